"""Two-thread scaling of independent seeds: ``ldgba-rl bench lcrl-grid`` with 1 and 2 threads.

Runs interleaved pairs (1 thread, then 2 threads, in fresh processes) so that both sides
of a pair see the same machine load, and prints every pair and the median speed-up per
grid size as a Markdown table. Not part of CI.

    python benches/threads.py [--sizes 5 25 40] [--pairs 7] [--episodes 30000] [--horizon 1000]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys


def bench(size: int, episodes: int, horizon: int, threads: int) -> dict[str, float]:
    """One ``bench lcrl-grid`` run in a fresh interpreter."""
    cmd = [sys.executable, "-m", "ldgba_rl", "bench", "lcrl-grid", "--size", str(size),
           "--episodes", str(episodes), "--horizon", str(horizon), "--seed", "1",
           "--threads", str(threads)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    result: dict[str, float] = json.loads(out)
    return result


def main() -> None:
    """Measure and print the table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[5, 25, 40])
    p.add_argument("--pairs", type=int, default=7)
    p.add_argument("--episodes", type=int, default=30000)
    p.add_argument("--horizon", type=int, default=1000)
    args = p.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    print("| grid | pair | 1 thread steps/s | 2 threads steps/s | speed-up |")
    print("|---|---|---|---|---|")
    medians = {}
    for size in args.sizes:
        ratios = []
        for k in range(args.pairs):
            one = bench(size, args.episodes, args.horizon, 1)["steps_per_second"]
            two = bench(size, args.episodes, args.horizon, 2)["steps_per_second"]
            ratios.append(two / one)
            print(f"| {size}×{size} | {k + 1} | {one:,.0f} | {two:,.0f} | {two / one:.2f}× |",
                  flush=True)
        medians[size] = statistics.median(ratios)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    for size, m in medians.items():
        print(f"median speed-up {size}×{size}: {m:.2f}×")


if __name__ == "__main__":
    main()
