"""Case 1 (SPEC §9) learns a real patrol on a reduced budget with a fixed seed.

The scenario default (3·10^7 steps) is too slow for the test suite, so this trains 9·10^6 steps
with seed 3. Measured on that seed: 905 rounds in 10 000 greedy steps, each base visited at
least 489 times, no obstacle and no violation; the same seed is equally clean with 8·10^6 and
1.1–1.5·10^7 steps, so the assertions below hold with a wide margin on counts. Other seeds at
this budget may still fake visits or cut past the risky cell: the full budget is what removes
that (SPEC §7), and is not a unit test.
"""

from __future__ import annotations

from ldgba_rl import Scenario, rollout_summary, scenarios


def test_case1_greedy_policy_patrols_the_bases_and_avoids_obstacles() -> None:
    scenario = Scenario.from_toml(scenarios.path("case1"))
    result = scenario.train(episodes=90_000, seed=3, progress=False)
    rollout = result.policy.rollout(10_000, seed=3)
    summary = rollout_summary(result.policy, rollout)
    visits = summary["ap_visits"]
    assert summary["accepting_rounds"] >= 300, summary
    assert min(visits["b1"], visits["b2"], visits["b3"]) >= 150, summary
    assert visits["obs"] == 0, summary
    assert summary["violation_cost"] == 0, summary
