"""ldgba-rl against LCRL 0.0.9.2 on the same slippery grid, task and budgets (not part of CI).

Usage: ``python benches/compare_lcrl.py [--sizes 5,25,40] [--seed 0]`` with ldgba_rl installed
in the running interpreter. LCRL goes into a throw-away venv (``--lcrl-venv``, default in
the temp folder), created on first use with
``pip install --no-deps lcrl==0.0.9.2 numpy matplotlib dill imageio tqdm``: its TensorFlow
dependency is only needed for its deep learners, not for tabular Q-learning.

Both learners see the grid of ``ldgba_core::mdp::lcrl_bench_grid`` (bases in three corners,
an unsafe block in the middle, start bottom-right, LCRL's slip model) and the task
``GF base1 & GF base2 & GF base3 & G !unsafe``, for the same episodes and episode length.
LCRL gets the task as an LDGBA in its own style whose automaton state carries the
accepting frontier and the set just earned, so its Q-table (indexed by MDP state and
automaton state) is Markov too; its own frontier then follows the one in the state exactly.
Each learner runs in its own process, so peak memory is its own.

Quality: our exact figures of the greedy policy (exact analysis of the product): ``p_exact``,
``p_accept`` and the long-run violation rate; and for both the completed frontier rounds per
episode-length rollout of the greedy policy, counted until the first visit of ``unsafe``
(where LCRL's automaton stops), averaged over rollouts. With slip > 0 every policy that tours
the bases eventually slips into the unsafe block, so ``p_exact`` (zero cost forever) is 0 for
all policies here; the violation rate says how rarely that happens.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

LCRL_VERSION = "0.0.9.2"
BUDGETS = {5: (5000, 100), 25: (1000, 500), 40: (1000, 1000)}
"""Episodes and episode length per grid side: LCRL needs about three minutes for all three."""
ROLLOUTS = 20
BASES = ("base1", "base2", "base3")


def peak_rss_mb() -> float:
    """Peak resident memory of this process in MiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def unsafe_block(n: int) -> range:
    """Rows (and columns) of the unsafe block, as in `lcrl_bench_grid`."""
    w = max(n // 5, 1)
    lo = (n - w) // 2
    return range(lo, lo + w)


# ---------------------------------------------------------------- LCRL side (its own venv)


def lcrl_worker(n: int, episodes: int, horizon: int, slip: float, seed: int) -> dict[str, Any]:
    """Train LCRL's tabular Q-learner and roll its greedy policy out."""
    import random

    import numpy as np
    from lcrl.automata.ldba import LDBA
    from lcrl.core.lcrl_core import LCRL
    from lcrl.environments.SlipperyGrid import SlipperyGrid

    random.seed(seed)
    np.random.seed(seed)
    grid = SlipperyGrid(shape=[n, n], initial_state=[n - 1, n - 1], slip_probability=slip)
    labels = np.empty([n, n], dtype=object)
    labels[:, :] = "safe"
    block = unsafe_block(n)
    labels[block.start : block.stop, block.start : block.stop] = "unsafe"
    labels[0, 0], labels[0, n - 1], labels[n - 1, 0] = BASES
    grid.labels = labels

    # State 4·(T − 1) + e: frontier bitmask T over the three bases, e the base this move
    # earned (0: none); -1 is LCRL's rejecting sink, entered on `unsafe`.
    def step(self: Any, label: str) -> int:
        if self.automaton_state == -1 or label == "unsafe":
            self.automaton_state = -1
            return -1
        t, bit, earned = self.automaton_state // 4 + 1, 0, 0
        if label in BASES:
            bit = 1 << BASES.index(label)
        if t & bit:
            earned = BASES.index(label) + 1
            t &= ~bit
            if t == 0:
                t = 7 & ~bit
        self.automaton_state = 4 * (t - 1) + earned
        return self.automaton_state

    sets = [[s for s in range(28) if s % 4 == i] for i in (1, 2, 3)]
    ldgba = LDBA(initial_automaton_state=4 * 6, accepting_sets=sets)
    ldgba.step = step.__get__(ldgba, LDBA)  # type: ignore[method-assign]
    # train()'s defaults: γ 0.95, α 0.9 decaying to 0.1, ε 0.1.
    task = LCRL(grid, ldgba, 0.95, 0.9, True, 0.1)
    with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
        start = time.perf_counter()
        task.train_ql(episodes, horizon)
        seconds = time.perf_counter() - start
    # path_length holds len(path) per episode; a path starts as the 3-element start state.
    steps = sum(length - 3 for length in task.path_length[1:])
    rounds = []
    for _ in range(ROLLOUTS):
        grid.reset()
        ldgba.reset()
        done = 0
        for _ in range(horizon):
            key = str(grid.current_state + [ldgba.automaton_state])
            qs = task.Q.get(key)
            if qs is None:
                action = random.choice(grid.action_space)
            else:
                values = np.array([qs[a] for a in grid.action_space])
                action = grid.action_space[random.choice(np.where(values == values.max())[0])]
            before = ldgba.automaton_state // 4 + 1
            q2 = ldgba.step(grid.state_label(grid.step(action)))
            if q2 == -1:
                break
            ldgba.accepting_frontier_function(q2)
            if q2 % 4 and before == 1 << (q2 % 4 - 1):
                done += 1
        rounds.append(done)
    return {
        "steps": steps,
        "seconds": seconds,
        "peak_rss_mb": peak_rss_mb(),
        "rounds": sum(rounds) / len(rounds),
        "q_states": len(task.Q),
    }


# ---------------------------------------------------------------- our side


def ours_worker(n: int, episodes: int, horizon: int, slip: float, seed: int) -> dict[str, Any]:
    """Train ldgba-rl with its defaults, evaluate the greedy policy exactly, roll it out."""
    from ldgba_rl import train
    from ldgba_rl import evaluate
    from ldgba_rl.bench_cli import bench_product

    product = bench_product(n, slip)
    result = train(product, episodes=episodes, horizon=horizon, seed=seed, progress=False)
    exact = evaluate(product, result.policy, tolerance=1e-9, max_sweeps=200_000).to_dict()
    rounds = []
    for k in range(ROLLOUTS):
        roll = result.policy.rollout(horizon, seed=seed + k)
        cost = roll["cost"]
        stop = int(cost.argmax()) if cost.any() else len(cost)
        rounds.append(int(roll["round"][:stop].sum()))
    return {
        "steps": result.steps,
        "seconds": result.seconds,
        "peak_rss_mb": peak_rss_mb(),
        "rounds": sum(rounds) / len(rounds),
        "p_exact": exact["p_exact"],
        "p_accept": exact["p_accept"],
        "violation_rate": exact["violation_rate"],
        "product_states": product.num_states,
        "pairs": len(result.q),
    }


# ---------------------------------------------------------------- driver


def lcrl_python(venv: Path) -> Path:
    """The throw-away venv's interpreter, with LCRL installed into it if missing."""
    python = venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    probe = [str(python), "-c", f"import lcrl, importlib.metadata as m; "
             f"assert m.version('lcrl') == '{LCRL_VERSION}'"]
    if python.exists() and subprocess.run(probe, capture_output=True).returncode == 0:
        return python
    print(f"installing LCRL {LCRL_VERSION} into {venv} ...", file=sys.stderr)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    packages = [f"lcrl=={LCRL_VERSION}", "numpy", "matplotlib", "dill", "imageio", "tqdm"]
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", *packages], check=True
    )
    return python


