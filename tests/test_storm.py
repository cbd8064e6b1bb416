"""max Pr(φ) against Storm (stormpy, which bundles Spot for LTL) on random MDPs and formulas,
through our DRN and PRISM exports.

Formulas are random trees rendered twice: in our syntax, and in Storm's with every operator
parenthesised (Storm's precedence differs from ours) and every AP replaced by its exported
label, or by ``false`` when no exported state carries it (Storm does not know such labels).
"""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

import pytest

import ldgba_rl as L

stormpy = pytest.importorskip("stormpy")

APS = ["a", "b", "c"]
TOLERANCE = 1e-6

Tree = tuple[Any, ...]


def random_mdp(rng: random.Random) -> dict[str, Any]:
    """A small MDP in the JSON schema of docs/formats.md, with probabilistic labels."""
    n = rng.randint(2, 7)
    transitions: list[list[Any]] = []
    for s in range(n):
        for a in rng.sample(["u", "v", "w"], rng.randint(1, 3)):
            targets = rng.sample(range(n), rng.randint(1, min(3, n)))
            weights = [rng.randint(1, 9) for _ in targets]
            total = sum(weights)
            transitions += [[s, a, t, w / total] for t, w in zip(targets, weights)]
    labels: list[list[Any]] = []
    for s in range(n):
        k = rng.choice([0, 1, 1, 2])
        sets = rng.sample([[], ["a"], ["b"], ["c"], ["a", "b"], ["b", "c"]], k)
        if k == 1:
            labels.append([s, sets[0], 1.0])
        elif k == 2:
            p = rng.choice([0.1, 0.25, 0.5, 0.8])
            labels += [[s, sets[0], p], [s, sets[1], 1 - p]]
    return {"aps": APS, "num_states": n, "initial_state": 0,
            "transitions": transitions, "labels": labels}


def random_tree(rng: random.Random, depth: int) -> Tree:
    if depth == 0 or rng.random() < 0.25:
        return ("ap", rng.choice(APS))
    op = rng.choice(["!", "X", "F", "G", "GF", "FG", "&", "|", "U", "R"])
    if op in ("&", "|", "U", "R"):
        return (op, random_tree(rng, depth - 1), random_tree(rng, depth - 1))
    return (op, random_tree(rng, depth - 1))


def ours(t: Tree) -> str:
    op = t[0]
    if op == "ap":
        return str(t[1])
    if len(t) == 3:
        return f"({ours(t[1])} {op} {ours(t[2])})"
    return f"{op}({ours(t[1])})"


def fold(t: Tree, absent: set[str]) -> Tree | bool:
    """`t` with the absent APs replaced by false and constants folded away: Storm reads a
    Boolean combination of constants as the name of an unknown label."""
    op = t[0]
    if op == "ap":
        return False if t[1] in absent else t
    args = [fold(c, absent) for c in t[1:]]
    if op == "!":
        return (not args[0]) if isinstance(args[0], bool) else ("!", args[0])
    if op in ("X", "F", "G", "GF", "FG"):
        return args[0] if isinstance(args[0], bool) else (op, args[0])
    a, b = args
    if op in ("&", "|"):
        absorbing = op == "|"
        for x, y in ((a, b), (b, a)):
            if isinstance(x, bool):
                return absorbing if x == absorbing else y
        return (op, a, b)
    if op == "U":
        if isinstance(b, bool):
            return b
        if isinstance(a, bool):
            return ("F", b) if a else b
        return (op, a, b)
    # Release: a R b = !(!a U !b).
    if isinstance(b, bool):
        return b
    if isinstance(a, bool):
        return b if a else ("G", b)
    return (op, a, b)


def storm(t: Tree, labels: dict[str, str], absent: set[str]) -> str:
    op = t[0]
    if op == "ap":
        return f'"{labels[t[1]]}"'
    if op == "R":
        # Storm has no release: a R b == !(!a U !b).
        a, b = storm(t[1], labels, absent), storm(t[2], labels, absent)
        return f"(!((!{a}) U (!{b})))"
    if len(t) == 3:
        return f"({storm(t[1], labels, absent)} {op} {storm(t[2], labels, absent)})"
    if op in ("GF", "FG"):
        return f"({op[0]} ({op[1]} {storm(t[1], labels, absent)}))"
    return f"({op} {storm(t[1], labels, absent)})"


