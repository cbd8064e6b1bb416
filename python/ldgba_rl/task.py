"""A task given where a formula is expected: LTL text, or a ``.hoa`` file of any acceptance.

``check MODEL TASK``, a scenario's ``formula`` and the reproduction scripts all read the task
through :func:`load_task`; the product converts a HOA automaton to an LDGBA when it needs to.
"""

from __future__ import annotations

from pathlib import Path

from ldgba_rl._ldgba import Automaton, HoaError

__all__ = ["is_hoa_path", "load_task"]


def is_hoa_path(task: str) -> bool:
    """Whether `task` names a HOA file (it ends in ``.hoa``) rather than an LTL formula."""
    return task.strip().lower().endswith(".hoa")


def load_task(task: str, index: int | None = None) -> Automaton:
    """The automaton of `task`: ``Automaton.from_hoa`` of the file for a ``.hoa`` path
    (`index`, 0-based, picks one automaton of a file holding several), else
    ``Automaton.from_ltl``. A missing or unreadable file is an ``OSError``; `index` with a
    formula, or a HOA error, a ``HoaError`` naming the file."""
    if not is_hoa_path(task):
        if index is not None:
            raise HoaError(f"an automaton index ({index}) applies to a .hoa file, not to the "
                           f"formula {task!r}")
        return Automaton.from_ltl(task)
    path = Path(task.strip())
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise HoaError(f"{path}: not UTF-8 text ({e.reason})") from None
    try:
        return Automaton.from_hoa(text, index=index)
    except HoaError as e:
        raise HoaError(f"{path}: {e}") from None
