"""The exact analysis from Python: feasibility, evaluation, optimum, guidance, exports, and
the ``check`` and ``evaluate`` commands."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from learn_fixtures import CORRIDOR_JSON, PHI1, case1_mdp, corridor_product

import ldgba_rl as L
from ldgba_rl import exact
from ldgba_rl.cli import main

# Two rooms: from `start`, action `go` reaches `goal` (absorbing, labelled g) with 0.3 and
# `trap` (absorbing, unlabelled) with 0.7; `safe` reaches goal surely but through `bad`.
TWO_WAYS = json.dumps({
    "aps": ["g", "bad"], "num_states": 5, "initial_state": 0,
    "state_names": ["start", "goal", "trap", "detour", "stay"],
    "transitions": [
        [0, "go", 1, 0.3], [0, "go", 2, 0.7], [0, "safe", 3, 1.0],
        [1, "stay", 1, 1.0], [2, "stay", 2, 1.0], [3, "on", 1, 1.0], [4, "stay", 4, 1.0],
    ],
    "labels": [[1, ["g"], 1.0], [3, ["bad"], 1.0]],
})


def test_feasibility_of_a_known_mdp() -> None:
    mdp = L.MDP.from_json(TWO_WAYS)
    f = L.feasibility(mdp, L.Automaton.from_ltl("FG g & G !bad"))
    assert f.max_p_phi == pytest.approx(0.3, abs=1e-9)
    assert f.lower <= 0.3 + 1e-12 and f.upper >= 0.3 - 1e-12
    assert f.feasible and f.converged and f.accepting_mecs >= 1
    f2 = L.feasibility(mdp, L.Automaton.from_ltl("FG g"))
    assert f2.max_p_phi == pytest.approx(1.0, abs=1e-9)
    f3 = L.feasibility(mdp, L.Automaton.from_ltl("GF bad"))
    assert f3.max_p_phi == 0.0 and not f3.feasible and f3.accepting_mecs == 0
    assert set(f.to_dict()) >= {"max_p_phi", "feasible", "accepting_mecs", "product_states"}
    assert "max_p_phi=0.3" in repr(f)


def test_optimal_scheduler_attains_max_p_phi() -> None:
    mdp = L.MDP.from_json(TWO_WAYS)
    aut = L.Automaton.from_ltl("FG g & G !bad")
    product = L.RelaxedProduct(mdp, aut)
    policy = L.feasibility(mdp, aut).policy(product)
    ev = L.evaluate(product, policy)
    assert ev.p_exact == pytest.approx(0.3, abs=1e-9)
    assert ev.violation_rate == 0.0 and ev.discounted_violation == 0.0


def test_evaluate_of_case1_optimum_and_learned_policy() -> None:
    product = L.RelaxedProduct(case1_mdp(), L.Automaton.from_ltl(PHI1))
    f = L.feasibility(product.mdp, product.automaton)
    assert f.max_p_phi == pytest.approx(1.0, abs=1e-9)
    ev = L.evaluate(product, f.policy(product))
    assert ev.p_exact == pytest.approx(1.0, abs=1e-9)
    assert ev.p_accept == pytest.approx(1.0, abs=1e-9)
    assert ev.violation_rate == 0.0
    assert any(b["accepting"] and b["zero_cost"] for b in ev.bsccs)
    assert 0.0 <= sum(b["probability"] for b in ev.bsccs) <= 1.0 + 1e-9


def test_compare_optimum_by_policy_and_by_q() -> None:
    product = corridor_product(reward="multi-discount")
    trainer = L.Trainer(product, episodes=300, horizon=40, seed=3)
    trainer.run(300)
    by_q = L.compare_optimum(product, q=trainer.q)
    by_policy = L.compare_optimum(product, policy=trainer.greedy_policy())
    assert by_q["optimal_value"] == pytest.approx(by_policy["optimal_value"])
    assert by_q["gap"] == pytest.approx(by_q["optimal_value"] - by_q["greedy_value"])
    assert 0.0 <= by_q["fraction_optimal_actions"] <= 1.0
    # The optimum's own greedy policy has no gap.
    optimum = L.compare_optimum(product, policy=trainer.greedy_policy())["optimal_value"]
    ev = L.evaluate(product, trainer.greedy_policy())
    assert ev.value <= optimum + 1e-9
    with pytest.raises(ValueError, match="exactly one"):
        L.compare_optimum(product)
    with pytest.raises(L.AnalysisError, match="Q-table has 3 entries"):
        L.compare_optimum(product, q=np.zeros(3))


def test_policy_of_another_product_is_refused() -> None:
    a = corridor_product()
    b = corridor_product(beta=2.0)
    policy = L.Trainer(a, episodes=5, horizon=5, seed=0).greedy_policy()
    with pytest.raises(ValueError, match="different product"):
        L.evaluate(b, policy)
    # A product rebuilt from the same inputs (e.g. a loaded policy's) is accepted.
    loaded = L.Policy.from_json(policy.to_json())
    assert L.evaluate(a, loaded).p_accept == L.evaluate(a, policy).p_accept


def test_state_cap_raises_analysis_error() -> None:
    product = L.RelaxedProduct(case1_mdp(), L.Automaton.from_ltl(PHI1))
    with pytest.raises(L.AnalysisError) as info:
        L.feasibility(product.mdp, product.automaton, max_states=10)
    assert info.value.limit == 10 and isinstance(info.value, L.LdgbaError)
    policy = L.feasibility(product.mdp, product.automaton).policy(product)
    with pytest.raises(L.AnalysisError, match="more than 5 states"):
        L.evaluate(product, policy, max_states=5)
    with pytest.raises(ValueError, match="epsilon"):
        L.feasibility(product.mdp, product.automaton, epsilon=0.0)


def test_guidance_explains_the_binding_bound() -> None:
    product = L.RelaxedProduct(case1_mdp(), L.Automaton.from_ltl(PHI1), reward="paper",
                               beta=1.0, r_acc=10.0, gamma=0.999)
    g = L.guidance(product)
    assert g.ratio == pytest.approx(10.0) and g.gamma == 0.999
    assert g.witness is None
    assert g.worst_case["binding"] in {"recurrent-hit", "recurrent-mass", "none"}
    text = g.explain()
    assert "Theorem 1" in text and "Worst case" in text
    witness = L.feasibility(product.mdp, product.automaton).policy(product)
    w = L.guidance(product, witness).witness
    assert w is not None and w["p_accept"] == pytest.approx(1.0)
    # A witness pins the constants down: it never asks for more than the worst case.
    assert w["ratio_needed_log10"] <= g.worst_case["ratio_needed_log10"] + 1e-9


def test_exports_for_storm() -> None:
    mdp = L.MDP.from_json(CORRIDOR_JSON)
    drn = L.export_mdp(mdp)
    assert "@type: MDP" in drn["text"] and drn["labels"] == {"a": "a", "b": "b", "obs": "obs"}
    prism = L.export_mdp(mdp, "prism")
    assert prism["text"].lstrip("/ ").splitlines()[1] == "mdp"
    product = corridor_product()
    for fmt in ("drn", "prism"):
        e = L.export_product(product, fmt)
        assert "reward" in e["text"] and "cost" in e["text"]
    with pytest.raises(ValueError, match="'drn' or 'prism'"):
        L.export_mdp(mdp, "dot")  # type: ignore[arg-type]


def test_exact_block_keys() -> None:
    product = corridor_product()
    policy = L.Trainer(product, episodes=50, horizon=20, seed=1).greedy_policy()
    block = exact.exact(policy)
    assert set(exact.EXACT_KEYS) <= set(block)
    # The middle cell shows obs with 0.2 at every visit: no policy satisfies G !obs.
    assert block["feasible"] is False and block["max_p_phi"] == 0.0 and block["p_exact"] == 0.0
    json.dumps(block)


def _mdp_file(tmp_path: Path) -> Path:
    path = tmp_path / "mdp.json"
    path.write_text(TWO_WAYS, encoding="utf-8")
    return path


def test_cli_check_prints_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(_mdp_file(tmp_path)), "FG g & G !bad"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_p_phi"] == pytest.approx(0.3, abs=1e-9)
    assert out["feasible"] is True
    assert set(out) >= {"max_p_phi", "feasible", "accepting_mecs", "product_states"}


def test_cli_check_reads_hoa_and_scenarios(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    hoa = tmp_path / "task.hoa"
    hoa.write_text(L.Automaton.from_ltl("GF bad").to_hoa(), encoding="utf-8")
    assert main(["check", str(_mdp_file(tmp_path)), str(hoa)]) == 0
    assert json.loads(capsys.readouterr().out)["feasible"] is False
    assert main(["check", "case4b"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] is False and out["max_p_phi"] == 0.0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["check", "MISSING.json", "GF a"], "cannot read MDP file"),
        (["check", "MDPFILE"], "needs a FORMULA"),
        (["check", "MDPFILE", "GF (g"], "expected"),
        (["check", "MDPFILE", "GF zzz"], "zzz"),
        (["evaluate", "MISSING.json"], "MISSING.json"),
    ],
)
def test_cli_analysis_errors(argv: list[str], message: str, tmp_path: Path,
                             capsys: pytest.CaptureFixture[str]) -> None:
    path = str(_mdp_file(tmp_path))
    argv = [path if a == "MDPFILE" else str(tmp_path / a) if a.startswith("MISSING") else a
            for a in argv]
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("ldgba-rl: error: ") and message in err and err.count("\n") == 1


def test_train_report_has_exact_block_and_evaluate_agrees(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    assert main(["train", "case4b", "--episodes", "300", "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "exact: the greedy policy" in text
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    block = report["exact"]
    assert set(exact.EXACT_KEYS) <= set(block)
    assert block["feasible"] is False and block["max_p_phi"] == 0.0
    assert main(["evaluate", str(out)]) == 0
    again = json.loads(capsys.readouterr().out)
    for key in exact.EXACT_KEYS:
        assert again[key] == block[key]
    assert main(["train", "case4b", "--episodes", "5", "--out", str(tmp_path / "r2"),
                 "--no-progress", "--exact", "never"]) == 0
    report = json.loads((tmp_path / "r2" / "report.json").read_text(encoding="utf-8"))
    assert report["exact"] is None


def test_a_lexicographic_product_compares_policies_not_one_table() -> None:
    product = corridor_product()
    trainer = L.Trainer(product, episodes=50, horizon=20, seed=3)
    trainer.run(50)
    with pytest.raises(L.AnalysisError, match="reads two Q-tables"):
        L.compare_optimum(product, q=trainer.q)
    c = L.compare_optimum(product, policy=L.optimal_policy(product))
    assert c["gap"] == pytest.approx(0.0, abs=1e-6) and c["fraction_optimal_actions"] == 1.0


@pytest.mark.parametrize("reward", ["multi-discount", "paper"])
def test_optimal_policy_has_no_gap(reward: str) -> None:
    product = corridor_product(reward=reward)
    policy = L.optimal_policy(product)
    c = L.compare_optimum(product, policy=policy)
    assert c["gap"] == pytest.approx(0.0, abs=1e-6)
    assert c["fraction_optimal_actions"] == 1.0
    # Nothing learned beats it.
    trainer = L.Trainer(product, episodes=200, horizon=30, seed=5)
    trainer.run(200)
    learned = L.compare_optimum(product, q=trainer.q)
    assert learned["greedy_value"] <= c["greedy_value"] + 1e-6
