"""The exception tree and the attributes that locate a problem."""

from __future__ import annotations

from pathlib import Path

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
        ldgba_rl.CheckpointError,
        ldgba_rl.MemoryLimitError,
        ldgba_rl.InternalError,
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
        "MemoryLimitError",
        "InternalError",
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
        "CheckpointError",
        "Feasibility",
        "Evaluation",
        "Guidance",
        "feasibility",
        "feasibility_of",
        "evaluate",
        "compare_optimum",
        "guidance",
        "least_violation",
        "optimal_policy",
        "sweep",
        "export_mdp",
        "export_product",
        "Product",
        "param_specs",
        "check_params",
        "defaults",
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


# One test per row of docs/errors.md that the tests above do not already cover (they cover
# syntax errors with their offset, HOA positions, unknown APs and the plain state cap).

WIDE = " | ".join(f"G(a{i} | X b{i})" for i in range(9))
"""Nine disjuncts whose translation used to run for minutes under any state cap."""


def test_state_cap_stops_a_construction_blow_up() -> None:
    # The work budget derived from max_states turns minutes of guessing into the cap error.
    with pytest.raises(StateLimitError) as info:
        Automaton.from_ltl(f"({WIDE}) & GF c", max_states=1000)
    assert info.value.limit == 1000


def test_too_many_aps_raise_translate_error() -> None:
    text = " & ".join(f"GF p{i}" for i in range(65))
    with pytest.raises(TranslateError, match="65 atomic propositions"):
        Automaton.from_ltl(text)


_ONE_STATE = '{"aps": [], "num_states": 1, "transitions": [[0, "a", 0, %s]]}'


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (_ONE_STATE % "0.5", r"sum to 0\.5, not 1"),
        (_ONE_STATE % "-0.1", r"probability -0\.1 .* not a number in \[0, 1\]"),
        (_ONE_STATE % "NaN", r"line 1, column"),
        ('{"aps": [], "num_states": 0, "transitions": []}', r"0"),
        ('{"aps": [], "num_states": 1000000000000, "transitions": []}', r"limit"),
        ('{"aps": [], "num_states": 1, "initial_state": 3, "transitions": []}', r"initial"),
    ],
)
def test_bad_mdp_json_raises_mdp_error(text: str, pattern: str) -> None:
    with pytest.raises(ldgba_rl.MdpError, match=pattern):
        ldgba_rl.MDP.from_json(text)


def test_undeclared_label_ap_raises_unknown_ap_error() -> None:
    text = ('{"aps": ["a"], "num_states": 1, "transitions": [[0, "a", 0, 1]],'
            ' "labels": [[0, ["b"], 1]]}')
    with pytest.raises(UnknownApError, match=r"'b' in labels\[0\]") as info:
        ldgba_rl.MDP.from_json(text)
    assert info.value.ap == "b"


@pytest.mark.parametrize(
    ("grid_map", "legend", "start", "refine", "pattern"),
    [
        ("", {}, (0, 0), 1, r"empty|no free"),
        (". #\n. .", {}, (0, 1), 1, r"wall"),
        (". .\n. .", {}, (5, 0), 1, r"outside|out of"),
        (". A", {"A": {"a": float("nan")}}, (0, 0), 1, r"probability|\[0, 1\]"),
        (". A", {"A": {"a": -0.5}}, (0, 0), 1, r"probability|\[0, 1\]"),
        (". .", {}, (0, 0), 10**6, r"limit"),
    ],
)
def test_bad_grid_raises_mdp_error(
    grid_map: str, legend: dict[str, dict[str, float]], start: tuple[int, int], refine: int,
    pattern: str,
) -> None:
    with pytest.raises(ldgba_rl.MdpError, match=pattern):
        ldgba_rl.MDP.csrl_grid(grid_map, legend, start, 0.9, refine=refine)


def test_product_over_the_pair_cap_raises_product_error() -> None:
    mdp = ldgba_rl.MDP.csrl_grid(". A\n. B", {"A": {"a": 1.0}, "B": {"b": 1.0}}, (0, 0), 0.9)
    with pytest.raises(ldgba_rl.ProductError, match="too large"):
        ldgba_rl.RelaxedProduct(mdp, Automaton.from_ltl("GF a & GF b"), max_pairs=1)


def test_q_tables_beyond_the_memory_limit_raise_memory_limit_error(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    mdp = ldgba_rl.MDP.csrl_grid(". A", {"A": {"a": 1.0}}, (0, 0), 0.9)
    product = ldgba_rl.RelaxedProduct(mdp, Automaton.from_ltl("GF a"))
    # Bytes: a product this small needs a few hundred.
    monkeypatch.setenv("LDGBA_RL_MAX_MEMORY", "16")
    with pytest.raises(ldgba_rl.MemoryLimitError, match="LDGBA_RL_MAX_MEMORY") as info:
        ldgba_rl.Trainer(product, episodes=1, horizon=1)
    assert info.value.needed > info.value.limit == 16
    with pytest.raises(ldgba_rl.MemoryLimitError):
        ldgba_rl.TrainerGroup(product, seeds=[0, 1], episodes=1, horizon=1)
    monkeypatch.setenv("LDGBA_RL_MAX_MEMORY", "1G")
    ldgba_rl.Trainer(product, episodes=1, horizon=1)


def test_bad_hyper_parameters_raise_train_error() -> None:
    mdp = ldgba_rl.MDP.csrl_grid(". A", {"A": {"a": 1.0}}, (0, 0), 0.9)
    product = ldgba_rl.RelaxedProduct(mdp, Automaton.from_ltl("GF a"))
    with pytest.raises(ldgba_rl.TrainError):
        ldgba_rl.Trainer(product, episodes=-1, horizon=1)
    with pytest.raises(ldgba_rl.TrainError):
        ldgba_rl.RelaxedProduct(mdp, Automaton.from_ltl("GF a"), gamma=float("nan"))


def test_policy_file_errors_name_the_file(tmp_path: Path) -> None:
    missing = tmp_path / "missing.json"
    with pytest.raises(ldgba_rl.PolicyFileError) as info:
        ldgba_rl.Policy.load(missing)
    assert info.value.path == str(missing)
    wrong = tmp_path / "wrong.json"
    wrong.write_text('{"format": "ldgba-rl-policy", "version": 999}')
    with pytest.raises(ldgba_rl.PolicyFileError, match="version 999"):
        ldgba_rl.Policy.load(wrong)
    other = tmp_path / "other.json"
    other.write_text('{"format": "something-else", "version": 1}')
    with pytest.raises(ldgba_rl.PolicyFileError, match="format"):
        ldgba_rl.Policy.load(other)


def test_scenario_errors_locate_the_problem(tmp_path: Path) -> None:
    with pytest.raises(ldgba_rl.ScenarioError, match="cannot read"):
        ldgba_rl.Scenario.from_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[mdp\n")
    with pytest.raises(ldgba_rl.ScenarioError, match="invalid TOML") as info:
        ldgba_rl.Scenario.from_toml(bad)
    assert info.value.line == 1


def test_cli_turns_the_state_cap_into_exit_code_2(capsys: pytest.CaptureFixture[str]) -> None:
    from ldgba_rl.cli import main

    with pytest.raises(SystemExit) as info:
        main(["translate", "--max-states", "1000", f"({WIDE}) & GF c"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["ldgba-rl: error: state limit of 1000 exceeded while translating the formula"]