def storm_max(export: dict[str, Any], fmt: str, formula: str, tmp: Path) -> float:
    path = tmp / f"model.{fmt}"
    path.write_text(export["text"], encoding="utf-8")
    prop = f"Pmax=? [ X {formula} ]" if export["pseudo_start"] else f"Pmax=? [ {formula} ]"
    if fmt == "drn":
        model = stormpy.build_model_from_drn(str(path))
        props = stormpy.parse_properties(prop)
    else:
        program = stormpy.parse_prism_program(str(path))
        props = stormpy.parse_properties(prop, program)
        model = stormpy.build_model(program, props)
    # Sound (interval) iteration: Storm's default value iteration stops on a small change,
    # which can be far from the fixed point.
    env = stormpy.environments.sound()
    result = stormpy.model_checking(model, props[0], only_initial_states=True, environment=env)
    return float(result.get_value(model.initial_states[0]))


CASES = list(range(24))


@pytest.mark.parametrize("case", CASES)
def test_max_p_phi_agrees_with_storm(case: int, tmp_path: Path) -> None:
    rng = random.Random(1000 + case)
    mdp = L.MDP.from_json(json.dumps(random_mdp(rng)))
    fmt = "drn" if case % 2 == 0 else "prism"
    export = L.export_mdp(mdp, fmt)
    absent = set(export["absent"])
    for _ in range(3):
        tree = random_tree(rng, 3)
        aut = L.Automaton.from_ltl(ours(tree))
        f = L.feasibility(mdp, aut)
        folded = fold(tree, {ap for ap, name in export["labels"].items() if name in absent})
        if isinstance(folded, bool):
            expected = float(folded)
        else:
            expected = storm_max(export, fmt, storm(folded, export["labels"], absent), tmp_path)
        assert f.lower - 1e-9 <= f.max_p_phi <= f.upper + 1e-9
        assert abs(f.max_p_phi - expected) <= TOLERANCE, (ours(tree), f, expected)
        assert f.feasible == (expected > 0), (ours(tree), f, expected)


@pytest.mark.parametrize("formula", ["GF b1 & GF b2 & GF b3 & G !obs", "GF b1 & G !obs"])
def test_case1_max_p_phi_agrees_with_storm(formula: str, tmp_path: Path) -> None:
    from learn_fixtures import case1_mdp

    mdp = case1_mdp()
    export = L.export_mdp(mdp, "drn")
    f = L.feasibility(mdp, L.Automaton.from_ltl(formula))
    tree_text = " & ".join(
        f'(G (F "{export["labels"][ap]}"))' for ap in ("b1", "b2", "b3") if f"GF {ap}" in formula
    )
    storm_formula = f'({tree_text}) & (G (!"{export["labels"]["obs"]}"))'
    assert abs(f.max_p_phi - storm_max(export, "drn", storm_formula, tmp_path)) <= TOLERANCE


def random_safety_tree(rng: random.Random, depth: int) -> Tree:
    """A random formula of the syntactic safety fragment (literals, &, |, X, G, R)."""
    if depth == 0 or rng.random() < 0.3:
        leaf: Tree = ("ap", rng.choice(APS))
        return ("!", leaf) if rng.random() < 0.5 else leaf
    op = rng.choice(["X", "G", "&", "|", "R"])
    if op in ("&", "|", "R"):
        return (op, random_safety_tree(rng, depth - 1), random_safety_tree(rng, depth - 1))
    return (op, random_safety_tree(rng, depth - 1))


@pytest.mark.parametrize("case", range(12))
def test_hard_task_feasibility_agrees_with_storm(case: int, tmp_path: Path) -> None:
    # max Pr(soft ∧ hard) through the hard task's monitor against Storm on the conjunction.
    rng = random.Random(5000 + case)
    mdp = L.MDP.from_json(json.dumps(random_mdp(rng)))
    export = L.export_mdp(mdp, "drn")
    absent = set(export["absent"])
    gone = {ap for ap, name in export["labels"].items() if name in absent}
    checked = 0
    while checked < 3:
        soft, hard = random_tree(rng, 2), random_safety_tree(rng, 2)
        try:
            f = L.feasibility(mdp, L.Automaton.from_ltl(ours(soft)), hard=ours(hard))
        except L.ProductError as e:
            # Only an unsatisfiable hard task may be refused: the fragment is safety.
            assert "no label sequence" in str(e), (ours(hard), e)
            continue
        folded = fold(("&", soft, hard), gone)
        if isinstance(folded, bool):
            expected = float(folded)
        else:
            expected = storm_max(export, "drn", storm(folded, export["labels"], absent), tmp_path)
        assert abs(f.max_p_phi - expected) <= TOLERANCE, (ours(soft), ours(hard), f, expected)
        checked += 1
