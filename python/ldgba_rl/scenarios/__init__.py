"""The paper's case studies (docs/reproduction.md) as scenario files; ``examples/`` at the repository root
links here, so the same files ship in the wheel."""

from __future__ import annotations

import difflib
from importlib import resources
from pathlib import Path


def names() -> list[str]:
    """Names of the shipped scenarios (file stems), sorted."""
    return sorted(p.name[: -len(".toml")] for p in resources.files(__name__).iterdir()
                  if p.name.endswith(".toml"))


def find(name: str | Path) -> Path:
    """`name` as a file path, or the shipped scenario of that name when no such file exists
    (how the command line and sweeps read a scenario argument)."""
    p = Path(name)
    if not p.exists() and str(name).removesuffix(".toml") in names():
        return path(str(name))
    return p


def suggest(name: str | Path) -> str:
    """A hint naming the shipped scenarios closest to `name` (difflib), or listing them all."""
    stem = Path(str(name)).name.removesuffix(".toml")
    close = difflib.get_close_matches(stem, names(), n=3, cutoff=0.6)
    if close:
        return f"did you mean {' or '.join(repr(c) for c in close)}?"
    return f"the shipped scenarios are {', '.join(names())}"


def resolve(name: str | Path) -> Path:
    """Like :func:`find`, but a name that is neither a file nor a shipped scenario raises
    ``FileNotFoundError`` suggesting the closest shipped names."""
    p = find(name)
    if not p.exists():
        raise FileNotFoundError(f"no scenario file or shipped scenario {str(name)!r}; {suggest(name)}")
    return p


def path(name: str) -> Path:
    """The file of a shipped scenario, by name (``"case1"`` or ``"case1.toml"``)."""
    stem = name[: -len(".toml")] if name.endswith(".toml") else name
    if stem not in names():
        raise FileNotFoundError(f"no shipped scenario named {name!r}; {suggest(name)}")
    return Path(str(resources.files(__name__).joinpath(f"{stem}.toml")))
