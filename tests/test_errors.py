"""The exception tree and the attributes that locate a problem."""

from __future__ import annotations

import pytest

import ldgba_rl
from ldgba_rl import (
    Automaton,
    HoaError,
    LdgbaError,
    ParseError,
    StateLimitError,
    TranslateError,
    UnknownApError,
    parse_ltl,
)


@pytest.mark.parametrize(
    "cls",
    [
        ParseError,
        HoaError,
        StateLimitError,
        TranslateError,
        UnknownApError,
        ldgba_rl.MdpError,
        ldgba_rl.ProductError,
        ldgba_rl.TrainError,
        ldgba_rl.PolicyFileError,
        ldgba_rl.ScenarioError,
        ldgba_rl.AnalysisError,
    ],
)
def test_every_error_derives_from_ldgba_error(cls: type[Exception]) -> None:
    assert issubclass(cls, LdgbaError)
    assert cls.__module__ == "ldgba_rl"


def test_base_is_an_ordinary_exception() -> None:
    # A plain `except Exception` must catch everything we raise on bad input.
    assert issubclass(LdgbaError, Exception)
    assert LdgbaError.__module__ == "ldgba_rl"


def test_public_names() -> None:
    expected = {
        "parse_ltl",
        "Formula",
        "Automaton",
        "LdgbaError",
        "ParseError",
        "HoaError",
        "StateLimitError",
        "TranslateError",
        "UnknownApError",
        "MdpError",
        "ProductError",
        "TrainError",
        "PolicyFileError",
        "ScenarioError",
        "MDP",
        "RelaxedProduct",
        "Trainer",
        "TrainerGroup",
        "Policy",
        "Scenario",
        "TrainResult",
        "TrainingInterrupted",
        "train",
        "train_many",
        "rollout_summary",
        "__version__",
        "AnalysisError",
        "Feasibility",
        "Evaluation",
        "Guidance",
        "feasibility",
        "evaluate",
        "compare_optimum",
        "guidance",
        "optimal_policy",
        "sweep",
        "export_mdp",
        "export_product",
    }
    assert set(ldgba_rl.__all__) == expected
    assert all(hasattr(ldgba_rl, name) for name in expected)
    assert isinstance(ldgba_rl.__version__, str) and ldgba_rl.__version__


def test_parse_error_locates_the_missing_parenthesis() -> None:
    text = "G (a & b"
    with pytest.raises(ParseError) as info:
        parse_ltl(text)
    err = info.value
    assert err.offset == len(text)
    assert err.input == text
    lines = str(err).splitlines()
    assert "')'" in lines[0]
    # The caret excerpt follows the one-line message: the input, then a caret under the offset.
    assert lines[-2] == text
    assert lines[-1] == " " * len(text) + "^"


@pytest.mark.parametrize("text", ["", "a &", "(a", "a U", "a b", "!", "a ) b", "G (a"])
def test_malformed_formulas_raise_parse_error(text: str) -> None:
    with pytest.raises(ParseError) as info:
        parse_ltl(text)
    assert 0 <= info.value.offset <= len(text.encode())


def test_translation_of_malformed_text_raises_parse_error() -> None:
    with pytest.raises(ParseError):
        Automaton.from_ltl("G (a & b")


def test_hoa_error_has_line_and_column() -> None:
    with pytest.raises(HoaError) as info:
        Automaton.from_hoa("this is not HOA")
    assert info.value.line >= 1
    assert info.value.column >= 1


def test_hoa_error_points_at_the_bad_line() -> None:
    text = "HOA: v1\nStates: 1\n@@@ garbage\n"
    with pytest.raises(HoaError) as info:
        Automaton.from_hoa(text)
    assert info.value.line == 3


def test_state_limit_error() -> None:
    with pytest.raises(StateLimitError) as info:
        Automaton.from_ltl("a U (b U (c U d))", max_states=1)
    assert info.value.limit == 1
    assert "1" in str(info.value)


def test_unknown_ap_names_the_ap_and_lists_the_known_ones() -> None:
    aut = Automaton.from_ltl("GF a & GF b")
    with pytest.raises(UnknownApError) as info:
        aut.accepts([], [{"a", "zebra"}])
    err = info.value
    assert err.ap == "zebra"
    assert sorted(err.aps) == ["a", "b"]
    assert "zebra" in str(err) and "'a'" in str(err) and "'b'" in str(err)
