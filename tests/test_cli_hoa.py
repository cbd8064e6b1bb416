"""HOA files wherever a formula is accepted (issue 14): ``check MODEL FILE.hoa [--index K]``,
a scenario's ``formula = "task.hoa"`` (+ ``formula_index``) in ``check`` and ``train``, and
one-line errors with exit code 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import ldgba_rl as L
from ldgba_rl.cli import main
from ldgba_rl.scenario import Scenario

# a is seen with probability 1/2 at every step: GF a holds almost surely, FG a never.
MDP = {"aps": ["a"], "num_states": 2, "initial_state": 0,
       "transitions": [[0, "go", 1, 0.5], [0, "go", 0, 0.5], [1, "go", 0, 1.0]],
       "labels": [[1, ["a"], 1.0]]}


def _files(tmp: Path) -> tuple[Path, Path]:
    """The MDP file and a HOA file of two automata: GF a (our LDGBA), FG a (our DRA)."""
    (tmp / "m.json").write_text(json.dumps(MDP), encoding="utf-8")
    two = L.Automaton.from_ltl("GF a").to_hoa() + L.Automaton.from_ltl("FG a").to_dra().to_hoa()
    (tmp / "two.hoa").write_text(two, encoding="utf-8")
    return tmp / "m.json", tmp / "two.hoa"


def _check(argv: list[str], capsys: pytest.CaptureFixture[str]) -> float:
    assert main(["check", *argv]) == 0
    return float(json.loads(capsys.readouterr().out)["max_p_phi"])


def test_check_index_picks_an_automaton(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mdp, hoa = _files(tmp_path)
    assert _check([str(mdp), str(hoa), "--index", "0"], capsys) == pytest.approx(1.0)
    assert _check([str(mdp), str(hoa), "--index", "1"], capsys) == pytest.approx(0.0)


def _scenario(tmp: Path, extra: str = "") -> Path:
    text = (f'formula = "two.hoa"\n{extra}[mdp]\nkind = "json"\nfile = "m.json"\n'
            "[train]\nepisodes = 200\nhorizon = 20\n")
    (tmp / "sc.toml").write_text(text, encoding="utf-8")
    return tmp / "sc.toml"


def test_scenario_formula_may_be_a_hoa_file(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    _files(tmp_path)
    sc = _scenario(tmp_path, "formula_index = 1\n")
    assert Scenario.from_toml(sc).automaton().num_acceptance_sets == 2  # the DRA's pair
    assert _check([str(sc)], capsys) == pytest.approx(0.0)
    assert _check([str(sc), "--index", "0"], capsys) == pytest.approx(1.0)
    # train, then rerun the run folder's config.toml from elsewhere: the path is kept resolved.
    out = tmp_path / "run"
    assert main(["train", str(_scenario(tmp_path, "formula_index = 0\n")), "--out", str(out),
                 "--no-progress"]) == 0
    assert "probability 1.000000" in capsys.readouterr().out
    again = Scenario.from_toml(out / "config.toml")
    assert again.formula_index == 0 and Path(again.formula).is_absolute()
    assert again.automaton().num_states == 1


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["MDP", "HOA"], "holds 2 automata"),
        (["MDP", "HOA", "--index", "2"], "out of range"),
        (["MDP", "HOA", "--index", "-1"], "expected an integer >= 0"),
        (["MDP", "GF a", "--index", "1"], "applies to a .hoa file"),
        (["MDP", "MISSING.hoa"], "no such file"),
        (["SCENARIO"], "holds 2 automata"),
    ],
)
def test_check_hoa_errors_are_one_line(argv: list[str], message: str, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    mdp, hoa = _files(tmp_path)
    names = {"MDP": str(mdp), "HOA": str(hoa), "MISSING.hoa": str(tmp_path / "missing.hoa"),
             "SCENARIO": str(_scenario(tmp_path))}
    with pytest.raises(SystemExit) as info:
        main(["check", *(names.get(a, a) for a in argv)])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("ldgba-rl: error: ") and message in err and err.count("\n") == 1, err


def test_formula_index_needs_a_hoa_formula(tmp_path: Path) -> None:
    text = ('formula = "GF a"\nformula_index = 0\n[mdp]\nkind = "json"\ntext = \'\'\''
            + json.dumps(MDP) + "'''\n[train]\nepisodes = 1\nhorizon = 1\n")
    with pytest.raises(L.ScenarioError, match="formula_index applies to a .hoa file"):
        Scenario.from_text(text)


# An MDP whose label is called "epsilon": seen at the first step with probability 1/2, then
# never (state 1) or at every step (state 2). F epsilon and GF epsilon: 1/2.
EPS_MDP = {"aps": ["epsilon"], "num_states": 3, "initial_state": 0,
           "transitions": [[0, "go", 1, 0.5], [0, "go", 2, 0.5], [1, "go", 1, 1.0],
                           [2, "go", 2, 1.0]],
           "labels": [[2, ["epsilon"], 1.0]]}
HEAD = 'HOA: v1\nStart: 0\nAP: 1 "epsilon"\n{extra}acc-name: Buchi\nAcceptance: 1 Inf(0)\n--BODY--\n'
GF_EPS = "State: 0\n[0] 0 {0}\n[!0] 0\n--END--\n"  # Spot's GF epsilon: a self-loop marker edge
F_EPS = "State: 0\n[!0] 0\n[0] 1\nState: 1\n[t] 1 {0}\n--END--\n"  # also Mungojerrie's jump shape


def test_an_ap_named_epsilon_is_never_read_silently_as_jumps(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "m.json").write_text(json.dumps(EPS_MDP), encoding="utf-8")
    model = str(tmp_path / "m.json")

    def hoa(name: str, body: str, extra: str = "") -> str:
        (tmp_path / name).write_text(HEAD.format(extra=extra) + body, encoding="utf-8")
        return str(tmp_path / name)

    # Used as no marker is, it is the model's label, as the LTL formula reads it.
    assert _check([model, hoa("gf.hoa", GF_EPS)], capsys) == pytest.approx(0.5)
    assert _check([model, "GF epsilon"], capsys) == pytest.approx(0.5)
    # Shaped like a marker's jump while the model has the label: refused, with the remedy.
    with pytest.raises(SystemExit) as info:
        main(["check", model, hoa("f.hoa", F_EPS)])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "f.hoa" in err and "ldgba-epsilon: none" in err and "Traceback" not in err
    # The header item says which reading is meant.
    assert _check([model, hoa("f_none.hoa", F_EPS, "ldgba-epsilon: none\n")],
                  capsys) == pytest.approx(0.5)
    jumps = hoa("f_eps.hoa", F_EPS, 'ldgba-epsilon: "epsilon"\n')
    assert main(["check", model, jumps]) == 0  # the jump reading: every word accepted
    assert json.loads(capsys.readouterr().out)["max_p_phi"] == pytest.approx(1.0)


def test_an_acceptance_too_large_to_convert_names_the_file_and_the_remedy(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mdp, _ = _files(tmp_path)
    pairs = " & ".join(f"(Fin({2 * i}) | Inf({2 * i + 1}))" for i in range(9))
    marks = " ".join(str(i) for i in range(0, 18, 2))
    hoa = tmp_path / "streett9.hoa"
    hoa.write_text(f'HOA: v1\nStates: 1\nStart: 0\nAP: 1 "a"\nAcceptance: 18 {pairs}\n'
                   f"--BODY--\nState: 0\n[0] 0 {{{marks}}}\n[!0] 0\n--END--\n", encoding="utf-8")
    with pytest.raises(SystemExit) as info:
        main(["check", str(mdp), str(hoa)])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "streett9.hoa: the acceptance condition has more than 256 disjuncts" in err
    assert "autfilt --parity" in err and "Traceback" not in err


def test_the_epsilon_guess_is_the_reader_s_for_the_automaton_chosen(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture,
) -> None:
    (tmp_path / "m.json").write_text(json.dumps(EPS_MDP), encoding="utf-8")
    model = str(tmp_path / "m.json")
    # The AP list split over lines, as HOA allows: still the marker's shape, still refused.
    split = (HEAD.format(extra="") + F_EPS).replace('AP: 1 "epsilon"', 'AP: 1\n  "epsilon"')
    (tmp_path / "split.hoa").write_text(split, encoding="utf-8")
    with pytest.raises(SystemExit):
        main(["check", model, str(tmp_path / "split.hoa")])
    assert "ldgba-epsilon: none" in capsys.readouterr().err
    # A stream: automaton 0 is GF epsilon (ordinary), automaton 1 the marker's shape.
    stream = HEAD.format(extra="") + GF_EPS + HEAD.format(extra="") + F_EPS
    (tmp_path / "two.hoa").write_text(stream, encoding="utf-8")
    caplog.clear()
    assert _check([model, str(tmp_path / "two.hoa"), "--index", "0"], capsys) == pytest.approx(0.5)
    assert not [r for r in caplog.records if "ε-jumps" in r.getMessage()]
    with pytest.raises(SystemExit):
        main(["check", model, str(tmp_path / "two.hoa"), "--index", "1"])
    assert "two.hoa" in capsys.readouterr().err
    # A scenario whose formula is such a file: check and train refuse it alike.
    (tmp_path / "sc.toml").write_text(
        'formula = "split.hoa"\n[mdp]\nkind = "json"\nfile = "m.json"\n'
        "[train]\nepisodes = 10\nhorizon = 5\n", encoding="utf-8")
    for command in (["check"], ["train", "--out", str(tmp_path / "run"), "--no-progress"]):
        with pytest.raises(SystemExit):
            main([command[0], str(tmp_path / "sc.toml"), *command[1:]])
        assert "ldgba-epsilon: none" in capsys.readouterr().err
