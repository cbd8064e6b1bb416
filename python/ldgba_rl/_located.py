"""Errors that say where: the message of an error raised inside a block gets a prefix naming
the file or table it came from, keeping the error's type and attributes (a ``ParseError``
keeps its offset, an ``UnknownApError`` its ``ap``)."""

from __future__ import annotations

from typing import Any

from ldgba_rl._ldgba import LdgbaError

__all__ = ["located"]


class located:
    """``with located("file.hoa"): ...``: prefix the message of an error of one of `kinds`
    (default every ``LdgbaError``) raised inside with `where`, unless it is one of `unless`."""

    def __init__(self, where: str, kinds: tuple[type[BaseException], ...] = (LdgbaError,),
                 unless: tuple[type[BaseException], ...] = ()) -> None:
        self.where, self.kinds, self.unless = where, kinds, unless

    def __enter__(self) -> None:
        return None

    def __exit__(self, tp: Any, exc: BaseException | None, tb: Any) -> bool:
        if isinstance(exc, self.kinds) and not isinstance(exc, self.unless) and exc.args:
            exc.args = (f"{self.where}: {exc.args[0]}", *exc.args[1:])
        return False
