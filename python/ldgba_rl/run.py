"""Run folders: everything one training run produced, in files that a later run can reuse.

A run folder holds ``config.toml`` (the scenario with its overrides: ``ldgba-rl train
config.toml`` reruns it), ``policy.json``, ``stats.npz``, ``report.json`` and, with matplotlib,
``trajectory.png`` and ``learning_curves.png``.
"""

from __future__ import annotations

import json
import logging
import platform
import shlex
import sys
from collections.abc import Callable
from pathlib import Path
from datetime import datetime, timezone
from typing import Any

import numpy as np

from ldgba_rl import _files
from ldgba_rl import exact as exact_analysis
from ldgba_rl.report import rollout_summary
from ldgba_rl.scenario import Scenario
from ldgba_rl.training import TrainResult

log = logging.getLogger(__name__)

command_line: list[str] | None = None
"""The command line that reports record; the CLI sets it (``ldgba-rl ARGS``), else
``sys.argv``."""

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
        log.info("exact analysis skipped (exact=%s, %d product states, auto limit %d)",
                 when, product.num_states, EXACT_AUTO_LIMIT)
        return None
    log.info("exact analysis of the greedy policy (%d product states)", product.num_states)
    return exact_analysis.exact(result.policy)


def provenance() -> dict[str, Any]:
    """Who wrote a report and when: package version, command line, UTC time, Python."""
    from ldgba_rl import __version__

    return {
        "package": "ldgba-rl",
        "version": __version__,
        "command": shlex.join(command_line if command_line is not None else sys.argv),
        "utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(terse=True),
    }


class RunFolderError(Exception):
    """The run folder cannot be used (it exists and is not empty)."""


def prepare(folder: Path, force: bool) -> None:
    """Create `folder`, refusing one that exists with content unless `force`."""
    if folder.exists() and not folder.is_dir():
        raise RunFolderError(f"{folder} exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()) and not force:
        raise RunFolderError(f"{folder} exists and is not empty; use --force to write into it")
    folder.mkdir(parents=True, exist_ok=True)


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
        "provenance": provenance(),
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
    # Every file through a temporary file, fsync and rename (ldgba_rl._files; the policy's
    # Rust writer does the same), so an interrupted run leaves no torn file.
    _files.write_text(folder / "config.toml", scenario.to_toml())
    result.policy.save(folder / "policy.json")
    _files.write_npz(folder / "stats.npz", result.stats)
    rollout = result.policy.rollout(ROLLOUT_STEPS, result.config["seed"])
    rep = report(scenario, result, rollout, exact_block(result, exact))
    _files.write_text(folder / "report.json", json.dumps(rep, indent=2) + "\n")
    log.info("wrote %s: config.toml, policy.json, stats.npz, report.json", folder)
    for line in plots(folder, scenario.name, result, rollout):
        say(line)
    return rep


def plots(folder: Path, name: str, result: TrainResult, rollout: dict[str, np.ndarray]) -> list[str]:
    """Draw the trajectory and learning curves; one line saying what was written or why not."""
    from ldgba_rl import plot

    if not plot.available():
        return ["plots skipped: matplotlib is not installed (pip install matplotlib)"]
    traj, curves = folder / "trajectory.png", folder / "learning_curves.png"
    plot.plot_trajectory(result.policy, rollout, traj, title=f"{name}: greedy trajectory")
    plot.plot_learning_curves(result.stats, curves, title=f"{name}: learning curves")
    return [f"plots: {traj}, {curves}"]
