"""The exact least-violation optimum (docs/objective.md) against an independent reference:
the product enumerated here from the MDP's and the automaton's JSON (only the violation
cost of a move is read from the library), its maximal end components found here, and the
constrained problem solved as one linear program with scipy (the multichain mean-payoff LP
over recurrent and transient frequencies, Puterman §9.3, with the recurrent mass on the
accepting MECs held at its maximum)."""

from __future__ import annotations

import json
import random
from collections import defaultdict
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.sparse import csr_matrix, lil_matrix
from scipy.sparse.csgraph import connected_components

import ldgba_rl as L
from test_objective import FORMULAS, random_mdp

TOL = 1e-6


def advance(frontier: int, marks: int, every: int) -> int:
    """The E-LDGBA frontier after an edge with `marks` (paper Def. 4)."""
    t = frontier & ~marks
    if t == 0:
        t = every & ~marks or every
    return t


class Explicit:
    """The reachable relaxed product: per state its choices (cost, marks, successors)."""

    def __init__(self, product: L.RelaxedProduct) -> None:
        mdp = json.loads(product.mdp.to_json())
        aut = json.loads(product.automaton.to_json())
        self.every = (1 << aut["num_sets"]) - 1
        succ: dict[tuple[int, str], list[tuple[int, float]]] = defaultdict(list)
        for s, a, t, pr in mdp["transitions"]:
            succ[(s, a)].append((t, pr))
        labels: dict[int, list[float]] = defaultdict(list)
        for s, _aps, pr in mdp.get("labels", []):
            labels[s].append(pr)
        lab = lambda s: labels.get(s) or [1.0]  # noqa: E731 - no entry: one empty label
        s0, q0 = mdp["initial_state"], aut["initial"][0]
        self.ids: list[int] = []
        self.index: dict[int, int] = {}
        self.choices: list[list[tuple[float, int, dict[int, float]]]] = []
        self.mu: dict[int, float] = {}
        for j, pr in enumerate(lab(s0)):
            x = self.intern(product.encode(s0, j, q0, self.every, 0))
            self.mu[x] = self.mu.get(x, 0.0) + pr
        head = 0
        while head < len(self.ids):
            x = self.ids[head]
            head += 1
            s, _l, q, frontier = product.decode(x)
            row = []
            for u in range(product.row(x)[1]):
                kind, name, k, cost = product.action_info(x, u)
                out: dict[int, float] = defaultdict(float)
                if kind == "epsilon":
                    out[self.intern(product.encode(s, _l, k, frontier, 0))] = 1.0
                    row.append((0.0, 0, dict(out)))
                    continue
                target, marks, _guard = aut["states"][q]["edges"][k]
                f2 = advance(frontier, marks, self.every)
                for t, pt in succ[(s, name)]:
                    for j, pl in enumerate(lab(t)):
                        out[self.intern(product.encode(t, j, target, f2, 0))] += pt * pl
                row.append((float(cost), marks, dict(out)))
            # A state without a move stops there unaccepted: a free self-loop.
            self.choices.append(row or [(0.0, 0, {head - 1: 1.0})])

    def intern(self, x: int) -> int:
        if x not in self.index:
            self.index[x] = len(self.ids)
            self.ids.append(x)
        return self.index[x]

    def mecs(self) -> list[tuple[set[int], list[tuple[int, int]]]]:
        """Maximal end components: (states, internal choices (state, index))."""
        n = len(self.ids)
        alive = [set(range(len(r))) for r in self.choices]
        states = set(range(n))
        while True:
            g = lil_matrix((n, n))
            for x in states:
                for c in alive[x]:
                    for t in self.choices[x][c][2]:
                        g[x, t] = 1
            _, comp = connected_components(csr_matrix(g), directed=True, connection="strong")
            changed = False
            for x in list(states):
                keep = {c for c in alive[x]
                        if all(t in states and comp[t] == comp[x] for t in self.choices[x][c][2])}
                if keep != alive[x]:
                    alive[x], changed = keep, True
                if not keep:
                    states.discard(x)
                    changed = True
            if not changed:
                break
        groups: dict[int, set[int]] = defaultdict(set)
        for x in states:
            groups[comp[x]].add(x)
        return [(g, [(x, c) for x in g for c in sorted(alive[x])]) for g in groups.values()]


def reference(product: L.RelaxedProduct) -> tuple[float, float]:
    """(max Pr(relaxed acceptance), least violation rate) by linear programming."""
    e = Explicit(product)
    accepting = set()
    for _states, internal in e.mecs():
        marks = 0
        for x, c in internal:
            marks |= e.choices[x][c][1]
        if marks & e.every == e.every:
            accepting |= set(internal)
    pairs = [(x, c) for x in range(len(e.ids)) for c in range(len(e.choices[x]))]
    k, n = len(pairs), len(e.ids)
    # Variables: recurrent y (k), then transient z (k).
    a = lil_matrix((2 * n, 2 * k))
    for i, (x, c) in enumerate(pairs):
        a[x, i] += 1.0
        a[n + x, i] += 1.0
        a[n + x, k + i] += 1.0
        for t, pr in e.choices[x][c][2].items():
            a[t, i] -= pr
            a[n + t, k + i] -= pr
    b = np.zeros(2 * n)
    for x, w in e.mu.items():
        b[n + x] = w
    acc = np.array([1.0 if p in accepting else 0.0 for p in pairs] + [0.0] * k)
    a_eq = csr_matrix(a)
    first = linprog(-acc, A_eq=a_eq, b_eq=b, bounds=(0, None), method="highs")
    assert first.status == 0, first.message
    p_max = -first.fun
    cost = np.array([e.choices[x][c][0] for x, c in pairs] + [0.0] * k)
    second = linprog(cost, A_ub=-acc[None, :], b_ub=[-(p_max - 1e-10)], A_eq=a_eq, b_eq=b,
                     bounds=(0, None), method="highs")
    assert second.status == 0, second.message
    return p_max, second.fun


