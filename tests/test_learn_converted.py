"""Learning on converted automata (issue 14): the E-LDGBA relaxed product, with its default
parameters, built on a Rabin, a parity and a generalized Rabin automaton read from HOA (so
converted to an LDGBA first), is learned with a small budget to the exact optimum: the greedy
policy's ``p_exact`` is max Pr(φ), and ``compare_optimum`` finds no gap.

The automata need the conversion's guesses (the copy construction's choice of a Rabin
pair / even priority / disjunct) to be learned, and the generalized Rabin one converts to two
acceptance sets, so the frontier works on the conversion's sets.
"""

from __future__ import annotations

import json

import pytest

import ldgba_rl as L

# Start: "l" to an a-sink (FG a: 0.5 of the time), "r" to a b-loop with probability 0.6.
FORK = {"aps": ["a", "b", "c"], "num_states": 5, "initial_state": 0,
        "transitions": [[0, "l", 4, 0.5], [0, "l", 1, 0.5], [0, "r", 2, 0.6], [0, "r", 3, 0.4],
                        [1, "stay", 1, 1.0], [2, "stay", 2, 0.5], [2, "stay", 0, 0.5],
                        [2, "go", 2, 1.0], [3, "stay", 3, 1.0], [4, "stay", 4, 1.0]],
        "labels": [[1, ["c"], 1.0], [2, ["b"], 1.0], [4, ["a"], 1.0]]}
# A ring a -> b -> a with a risky return (to the c-sink) and a safe detour.
RING = {"aps": ["a", "b", "c"], "num_states": 6, "initial_state": 0,
        "transitions": [[0, "r", 1, 0.7], [0, "r", 3, 0.3], [0, "l", 5, 1.0],
                        [1, "go", 2, 1.0], [2, "risky", 1, 0.9], [2, "risky", 3, 0.1],
                        [2, "safe", 4, 1.0], [3, "stay", 3, 1.0], [4, "on", 1, 1.0],
                        [5, "stay", 5, 1.0]],
        "labels": [[1, ["a"], 1.0], [2, ["b"], 1.0], [3, ["c"], 1.0], [5, ["a"], 1.0]]}

# FG a | GF b as a one-state parity max even automaton: b -> 2, a & !b -> 0, else 1.
DPA = """HOA: v1
States: 1
Start: 0
AP: 2 "a" "b"
acc-name: parity max even 3
Acceptance: 3 Inf(2) | (Fin(1) & Inf(0))
--BODY--
State: 0
[1] 0 {2}
[!0&!1] 0 {1}
[0&!1] 0 {0}
--END--
"""


def _gen_rabin() -> str:
    """GF a & GF b & FG !c: one generalized Rabin pair, every set on the letters of its AP."""
    lines = ["HOA: v1", "States: 1", "Start: 0", 'AP: 3 "a" "b" "c"',
             "acc-name: generalized-Rabin 1 2", "Acceptance: 3 Fin(2) & Inf(0) & Inf(1)",
             "--BODY--", "State: 0"]
    for bits in range(8):
        cube = "&".join(str(i) if bits >> i & 1 else f"!{i}" for i in range(3))
        marks = " ".join(str(i) for i in range(3) if bits >> i & 1)
        lines.append(f"[{cube}] 0" + (f" {{{marks}}}" if marks else ""))
    return "\n".join(lines + ["--END--", ""])


CASES = {
    "our DRA of FG a | GF b": (FORK, lambda: L.Automaton.from_ltl("FG a | GF b").to_dra().to_hoa(),
                               0.6),
    "parity max even FG a | GF b": (FORK, lambda: DPA, 0.6),
    "generalized Rabin GF a & GF b & FG !c": (RING, _gen_rabin, 0.7),
}


@pytest.mark.parametrize("case", list(CASES))
def test_learning_on_a_converted_automaton_reaches_the_optimum(case: str) -> None:
    model, hoa, optimum = CASES[case]
    mdp = L.MDP.from_json(json.dumps(model))
    aut = L.Automaton.from_hoa(hoa())
    assert not aut.is_product_ready()
    product = L.RelaxedProduct(mdp, aut)
    assert product.automaton.is_product_ready()
    if case.startswith("generalized"):
        assert product.automaton.num_acceptance_sets == 2  # the frontier has two sets
    max_p = L.feasibility(mdp, aut).max_p_phi
    assert max_p == pytest.approx(optimum, abs=1e-9)
    for seed in range(4):
        trainer = L.Trainer(product, episodes=20_000, horizon=50, seed=seed)
        trainer.run(20_000)
        policy = trainer.greedy_policy()
        assert L.evaluate(product, policy).p_exact == pytest.approx(max_p, abs=1e-6), seed
        # The default objective's first stage is max Pr(φ) itself.
        c = L.compare_optimum(product, policy=policy)
        assert c["optimal_sat_value"] == pytest.approx(max_p, abs=1e-9), seed
