"""`ldgba-rl bench lcrl-grid`: one JSON line of throughput figures, one-line errors."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable

import pytest

from ldgba_rl import Automaton, RelaxedProduct, train
from ldgba_rl import evaluate
from ldgba_rl._ldgba import LCRL_BENCH_TASK, lcrl_bench_grid

RunCli = Callable[..., subprocess.CompletedProcess[str]]
KEYS = {"steps", "seconds", "steps_per_second", "threads", "peak_rss_mb"}
TINY = ["bench", "lcrl-grid", "--size", "5", "--episodes", "3", "--horizon", "20"]


@pytest.mark.parametrize("threads", ["1", "2"])
def test_prints_one_json_line(cli: RunCli, threads: str) -> None:
    proc = cli(*TINY, "--threads", threads, "--seed", "7", "--slip", "0.2")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == 1
    figures = json.loads(lines[0])
    assert set(figures) == KEYS
    # Episodes never end early on the relaxed product, so every run takes E·H steps.
    assert figures["steps"] == 3 * 20 * int(threads)
    assert figures["threads"] == int(threads)
    assert figures["seconds"] > 0 and figures["steps_per_second"] > 0
    assert figures["peak_rss_mb"] > 0


@pytest.mark.parametrize(
    "extra",
    [
        ["--size", "2"],
        ["--slip", "1.5"],
        ["--slip", "nan"],
        ["--episodes", "0"],
        ["--threads", "0"],
        ["--seed", "-1"],
        ["--horizon", "x"],
    ],
)
def test_bad_arguments_exit_2_with_one_line(cli: RunCli, extra: list[str]) -> None:
    proc = cli(*TINY, *extra)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("ldgba-rl: error: "), proc.stderr
    assert proc.stdout == ""


def test_unknown_benchmark_exits_2(cli: RunCli) -> None:
    proc = cli("bench", "no-such-grid")
    assert proc.returncode == 2
    assert len(proc.stderr.splitlines()) == 1


def test_grid_task_and_exact_evaluation() -> None:
    mdp = lcrl_bench_grid(5, 0.1)
    assert mdp.num_states == 25
    product = RelaxedProduct(mdp, Automaton.from_ltl(LCRL_BENCH_TASK))
    result = train(product, episodes=200, horizon=100, seed=1, progress=False)
    figures = evaluate(product, result.policy)
    assert 0.0 <= figures.p_exact <= figures.p_accept <= 1.0
    assert figures.states >= 1
