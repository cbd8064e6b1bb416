"""A small TOML writer for scenario files (the standard library only reads TOML).

It writes what scenarios hold: strings (multi-line ones as ``\"\"\"`` blocks, so maps stay
readable), booleans, integers, floats, lists and tables.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from typing import Any

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE.match(k) else json.dumps(k, ensure_ascii=False)


def _string(s: str) -> str:
    if "\n" in s and "\r" not in s:
        # A newline right after the opening quotes is dropped by TOML readers, so the text
        # starts on its own line; backslashes and quotes are escaped as in basic strings.
        body = s.replace("\\", "\\\\").replace('"', '\\"')
        return f'"""\n{body}"""'
    return json.dumps(s, ensure_ascii=False)


def value(v: Any) -> str:
    """One TOML value (tables inline)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, Mapping):
        inner = ", ".join(f"{_key(str(k))} = {value(x)}" for k, x in v.items())
        return "{ " + inner + " }" if inner else "{}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _is_table_of_tables(v: Any) -> bool:
    return isinstance(v, Mapping) and bool(v) and all(isinstance(x, Mapping) for x in v.values())


def _table(lines: list[str], name: str, table: Mapping[str, Any]) -> None:
    subtables = []
    for k, v in table.items():
        if _is_table_of_tables(v):
            subtables.append((k, v))
        else:
            lines.append(f"{_key(k)} = {value(v)}")
    for k, v in subtables:
        lines.append("")
        lines.append(f"[{name}.{_key(k)}]")
        for sk, sv in v.items():
            lines.append(f"{_key(str(sk))} = {value(sv)}")


def dumps(doc: Mapping[str, Any]) -> str:
    """A TOML document: top-level tables become ``[sections]``; tables whose values are all
    tables (legends, regions) become ``[section.sub]`` with inline entries."""
    lines: list[str] = []
    tables = []
    for k, v in doc.items():
        if isinstance(v, Mapping):
            tables.append((k, v))
        else:
            lines.append(f"{_key(k)} = {value(v)}")
    for k, v in tables:
        lines.append("")
        lines.append(f"[{_key(k)}]")
        _table(lines, _key(k), v)
    return "\n".join(lines) + "\n"
