"""The `ldgba-rl` command line, run as a subprocess like a user would."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from ldgba_rl import Automaton, __version__

PHI1 = "GF b1 & GF b2 & GF b3 & G !obs"
JSON_KEYS = {"states", "acceptance_sets", "aps", "epsilon_edges", "deterministic_states"}

Proc = subprocess.CompletedProcess[str]
RunCli = Callable[..., Proc]  # the `cli` fixture of conftest.py


def terminated(text: str) -> str:
    """The CLI ends every automaton's output with a newline."""
    return text if text.endswith("\n") else text + "\n"


def assert_one_line_error(proc: Proc) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("ldgba-rl: error: ")
    assert "Traceback" not in proc.stderr


def test_help(cli: RunCli) -> None:
    proc = cli("--help")
    assert proc.returncode == 0
    assert "translate" in proc.stdout
    assert proc.stdout.startswith("usage: ldgba-rl")


def test_translate_help(cli: RunCli) -> None:
    proc = cli("translate", "--help")
    assert proc.returncode == 0
    for option in ("--format", "--epsilon", "--construction", "--max-states", "-F"):
        assert option in proc.stdout


def test_version(cli: RunCli) -> None:
    proc = cli("--version")
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"ldgba-rl {__version__}"


def test_json_summary(cli: RunCli) -> None:
    proc = cli("translate", PHI1, "--format", "summary")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1
    summary = json.loads(lines[0])
    assert set(summary) == JSON_KEYS
    aut = Automaton.from_ltl(PHI1)
    assert summary == {
        "states": aut.num_states,
        "acceptance_sets": 3,
        "aps": aut.aps,
        "epsilon_edges": aut.num_epsilon_edges,
        "deterministic_states": aut.deterministic_states(),
    }
    assert sorted(summary["aps"]) == ["b1", "b2", "b3", "obs"]


def test_hoa_is_the_default_format(cli: RunCli) -> None:
    proc = cli("translate", PHI1)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("HOA: v1")
    assert proc.stdout == terminated(Automaton.from_ltl(PHI1).to_hoa())


def test_hoa_keep_epsilon(cli: RunCli) -> None:
    proc = cli("translate", "FG a", "--epsilon", "keep")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == terminated(Automaton.from_ltl("FG a").to_hoa(epsilon="keep"))
    assert '"epsilon"' in proc.stdout


def test_dot_format(cli: RunCli) -> None:
    proc = cli("translate", "a U b", "--format", "dot")
    assert proc.returncode == 0, proc.stderr
    assert "digraph" in proc.stdout


@pytest.mark.parametrize("construction", ["symmetric", "asymmetric"])
def test_construction_option(cli: RunCli, construction: str) -> None:
    proc = cli("translate", "GF a & FG b", "--format", "summary", "--construction", construction)
    assert proc.returncode == 0, proc.stderr
    expected = Automaton.from_ltl("GF a & FG b", construction=construction)
    assert json.loads(proc.stdout)["states"] == expected.num_states


def test_malformed_formula_exits_2_with_one_line(cli: RunCli) -> None:
    proc = cli("translate", "G (a & b")
    assert_one_line_error(proc)
    assert proc.stdout == ""
    assert "G (a & b" in proc.stderr


def test_state_cap_exits_2(cli: RunCli) -> None:
    proc = cli("translate", "a U (b U (c U d))", "--max-states", "1")
    assert_one_line_error(proc)
    assert "state limit" in proc.stderr


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["frobnicate"],
        ["translate"],
        ["translate", "a", "--format", "xml"],
        ["translate", "a", "--epsilon", "drop"],
        ["translate", "a", "--construction", "fastest"],
        ["translate", "a", "--max-states", "0"],
        ["translate", "a", "--max-states", "many"],
        ["translate", "a", "--no-such-option"],
        ["translate", "a", "-F", "formulas.txt"],
    ],
)
def test_bad_options_exit_2_with_one_line(cli: RunCli, args: list[str]) -> None:
    assert_one_line_error(cli(*args))


def test_missing_file_exits_2(cli: RunCli) -> None:
    proc = cli("translate", "-F", "no-such-file.txt")
    assert_one_line_error(proc)
    assert "no-such-file.txt" in proc.stderr


