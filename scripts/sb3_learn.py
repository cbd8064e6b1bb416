"""Stable-Baselines3 PPO or DQN on a shipped scenario's product, with its greedy policy
evaluated exactly on the known model at checkpoints (docs/gym.md, "Stable-Baselines3").

    pip install '.[sb3]'
    python scripts/sb3_learn.py [--scenario case2] [--algo ppo] [--timesteps 1000000]

The environment is ``ldgba_rl.sb3.ProductVecEnv`` (episodes stepped in Rust, discounts as
random terminations so the constant-γ learner optimises our multi-discount objective). Every
``--eval-every`` steps the greedy action of every product state is read from the model and the
resulting policy evaluated exactly (``ldgba_rl.evaluate``); training stops once its exact
Pr(task) reaches ``--target``. Prints one line per checkpoint and a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any


def _model(algo: str, env: Any, gamma: float, seed: int) -> Any:
    """The SB3 learner with the settings docs/gym.md reports."""
    from stable_baselines3 import DQN, PPO

    net = {"net_arch": [256, 256]}
    if algo == "ppo":
        return PPO("MlpPolicy", env, gamma=gamma, n_steps=256, batch_size=1024, n_epochs=4,
                   ent_coef=0.01, learning_rate=3e-4, policy_kwargs=net, seed=seed,
                   device="cpu")
    return DQN("MlpPolicy", env, gamma=gamma, learning_starts=5000, buffer_size=200_000,
               batch_size=128, train_freq=1, gradient_steps=4, target_update_interval=2000,
               exploration_fraction=0.3, exploration_final_eps=0.05, learning_rate=5e-4,
               policy_kwargs=net, seed=seed, device="cpu")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="case2")
    ap.add_argument("--algo", choices=("ppo", "dqn"), default="ppo")
    ap.add_argument("--moves", choices=("free", "all"), default="free",
                    help="actions: the moves of cost 0 (default) or every row index")
    ap.add_argument("--features", choices=("factored", "onehot"), default="factored")
    ap.add_argument("--timesteps", type=int, default=1_000_000)
    ap.add_argument("--num-envs", type=int, default=32)
    ap.add_argument("--horizon", type=int, default=200)
    ap.add_argument("--eval-every", type=int, default=15_000)
    ap.add_argument("--target", type=float, default=0.99)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1, help="PyTorch threads")
    args = ap.parse_args()
    try:
        import torch

        from ldgba_rl.sb3 import ExactCheckpoints, ProductVecEnv
    except ImportError as e:
        print(f"this script needs stable-baselines3 ({e.name} is missing): "
              "pip install '.[sb3]'", file=sys.stderr)
        return 2
    torch.set_num_threads(args.threads)
    env = ProductVecEnv(scenario=args.scenario, num_envs=args.num_envs, horizon=args.horizon,
                        features=args.features, moves=args.moves, seed=args.seed)
    model = _model(args.algo, env, env.gamma, args.seed)
    checks = ExactCheckpoints(env, args.eval_every, args.target, say=print)
    start = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, callback=checks)
    seconds = time.perf_counter() - start
    steps, _, p_exact, value = checks.history[-1] if checks.history else (0, 0.0, 0.0, 0.0)
    print(json.dumps({"scenario": args.scenario, "algo": args.algo, "moves": args.moves,
                      "features": args.features, "seed": args.seed, "steps": steps,
                      "seconds": round(seconds, 1), "p_exact": p_exact, "value": value,
                      "reached": p_exact >= args.target}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
