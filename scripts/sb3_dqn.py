"""Train stable-baselines3 DQN on a shipped scenario's product, then roll the greedy policy.

    pip install 'ldgba-rl[gym]' stable-baselines3
    python scripts/sb3_dqn.py [--scenario case1] [--timesteps 100000]

DQN ignores action masks; the environment's default ``invalid_action="wrap"`` maps every
action index onto an allowed move, so DQN still acts in the product. The observation is the
dict (s, l, q, T) flattened to one-hot features, which a small MLP can use.
"""

from __future__ import annotations

import argparse
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="case1")
    ap.add_argument("--timesteps", type=int, default=100_000)
    ap.add_argument("--horizon", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    try:
        import gymnasium as gym
        from stable_baselines3 import DQN
    except ImportError as e:
        print(
            f"this example needs gymnasium and stable-baselines3 ({e.name} is missing): "
            "pip install 'ldgba-rl[gym]' stable-baselines3",
            file=sys.stderr,
        )
        return 2

    from ldgba_rl import Scenario, scenarios
    from ldgba_rl.envs import ENV_ID

    product = Scenario.from_toml(scenarios.path(args.scenario)).product()
    env = gym.wrappers.FlattenObservation(
        gym.make(ENV_ID, product=product, horizon=args.horizon, observation="dict",
                 random_start=True)
    )
    model = DQN("MlpPolicy", env, learning_starts=1000, exploration_fraction=0.3,
                gamma=product.gamma, seed=args.seed, verbose=0)
    model.learn(total_timesteps=args.timesteps, progress_bar=False)

    eval_env = gym.wrappers.FlattenObservation(
        gym.make(ENV_ID, product=product, horizon=args.horizon, observation="dict")
    )
    obs, _ = eval_env.reset(seed=args.seed)
    ret = cost = rounds = 0.0
    for _ in range(args.horizon):
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, info = eval_env.step(int(action))
        ret, cost, rounds = ret + r, cost + info["cost"], rounds + info["round"]
        if term or trunc:
            break
    print(f"{args.scenario}: greedy DQN over {args.horizon} steps: return {ret:.3f}, "
          f"violation cost {cost:.0f}, accepting rounds {rounds:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
