"""Train stable-baselines3 DQN on a shipped scenario's product, then evaluate its greedy
policy exactly on the known model.

    pip install '.[sb3]'
    python scripts/sb3_dqn.py [--scenario case2] [--timesteps 100000] [--horizon 200]

The environment is wrapped in ``DiscountAsTermination`` and DQN gets its ``gamma``, so the
constant-γ return DQN maximises has the expectation of our multi-discount objective
(docs/gym.md). DQN ignores action masks; the environment's default ``invalid_action="wrap"``
maps every action index onto an allowed move, and the greedy policy read back from the
Q-network is mapped the same way. SB3 one-hot encodes the ``Discrete`` product state.
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="case2")
    ap.add_argument("--timesteps", type=int, default=100_000)
    ap.add_argument("--horizon", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    try:
        import numpy as np
        from stable_baselines3 import DQN
    except ImportError as e:
        print(f"this example needs stable-baselines3 ({e.name} is missing): "
              "pip install '.[sb3]'", file=sys.stderr)
        return 2

    import ldgba_rl as L
    from ldgba_rl.envs import DiscountAsTermination, ProductEnv

    product = L.Scenario.from_toml(L.scenarios.path(args.scenario)).product()
    env = DiscountAsTermination(ProductEnv(product, horizon=args.horizon, random_start=True))
    model = DQN("MlpPolicy", env, gamma=env.gamma, learning_starts=1000,
                exploration_fraction=0.5, policy_kwargs={"net_arch": [128]}, seed=args.seed,
                device="cpu", verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, progress_bar=False)
    seconds = time.perf_counter() - start

    # The greedy action of every product state, wrapped onto the state's row as the env does.
    actions, _ = model.predict(np.arange(product.num_states), deterministic=True)
    rows = np.array([product.row(x)[1] for x in range(product.num_states)])
    actions = np.where(rows > 0, np.asarray(actions) % np.maximum(rows, 1), 0)
    policy = L.Policy.from_json(json.dumps({
        "format": "ldgba-rl-policy", "version": 2, "product": json.loads(product.to_json()),
        "actions": [int(a) for a in actions],
    }))
    ev = L.evaluate(product, policy)
    print(f"{args.scenario}: DQN, {args.timesteps} steps in {seconds:.0f} s; greedy policy: "
          f"exact Pr(task) {ev.p_exact:.6f}, value "
          f"{ev.value:.6f}, violation rate {ev.violation_rate:.4g} per step")
    return 0


if __name__ == "__main__":
    sys.exit(main())
