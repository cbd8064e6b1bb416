"""A task given where a formula is expected: LTL text, or a ``.hoa`` file of any acceptance.

``check MODEL TASK``, a scenario's ``formula`` and the reproduction scripts all read the task
through :func:`load_task`; the product converts a HOA automaton to an LDGBA when it needs to.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from pathlib import Path

from ldgba_rl._ldgba import Automaton, HoaError

__all__ = ["epsilon_by_name", "is_hoa_path", "load_task", "refuse_epsilon_label"]

log = logging.getLogger(__name__)

EPSILON_AP = "epsilon"
"""The AP name that marks ε-jumps in HOA files without ``ldgba-epsilon:`` (Mungojerrie's
convention, docs/formats.md)."""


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
        aut, guessed = Automaton.from_hoa_guessing(text, index=index)
    except HoaError as e:
        raise HoaError(f"{path}: {e}") from None
    if guessed:
        log.warning("%s: the AP \"%s\" is read as Mungojerrie's marker of ε-jumps; if it is a "
                    "label of the model, add the header line 'ldgba-epsilon: none'", path,
                    EPSILON_AP)
    return aut


def epsilon_by_name(task: str | None, index: int | None = None) -> bool:
    """Whether the automaton of the task `task` (its `index`-th, for a ``.hoa`` file) takes an
    AP named "epsilon" as the marker of ε-jumps by its name alone (no ``ldgba-epsilon:``)."""
    if task is None or not is_hoa_path(task):
        return False
    try:
        text = Path(task.strip()).read_text(encoding="utf-8")
        return Automaton.from_hoa_guessing(text, index=index)[1]
    except (OSError, UnicodeDecodeError, HoaError):
        return False


def refuse_epsilon_label(task: str | None, index: int | None, labels: Iterable[str],
                         model: str) -> None:
    """A ``HoaError`` when the task's automaton reads the AP "epsilon" as ε-jumps by its name
    while the model has a label of that name: the file would then mean another task than the
    user's (docs/formats.md, "ε-jumps")."""
    if task is not None and EPSILON_AP in labels and epsilon_by_name(task, index):
        raise HoaError(f"{task.strip()}: the AP \"{EPSILON_AP}\" marks ε-jumps by Mungojerrie's "
                       f"convention, but {model} has a label \"{EPSILON_AP}\": add the header "
                       f"line 'ldgba-epsilon: none' to read it as that label, or "
                       f"'ldgba-epsilon: \"{EPSILON_AP}\"' to keep the jumps")
