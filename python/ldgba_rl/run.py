"""Run folders: everything one training run produced, in files that a later run can reuse.

A run folder holds ``config.toml`` (the scenario with its overrides: ``ldgba-rl train
config.toml`` reruns it), ``policy.json`` (with ``policy_actions.npy`` when it references a
large model file, :mod:`ldgba_rl.policy_file`), ``stats.npz``, ``report.json`` and, with matplotlib,
``trajectory.png`` and ``learning_curves.png``.
"""

from __future__ import annotations

import json
import logging
import platform
import shlex
import sys
import time
from collections.abc import Callable
from pathlib import Path
from datetime import datetime, timezone
from typing import Any

import numpy as np

from ldgba_rl import _files
from ldgba_rl._ldgba import RelaxedProduct
from ldgba_rl import exact as exact_analysis
from ldgba_rl import policy_file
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


def exact_skipped(result: TrainResult, when: str) -> str | None:
    """Why :func:`exact_block` gives no analysis for `when` (None when it does one); the
    reason goes into ``report.json`` as ``exact_skipped``."""
    assert result.product is not None
    return exact_skipped_for(result.product, when)


def exact_skipped_for(product: RelaxedProduct, when: str) -> str | None:
    """:func:`exact_skipped` for a product (before training)."""
    if when == "never":
        return "--exact never"
    if when == "auto" and product.num_states > EXACT_AUTO_LIMIT:
        return (f"the product has {product.num_states} states, more than the automatic limit "
                f"of {EXACT_AUTO_LIMIT} (--exact auto); run 'ldgba-rl evaluate RUN_FOLDER' or "
                f"train with --exact always")
    return None


def exact_block(result: TrainResult, when: str) -> dict[str, Any] | None:
    """The ``exact`` block of ``report.json``; `when` is "auto", "always" or "never"."""
    product = result.product
    assert product is not None
    if exact_skipped(result, when) is not None:
        log.info("exact analysis skipped (exact=%s, %d product states, auto limit %d)",
                 when, product.num_states, EXACT_AUTO_LIMIT)
        return None
    log.info("exact analysis of the greedy policy (%d product states)", product.num_states)
    return exact_analysis.exact(result.policy)


def policy_file_info(stored: str) -> dict[str, Any]:
    """The ``policy_file`` block of ``report.json``: how ``policy.json`` holds the model."""
    if stored == "embedded":
        return {"model": "embedded"}
    return {"model": "by reference",
            "why": f"the model has more than {policy_file.EMBED_LIMIT} states; policy.json "
                   f"stores the model file's path and SHA-256, the actions are in "
                   f"{policy_file.ACTIONS_FILE}"}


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
        "exact_curve": curve_lists(result),
        "provenance": provenance(),
    }


def curve_lists(result: TrainResult) -> dict[str, list[Any]] | None:
    """``TrainResult.exact_curve`` as JSON lists (None without one)."""
    if result.exact_curve is None:
        return None
    return {k: v.tolist() for k, v in result.exact_curve.items()}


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
    # Every file through a temporary file, fsync and rename (ldgba_rl._files; the policy's
    # Rust writer does the same), so an interrupted run leaves no torn file.
    _files.write_text(folder / "config.toml", scenario.to_toml())
    stored = policy_file.save(folder, scenario, result.policy, result.policy.product.num_mdp_states)
    _files.write_npz(folder / "stats.npz", result.stats)
    rollout = result.policy.rollout(ROLLOUT_STEPS, result.config["seed"])
    rep = report(scenario, result, rollout, ex)
    rep["exact_skipped"] = exact_skipped(result, exact)
    rep["policy_file"] = policy_file_info(stored)
    rep["plots"] = {"skipped": "not drawn yet (interrupted while plotting)"}
    _files.write_text(folder / "report.json", json.dumps(rep, indent=2) + "\n")
    log.info("wrote %s: config.toml, policy.json, stats.npz, report.json", folder)
    times["report"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    lines, rep["plots"] = plot_files(folder, scenario.name, result, rollout, ex)
    for line in lines:
        say(line)
    times["plots"] = time.perf_counter() - t0
    rep["timings"] = {k: round(v, 3) for k, v in times.items()}
    _files.write_text(folder / "report.json", json.dumps(rep, indent=2) + "\n")
    return rep


def plots(folder: Path, name: str, result: TrainResult, rollout: dict[str, np.ndarray],
          exact: dict[str, Any] | None = None) -> list[str]:
    """Draw the trajectory and learning curves; one line saying what was written or why not."""
    return plot_files(folder, name, result, rollout, exact)[0]


def plot_files(folder: Path, name: str, result: TrainResult, rollout: dict[str, np.ndarray],
               exact: dict[str, Any] | None = None) -> tuple[list[str], dict[str, Any]]:
    """:func:`plots`, and what ``report.json`` says of them: the files and what the
    trajectory shows (``trajectory_kind``: grid, regions or visits), or ``skipped``. The
    learning curves show ``result.exact_curve`` against the optimum and max Pr(φ) of
    `exact` (the ``exact`` block) when there is one."""
    from ldgba_rl import plot

    if not plot.available():
        why = "matplotlib is not installed (pip install matplotlib)"
        return [f"plots skipped: {why}"], {"skipped": why}
    mdp = result.policy.product.mdp  # a copy of the model: taken once
    kind = plot.trajectory_kind(mdp)
    traj, curves = folder / "trajectory.png", folder / "learning_curves.png"
    plot.plot_trajectory(result.policy, rollout, traj, mdp=mdp,
                         title=f"{name}: greedy trajectory")
    best = exact or {}
    plot.plot_learning_curves(result.stats, curves, title=f"{name}: learning curves",
                              exact_curve=result.exact_curve,
                              optimal_value=best.get("optimal_value"),
                              max_p_phi=best.get("max_p_phi"))
    lines = [f"plots: {traj}, {curves}"]
    if kind == "visits":
        lines.append(f"plots: the trajectory shows the states the greedy rollout visits (at most "
                     f"{plot.VISIT_CAP}), not the model's "
                     f"{mdp.num_states} states")
    info = {"trajectory": traj.name, "trajectory_kind": kind, "learning_curves": curves.name}
    return lines, info
