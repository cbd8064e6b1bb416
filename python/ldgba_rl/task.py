"""A task given where a formula is expected: LTL text, or a ``.hoa`` file of any acceptance.

``check MODEL TASK``, a scenario's ``formula`` and the reproduction scripts all read the task
through :func:`load_task`; the product converts a HOA automaton to an LDGBA when it needs to.
"""

from __future__ import annotations

import logging
import re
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
        aut = Automaton.from_hoa(text, index=index)
    except HoaError as e:
        raise HoaError(f"{path}: {e}") from None
    if _epsilon_by_name(text, aut):
        log.warning("%s: the AP \"%s\" is read as Mungojerrie's marker of ε-jumps; if it is a "
                    "label of the model, add the header line 'ldgba-epsilon: none'", path,
                    EPSILON_AP)
    return aut


def _epsilon_by_name(text: str, aut: Automaton) -> bool:
    """Whether reading `text` turned its AP "epsilon" into ε-jumps by that name alone."""
    declared = re.search(rf'^\s*AP:[^\n]*"{EPSILON_AP}"', text, re.MULTILINE) is not None
    return declared and EPSILON_AP not in aut.aps and "ldgba-epsilon:" not in text


def epsilon_by_name(task: str, aut: Automaton) -> bool:
    """Whether `aut`, read from the task `task`, took an AP named "epsilon" as the marker of
    ε-jumps by its name (a ``.hoa`` file without ``ldgba-epsilon:``)."""
    if not is_hoa_path(task):
        return False
    try:
        text = Path(task.strip()).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    return _epsilon_by_name(text, aut)


def refuse_epsilon_label(task: str, aut: Automaton, labels: Iterable[str], model: str) -> None:
    """A ``HoaError`` when `aut` read the AP "epsilon" of `task` as ε-jumps while the model
    has a label of that name: the file would then mean another task than the user's."""
    if EPSILON_AP in labels and epsilon_by_name(task, aut):
        raise HoaError(f"{task.strip()}: the AP \"{EPSILON_AP}\" marks ε-jumps by Mungojerrie's "
                       f"convention, but {model} has a label \"{EPSILON_AP}\": add the header "
                       f"line 'ldgba-epsilon: none' to read it as that label, or "
                       f"'ldgba-epsilon: \"{EPSILON_AP}\"' to keep the jumps")
