"""One (pair, seed) of a benchmark: build the product with the library's defaults, compute
max Pr(φ), the default objective's exact optimum (and, where max Pr(φ) = 0, the exact least
violation), train with the defaults in chunks,
evaluate the greedy policy exactly at log-spaced checkpoints, and return one JSON-ready record.

Nothing raised by a pair escapes :func:`run_task` except ``KeyboardInterrupt``: every other
failure becomes a record with ``status = "error"``.
"""

from __future__ import annotations

import logging
import math
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ldgba_rl import models
from ldgba_rl._ldgba import (
    MDP,
    Automaton,
    RelaxedProduct,
    Trainer,
    evaluate,
    feasibility,
    least_violation,
    optimal_policy,
)
from ldgba_rl.benchmark.folder import Pair
from ldgba_rl.scenario import Scenario
from ldgba_rl.training import DEFAULTS
from ldgba_rl.task import is_hoa_path, load_task, refuse_epsilon_label

log = logging.getLogger(__name__)

__all__ = ["CHECKPOINTS", "TOLERANCE", "Budget", "Task", "faithful", "run_task"]

TOLERANCE = 0.01
"""A learned policy succeeds within this of max Pr(φ) (or of the optimum's violation rate)."""

FAITHFUL_TOLERANCE = 1e-6
"""The default objective is faithful on a pair when its optimum's p_exact is this close to
max Pr(φ) (absolute), or, where max Pr(φ) = 0, when its p_accept is this close to the maximal
relaxed acceptance and its violation rate at most this above the least violation (absolute,
in cost per step)."""

CHECKPOINTS = 10
"""Exact evaluations of the greedy policy per run, log-spaced in episodes up to the budget."""

FIRST_CHECKPOINT = 1e-3
"""The first checkpoint, as a fraction of the run's episodes."""

EVAL_TOLERANCE = 1e-14
"""Tolerance of the exact evaluations; one whose residual stays above it (a sweep cap was
hit) is flagged as not converged."""

CHECKPOINT_SWEEPS = 20_000
"""Sweep cap of the exact evaluations at the checkpoints before the last (which has the
core's cap): an early greedy policy on a large grid can make a chain that mixes so slowly
that its evaluation takes minutes (a 60,000-state product: 289 s, 2·10⁶ sweeps, residual
5.5e-8). A checkpoint whose evaluation did not converge does not count as learned."""

CHUNK_STEPS = 200_000
"""Steps per call of the trainer between two checkpoints (keeps Ctrl-C responsive)."""


@dataclass(frozen=True)
class Budget:
    """How long each run trains: ``steps`` (episodes = ⌈steps / horizon⌉) or ``episodes``."""

    steps: int | None = None
    episodes: int | None = None

    def __post_init__(self) -> None:
        if (self.steps is None) == (self.episodes is None):
            raise ValueError("give exactly one of steps and episodes")
        value = self.steps if self.steps is not None else self.episodes
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"the budget must be a positive integer, got {value!r}")

    def episodes_for(self, horizon: int) -> int:
        """Episodes of a run whose episodes last `horizon` steps."""
        if self.episodes is not None:
            return self.episodes
        assert self.steps is not None
        return max(1, math.ceil(self.steps / horizon))

    def to_dict(self) -> dict[str, int]:
        """``{"steps": N}`` or ``{"episodes": N}``."""
        return {"steps": self.steps} if self.steps is not None else {"episodes": self.episodes or 0}


@dataclass(frozen=True)
class Task:
    """What one worker runs: a pair, a seed, the budget, the state cap and the number of
    exact evaluations."""

    pair: Pair
    seed: int
    budget: Budget
    max_states: int | None = None
    checkpoints: int = CHECKPOINTS


def checkpoints(episodes: int, count: int = CHECKPOINTS) -> list[int]:
    """`count` log-spaced episode counts from ``FIRST_CHECKPOINT · episodes`` to `episodes`
    (fewer when they coincide), ascending, the last one `episodes`."""
    if count < 2:
        return [episodes]
    lo = math.log(max(1.0, FIRST_CHECKPOINT * episodes))
    hi = math.log(episodes)
    points = {max(1, round(math.exp(lo + (hi - lo) * i / (count - 1)))) for i in range(count)}
    return sorted(points | {episodes})


