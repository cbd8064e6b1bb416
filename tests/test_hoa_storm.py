"""``check MODEL FILE.hoa`` equals ``check MODEL FORMULA`` and Storm's ``Pmax=? [φ]`` (issue 14).

Automata of every acceptance kind, each with the LTL formula of its language: the DRAs our own
``to_dra()`` writes (read back from their HOA), hand-written parity automata (min/max,
even/odd, state- and transition-based), co-Büchi, generalized co-Büchi, Streett, generalized
Rabin, ``t`` acceptance, and nondeterministic Büchi automata that are not limit-deterministic
(a product built on them directly gave 0 or 0.5 where the optimum is 1).  On random MDPs
(``test_storm.random_mdp``) ``feasibility(mdp, Automaton.from_hoa(text))`` and the command
``ldgba-rl check MDP.json FILE.hoa`` must give max Pr(φ) of the formula and Storm's value
within 1e-6.
"""

from __future__ import annotations

import json
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from test_storm import Tree, fold, ours, random_mdp, random_tree, storm, storm_max

import ldgba_rl as L
from ldgba_rl.cli import main

pytest.importorskip("stormpy")

TOLERANCE = 1e-6

A, B, C = ("ap", "a"), ("ap", "b"), ("ap", "c")


def _not(t: Tree) -> Tree:
    return ("!", t)


def _or(*ts: Tree) -> Tree:
    out = ts[0]
    for t in ts[1:]:
        out = ("|", out, t)
    return out


def _and(*ts: Tree) -> Tree:
    out = ts[0]
    for t in ts[1:]:
        out = ("&", out, t)
    return out


def one_state(aps: list[str], acc_name: str, acceptance: str,
              marks: Any, version: str = "v1") -> str:
    """A one-state deterministic, complete automaton with transition-based marks: every
    letter (a tuple of booleans over `aps`) gets the edge ``marks(letter)``."""
    lines = [f"HOA: {version}", "States: 1", "Start: 0",
             f"AP: {len(aps)} " + " ".join(f'"{p}"' for p in aps),
             f"acc-name: {acc_name}", f"Acceptance: {acceptance}",
             "properties: trans-acc deterministic complete", "--BODY--", "State: 0"]
    for bits in range(2 ** len(aps)):
        letter = tuple(bool(bits >> i & 1) for i in range(len(aps)))
        cube = "&".join(str(i) if v else f"!{i}" for i, v in enumerate(letter))
        ms = marks(*letter)
        tail = " {" + " ".join(map(str, ms)) + "}" if ms else ""
        lines.append(f"[{cube}] 0{tail}")
    return "\n".join(lines + ["--END--", ""])


def _hoa(header: str, body: str) -> str:
    return f"HOA: v1\n{header.strip()}\n--BODY--\n{body.strip()}\n--END--\n"


# Nondeterministic Büchi automata, not limit-deterministic: an accepting SCC has a choice.
NBA_GF = _hoa(
    'States: 2\nStart: 0\nAP: 1 "a"\nacc-name: Buchi\nAcceptance: 1 Inf(0)',
    "State: 0\n[t] 0\n[0] 1 {0}\nState: 1\n[t] 0",
)
NBA_FG = _hoa(
    'States: 3\nStart: 0\nAP: 1 "a"\nacc-name: Buchi\nAcceptance: 1 Inf(0)',
    "State: 0\n[t] 0\n[0] 1\nState: 1\n[0] 1 {0}\n[0] 2\nState: 2\n[0] 1 {0}",
)
NBA_F_AA = _hoa(
    'States: 3\nStart: 0\nAP: 1 "a"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n'
    "properties: state-acc",
    "State: 0\n[t] 0\n[0] 1\nState: 1\n[0] 2\n[!0] 0\nState: 2 {0}\n[t] 2\n[t] 0",
)
NBA_GF_OR_GF_NOT = _hoa(
    'States: 3\nStart: 0\nAP: 1 "a"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n'
    "properties: state-acc",
    "State: 0\n[0] 1\n[!0] 2\n[t] 0\nState: 1 {0}\n[t] 0\nState: 2 {0}\n[t] 0",
)
NGBA_GF_GF = _hoa(
    'States: 2\nStart: 0\nAP: 2 "a" "b"\nacc-name: generalized-Buchi 2\n'
    "Acceptance: 2 Inf(0) & Inf(1)",
    "State: 0\n[t] 0\n[0] 1 {0}\n[1] 1 {1}\nState: 1\n[t] 0",
)
# State-based parity max even: the state remembers the kind of the last letter.
_LAST = "[1] 0\n[0&!1] 1\n[!0&!1] 2"
DPA_MAX_EVEN = _hoa(
    'States: 3\nStart: 2\nAP: 2 "a" "b"\nacc-name: parity max even 3\n'
    "Acceptance: 3 Inf(2) | (Fin(1) & Inf(0))\nproperties: state-acc deterministic",
    f"State: 0 {{2}}\n{_LAST}\nState: 1 {{1}}\n{_LAST}\nState: 2 {{0}}\n{_LAST}",
)

