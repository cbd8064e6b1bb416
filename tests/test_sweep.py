"""Sweeps: the table's shape and order, independence from the backend and worker count, and
errors for bad grids."""

from __future__ import annotations

import pytest

from ldgba_rl import ScenarioError
from ldgba_rl.sweeps import TIMING, sweep


def _stable(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def _small(**kwargs: object) -> list[dict]:
    return sweep(["case4b"], params={"beta": [1.0, 3.0], "episodes": [40]}, seeds=[0, 1],
                 progress=False, exact="never", **kwargs)  # type: ignore[arg-type]


def test_sweep_table_order_and_columns() -> None:
    rows = _small(workers=2)
    assert [(r["param.beta"], r["seed"]) for r in rows] == [(1.0, 0), (1.0, 1), (3.0, 0), (3.0, 1)]
    for r in rows:
        assert r["scenario"] == "case4b" and r["episodes"] == 40 and r["beta"] == r["param.beta"]
        assert {"steps", "seconds", "rollout.accepting_rounds", "product.states"} <= set(r)
        assert r["exact"] is None


def test_sweep_results_do_not_depend_on_workers() -> None:
    assert _stable(_small(workers=1)) == _stable(_small(workers=2))


def test_sweep_with_exact_columns_and_paper_reward() -> None:
    rows = sweep(["case4b"], params={"reward": ["paper"], "beta": [2.0], "episodes": [30]},
                 progress=False, exact="always")
    (row,) = rows
    assert row["reward_mode"] == "paper" and row["beta"] == 2.0
    assert row["exact.feasible"] is False and row["exact.max_p_phi"] == 0.0


@pytest.mark.parametrize(
    ("params", "error", "match"),
    [
        ({"seed": [1]}, ValueError, "cannot sweep seed"),
        ({"beta": 1.0}, ValueError, "must be a list"),
        ({"gamma": [1.5]}, ScenarioError, "gamma"),
    ],
)
def test_sweep_rejects_bad_grids(params: dict, error: type[Exception], match: str) -> None:
    with pytest.raises(error, match=match):
        sweep(["case4b"], params=params, progress=False)


def test_sweep_rejects_unknown_backend() -> None:
    with pytest.raises(ValueError, match="backend"):
        sweep(["case4b"], backend="dask", progress=False)


def test_sweep_on_a_local_ray_instance() -> None:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = _small(backend="ray")
    finally:
        ray.shutdown()
    assert _stable(on_ray) == _stable(_small(workers=2))
