"""The ``benchmark`` subcommand: ``ldgba-rl benchmark DIR [--steps N | --episodes N] [--seeds
K] [--workers W] [--filter REGEX] [--max-states N] [--out OUT]``."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

from ldgba_rl.benchmark.pair_run import CHECKPOINTS
from ldgba_rl.benchmark.runner import DEFAULT_STEPS, BenchmarkInterrupted, run_benchmark
from ldgba_rl.benchmark.tables import JSON, MARKDOWN

__all__ = ["add_benchmark"]

EXIT_INTERRUPTED = 130


def add_benchmark(sub: Any, positive_int: Callable[[str], int]) -> None:
    """Register ``benchmark``."""
    p = sub.add_parser(
        "benchmark",
        help="train and evaluate every (model, formula) pair of a folder with the defaults",
        description="Train every (model, formula) pair of a folder (a manifest.toml, or model "
        "files with NAME.ltl formula files beside them) with the library's defaults, evaluate "
        "each learned policy exactly, and write results.json and results.md (docs/benchmark.md). "
        "Resumable: a rerun skips the runs recorded in the output folder.",
    )
    p.add_argument("folder", metavar="DIR", help="the benchmark folder")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--steps", type=positive_int, metavar="N",
                        help=f"training steps per run (default {DEFAULT_STEPS}; episodes = "
                        "steps / the default horizon, rounded up)")
    budget.add_argument("--episodes", type=positive_int, metavar="N",
                        help="training episodes per run, instead of --steps")
    p.add_argument("--seeds", type=positive_int, default=1, metavar="K",
                   help="runs per pair, seeds 0 … K-1 (default 1)")
    p.add_argument("--workers", type=positive_int, default=1, metavar="W",
                   help="runs at once, each in its own process (default 1)")
    p.add_argument("--filter", metavar="REGEX", help="only pairs whose id matches (re.search)")
    p.add_argument("--max-states", type=positive_int, metavar="N",
                   help="skip pairs whose model or product has more states (noted in the table)")
    p.add_argument("--checkpoints", type=positive_int, default=CHECKPOINTS, metavar="C",
                   help=f"exact evaluations of the greedy policy per run, log-spaced "
                   f"(default {CHECKPOINTS}; the last one gives the table's figures)")
    p.add_argument("--out", metavar="OUT",
                   help="output folder (default runs/benchmark-<DIR's name>)")
    p.add_argument("--retry-errors", action="store_true",
                   help="run again the pairs recorded as errors")
    p.add_argument("--force", action="store_true",
                   help="start over: forget the runs recorded in the output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=_run)


def _run(args: argparse.Namespace, out: TextIO) -> int:
    folder = Path(args.folder)
    target = Path(args.out) if args.out else Path("runs") / f"benchmark-{folder.resolve().name}"
    try:
        doc = run_benchmark(folder, target, steps=args.steps, episodes=args.episodes,
                            seeds=args.seeds, workers=args.workers, filter=args.filter,
                            max_states=args.max_states, checkpoints=args.checkpoints,
                            force=args.force,
                            retry_errors=args.retry_errors, progress=not args.no_progress)
    except BenchmarkInterrupted as e:
        print(f"{e}", file=out)
        return EXIT_INTERRUPTED
    s = doc["summary"]
    f, learned = s["faithful"], s["learned"]
    print(f"{s['runs']} runs over {s['pairs']} pairs: {s['ok']} evaluated, {s['errors']} errors, "
          f"{s['skipped']} skipped", file=out)
    print(f"faithful: {f['faithful']} of {f['feasible_pairs']} pairs with max Pr > 0, "
          f"{f['infeasible_faithful']} of {f['infeasible_pairs']} with max Pr = 0 "
          "(against the least violation)", file=out)
    print(f"learned: {learned['learned']} of {learned['runs']} runs", file=out)
    print(f"wrote {target / JSON} and {target / MARKDOWN}", file=out)
    return 0
