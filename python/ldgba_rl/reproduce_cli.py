"""``ldgba-rl reproduce [--quick]``: the paper's comparisons and Table I, written as
``reproduction.md`` with plots (see :mod:`ldgba_rl.reproduce`)."""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ldgba_rl import _files
from ldgba_rl import reproduce as R
from ldgba_rl.scenario import Scenario

__all__ = ["add_reproduce"]

QUICK = {"seeds": 3, "episodes": 2_000, "checkpoints": 8, "table1": ("table1_15",),
         "table1_episodes": 3_000}
FULL = {"seeds": 10, "episodes": None, "checkpoints": 20,
        "table1": ("table1_15", "table1_25", "table1_40"), "table1_episodes": None}


def add_reproduce(sub: Any) -> None:
    """Register ``reproduce``."""
    p = sub.add_parser(
        "reproduce",
        help="rerun the paper's comparisons and Table I with exact metrics",
        description="Train E-LDGBA, plain LDGBA, LDBA and DRA on every case study in both reward "
        "modes over several seeds, evaluate the greedy policies exactly during training, run "
        "Table I, and write reproduction.md with tables and plots.",
    )
    p.add_argument("--quick", action="store_true",
                   help="3 seeds, 2000 episodes, Table I on 15x15 only (a few minutes)")
    p.add_argument("--out", default="docs", metavar="DIR",
                   help="folder for reproduction.md and reproduction/*.png (default docs)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, metavar="N")
    p.add_argument("--cases", nargs="+", choices=R.CASES, default=list(R.CASES))
    p.add_argument("--seeds", type=int, metavar="N", help="seeds per configuration")
    p.add_argument("--episodes", type=int, metavar="N",
                   help="episodes per run (default: each scenario's own; --quick: 2000)")
    p.add_argument("--checkpoints", type=int, metavar="N", help="exact evaluations per run")
    p.add_argument("--table1", nargs="*", metavar="GRID",
                   choices=("table1_15", "table1_25", "table1_40"),
                   help="Table I grids (none: skip Table I)")
    p.set_defaults(run=_run)


def _mean_std(xs: list[float]) -> str:
    return f"{np.mean(xs):.4f} ± {np.std(xs):.4f}" if xs else "-"


def _episodes(curves: list[R.Curve]) -> str:
    done = [c.success_episode for c in curves if c.success_episode is not None]
    if not done:
        return f"0/{len(curves)}"
    return f"{len(done)}/{len(curves)}: median {int(np.median(done))} [{min(done)}, {max(done)}]"


def _plots(folder: Path, curves: list[R.Curve]) -> list[str]:
    from ldgba_rl import plot

    if not plot.available():
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    names = []
    for case in sorted({c.case for c in curves}):
        fig, axes = plt.subplots(1, 3, figsize=(15, 4), layout="constrained")
        for (variant, reward), group in _groups([c for c in curves if c.case == case]).items():
            label = f"{variant}, {reward}"
            x = np.array(group[0].episodes)
            for ax, key in ((axes[0], "p_exact"), (axes[1], "violation_rate")):
                y = np.array([getattr(c, key) for c in group])
                ax.plot(x, y.mean(0), label=label)
                ax.fill_between(x, y.mean(0) - y.std(0), y.mean(0) + y.std(0), alpha=0.2)
            rets = np.array([c.returns for c in group])
            width = max(1, rets.shape[1] // 100)
            smooth = np.array([np.convolve(r, np.ones(width) / width, "valid") for r in rets])
            scale = max(1e-12, float(np.abs(smooth).max()))
            m, s = smooth.mean(0) / scale, smooth.std(0) / scale
            xs = np.arange(len(m)) + width
            axes[2].plot(xs, m, label=label)
            axes[2].fill_between(xs, m - s, m + s, alpha=0.2)
        axes[0].set(title=f"{case}: exact satisfaction of the greedy policy", xlabel="episode",
                    ylabel="p_exact")
        axes[1].set(title="violation rate (cost per step)", xlabel="episode")
        axes[2].set(title="normalized episode return", xlabel="episode")
        axes[0].legend(fontsize=7)
        name = f"{case}.png"
        _files.write_figure(fig, folder / name, dpi=90)
        plt.close(fig)
        names.append(name)
    return names


def _groups(curves: list[R.Curve]) -> dict[tuple[str, str], list[R.Curve]]:
    out: dict[tuple[str, str], list[R.Curve]] = {}
    for c in curves:
        out.setdefault((c.variant, c.reward), []).append(c)
    return out


def _markdown(cfg: dict[str, Any], curves: list[R.Curve], refs: dict[str, R.Reference],
              table: list[dict[str, Any]], plots: list[str], seconds: float) -> str:
    lines = [
        "# Reproduction of the paper's comparisons",
        "",
        f"Written by `ldgba-rl reproduce{' --quick' if cfg['quick'] else ''}` in {seconds:.0f} s "
        f"on {os.cpu_count()} cores ({platform.machine()}); {cfg['seeds']} seeds per "
        f"configuration; {cfg['episodes'] or 'each scenario' + chr(39) + 's own number of'} "
        "episodes; each scenario's own horizon and schedules (docs/learning.md); "
        f"the greedy policy is evaluated exactly {cfg['checkpoints']} times per run.",
        "",
        "A run **succeeds** from the first evaluation after which every evaluated greedy policy "
        f"meets the criterion: where the optimum of the default objective (multi-discount, "
        f"E-LDGBA product, value iteration) satisfies the task, exact satisfaction ≥ {R.SUCCESS_P}; "
        f"elsewhere relaxed acceptance ≥ {R.SUCCESS_P} with a long-run violation rate at most "
        f"the optimum's + {R.SUCCESS_SLACK} (least violation).",
        "",
        "## Exact optimum per case (multi-discount, E-LDGBA)",
        "",
        "| case | p_exact | p_accept | violation rate |",
        "|---|---|---|---|",
    ]
    for case, ref in refs.items():
        lines.append(f"| {case} | {ref.p_exact:.6f} | {ref.p_accept:.6f} | {ref.violation_rate:.6f} |")
    lines += ["", "## Learned policies", "",
              "| case | variant | reward | episodes | successes: episodes to success | "
              "final p_exact | final violation rate | s per run |", "|---|---|---|---|---|---|---|---|"]
    for case in refs:
        for (variant, reward), group in _groups([c for c in curves if c.case == case]).items():
            lines.append(
                f"| {case} | {variant} | {reward} | {group[0].episodes[-1]} | {_episodes(group)} | "
                f"{_mean_std([c.p_exact[-1] for c in group])} | "
                f"{_mean_std([c.violation_rate[-1] for c in group])} | "
                f"{np.mean([c.seconds for c in group]):.1f} |")
    lines += ["", "## Table I (φ1, E-LDGBA, multi-discount)", "",
              "| grid | updates | episodes run | MDP states | product states | pairs | successes | "
              "episodes to p_exact ≥ 0.99 (median, max) | final p_exact | s per run | paper |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    paper = {"table1_15": "30 000", "table1_25": "50 000", "table1_40": "100 000"}
    for r in table:
        lines.append(
            f"| {r['scenario']} | {'counterfactual' if r.get('counterfactual') else 'real only'} | "
            f"{r.get('episodes', '-')} | {r['mdp_states']} | {r['product_states']} | {r['pairs']} | "
            f"{r['succeeded']} | {r['episodes_median']}, {r['episodes_max']} | "
            f"{r['final_p_exact_mean']:.4f} | {r['seconds_mean']:.1f} | {paper.get(r['scenario'], '-')} |")
    if plots:
        lines += ["", "## Plots", ""]
        lines += [f"![{p}](reproduction/{p})" for p in plots]
    return "\n".join(lines) + "\n"


def _run(args: argparse.Namespace, out: TextIO) -> int:
    cfg = dict(QUICK if args.quick else FULL, quick=args.quick)
    for key in ("seeds", "episodes", "checkpoints"):
        if getattr(args, key) is not None:
            if getattr(args, key) < 1:
                raise R.ReproduceError(f"--{key} must be at least 1")
            cfg[key] = getattr(args, key)
            if key == "episodes":
                cfg["table1_episodes"] = args.episodes
    if args.table1 is not None:
        cfg["table1"] = tuple(args.table1)
    seeds = list(range(cfg["seeds"]))
    start = time.perf_counter()

    def episodes(sc: Scenario) -> int:
        return int(cfg["episodes"] or sc.train_params["episodes"])

    def every(n: int) -> int:
        return max(1, n // cfg["checkpoints"])

    say = lambda line: print(line, file=out, flush=True)  # noqa: E731
    curves, refs = R.run_all(args.cases, R.VARIANTS, R.REWARDS, seeds, episodes, every,
                             args.workers, say)
    t_eps = cfg["table1_episodes"]
    table = []
    for name in cfg["table1"]:
        sc = Scenario.from_toml(R.scenarios.path(name))
        n = int(t_eps or sc.train_params["episodes"])
        table += R.table1([name], seeds, n, every(n), args.workers, say)
        # Counterfactual updates, on the paper's own budget for the grid.
        n_cf = int(t_eps or sc.paper.get("episodes", n))
        table += R.table1([name], seeds, n_cf, every(n_cf), args.workers, say,
                          counterfactual=True)
    folder = Path(args.out)
    plots = _plots(folder / "reproduction", curves)
    text = _markdown(cfg, curves, refs, table, plots, time.perf_counter() - start)
    folder.mkdir(parents=True, exist_ok=True)
    _files.write_text(folder / "reproduction.md", text)
    raw = R.curves_json(curves, refs)
    raw["table1"] = table
    (folder / "reproduction").mkdir(parents=True, exist_ok=True)
    _files.write_text(folder / "reproduction" / "runs.json", json.dumps(raw) + "\n")
    say(f"wrote {folder / 'reproduction.md'}")
    return 0
