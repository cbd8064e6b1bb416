"""Rollout summaries, rolling means and the PNG plots."""

from __future__ import annotations

import builtins
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from learn_fixtures import corridor_product
from ldgba_rl import MDP, Scenario, rollout_summary, scenarios, train
from ldgba_rl import plot
from ldgba_rl.report import rolling_mean


def test_summary_counts_label_visits() -> None:
    r = train(corridor_product(), episodes=500, horizon=30, seed=0, progress=False)
    roll = r.policy.rollout(400, 1)
    s = rollout_summary(r.policy, roll)
    assert {"steps", "accepting_rounds", "violation_cost", "ap_visits"} <= set(s)
    assert s["steps"] == 400 and set(s["ap_visits"]) == {"a", "b", "obs"}
    labels = r.policy.step_labels(roll)
    assert s["ap_visits"]["a"] == sum("a" in x for x in labels)
    assert s["accepting_rounds"] == int(roll["round"].sum())
    assert s["violation_cost"] == int(roll["cost"].sum())


def test_rolling_mean() -> None:
    x = np.array([1.0, 3.0, 5.0, 7.0])
    assert np.allclose(rolling_mean(x, 2), [1.0, 2.0, 4.0, 6.0])
    assert np.allclose(rolling_mean(x, 10), [1.0, 2.0, 3.0, 4.0])
    assert rolling_mean(np.array([]), 3).size == 0


def is_png(path: Path) -> bool:
    return path.read_bytes().startswith(b"\x89PNG")


def test_grid_trajectory_and_curves(tmp_path: Path) -> None:
    sc = Scenario.from_toml(scenarios.path("case1"))
    r = sc.train(episodes=100, progress=False)
    roll = r.policy.rollout(200, 0)
    fig = plot.plot_trajectory(r.policy, roll, tmp_path / "t.png")
    assert is_png(tmp_path / "t.png")
    labels = fig.axes[0].get_legend_handles_labels()[1] + [
        t.get_text() for t in fig.axes[0].get_legend().get_texts()
    ]
    assert {"start", "b1", "obs"} <= set(labels)
    bad = int((roll["cost"][:200] > 0).sum())
    assert f"violating step (cost > 0)\n{bad} of 200 steps" in labels
    fig = plot.plot_learning_curves(r.stats, tmp_path / "c.png", window=10)
    assert is_png(tmp_path / "c.png") and len(fig.axes) == 4
    assert plot.plot_learning_curves(r.stats).axes  # no path: the figure only
    assert plot.grid_cells(sc.mdp()) is not None


def test_region_graph_plot(tmp_path: Path) -> None:
    sc = Scenario.from_toml(scenarios.path("case4b"))
    r = sc.train(episodes=50, progress=False)
    plot.plot_trajectory(r.policy, r.policy.rollout(300, 0), tmp_path / "o.png")
    assert is_png(tmp_path / "o.png")
    assert len(plot.region_edges(sc.mdp())) == 4 + 5
    generic = MDP.region_graph({"A": {"a": 1.0}, "B": {}, "C": {}}, [("A", "B"), ("B", "C")], "A")
    assert plot.grid_cells(generic) is None
    plot.plot_regions(generic, tmp_path / "g.png")
    assert is_png(tmp_path / "g.png")


def test_missing_matplotlib_is_a_clear_import_error(monkeypatch: pytest.MonkeyPatch) -> None:
    real_import = builtins.__import__

    def no_matplotlib(name: str, *args: Any, **kwargs: Any) -> Any:
        if name.startswith("matplotlib"):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    assert not plot.available()
    with pytest.raises(ImportError, match="pip install matplotlib"):
        plot.plot_learning_curves({"return": np.zeros(3)}, "x.png")


def _chain(n: int) -> MDP:
    """A generic (non-grid) MDP of `n` states: a ring with a goal every tenth state."""
    transitions = [[s, "next", (s + 1) % n, 0.9] for s in range(n)]
    transitions += [[s, "next", s, 0.1] for s in range(n)]
    transitions += [[s, "stay", s, 1.0] for s in range(n)]
    labels = [[s, ["goal"], 1.0] for s in range(0, n, 10)]
    return MDP.from_json(json.dumps({"aps": ["goal"], "num_states": n, "initial_state": 0,
                                     "transitions": transitions, "labels": labels}))


def test_a_large_generic_model_plots_the_visited_states(tmp_path: Path) -> None:
    from ldgba_rl import Automaton, RelaxedProduct

    mdp = _chain(500)
    assert plot.trajectory_kind(mdp) == "visits"
    assert plot.trajectory_kind(_chain(20)) == "regions"
    r = train(RelaxedProduct(mdp, Automaton.from_ltl("GF goal")), episodes=20, horizon=50, seed=0,
              progress=False)
    roll = r.policy.rollout(1000, 0)
    plot.plot_trajectory(r.policy, roll, tmp_path / "v.png")
    assert is_png(tmp_path / "v.png")
    fig = plot.plot_visits(mdp, tmp_path / "w.png", roll, steps=50, cap=5)
    assert is_png(tmp_path / "w.png")
    bad = int((roll["cost"][:50] > 0).sum())
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert f"violating step (cost > 0)\n{bad} of 50 steps" in texts


def test_atomic_writes_and_compressed_npz(tmp_path: Path) -> None:
    import zipfile

    from ldgba_rl import _files

    arrays = {"return": np.zeros(10_000), "rounds": np.arange(10_000)}
    path = _files.write_npz(tmp_path / "stats.npz", arrays)
    with zipfile.ZipFile(path) as z:
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in z.infolist())
    with np.load(path) as back:
        assert np.array_equal(back["rounds"], arrays["rounds"])
    _files.write_text(tmp_path / "a.txt", "one")
    _files.write_text(tmp_path / "a.txt", "two")
    assert (tmp_path / "a.txt").read_text() == "two"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "stats.npz"]


def test_real_rounds_are_those_without_a_violating_move() -> None:
    from ldgba_rl.report import real_rounds

    # Rounds end at steps 2, 5 and 7; step 4 violates, so the second round is relaxed.
    roll = {"round": np.array([0, 0, 1, 0, 0, 1, 0, 1, 0], dtype=bool),
            "cost": np.array([0, 0, 0, 0, 3, 0, 0, 0, 2])}
    assert real_rounds(roll) == 2
    roll["cost"][0] = 1
    assert real_rounds(roll) == 1
    # The move completing a round starts the next one too (its marks carry over).
    roll["cost"][:] = 0
    roll["cost"][2] = 1
    assert real_rounds(roll) == 1
    assert real_rounds({"round": np.zeros(4, bool), "cost": np.ones(4)}) == 0


def test_summary_splits_real_and_relaxed_rounds() -> None:
    sc = Scenario.from_toml(scenarios.path("case1"))
    r = sc.train(episodes=100, progress=False)
    roll = r.policy.rollout(3000, 0)
    s = rollout_summary(r.policy, roll)
    assert s["real_rounds"] + s["relaxed_rounds"] == s["accepting_rounds"]
    assert s["violating_steps"] == int((roll["cost"] > 0).sum())
    if s["violation_cost"] == 0:
        assert s["relaxed_rounds"] == 0