# (name, HOA text, formula of its language, False for a Büchi automaton that is not
# limit-deterministic)
HAND: list[tuple[str, str, Tree, bool]] = [
    ("parity max odd", one_state(["a"], "parity max odd 3", "3 Fin(2) & (Inf(1) | Fin(0))",
                                 lambda a: [1] if a else [2]), ("FG", A), True),
    ("parity min odd", one_state(["a", "b"], "parity min odd 3", "3 Fin(0) & (Inf(1) | Fin(2))",
                                 lambda a, b: [0] if b else [1] if a else [2], "v1.1"),
     _and(("GF", A), ("FG", _not(B))), True),
    ("parity min even", one_state(["a", "b"], "parity min even 4",
                                  "4 Inf(0) | (Fin(1) & (Inf(2) | Fin(3)))",
                                  lambda a, b: [1] if b else [2] if a else [3]),
     _and(("GF", A), ("FG", _not(B))), True),
    ("parity max even (state-based)", DPA_MAX_EVEN, _or(("GF", B), ("FG", _not(A))), True),
    ("co-Büchi", one_state(["a"], "co-Buchi", "1 Fin(0)", lambda a: [] if a else [0]),
     ("FG", A), True),
    ("generalized co-Büchi", one_state(["a", "b"], "generalized-co-Buchi 2", "2 Fin(0) | Fin(1)",
                                       lambda a, b: ([] if a else [0]) + ([] if b else [1])),
     _or(("FG", A), ("FG", B)), True),
    ("Streett 1", one_state(["a", "b"], "Streett 1", "2 Fin(0) | Inf(1)",
                            lambda a, b: ([0] if a else []) + ([1] if b else [])),
     _or(("FG", _not(A)), ("GF", B)), True),
    ("Streett 2", one_state(["a", "b", "c"], "Streett 2", "4 (Fin(0) | Inf(1)) & (Fin(2) | Inf(3))",
                            lambda a, b, c: ([0] if a else []) + ([1, 2] if b else [])
                            + ([3] if c else [])),
     _and(_or(("FG", _not(A)), ("GF", B)), _or(("FG", _not(B)), ("GF", C))), True),
    ("generalized Rabin", one_state(["a", "b", "c"], "generalized-Rabin 2 2 1",
                                    "5 (Fin(0) & Inf(1) & Inf(2)) | (Fin(3) & Inf(4))",
                                    lambda a, b, c: ([0, 4] if a else []) + ([1] if b else [3])
                                    + ([2] if c else [])),
     # (Storm 1.x with Spot refuses the disjuncts the other way round: "The acceptance given
     # by the Acceptance and by the acc-name headers do not match syntactically".)
     _or(_and(("GF", A), ("FG", B)), _and(("FG", _not(A)), ("GF", B), ("GF", C))), True),
    ("t (safety)", _hoa('States: 1\nStart: 0\nAP: 1 "a"\nacc-name: all\nAcceptance: 0 t',
                        "State: 0\n[0] 0"), ("G", A), True),
    ("NBA GF a", NBA_GF, ("GF", A), False),
    ("NBA FG a", NBA_FG, ("FG", A), False),
    ("NBA F(a & X a)", NBA_F_AA, ("F", _and(A, ("X", A))), False),
    ("NBA (GF a) | (GF !a)", NBA_GF_OR_GF_NOT, _or(("GF", A), ("GF", _not(A))), False),
    ("NGBA GF a & GF b", NGBA_GF_GF, _and(("GF", A), ("GF", B)), False),
]

MDPS = 6  # random MDPs per automaton


def trap_mdp(rng: random.Random) -> dict[str, Any]:
    """``test_storm.random_mdp`` with two absorbing states of their own labels added, reached
    with a random probability from some choices: values strictly between 0 and 1 are common."""
    data = random_mdp(rng)
    n = data["num_states"]
    moved = []
    for s, a, t, p in data["transitions"]:
        if rng.random() < 0.4:
            k = rng.random()
            moved += [[s, a, t, p * k], [s, a, n + rng.randint(0, 1), p * (1 - k)]]
        else:
            moved.append([s, a, t, p])
    moved += [[n, "u", n, 1.0], [n + 1, "u", n + 1, 1.0]]
    data["transitions"] = moved
    data["labels"] += [[n, rng.choice([["a"], ["b"], ["a", "c"]]), 1.0],
                       [n + 1, rng.choice([[], ["b"], ["c"], ["a", "b"]]), 1.0]]
    data["num_states"] = n + 2
    return data


