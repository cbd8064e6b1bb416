"""The default lexicographic objective (docs/objective.md): its exact optimum attains max
Pr(φ) where the multi-discount optimum trades it for a cheaper violation, the learner
reaches it, and on random MDPs and formulas the optimum is faithful."""

from __future__ import annotations

import json
import random

import pytest

import ldgba_rl as L

CHAIN = 40


def shortcut_mdp() -> L.MDP:
    """From `start`, `risky` reaches `goal` with 0.8 and `trap` (then goal) with 0.2;
    `safe` reaches goal surely through a chain of 40 states. Task `!trap U g`."""
    tr = [[0, "risky", 1, 0.8], [0, "risky", 2, 0.2], [0, "safe", 3, 1.0],
          [1, "stay", 1, 1.0], [2, "on", 1, 1.0]]
    tr += [[3 + i, "on", 3 + i + 1 if i < CHAIN - 1 else 1, 1.0] for i in range(CHAIN)]
    return L.MDP.from_json(json.dumps({
        "aps": ["g", "trap"], "num_states": 3 + CHAIN, "initial_state": 0,
        "transitions": tr, "labels": [[1, ["g"], 1.0], [2, ["trap"], 1.0]],
    }))


def optimum_p(product: L.RelaxedProduct, **kw: bool) -> float:
    return L.evaluate(product, L.optimal_policy(product, **kw)).p_exact


def test_lexicographic_is_the_default_and_keeps_the_likelier_satisfaction() -> None:
    mdp, aut = shortcut_mdp(), L.Automaton.from_ltl("!trap U g")
    assert L.defaults()["reward"] == "lexicographic"
    assert L.feasibility(mdp, aut).max_p_phi == pytest.approx(1.0)
    # The former default fakes `!trap` once on the short path: 0.8.
    assert optimum_p(L.Product(mdp, aut, reward="multi-discount")) == pytest.approx(0.8)
    lex = L.Product(mdp, aut)
    assert optimum_p(lex) == pytest.approx(1.0)
    assert optimum_p(lex, learned=True) == pytest.approx(1.0)
    cmp = L.compare_optimum(lex, policy=L.optimal_policy(lex))
    assert cmp["optimal_sat_value"] == pytest.approx(1.0)
    assert cmp["gap"] == pytest.approx(0.0, abs=1e-9)


def test_the_learner_finds_the_sure_path() -> None:
    mdp, aut = shortcut_mdp(), L.Automaton.from_ltl("!trap U g")
    lex = L.Product(mdp, aut)
    res = L.train(lex, episodes=30_000, horizon=60, seed=3, progress=False)
    assert L.evaluate(lex, res.policy).p_exact == pytest.approx(1.0)
    assert res.q_sat is not None and len(res.q_sat) == len(res.q) == lex.num_pairs
    md = L.Product(mdp, aut, reward="multi-discount")
    res = L.train(md, episodes=30_000, horizon=60, seed=3, progress=False)
    assert L.evaluate(md, res.policy).p_exact == pytest.approx(0.8)


def test_the_optimum_never_waits_where_waiting_is_as_good() -> None:
    # From `a`, `wait` loops; `go` reaches `goal` or the absorbing `trap` with 0.5 each. With
    # γ_sat = 1 waiting keeps the satisfaction value (0.5) and the trap branch makes `go`'s
    # second value very negative: the optimum must still go (Pr 0.5), not wait (Pr 0).
    mdp = L.MDP.from_json(json.dumps({
        "aps": ["goal", "trap"], "num_states": 3, "initial_state": 0,
        "transitions": [[0, "wait", 0, 1.0], [0, "go", 1, 0.5], [0, "go", 2, 0.5],
                        [1, "stay", 1, 1.0], [2, "stay", 2, 1.0]],
        "labels": [[1, ["goal"], 1.0], [2, ["trap"], 1.0]],
    }))
    aut = L.Automaton.from_ltl("GF goal & G !trap")
    assert L.feasibility(mdp, aut).max_p_phi == pytest.approx(0.5)
    assert optimum_p(L.Product(mdp, aut)) == pytest.approx(0.5)


def test_rabin_mode_needs_a_single_table_reward() -> None:
    mdp, aut = shortcut_mdp(), L.Automaton.from_ltl("!trap U g")
    with pytest.raises(L.TrainError, match="reward = 'multi-discount' or 'paper'"):
        L.Product(mdp, aut.to_dra(), mode="rabin")
    L.Product(mdp, aut.to_dra(), mode="rabin", reward="multi-discount")


def test_checkpoints_keep_both_tables(tmp_path) -> None:
    mdp, aut = shortcut_mdp(), L.Automaton.from_ltl("!trap U g")
    p = L.Product(mdp, aut)
    full = L.Trainer(p, episodes=400, horizon=50, seed=5)
    full.run(400)
    half = L.Trainer(p, episodes=400, horizon=50, seed=5)
    half.run(200)
    path = tmp_path / "run.ckpt"
    half.save_checkpoint(str(path))
    back = L.Trainer.load_checkpoint(str(path))
    back.run(200)
    assert (back.q_sat == full.q_sat).all() and (back.q == full.q).all()


def random_mdp(rng: random.Random, n: int) -> L.MDP:
    """`n` states, 1–3 actions each with 1–3 successors, APs a and b at random."""
    tr, labels = [], []
    for s in range(n):
        for a in range(rng.randint(1, 3)):
            succ = rng.sample(range(n), rng.randint(1, min(3, n)))
            w = [rng.random() + 0.05 for _ in succ]
            tr += [[s, f"a{a}", t, wi / sum(w)] for t, wi in zip(succ, w)]
        aps = [ap for ap in ("a", "b") if rng.random() < 0.4]
        labels.append([s, aps, 1.0])
    return L.MDP.from_json(json.dumps({"aps": ["a", "b"], "num_states": n, "initial_state": 0,
                                       "transitions": tr, "labels": labels}))


FORMULAS = ["GF a", "FG a", "GF a & GF b", "a U b", "F (a & X b)", "G (a -> F b)",
            "FG a | GF b", "!(GF a)", "F G !b & GF a", "(a U b) & GF a"]


@pytest.mark.parametrize("seed", range(12))
def test_the_exact_optimum_is_faithful_on_random_models(seed: int) -> None:
    rng = random.Random(20261218 + seed)
    mdp = random_mdp(rng, rng.randint(2, 9))
    for f in rng.sample(FORMULAS, 3):
        aut = L.Automaton.from_ltl(f)
        best = L.feasibility(mdp, aut).max_p_phi
        p = optimum_p(L.Product(mdp, aut))
        assert p >= best - 1e-6, (f, p, best)
