"""Hard + soft constraints on cases 3a and 3b: exact figures of the learned and the optimal
policy, with G !obs soft (the paper's relaxed product) and with G !obs hard.

    python scripts/hard_soft.py [--episodes N] [--seeds 0 1 2]

Prints a Markdown table (docs/hard_constraints.md quotes one run).
"""

from __future__ import annotations

import argparse

import ldgba_rl as L


def b2_share(product: L.RelaxedProduct, policy: L.Policy, steps: int = 20000) -> float:
    """Fraction of rollout steps spent on b2 (0 when the policy gives b2 up)."""
    r = policy.rollout(steps, seed=0)
    names = [product.label_names(int(s), int(lab)) for s, lab in zip(r["s"], r["label"])]
    return sum("b2" in n for n in names) / max(len(names), 1)


def row(name: str, how: str, product: L.RelaxedProduct, policy: L.Policy) -> str:
    ev = L.evaluate(product, policy)
    return (f"| {name} | {how} | {ev.p_hard_violation:.6f} | {ev.p_accept:.6f} | "
            f"{ev.violation_rate:.4f} | {b2_share(product, policy):.4f} | {ev.value:.4f} |")


def main() -> None:
    """Train, evaluate and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=None, help="default: the scenario's")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    args = ap.parse_args()
    print("| scenario | policy | P(hard violated) | p_accept | violation/step | b2 share | value |")
    print("|---|---|---|---|---|---|---|")
    for name in ("case3a", "case3a_hard", "case3b", "case3b_hard"):
        sc = L.Scenario.from_toml(L.scenarios.find(name))
        product = sc.product()
        print(row(name, "optimum", product, L.optimal_policy(product)), flush=True)
        for seed in args.seeds:
            result = sc.train(episodes=args.episodes, seed=seed, progress=False)
            print(row(name, f"Q-learning seed {seed}", product, result.policy), flush=True)
    print()
    for name in ("case3a_hard", "case3b_hard"):
        sc = L.Scenario.from_toml(L.scenarios.find(name))
        f = L.feasibility(sc.mdp(), sc.automaton(), hard=sc.hard)
        print(f"{name}: max Pr(soft task and G !obs) = {f.max_p_phi:.6f}; "
              f"hard_penalty = {sc.product().hard_penalty:.1f}")


if __name__ == "__main__":
    main()
