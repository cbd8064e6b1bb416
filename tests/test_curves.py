"""Learning curves of the greedy policy evaluated exactly, the figures that show them, the
40x40 grid figure's size and legend, and ``evaluate --no-optimum`` with its progress lines."""

from __future__ import annotations

import io
import json
import time
from pathlib import Path

import numpy as np
import pytest

from ldgba_rl import Scenario, evaluate, scenarios, train
from ldgba_rl import plot
from ldgba_rl.analysis_cli import Phase
from ldgba_rl.cli import main
from ldgba_rl.training import ExactCurve

pytest.importorskip("matplotlib")


def _case1() -> Scenario:
    return Scenario.from_toml(scenarios.path("case1"))


def test_exact_points_evaluate_the_greedy_policy_at_even_episode_counts() -> None:
    sc = _case1()
    product = sc.product()
    params = {**sc.learner_params(), "episodes": 600}
    r = train(product, progress=False, exact_points=4, **params)
    c = r.exact_curve
    assert c is not None
    assert c["episode"].tolist() == [150, 300, 450, 600]
    assert c["steps"].tolist() == [150 * 100 * k for k in range(1, 5)]
    # The last point is the final greedy policy.
    final = evaluate(product, r.policy)
    assert c["p_exact"][-1] == pytest.approx(final.p_exact, abs=1e-8)
    assert c["value"][-1] == pytest.approx(final.value, abs=1e-6)
    assert (c["residual"] >= 0).all()
    # The same run without points learns the same Q-table (evaluating does not perturb it).
    plain = train(product, progress=False, **params)
    assert plain.exact_curve is None and np.array_equal(plain.q, r.q)
    with pytest.raises(Exception, match="exact_points"):
        ExactCurve(10, -1, 0)


def test_train_writes_the_curve_and_draws_it_against_the_optimum(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["train", "case1", "--episodes", "400", "--out", str(out), "--no-progress",
                 "--exact-points", "5"]) == 0
    rep = json.loads((out / "report.json").read_text())
    curve = rep["exact_curve"]
    assert curve["episode"] == [80, 160, 240, 320, 400]
    assert curve["p_exact"][-1] == pytest.approx(rep["exact"]["p_exact"], abs=1e-8)
    out0 = tmp_path / "run0"
    assert main(["train", "case1", "--episodes", "50", "--out", str(out0), "--no-progress",
                 "--exact-points", "0"]) == 0
    assert json.loads((out0 / "report.json").read_text())["exact_curve"] is None
    # --exact never: no analysis, so no points by default.
    out1 = tmp_path / "run1"
    assert main(["train", "case1", "--episodes", "50", "--out", str(out1), "--no-progress",
                 "--exact", "never"]) == 0
    assert json.loads((out1 / "report.json").read_text())["exact_curve"] is None


def test_curve_figures_return_the_figure_or_draw_into_given_axes(tmp_path: Path) -> None:
    sc = _case1()
    r = train(sc.product(), progress=False, exact_points=3,
              **{**sc.learner_params(), "episodes": 300})
    assert r.exact_curve is not None
    fig = plot.plot_learning_curves(r.stats, tmp_path / "c.png", exact_curve=r.exact_curve,
                                    optimal_value=0.95, max_p_phi=1.0)
    assert len(fig.axes) == 6 and (tmp_path / "c.png").stat().st_size > 1000
    top = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert top == ["greedy policy (3 points)", "max Pr(φ), any policy"]
    assert "optimal value" in [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    from matplotlib.figure import Figure

    mine = Figure()
    axes = mine.subplots(1, 2)
    assert plot.plot_exact_curve(r.exact_curve, axes=axes) is mine
    assert len(axes[0].lines) == 1  # no optimum given: no reference line
    assert len(plot.plot_exact_curve(r.exact_curve).axes) == 2


def test_a_40x40_grid_figure_keeps_its_legend_readable() -> None:
    sc = Scenario.from_toml(scenarios.path("table1_40"))
    r = train(sc.product(), progress=False, **{**sc.learner_params(), "episodes": 5})
    roll = r.policy.rollout(300, 0)
    fig = plot.plot_trajectory(r.policy, roll)
    width, height = fig.get_size_inches()
    assert width <= 14 and height <= 12  # a 10-inch map and the legend beside it
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    bad = int((roll["cost"][:300] > 0).sum())
    assert {"trajectory", "start", "b1", "b2", "b3", "obs", "sply"} <= set(texts)
    assert f"violating step (cost > 0)\n{bad} of 300 steps" in texts


def test_evaluate_without_the_optimum(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["train", "case1", "--episodes", "200", "--out", str(out), "--no-progress",
                 "--exact", "never"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(out), "--no-optimum"]) == 0
    skipped = json.loads(capsys.readouterr().out)
    assert skipped["optimal_value"] is None and skipped["gap"] is None
    assert skipped["optimum_skipped"] == "--no-optimum"
    assert main(["evaluate", str(out), "--no-progress"]) == 0
    full = json.loads(capsys.readouterr().out)
    assert full["optimal_value"] is not None and "optimum_skipped" not in full
    assert full["p_exact"] == skipped["p_exact"] and full["value"] == skipped["value"]


def test_phase_lines_only_for_steps_over_a_second() -> None:
    quick = io.StringIO()
    with Phase("quick", quick):
        pass
    assert quick.getvalue() == ""
    slow = io.StringIO()
    with Phase("slow step", slow):
        time.sleep(Phase.QUIET_SECONDS + 0.3)
    lines = slow.getvalue().splitlines()
    assert lines[0] == "ldgba-rl: slow step..."
    assert lines[1].startswith("ldgba-rl: slow step: 1.") and lines[1].endswith(" s")