def _load(pair: Pair) -> tuple[MDP, Automaton, str | None]:
    """The MDP, the task's automaton and the hard task (scenarios only)."""
    if pair.scenario_file is not None:
        sc = Scenario.from_toml(pair.scenario_file)
        mdp = sc.mdp()
        refuse_epsilon_label(pair.formula, None, mdp.aps, str(pair.scenario_file))
        return mdp, load_task(pair.formula), sc.hard
    assert pair.model_file is not None
    mdp = models.load_model(pair.model_file, pair.model_format, pair.constants,
                            list(pair.labels) if pair.labels else None)
    refuse_epsilon_label(pair.formula, None, mdp.aps, str(pair.model_file))
    return mdp, load_task(pair.formula), None


def _figures(ev: Any) -> dict[str, Any]:
    return {"p_exact": ev.p_exact, "p_accept": ev.p_accept,
            "violation_rate": ev.violation_rate, "value": ev.value, "residual": ev.residual,
            "converged": ev.residual <= EVAL_TOLERANCE}


class _Criterion:
    """Success of a policy: p_exact ≥ max Pr(φ) − 0.01 where φ is feasible; else (the
    paper's Problem 2) p_accept ≥ the maximal relaxed acceptance − 0.01 and a violation rate
    at most the reference + 0.01: the exact least violation where a memoryless policy attains
    it, else the default objective's optimum (the least is then an infimum that no policy of
    the learner's kind reaches, and the library has no exact best memoryless figure)."""

    def __init__(self, feasible: bool, max_p: float, least: dict[str, Any] | None,
                 optimum: dict[str, Any]) -> None:
        self.feasible, self.max_p, self.least = feasible, max_p, least
        self.reference = None
        if least is not None:
            self.reference = (least["violation_rate"] if least["memoryless"]
                              else max(least["violation_rate"], optimum["violation_rate"]))

    def __call__(self, fig: dict[str, Any]) -> bool:
        if not fig["converged"]:
            return False
        if self.feasible:
            return bool(fig["p_exact"] >= self.max_p - TOLERANCE)
        assert self.least is not None
        return bool(fig["p_accept"] >= self.least["p_accept"] - TOLERANCE
                    and fig["violation_rate"] <= self.reference + TOLERANCE)


def _least(product: RelaxedProduct) -> dict[str, Any]:
    """The exact least-violation optimum's figures (docs/objective.md)."""
    lv = least_violation(product)
    return {k: lv[k] for k in ("p_accept", "violation_rate", "memoryless",
                                "policy_violation_rate", "residual")}


def faithful(optimum: dict[str, Any], max_p: float, least: dict[str, Any] | None) -> bool:
    """Whether the default objective's optimum is faithful: max Pr(φ) where it is > 0 (`least`
    None), else maximal relaxed acceptance and the least violation (docs/benchmark.md)."""
    if least is None:
        return bool(max_p - optimum["p_exact"] <= FAITHFUL_TOLERANCE)
    return bool(optimum["p_accept"] >= least["p_accept"] - FAITHFUL_TOLERANCE
                and optimum["violation_rate"] <= least["violation_rate"] + FAITHFUL_TOLERANCE)


def _steps_to_target(curve: list[dict[str, Any]]) -> int | None:
    """Steps at the first checkpoint from which every later checkpoint succeeds."""
    at = None
    for point in reversed(curve):
        if not point["success"]:
            break
        at = point["steps"]
    return at


