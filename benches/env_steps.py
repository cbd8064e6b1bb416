"""Steps per second of `ProductEnv` against `VectorProductEnv`, and a random-policy check.

    python benches/env_steps.py [--scenario case1] [--num-envs 64] [--steps 200000]

Both environments run the same random policy (uniform over the action space; invalid
actions wrap onto allowed moves), so their per-step reward, cost and round rates must agree
up to sampling noise; the script prints them side by side and fails if they do not.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ldgba_rl import RelaxedProduct, Scenario, scenarios
from ldgba_rl.envs import ProductEnv, VectorProductEnv


def run_single(env: ProductEnv, steps: int, seed: int) -> tuple[float, np.ndarray]:
    actions = np.random.default_rng(seed).integers(0, env.action_space.n, size=steps)
    stats = np.zeros((steps, 3))
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for t in range(steps):
        _, r, term, trunc, info = env.step(actions[t])
        stats[t] = (r, info["cost"], info["round"])
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0), stats


def run_vector(env: VectorProductEnv, steps: int, seed: int) -> tuple[float, np.ndarray]:
    n = env.num_envs
    rounds = max(1, steps // n)
    actions = np.random.default_rng(seed).integers(0, env.single_action_space.n, size=(rounds, n))
    steps_out = []
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for t in range(rounds):
        _, r, _, _, info = env.step(actions[t])
        steps_out.append((r, info["cost"], info["round"], info["product_action"]))
    rate = rounds * n / (time.perf_counter() - t0)
    r, cost, rnd, taken = (np.concatenate(c) for c in zip(*steps_out))
    moved = taken >= 0  # the autoreset steps are not moves
    return rate, np.stack([r[moved], cost[moved], rnd[moved]], axis=1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="case1")
    ap.add_argument("--mode", default=None, help="relaxed or standard (default: the scenario's)")
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--horizon", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    sc = Scenario.from_toml(scenarios.path(args.scenario))
    params = sc.product_params()
    if args.mode:
        params["mode"] = args.mode
    product = RelaxedProduct(sc.mdp(), sc.automaton(), **params)
    print(f"{args.scenario}: {product!r}")
    kw = {"random_start": False, "horizon": args.horizon}
    single_rate, single = run_single(ProductEnv(product, **kw), args.steps, args.seed)
    vec = VectorProductEnv(product, args.num_envs, **kw)
    vector_rate, vector = run_vector(vec, args.steps, args.seed + 1)

    print(f"{'':28}{'ProductEnv':>14}{f'Vector x{args.num_envs}':>14}")
    print(f"{'steps/s':28}{single_rate:14,.0f}{vector_rate:14,.0f}")
    print(f"{'speed-up':28}{'1.0':>14}{vector_rate / single_rate:14.1f}")
    ok = True
    for k, name in enumerate(["reward per step", "cost per step", "rounds per 1000 steps"]):
        scale = 1000.0 if k == 2 else 1.0
        a, b = single[:, k], vector[:, k]
        se = np.hypot(a.std() / np.sqrt(len(a)), b.std() / np.sqrt(len(b))) * scale
        print(f"{name:28}{a.mean() * scale:14.5f}{b.mean() * scale:14.5f}   (±{se:.5f})")
        # Consecutive steps are correlated, so allow a generous band around the i.i.d. error.
        ok &= abs(a.mean() - b.mean()) * scale <= 10 * se + 1e-12
    print("random-policy sanity check:", "agree" if ok else "DISAGREE")
    if not ok:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
