"""Formula: parsing, printing, equality, normal forms."""

from __future__ import annotations

import pickle

import pytest
from hypothesis import given, settings

from ldgba_rl import Formula, parse_ltl
from ltl_strategies import formula_text

EXAMPLES = [
    "a",
    "true",
    "false",
    "!a",
    "G (a & b)",
    "GF b1 & GF b2 & GF b3 & G !obs",
    "a U (b U (c U d))",
    "(a U b) U c",
    "a -> b -> c",
    "(a -> b) -> c",
    "a <-> b xor c",
    "F G a | X X b",
    "a W b R c M d V e",
    '"door open" U "Fx"',
    "GF (sply -> X (!sply U (b1 | b2 | b3)))",
    "~a && []<>b || c /\\ d \\/ e => f <=> g ^ h",
]


@pytest.mark.parametrize("text", EXAMPLES)
def test_printed_text_parses_back_to_an_equal_formula(text: str) -> None:
    f = parse_ltl(text)
    g = parse_ltl(str(f))
    assert g == f
    assert str(g) == str(f)
    assert hash(g) == hash(f)


def test_compact_forms_read_as_nested_operators() -> None:
    assert parse_ltl("GFa") == parse_ltl("G (F a)")
    assert parse_ltl("XXb") == parse_ltl("X X b")


def test_aps_in_order_of_occurrence() -> None:
    assert parse_ltl("GF b2 & GF b1 & G !obs & F b2").aps == ["b2", "b1", "obs"]
    assert parse_ltl("true").aps == []
    assert parse_ltl('G "door open"').aps == ["door open"]


def test_formula_constructor_equals_parse_ltl_and_repr_evaluates_back() -> None:
    f = parse_ltl("a U (b & X c)")
    assert Formula("a U (b & X c)") == f
    r = repr(f)
    assert r.startswith("Formula(") and r.endswith(")")
    assert eval(r, {"Formula": Formula}) == f


def test_equality_is_by_printed_text_and_not_with_str() -> None:
    f = parse_ltl("a & b")
    assert f == parse_ltl("a & b")
    assert f != "a & b"
    assert f != parse_ltl("a | b")
    assert len({f, parse_ltl("a & b"), parse_ltl("a | b")}) == 2


def test_pickle_round_trip() -> None:
    f = parse_ltl("GF a -> G (b U c)")
    assert pickle.loads(pickle.dumps(f)) == f


def test_size_counts_tree_nodes() -> None:
    assert parse_ltl("a").size == 1
    assert parse_ltl("!a").size == 2
    assert parse_ltl("G (a U b)").size == 4


def test_nnf_and_simplify_return_new_formulas_in_nnf() -> None:
    f = parse_ltl("!(a U b) -> G !F c")
    n = f.nnf()
    s = f.simplify()
    assert isinstance(n, Formula) and isinstance(s, Formula)
    for g in (n, s):
        text = str(g)
        assert "->" not in text and "<->" not in text
        assert parse_ltl(text) == g
    assert str(f) == str(parse_ltl("!(a U b) -> G !F c"))  # unchanged


def test_simplify_merges_like_operators() -> None:
    assert parse_ltl("G a & G b").simplify() == parse_ltl("G (a & b)").simplify()
    assert parse_ltl("X a & X b").simplify().size <= parse_ltl("X (a & b)").size


@settings(max_examples=300, deadline=None)
@given(formula_text(["a", "b", "c", "p_1", '"door open"']))
def test_print_parse_round_trip_on_random_text(text: str) -> None:
    f = parse_ltl(text)
    g = parse_ltl(str(f))
    assert g == f
    assert str(g) == str(f)
    assert set(g.aps) <= {"a", "b", "c", "p_1", "door open"}