CASES = [(seed, f) for seed in range(10) for f in random.Random(seed).sample(FORMULAS, 3)]


@pytest.mark.parametrize(("seed", "formula"), CASES)
def test_least_violation_matches_the_linear_program(seed: int, formula: str) -> None:
    rng = random.Random(7_000 + seed)
    mdp = random_mdp(rng, rng.randint(2, 6))
    product = L.Product(mdp, L.Automaton.from_ltl(formula))
    lv = L.least_violation(product)
    p_max, rate = reference(product)
    assert lv["p_accept"] == pytest.approx(p_max, abs=TOL)
    assert lv["violation_rate"] == pytest.approx(rate, abs=TOL)
    assert lv["residual"] <= 1e-9
    # The policy returned is what it says: exact figures, max acceptance, and the least
    # violation where it claims memoryless attainment.
    ev = L.evaluate(product, lv["policy"])
    assert ev.p_accept == pytest.approx(lv["policy_p_accept"], abs=1e-12)
    assert ev.violation_rate == pytest.approx(lv["policy_violation_rate"], abs=1e-12)
    assert ev.p_accept >= lv["p_accept"] - TOL
    assert ev.violation_rate >= lv["violation_rate"] - TOL
    if lv["memoryless"]:
        assert ev.violation_rate == pytest.approx(lv["violation_rate"], abs=TOL)


def test_forced_violation_by_hand() -> None:
    # `a` moves to `o` with 0.5 (else stays); `o` must come back. `G a`: the only violation
    # is at `o`, a third of the time, and a memoryless policy attains it.
    mdp = L.MDP.from_json(json.dumps({
        "aps": ["a"], "num_states": 2, "initial_state": 0,
        "transitions": [[0, "go", 0, 0.5], [0, "go", 1, 0.5], [1, "back", 0, 1.0]],
        "labels": [[0, ["a"], 1.0]],
    }))
    product = L.Product(mdp, L.Automaton.from_ltl("G a"))
    lv = L.least_violation(product)
    assert lv["p_accept"] == pytest.approx(1.0)
    assert lv["violation_rate"] == pytest.approx(1.0 / 3.0, abs=1e-9)
    assert lv["memoryless"] is True
    assert lv["policy_violation_rate"] == pytest.approx(1.0 / 3.0, abs=1e-9)
    assert reference(product) == pytest.approx((1.0, 1.0 / 3.0), abs=TOL)


def test_rabin_mode_is_refused() -> None:
    mdp = random_mdp(random.Random(1), 3)
    aut = L.Automaton.from_ltl("GF a").to_dra()
    product = L.Product(mdp, aut, mode="rabin", reward="multi-discount")
    with pytest.raises(L.AnalysisError, match="generalized Büchi"):
        L.least_violation(product)


def _infeasible_cases() -> list[tuple[Any, str]]:
    out = []
    for seed in range(40):
        rng = random.Random(9_000 + seed)
        mdp = random_mdp(rng, rng.randint(2, 6))
        for f in rng.sample(FORMULAS, 3):
            if not L.feasibility(mdp, L.Automaton.from_ltl(f)).feasible:
                out.append((mdp, f))
    return out


# The smallest case found (random MDP, seed 9001 of the search in docs/objective.md) where
# max Pr(φ) = 0 and the default objective's exact optimum is not the least violation: at
# β = 1 an earning fake nets exactly 0, so never accepting (violation 0, p_accept 0) ties with
# accepting at the least violation (p_accept 1, 0.404 per step), and the tie goes to the
# former. A memoryless policy attains the least violation here, so a faithful objective can.
UNFAITHFUL = {
    "aps": ["a", "b"], "num_states": 2, "initial_state": 0,
    "transitions": [[0, "a0", 0, 0.48555085818157895], [0, "a0", 1, 0.5144491418184212],
                    [0, "a1", 1, 1.0], [1, "a0", 0, 0.7423460057464705],
                    [1, "a0", 1, 0.2576539942535295], [1, "a1", 0, 0.7580455110846576],
                    [1, "a1", 1, 0.24195448891534238]],
    "labels": [[1, ["a", "b"], 1.0]],
}


def test_the_smallest_unfaithful_case_is_what_it_says() -> None:
    product = L.Product(L.MDP.from_json(json.dumps(UNFAITHFUL)),
                        L.Automaton.from_ltl("F G !b & GF a"))
    assert not L.feasibility(product.mdp, product.automaton).feasible
    lv = L.least_violation(product)
    assert lv["memoryless"] and lv["p_accept"] == pytest.approx(1.0)
    assert lv["violation_rate"] == pytest.approx(reference(product)[1], abs=TOL)
    assert lv["violation_rate"] == pytest.approx(0.404284, abs=1e-6)


@pytest.mark.xfail(strict=True, reason="the default objective is not faithful where max Pr = 0 "
                   "(docs/objective.md): remove this mark when it is")
def test_the_default_objective_is_the_least_violation_where_max_pr_is_zero() -> None:
    for mdp, f in [(L.MDP.from_json(json.dumps(UNFAITHFUL)), "F G !b & GF a"),
                   *_infeasible_cases()]:
        product = L.Product(mdp, L.Automaton.from_ltl(f))
        lv = L.least_violation(product)
        ev = L.evaluate(product, L.optimal_policy(product))
        assert ev.p_accept >= lv["p_accept"] - TOL, f
        assert ev.violation_rate <= lv["violation_rate"] + TOL, f