def run_worker(python: Path | str, which: str, n: int, args: argparse.Namespace) -> dict[str, Any]:
    """Run one learner on one grid in its own process (so its peak memory is its own)."""
    episodes, horizon = BUDGETS.get(n, (1000, 10 * n))
    cmd = [str(python), __file__, "--worker", which, "--size", str(n),
           "--episodes", str(episodes), "--horizon", str(horizon),
           "--slip", str(args.slip), "--seed", str(args.seed)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return {**json.loads(out.splitlines()[-1]), "episodes": episodes, "horizon": horizon}


def main() -> None:
    """Install LCRL if needed, run both learners per size, print the table and raw JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="5,25,40")
    parser.add_argument("--slip", type=float, default=0.1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--lcrl-venv", type=Path, default=Path(tempfile.gettempdir()) / "ldgba-lcrl-venv"
    )
    parser.add_argument("--worker", choices=["lcrl", "ours"], help=argparse.SUPPRESS)
    parser.add_argument("--size", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--episodes", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--horizon", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        work = lcrl_worker if args.worker == "lcrl" else ours_worker
        print(json.dumps(work(args.size, args.episodes, args.horizon, args.slip, args.seed)))
        return
    python = lcrl_python(args.lcrl_venv)
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    head = ("size", "ep×H", "LCRL steps/s", "ours steps/s", "ratio", "LCRL MiB", "ours MiB",
            "LCRL rounds", "ours rounds", "ours p_exact", "ours p_accept", "ours viol/step")
    print(" | ".join(head))
    rows = []
    for n in (int(s) for s in args.sizes.split(",")):
        lcrl = run_worker(python, "lcrl", n, args)
        ours = run_worker(sys.executable, "ours", n, args)
        rate_l, rate_o = lcrl["steps"] / lcrl["seconds"], ours["steps"] / ours["seconds"]
        row = (f"{n}×{n}", f"{ours['episodes']}×{ours['horizon']}", f"{rate_l:,.0f}",
               f"{rate_o:,.0f}", f"{rate_o / rate_l:,.0f}×", f"{lcrl['peak_rss_mb']:.1f}",
               f"{ours['peak_rss_mb']:.1f}", f"{lcrl['rounds']:.2f}", f"{ours['rounds']:.2f}",
               f"{ours['p_exact']:.4f}", f"{ours['p_accept']:.4f}",
               f"{ours['violation_rate']:.2e}")
        print(" | ".join(row), flush=True)
        rows.append({"size": n, "lcrl": lcrl, "ours": ours})
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
