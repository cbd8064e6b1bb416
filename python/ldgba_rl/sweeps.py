"""Parameter sweeps: every scenario × parameter combination × seed trained independently, on
threads of this process or on a Ray cluster, returned as a table of ``report.json`` rows.

A job is plain data (the scenario's TOML text, the overrides, the seed), so it travels to Ray
workers as is, and its result depends on nothing but that data: the table is the same for any
backend and any number of workers (but for the timing columns).
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from ldgba_rl import run, scenarios as shipped
from ldgba_rl._ldgba import param_specs
from ldgba_rl.scenario import Scenario
from ldgba_rl.training import progress_bar

BACKENDS = ("threads", "ray")

SWEEPABLE = tuple(s["name"] for s in param_specs() if s["name"] != "seed")
"""``[train]`` keys a sweep may vary (the seed has its own argument)."""

TIMING = ("seconds", "steps_per_second", "exact.seconds")
"""Columns that vary between runs of the same job."""


def _scenario(item: str | Path | Scenario) -> Scenario:
    if isinstance(item, Scenario):
        return item
    return Scenario.from_toml(shipped.find(item))


def with_params(sc: Scenario, params: Mapping[str, Any], seed: int) -> Scenario:
    """`sc` with ``[train]`` values replaced (with the paper's reward, β, γ and r_acc go where
    that reward reads them, ``[paper]``), re-read so that a bad value raises
    ``ScenarioError`` naming its key; an unknown key raises ``ValueError``."""
    unknown = sorted(set(params) - set(SWEEPABLE))
    if unknown:
        raise ValueError(f"cannot sweep {', '.join(unknown)}; the sweepable keys are "
                         f"{', '.join(SWEEPABLE)}")
    return sc.with_overrides(seed=seed).with_params(params)


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping) and k != "ap_visits":
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def run_job(job: Mapping[str, Any]) -> dict[str, Any]:
    """Train one job and return its row: the report's fields, nested ones as ``a.b`` columns,
    with the swept parameters first."""
    sc = Scenario.from_text(job["toml"], source=job["source"], name=job["name"])
    t = sc.train_params
    result = sc.train(progress=False)
    rollout = result.policy.rollout(run.ROLLOUT_STEPS, t["seed"])
    report = run.report(sc, result, rollout, run.exact_block(result, job["exact"]))
    report.pop("config")
    # Provenance is the same for the whole sweep (and its time differs per row).
    report.pop("provenance")
    row = {"scenario": sc.name, "seed": t["seed"], **{f"param.{k}": v for k, v in job["params"].items()}}
    row.update(_flatten(report))
    return row


def jobs(
    scenario_list: Iterable[str | Path | Scenario],
    params: Mapping[str, Sequence[Any]] | None = None,
    seeds: Sequence[int] = (0,),
    exact: str = "auto",
) -> list[dict[str, Any]]:
    """The jobs of a sweep, in table order: scenario, then parameter grid, then seed."""
    grid = params or {}
    keys = list(grid)
    for k in keys:
        if isinstance(grid[k], (str, bytes)) or not isinstance(grid[k], Sequence):
            raise ValueError(f"params[{k!r}] must be a list of values, got {grid[k]!r}")
    out = []
    for item in scenario_list:
        sc = _scenario(item)
        for values in itertools.product(*(grid[k] for k in keys)):
            point = dict(zip(keys, values))
            for seed in seeds:
                new = with_params(sc, point, seed)
                out.append({"toml": new.to_toml(), "source": new.source, "name": sc.name,
                            "params": point, "exact": exact})
    return out


def sweep(
    scenarios: Iterable[str | Path | Scenario],
    params: Mapping[str, Sequence[Any]] | None = None,
    seeds: Sequence[int] = (0,),
    backend: str = "threads",
    workers: int | None = None,
    exact: str = "auto",
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Train every scenario × parameter combination (`params` maps ``[train]`` keys to lists
    of values) × seed and return one row per run, in that order.

    ``backend="threads"`` runs `workers` trainings at once in this process (training releases
    the GIL); ``backend="ray"`` submits them to Ray (``pip install 'ldgba-rl[ray]'``), starting
    a local instance unless one is already initialised. `exact` is as for ``ldgba-rl train
    --exact``. Columns: ``scenario``, ``seed``, ``param.<key>``, then the ``report.json``
    fields with nested ones as ``rollout.<key>`` and ``exact.<key>``.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, not {backend!r}")
    if exact not in ("auto", "always", "never"):
        raise ValueError(f"exact must be 'auto', 'always' or 'never', not {exact!r}")
    todo = jobs(scenarios, params, seeds, exact)
    bar = progress_bar(progress, total=len(todo), desc="sweep", unit="run")
    try:
        if backend == "ray":
            return _on_ray(todo, workers, bar)
        with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
            futures = [pool.submit(run_job, j) for j in todo]
            rows = []
            try:
                for f in futures:
                    rows.append(f.result())
                    bar.update()
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
            return rows
    finally:
        bar.close()


def _on_ray(todo: list[dict[str, Any]], workers: int | None, bar: Any) -> list[dict[str, Any]]:
    try:
        import ray
    except ImportError:
        raise ImportError("backend='ray' needs Ray: pip install 'ldgba-rl[ray]'") from None
    if not ray.is_initialized():
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    remote = ray.remote(run_job)
    refs = [remote.remote(j) for j in todo]
    pending = list(refs)
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        bar.update(len(done))
    return list(ray.get(refs))