def _train(product: RelaxedProduct, task: Task, criterion: _Criterion,
           times: dict[str, float]) -> tuple[Trainer, list[dict[str, Any]]]:
    """Train with the defaults (only episodes, the default horizon and the seed given) and
    evaluate at checkpoints."""
    # The trainer needs the horizon given; the episode length it then uses (its config) is
    # what the budget in steps is divided by.
    default = DEFAULTS["horizon"]
    horizon = int(Trainer(product, episodes=1, horizon=default, seed=task.seed).config["horizon"])
    episodes = task.budget.episodes_for(horizon)
    trainer = Trainer(product, episodes=episodes, horizon=default, seed=task.seed)
    chunk = max(1, CHUNK_STEPS // horizon)
    curve = []
    points = checkpoints(episodes, task.checkpoints)
    for target in points:
        t0 = time.perf_counter()
        while trainer.episodes_done < target:
            if trainer.run(min(chunk, target - trainer.episodes_done)) == 0:
                break
        t1 = time.perf_counter()
        cap = {} if target == points[-1] else {"max_sweeps": CHECKPOINT_SWEEPS}
        policy = trainer.greedy_policy(task.seed)
        fig = _figures(evaluate(product, policy, tolerance=EVAL_TOLERANCE, **cap))
        times["train"] += t1 - t0
        times["evaluate"] += time.perf_counter() - t1
        curve.append({"episodes": trainer.episodes_done, "steps": trainer.steps_done, **fig,
                      "success": criterion(fig)})
    return trainer, curve


def _skip(record: dict[str, Any], what: str, states: int, cap: int) -> dict[str, Any]:
    record.update(status="skipped", note=f"{states} {what} states > max_states {cap}")
    return record


def _run(task: Task, record: dict[str, Any], times: dict[str, float]) -> dict[str, Any]:
    pair, cap = task.pair, task.max_states
    if cap is not None and pair.mdp_states is not None and pair.mdp_states > cap:
        return _skip(record, "model", pair.mdp_states, cap)
    t0 = time.perf_counter()
    mdp, aut, hard = _load(pair)
    record["mdp_states"] = mdp.num_states
    if cap is not None and mdp.num_states > cap:
        return _skip(record, "model", mdp.num_states, cap)
    product = RelaxedProduct(mdp, aut) if hard is None else RelaxedProduct(mdp, aut, hard=hard)
    record.update(product_states=product.num_states, product_pairs=product.num_pairs,
                  product=product.params)
    times["build"] = time.perf_counter() - t0
    if cap is not None and product.num_states > cap:
        return _skip(record, "product", product.num_states, cap)
    t0 = time.perf_counter()
    feas = feasibility(mdp, aut, hard=hard)
    optimum = _figures(evaluate(product, optimal_policy(product), tolerance=EVAL_TOLERANCE))
    least = None if feas.feasible else _least(product)
    times["exact"] = time.perf_counter() - t0
    criterion = _Criterion(feas.feasible, feas.max_p_phi, least, optimum)
    record.update(max_p_phi=feas.max_p_phi, feasible=feas.feasible, optimum=optimum,
                  least_violation=least, faithful=faithful(optimum, feas.max_p_phi, least))
    trainer, curve = _train(product, task, criterion, times)
    record.update(
        status="ok",
        horizon=int(trainer.config["horizon"]),
        episodes=trainer.episodes_done,
        steps=trainer.steps_done,
        learned={k: v for k, v in curve[-1].items() if k not in ("episodes", "steps", "success")},
        success=curve[-1]["success"],
        steps_to_target=_steps_to_target(curve),
        curve=curve,
    )
    figures = (("optimum", optimum), ("learned policy", curve[-1]))
    unconverged = [(name, fig["residual"]) for name, fig in figures if not fig["converged"]]
    if unconverged:
        said = " and ".join(f"the {name} (residual {r:.2g})" for name, r in unconverged)
        record["note"] = f"the exact evaluation of {said} hit the sweep cap"
    return record


def run_task(task: Task) -> dict[str, Any]:
    """The record of one (pair, seed); a failure is recorded, never raised (except Ctrl-C)."""
    pair = task.pair
    record: dict[str, Any] = {
        "pair": pair.id, "seed": task.seed, "model": pair.model,
        # A .hoa task by its file name: records carry no machine-specific paths.
        "formula": Path(pair.formula).name if is_hoa_path(pair.formula) else pair.formula,
        "kind": "scenario" if pair.scenario_file else "model", "storm_pmax": pair.storm_pmax,
        "budget": task.budget.to_dict(), **pair.extra,
    }
    times = {"build": 0.0, "exact": 0.0, "train": 0.0, "evaluate": 0.0}
    start = time.perf_counter()
    try:
        _run(task, record, times)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as e:  # noqa: BLE001 - one pair's failure (a Rust panic included)
        first = (str(e).strip().splitlines() or [""])[0]
        record.update(status="error", error=f"{type(e).__name__}: {first}")
        log.debug("%s seed %d:\n%s", pair.id, task.seed, traceback.format_exc())
    times["total"] = time.perf_counter() - start
    record["seconds"] = {k: round(v, 4) for k, v in times.items()}
    return record