def _expected(mdp: Any, tree: Tree, tmp: Path) -> float:
    """Storm's Pmax=? [tree] on `mdp` (through the DRN export)."""
    export = L.export_mdp(mdp, "drn")
    absent = set(export["absent"])
    folded = fold(tree, {ap for ap, name in export["labels"].items() if name in absent})
    if isinstance(folded, bool):
        return float(folded)
    return storm_max(export, "drn", storm(folded, export["labels"], absent), tmp)


def _agree(text: str, tree: Tree, seed: int, tmp: Path, capsys: Any) -> None:
    rng = random.Random(seed)
    data = random_mdp(rng) if seed % 3 == 0 else trap_mdp(rng)
    mdp = L.MDP.from_json(json.dumps(data))
    aut = L.Automaton.from_hoa(text)
    formula = ours(tree)
    got = L.feasibility(mdp, aut).max_p_phi
    want = L.feasibility(mdp, L.Automaton.from_ltl(formula)).max_p_phi
    reference = _expected(mdp, tree, tmp)
    assert abs(got - want) <= TOLERANCE, (formula, got, want)
    assert abs(got - reference) <= TOLERANCE, (formula, got, reference)
    (tmp / "mdp.json").write_text(json.dumps(data), encoding="utf-8")
    (tmp / "task.hoa").write_text(text, encoding="utf-8")
    capsys.readouterr()
    assert main(["check", str(tmp / "mdp.json"), str(tmp / "task.hoa")]) == 0
    cli = json.loads(capsys.readouterr().out)["max_p_phi"]
    assert abs(cli - reference) <= TOLERANCE, (formula, cli, reference)


@pytest.mark.parametrize(("name", "text", "tree", "ld"), HAND, ids=[h[0] for h in HAND])
def test_hand_written_automaton_agrees_with_formula_and_storm(
        name: str, text: str, tree: Tree, ld: bool, tmp_path: Path, capsys: Any) -> None:
    aut = L.Automaton.from_hoa(text)
    if not ld:
        # A product built on it directly would be wrong: the conversion has to happen.
        assert not aut.is_limit_deterministic() and not aut.is_product_ready(), name
    for k in range(MDPS):
        _agree(text, tree, 7000 + 31 * k + len(name), tmp_path, capsys)


DRA_FORMULAS: list[Tree] = [
    _and(("GF", A), ("FG", B)),
    _or(("FG", _not(A)), ("GF", B)),
    _or(("FG", A), _and(("GF", B), ("GF", C))),
    ("F", _and(A, ("X", ("U", B, C)))),
    _and(("GF", A), ("GF", B), ("FG", _not(C))),
    _or(("U", A, B), ("GF", C)),
    ("FG", _or(A, ("X", B))),
    _and(_or(("FG", _not(A)), ("GF", B)), _or(("FG", _not(B)), ("GF", C))),
]


@pytest.mark.parametrize("case", range(16))
def test_our_dra_read_back_agrees_with_formula_and_storm(
        case: int, tmp_path: Path, capsys: Any) -> None:
    rng = random.Random(9100 + case)
    tree = DRA_FORMULAS[case] if case < len(DRA_FORMULAS) else random_tree(rng, 3)
    text = L.Automaton.from_ltl(ours(tree)).to_dra().to_hoa()
    assert "Rabin" in text
    _agree(text, tree, 9200 + case, tmp_path, capsys)


def test_cli_check_hoa_as_a_process(tmp_path: Path) -> None:
    # The installed entry point on one of the automata that used to give a wrong answer.
    data = {"aps": ["a"], "num_states": 2, "initial_state": 0,
            "transitions": [[0, "go", 1, 0.5], [0, "go", 0, 0.5], [1, "go", 0, 1.0]],
            "labels": [[1, ["a"], 1.0]]}
    (tmp_path / "m.json").write_text(json.dumps(data), encoding="utf-8")
    (tmp_path / "t.hoa").write_text(NBA_GF, encoding="utf-8")
    out = subprocess.run([sys.executable, "-m", "ldgba_rl", "check", str(tmp_path / "m.json"),
                          str(tmp_path / "t.hoa")], capture_output=True, text=True, check=True)
    assert abs(json.loads(out.stdout)["max_p_phi"] - 1.0) <= TOLERANCE