FILE_TEXT = """# case studies
GF b1 & GF b2 & GF b3 & G !obs

  # indented comment
a U b
FG a
"""


def test_file_mode_json_one_object_per_formula(cli: RunCli, tmp_path: Path) -> None:
    (tmp_path / "formulas.txt").write_text(FILE_TEXT, encoding="utf-8")
    proc = cli("translate", "-F", "formulas.txt", "--format", "summary")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 3
    for line, formula in zip(lines, [PHI1, "a U b", "FG a"]):
        summary = json.loads(line)
        assert set(summary) == JSON_KEYS
        assert summary["states"] == Automaton.from_ltl(formula).num_states
        assert summary["aps"] == Automaton.from_ltl(formula).aps


def test_file_mode_hoa_in_order(cli: RunCli, tmp_path: Path) -> None:
    (tmp_path / "formulas.txt").write_text(FILE_TEXT, encoding="utf-8")
    proc = cli("translate", "-F", "formulas.txt")
    assert proc.returncode == 0, proc.stderr
    expected = "".join(terminated(Automaton.from_ltl(f).to_hoa()) for f in [PHI1, "a U b", "FG a"])
    assert proc.stdout == expected
    assert proc.stdout.count("--END--") == 3


def test_file_mode_from_stdin(cli: RunCli) -> None:
    proc = cli("translate", "-F", "-", "--format", "json", stdin="a U b\n\nGF a\n")
    assert proc.returncode == 0, proc.stderr
    assert len(proc.stdout.splitlines()) == 2


def test_file_mode_error_names_the_line(cli: RunCli, tmp_path: Path) -> None:
    (tmp_path / "formulas.txt").write_text("a U b\n# fine\nG (a & b\nF a\n", encoding="utf-8")
    proc = cli("translate", "-F", "formulas.txt", "--format", "json")
    assert_one_line_error(proc)
    assert "formulas.txt:3:" in proc.stderr
    # The formula before the bad line was already translated and printed.
    assert len(proc.stdout.splitlines()) == 1


def test_json_is_the_exact_automaton(cli: RunCli) -> None:
    proc = cli("translate", "-f", PHI1, "-f", "FG a", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 2
    for line, formula in zip(lines, [PHI1, "FG a"]):
        assert Automaton.from_json(line) == Automaton.from_ltl(formula)


def test_automaton_json_round_trip() -> None:
    import pickle

    for formula in [PHI1, "FG a", "a U b", "GF a & FG b"]:
        aut = Automaton.from_ltl(formula)
        back = Automaton.from_json(aut.to_json())
        assert back == aut and back.to_hoa(epsilon="keep") == aut.to_hoa(epsilon="keep")
        assert pickle.loads(pickle.dumps(aut)) == aut
    dra = Automaton.from_ltl("GF a").to_dra()
    assert Automaton.from_json(dra.to_json()) == dra  # Rabin acceptance kept
    assert Automaton.from_ltl("GF a") != Automaton.from_ltl("FG a")
    with pytest.raises(ValueError, match="invalid automaton JSON"):
        Automaton.from_json('{"aps": []}')
    with pytest.raises(ValueError, match="invalid automaton JSON"):
        Automaton.from_json("{")


def test_spot_style_inputs_in_order(cli: RunCli, tmp_path: Path) -> None:
    (tmp_path / "f.csv").write_text('name,formula\nfirst,"a U b"\nsecond,FG a\n', encoding="utf-8")
    (tmp_path / "plain.txt").write_text("GF a\n", encoding="utf-8")
    proc = cli("translate", "-F", "f.csv/-2", "-f", "a", "-F", "plain.txt", "--format", "summary")
    assert proc.returncode == 0, proc.stderr
    states = [json.loads(line)["states"] for line in proc.stdout.splitlines()]
    expected = [Automaton.from_ltl(f).num_states for f in ["a U b", "FG a", "a", "GF a"]]
    assert states == expected
    proc = cli("translate", "-F", "f.csv/5")
    assert_one_line_error(proc)
    assert "f.csv:1: no column 5" in proc.stderr
    proc = cli("translate", "-F", "f.csv/2")  # the header "formula" is an AP formula
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count("--END--") == 3
