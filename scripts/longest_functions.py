"""The longest Rust functions of some folders (lines from `fn` to its closing brace).

Usage: python scripts/longest_functions.py crates/ldgba_core/src/product ... [--top N]
Brace counting ignores strings and comments well enough for this code base's style.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

FN = re.compile(r"^\s*(pub(\([a-z]+\))?\s+)?(const\s+)?(unsafe\s+)?fn\s+(\w+)")


def functions(path: Path) -> list[tuple[int, str, int]]:
    """(length, name, first line) of every function in a file, test modules excluded."""
    lines = path.read_text(encoding="utf-8").splitlines()
    out: list[tuple[int, str, int]] = []
    stop = next((i for i, line in enumerate(lines) if line.strip() == "#[cfg(test)]"), len(lines))
    i = 0
    while i < stop:
        m = FN.match(lines[i])
        if not m:
            i += 1
            continue
        depth, j, opened = 0, i, False
        while j < len(lines):
            code = re.sub(r'"(\\.|[^"\\])*"|//.*', "", lines[j])
            depth += code.count("{") - code.count("}")
            opened = opened or "{" in code
            if opened and depth <= 0 or (not opened and code.rstrip().endswith(";")):
                break
            j += 1
        out.append((j - i + 1, m.group(5), i + 1))
        i = j + 1 if opened else i + 1
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--top", type=int, default=3)
    args = ap.parse_args()
    for folder in args.folders:
        found = [(n, f"{p}:{line} {name}") for p in sorted(Path(folder).rglob("*.rs"))
                 for n, name, line in functions(p)]
        found.sort(reverse=True)
        print(folder)
        for n, where in found[: args.top]:
            print(f"  {n:4d} lines  {where}")


if __name__ == "__main__":
    main()
