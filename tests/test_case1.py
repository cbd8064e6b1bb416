"""Case 1 (docs/reproduction.md) learns a real patrol on a reduced budget with a fixed seed.

This trains 2·10^7 steps (the scenario default is 3·10^7) with seed 1, the budget and seed of
the Rust test `crates/ldgba_core/tests/case1.rs`, which also checks that this policy is within
1% of the exact optimum. Measured with the scenario defaults over 10 seeds at the full budget:
every seed within 0.1% of the optimum, no obstacle, no violation (docs/learning.md).
"""

from __future__ import annotations

from ldgba_rl import Scenario, rollout_summary, scenarios


def test_case1_greedy_policy_patrols_the_bases_and_avoids_obstacles() -> None:
    scenario = Scenario.from_toml(scenarios.path("case1"))
    result = scenario.train(episodes=200_000, seed=1, progress=False)
    rollout = result.policy.rollout(10_000, seed=3)
    summary = rollout_summary(result.policy, rollout)
    visits = summary["ap_visits"]
    assert summary["accepting_rounds"] >= 300, summary
    assert min(visits["b1"], visits["b2"], visits["b3"]) >= 150, summary
    assert visits["obs"] == 0, summary
    assert summary["violation_cost"] == 0, summary
