"""``ldgba-rl bench lcrl-grid``: training throughput on the LCRL-compatible slippery grid.

Prints one JSON line ``{"steps", "seconds", "steps_per_second", "threads", "peak_rss_mb"}``;
with ``--counterfactual`` also ``"updates"`` and ``"updates_per_second"``.
``--threads T`` trains T independent seeds (``seed`` … ``seed + T - 1``) at once, so the
figure is the total throughput of T runs; ``seconds`` is the wall time of the training loop
only (building the grid, the automaton and the product is not timed). The product uses
β = :data:`BENCH_BETA`, the multi-discount reward and otherwise the default schedules.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import Any, TextIO

from ldgba_rl import Automaton, LdgbaError, RelaxedProduct, train_many
from ldgba_rl._ldgba import LCRL_BENCH_TASK, lcrl_bench_grid

BENCH_BETA = 10.0
"""Violation weight of the benchmark: high enough that faking a base never pays (at β = 1
the learned policies trade violations for earnings on this grid)."""


def _probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a probability, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise argparse.ArgumentTypeError(f"expected a probability in [0, 1], got {text!r}")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a seed >= 0, got {text!r}") from None
    if not 0 <= value < 2**64:
        raise argparse.ArgumentTypeError(f"expected a seed in [0, 2^64), got {text!r}")
    return value


def add_bench(sub: Any, positive_int: Callable[[str], int]) -> None:
    """Register the ``bench`` subcommand."""
    p = sub.add_parser(
        "bench",
        help="measure training throughput on a benchmark",
        description="Train on a fixed benchmark and print one JSON line of throughput figures.",
    )
    p.add_argument("benchmark", choices=["lcrl-grid"], help="the benchmark to run")
    p.add_argument("--size", type=positive_int, default=25, metavar="N", help="grid side (>= 3)")
    p.add_argument("--episodes", type=positive_int, default=1000, metavar="E")
    p.add_argument("--horizon", type=positive_int, default=500, metavar="H")
    p.add_argument("--slip", type=_probability, default=0.1, metavar="P")
    p.add_argument("--seed", type=_seed, default=0, metavar="S")
    p.add_argument(
        "--threads", type=positive_int, default=1, metavar="T", help="independent seeds at once"
    )
    p.add_argument("--counterfactual", action="store_true",
                   help="counterfactual updates (reports updates/s too)")
    p.set_defaults(run=run_bench)


def peak_rss_mb() -> float:
    """Peak resident memory of this process in MiB (Linux reports KiB, macOS bytes; 0 where
    the `resource` module does not exist, as on Windows)."""
    try:
        import resource
    except ImportError:
        return 0.0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024 * 1024) if sys.platform == "darwin" else peak / 1024


def bench_product(size: int, slip: float) -> RelaxedProduct:
    """The benchmark's relaxed product: the grid, its task and β = ``BENCH_BETA``, with the
    one-table multi-discount reward (the family LCRL and Mungojerrie learn, docs/performance.md)."""
    aut = Automaton.from_ltl(LCRL_BENCH_TASK)
    grid = lcrl_bench_grid(size, slip)
    return RelaxedProduct(grid, aut, beta=BENCH_BETA, reward="multi-discount")


def bench_lcrl_grid(
    size: int, episodes: int, horizon: int, slip: float, seed: int, threads: int,
    counterfactual: bool = False,
) -> dict[str, Any]:
    """Train ``threads`` seeds on the grid and return the throughput figures."""
    product = bench_product(size, slip)
    seeds = [seed + i for i in range(threads)]
    results = train_many(
        product,
        seeds=seeds,
        threads=threads,
        episodes=episodes,
        horizon=horizon,
        counterfactual=counterfactual,
        progress=False,
    )
    steps = sum(r.steps for r in results)
    seconds = results[0].seconds
    figures = {
        "steps": steps,
        "seconds": seconds,
        "steps_per_second": steps / seconds if seconds > 0 else 0.0,
        "threads": threads,
        "peak_rss_mb": round(peak_rss_mb(), 1),
    }
    if counterfactual:
        updates = sum(r.updates for r in results)
        figures["updates"] = updates
        figures["updates_per_second"] = updates / seconds if seconds > 0 else 0.0
    return figures


def run_bench(args: argparse.Namespace, out: TextIO) -> None:
    """Run ``ldgba-rl bench``."""
    if args.seed + args.threads > 2**64:
        raise LdgbaError("seed + threads must stay below 2^64")
    figures = bench_lcrl_grid(
        args.size, args.episodes, args.horizon, args.slip, args.seed, args.threads,
        args.counterfactual,
    )
    out.write(json.dumps(figures) + "\n")
