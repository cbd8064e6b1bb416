"""Exact figures of the shipped scenarios (docs/reproduction.md) in both reward modes: max Pr(φ), the
optimum of the training objective, and what its optimal policy does (exact satisfaction,
violation rate, AP visits in a greedy rollout). Prints a Markdown table.

    python scripts/exact_scenarios.py [SCENARIO ...]

Default: the case studies (case1 ... case4b). The table1_* scenarios take minutes each.
"""

from __future__ import annotations

import sys
import time

import ldgba_rl as L
from ldgba_rl import rollout_summary, scenarios

CASES = ["case1", "case2", "case3a", "case3b", "case4a", "case4b"]
ROLLOUT = 10_000


def row(name: str, reward: str) -> str:
    sc = L.Scenario.from_toml(scenarios.path(name))
    product = sc.product(reward=reward)
    params = sc.product_params(reward)
    start = time.perf_counter()
    feas = L.feasibility(product.mdp, product.automaton)
    policy = L.optimal_policy(product)
    opt = L.compare_optimum(product, policy=policy)
    ev = L.evaluate(product, policy)
    seconds = time.perf_counter() - start
    roll = rollout_summary(policy, policy.rollout(ROLLOUT, 0))
    visits = ", ".join(f"{ap} {n}" for ap, n in roll["ap_visits"].items() if n)
    return (
        f"| {name} | {reward} | {params['beta']:g} | {product.num_states} | "
        f"{feas.max_p_phi:.6f} | {opt['optimal_value']:.6f} | {ev.p_exact:.6f} | "
        f"{ev.p_accept:.6f} | {ev.violation_rate:.4g} | {roll['accepting_rounds']} | "
        f"{visits or '-'} | {seconds:.1f} |"
    )


def main(names: list[str]) -> None:
    print("| scenario | reward | β | product states | max Pr(φ) | V* | p_exact(π*) | "
          "p_accept(π*) | violation rate(π*) | rounds in 10⁴ steps | AP visits | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        for reward in ("multi-discount", "paper"):
            print(row(name, reward), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or CASES)
