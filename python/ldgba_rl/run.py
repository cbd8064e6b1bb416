"""Run folders: everything one training run produced, in files that a later run can reuse.

A run folder holds ``config.toml`` (the scenario with its overrides: ``ldgba-rl train
config.toml`` reruns it), ``policy.json``, ``stats.npz``, ``report.json`` and, with matplotlib,
``trajectory.png`` and ``learning_curves.png``.
"""

from __future__ import annotations

import json
import os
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


def exact_block(result: TrainResult, when: str) -> dict[str, Any] | None:
    """The ``exact`` block of ``report.json``; `when` is "auto", "always" or "never"."""
    product = result.product
    assert product is not None
    if when == "never" or (when == "auto" and product.num_states > EXACT_AUTO_LIMIT):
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
) -> dict[str, Any]:
    """Write a run folder (which must exist); returns the report. `exact` says when to
    analyse the policy exactly ("auto": products up to ``EXACT_AUTO_LIMIT`` states)."""
    _write_text(folder / "config.toml", scenario.to_toml())
    result.policy.save(folder / "policy.json")
    np.savez(folder / "stats.npz", **result.stats)
    rollout = result.policy.rollout(ROLLOUT_STEPS, result.config["seed"])
    rep = report(scenario, result, rollout, exact_block(result, exact))
    _write_text(folder / "report.json", json.dumps(rep, indent=2) + "\n")
    for line in plots(folder, scenario.name, result, rollout):
        say(line)
    return rep


def plots(folder: Path, name: str, result: TrainResult, rollout: dict[str, np.ndarray]) -> list[str]:
    """Draw the trajectory and learning curves; one line saying what was written or why not."""
    from ldgba_rl import plot

    if not plot.available():
        return ["plots skipped: matplotlib is not installed (pip install 'ldgba-rl[plot]')"]
    traj = plot.plot_trajectory(result.policy, rollout, folder / "trajectory.png",
                                title=f"{name}: greedy trajectory")
    curves = plot.plot_learning_curves(result.stats, folder / "learning_curves.png",
                                       title=f"{name}: learning curves")
    return [f"plots: {traj}, {curves}"]
