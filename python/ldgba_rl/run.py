"""Run folders: everything one training run produced, in files that a later run can reuse.

A run folder holds ``config.toml`` (the scenario with its overrides: ``ldgba-rl train
config.toml`` reruns it), ``policy.json``, ``stats.npz``, ``report.json`` and, with matplotlib,
``trajectory.png`` and ``learning_curves.png``.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ldgba_rl import exact as exact_analysis
from ldgba_rl.report import rollout_summary
from ldgba_rl.scenario import Scenario
from ldgba_rl.training import TrainResult

ROLLOUT_STEPS = 10_000
"""Length of the greedy rollout that reports evaluate."""

EXACT_AUTO_LIMIT = 50_000
"""Largest product (states) whose exact analysis a run does unless told otherwise: beyond it,
value iteration of the optimum takes minutes (``ldgba-rl evaluate`` does it later)."""


def exact_skipped(result: TrainResult, when: str) -> str | None:
    """Why :func:`exact_block` gives no analysis for `when` (None when it does one); the
    reason goes into ``report.json`` as ``exact_skipped``."""
    product = result.product
    assert product is not None
    if when == "never":
        return "--exact never"
    if when == "auto" and product.num_states > EXACT_AUTO_LIMIT:
        return (f"the product has {product.num_states} states, more than the automatic limit "
                f"of {EXACT_AUTO_LIMIT} (--exact auto); run 'ldgba-rl evaluate RUN_FOLDER' or "
                f"train with --exact always")
    return None


def exact_block(result: TrainResult, when: str) -> dict[str, Any] | None:
    """The ``exact`` block of ``report.json``; `when` is "auto", "always" or "never"."""
    if exact_skipped(result, when) is not None:
        return None
    return exact_analysis.exact(result.policy)


class RunFolderError(Exception):
    """The run folder cannot be used (it exists and is not empty)."""


def prepare(folder: Path, force: bool) -> None:
    """Create `folder`, refusing one that exists with content unless `force`."""
    if folder.exists() and not folder.is_dir():
        raise RunFolderError(f"{folder} exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()) and not force:
        raise RunFolderError(f"{folder} exists and is not empty; use --force to write into it")
    folder.mkdir(parents=True, exist_ok=True)


def _write_text(path: Path, text: str) -> None:
    # Through a temporary file and a rename, so an interrupted write leaves no torn file.
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def report(
    scenario: Scenario,
    result: TrainResult,
    rollout: dict[str, np.ndarray],
    exact: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The contents of ``report.json`` (``exact`` is None when the analysis was skipped)."""
    product = result.product
    assert product is not None
    aut = product.automaton
    return {
        "scenario": scenario.name,
        "formula": scenario.formula,
        "episodes": result.episodes,
        "steps": result.steps,
        "seconds": round(result.seconds, 4),
        "steps_per_second": round(result.steps_per_second, 1),
        "seed": result.config["seed"],
        "reward_mode": result.config["reward"],
        "beta": result.config["beta"],
        "interrupted": result.interrupted,
        "automaton": {"states": aut.num_states, "acceptance_sets": aut.num_acceptance_sets},
        "product": {"states": product.num_states, "pairs": product.num_pairs},
        "config": result.config,
        "rollout": rollout_summary(result.policy, rollout),
        "exact": exact,
    }


def write(
    folder: Path,
    scenario: Scenario,
    result: TrainResult,
    say: Callable[[str], None] = print,
    exact: str = "auto",
    timings: dict[str, float] | None = None,
) -> dict[str, Any]:
    """Write a run folder (which must exist); returns the report. `exact` says when to
    analyse the policy exactly ("auto": products up to ``EXACT_AUTO_LIMIT`` states).

    ``report.json`` gets ``exact_skipped`` (why there is no exact block, or None), ``plots``
    (what the PNGs show, or why they were skipped) and ``timings``: `timings` (seconds of
    the phases before, e.g. ``load``, ``product``, ``train``) with ``exact``, ``report`` and
    ``plots`` added. It is written before the plots are drawn and again after."""
    times = dict(timings or {})
    t0 = time.perf_counter()
    ex = exact_block(result, exact)
    times["exact"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    _write_text(folder / "config.toml", scenario.to_toml())
    result.policy.save(folder / "policy.json")
    np.savez(folder / "stats.npz", **result.stats)
    rollout = result.policy.rollout(ROLLOUT_STEPS, result.config["seed"])
    rep = report(scenario, result, rollout, ex)
    rep["exact_skipped"] = exact_skipped(result, exact)
    rep["plots"] = {"skipped": "not drawn yet (interrupted while plotting)"}
    _write_text(folder / "report.json", json.dumps(rep, indent=2) + "\n")
    times["report"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    lines, rep["plots"] = plot_files(folder, scenario.name, result, rollout)
    for line in lines:
        say(line)
    times["plots"] = time.perf_counter() - t0
    rep["timings"] = {k: round(v, 3) for k, v in times.items()}
    _write_text(folder / "report.json", json.dumps(rep, indent=2) + "\n")
    return rep


def plots(folder: Path, name: str, result: TrainResult, rollout: dict[str, np.ndarray]) -> list[str]:
    """Draw the trajectory and learning curves; one line saying what was written or why not."""
    return plot_files(folder, name, result, rollout)[0]


def plot_files(folder: Path, name: str, result: TrainResult, rollout: dict[str, np.ndarray],
               ) -> tuple[list[str], dict[str, Any]]:
    """:func:`plots`, and what ``report.json`` says of them: the files and what the
    trajectory shows (``trajectory_kind``: grid, regions or visits), or ``skipped``."""
    from ldgba_rl import plot

    if not plot.available():
        why = "matplotlib is not installed (pip install 'ldgba-rl[plot]')"
        return [f"plots skipped: {why}"], {"skipped": why}
    kind = plot.trajectory_kind(result.policy.product.mdp)
    traj = plot.plot_trajectory(result.policy, rollout, folder / "trajectory.png",
                                title=f"{name}: greedy trajectory")
    curves = plot.plot_learning_curves(result.stats, folder / "learning_curves.png",
                                       title=f"{name}: learning curves")
    lines = [f"plots: {traj}, {curves}"]
    if kind == "visits":
        lines.append(f"plots: the trajectory shows the states the greedy rollout visits (at most "
                     f"{plot.VISIT_CAP}), not the model's "
                     f"{result.policy.product.mdp.num_states} states")
    info = {"trajectory": traj.name, "trajectory_kind": kind, "learning_curves": curves.name}
    return lines, info
