"""Hypothesis strategies for LTL text over the whole docs/translator.md syntax (aliases, compact forms)."""

from __future__ import annotations

from collections.abc import Sequence

from hypothesis import strategies as st

CONSTANTS = ["true", "false", "1", "0", "tt", "ff"]
UNARY = ["!", "~", "X ", "F ", "G ", "<> ", "[] "]
BINARY = ["&", "&&", "/\\", "|", "||", "\\/", "->", "=>", "<->", "<=>", "^", "xor"]
TEMPORAL = ["U", "W", "R", "V", "M"]


def formula_text(aps: Sequence[str], max_leaves: int = 12) -> st.SearchStrategy[str]:
    """Text of random formulas over `aps` (written as they must appear, quoted if needed)."""
    plain = [a for a in aps if not a.startswith('"')]
    compact = [f"{ops}{a}" for ops in ("GF", "FG", "XX", "GX") for a in plain[:1]]
    atoms = st.sampled_from([*aps, *CONSTANTS, *compact])

    def unary(x: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        return st.tuples(st.sampled_from(UNARY), x).map(lambda t: f"{t[0]}({t[1]})")

    def binary(x: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        def fmt(t: tuple[str, str, str, bool]) -> str:
            left, op, right, paren = t
            # Unparenthesised operands exercise precedence and associativity.
            return f"({left}) {op} ({right})" if paren else f"{left} {op} {right}"

        ops = st.sampled_from(BINARY + TEMPORAL)
        return st.tuples(x, ops, x, st.booleans()).map(fmt)

    return st.recursive(atoms, lambda x: unary(x) | binary(x), max_leaves=max_leaves)
