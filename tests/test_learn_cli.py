"""`ldgba-rl train` and `ldgba-rl demo`, run as subprocesses like a user would."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ldgba_rl import Policy, Scenario
from test_cli import RunCli, assert_one_line_error

REPORT_KEYS = {"scenario", "formula", "episodes", "steps", "seconds", "steps_per_second", "seed",
               "reward_mode", "rollout"}
ROLLOUT_KEYS = {"steps", "accepting_rounds", "violation_cost", "ap_visits"}


def test_train_writes_the_run_folder(cli: RunCli, tmp_path: Path) -> None:
    proc = cli("train", "case1", "--episodes", "200", "--seed", "4", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    run = tmp_path / "runs" / "case1-4"
    names = {p.name for p in run.iterdir()}
    assert names == {"config.toml", "policy.json", "stats.npz", "report.json", "trajectory.png",
                     "learning_curves.png"}
    report = json.loads((run / "report.json").read_text())
    assert REPORT_KEYS <= set(report) and ROLLOUT_KEYS <= set(report["rollout"])
    assert (report["scenario"], report["episodes"], report["seed"]) == ("case1", 200, 4)
    assert report["steps"] == 200 * 100 and report["reward_mode"] == "multi-discount"
    assert report["rollout"]["steps"] == 10_000
    assert set(report["rollout"]["ap_visits"]) == {"b1", "b2", "b3", "sply", "obs"}
    stats = np.load(run / "stats.npz")
    assert sorted(stats.files) == ["accepting", "return", "rounds", "violation"]
    assert len(stats["return"]) == 200
    config = Scenario.from_toml(run / "config.toml")
    assert config.train_params["episodes"] == 200 and config.train_params["seed"] == 4
    policy = Policy.load(run / "policy.json")
    assert policy.product.num_states == report["product"]["states"]
    assert (run / "trajectory.png").read_bytes().startswith(b"\x89PNG")
    assert "wrote runs/case1-4" in proc.stdout


def test_config_toml_reruns_the_same_run(cli: RunCli, tmp_path: Path) -> None:
    args = ["--episodes", "50", "--reward", "paper", "--beta", "3", "--no-progress"]
    assert cli("train", "case1", "--out", "a", *args).returncode == 0
    proc = cli("train", "a/config.toml", "--out", "b", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    ra = json.loads((tmp_path / "a" / "report.json").read_text())
    rb = json.loads((tmp_path / "b" / "report.json").read_text())
    assert ra["reward_mode"] == rb["reward_mode"] == "paper" and ra["beta"] == rb["beta"] == 3.0
    assert ra["rollout"] == rb["rollout"] and ra["config"] == rb["config"]
    a, b = np.load(tmp_path / "a" / "stats.npz"), np.load(tmp_path / "b" / "stats.npz")
    assert np.array_equal(a["return"], b["return"])


def test_train_refuses_a_non_empty_folder(cli: RunCli, tmp_path: Path) -> None:
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "keep.txt").write_text("mine")
    proc = cli("train", "case4a", "--episodes", "5", "--out", "out", "--no-progress")
    assert_one_line_error(proc)
    assert "not empty" in proc.stderr and "--force" in proc.stderr
    assert (tmp_path / "out" / "keep.txt").read_text() == "mine"
    forced = cli("train", "case4a", "--episodes", "5", "--out", "out", "--force", "--no-progress")
    assert forced.returncode == 0, forced.stderr
    assert (tmp_path / "out" / "report.json").exists()


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (["train", "missing.toml"], "missing.toml"),
        (["train", "bad.toml"], "invalid TOML"),
        (["train", "case1", "--reward", "bonus"], "invalid choice"),
        (["train", "case1", "--beta", "-1"], "number >= 0"),
        (["train", "case1", "--episodes", "0"], "positive integer"),
        (["train", "unknown_ap.toml"], "atomic proposition 'zebra'"),
        (["train", "cas1"], "cas1: no such file, nor a shipped scenario; did you mean 'case1'"),
        (["check", "case3a_hrd"], "did you mean 'case3a_hard'"),
        (["check", "bad.json", "GF a"], "bad.json: JSON error at line 1"),
        (["evaluate", "bad.json"], "bad.json is not a valid policy file"),
        (["check", "unknown_ap.toml", "GF b"], "unknown_ap.toml: unknown atomic proposition 'b'"),
        (["demo", "--episodes", "x"], "positive integer"),
    ],
)
def test_train_errors_exit_2_with_one_line(
    cli: RunCli, tmp_path: Path, args: list[str], text: str
) -> None:
    (tmp_path / "bad.toml").write_text("formula = \n", encoding="utf-8")
    (tmp_path / "bad.json").write_text('{"aps": [', encoding="utf-8")
    (tmp_path / "unknown_ap.toml").write_text(
        'formula = "GF zebra"\n[mdp]\nkind = "office"\n[train]\nepisodes = 1\nhorizon = 1\n',
        encoding="utf-8",
    )
    proc = cli(*args)
    assert_one_line_error(proc)
    assert text in proc.stderr
    assert not (tmp_path / "runs").exists()


def test_train_help_lists_every_shipped_scenario(cli: RunCli) -> None:
    from ldgba_rl import scenarios

    proc = cli("train", "--help")
    assert proc.returncode == 0
    text = " ".join(proc.stdout.split())
    for name in scenarios.names():
        assert name in text


def test_demo_reports_and_plots(cli: RunCli, tmp_path: Path) -> None:
    proc = cli("demo", "--episodes", "300", "--out", "demo", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    for word in ("GF b1 & GF b2 & GF b3 & G !obs", "automaton", "product", "M steps/s",
                 "per 1000 steps", "violations", "AP visits", "trajectory.png",
                 "learning_curves.png"):
        assert word in out, word
    assert (tmp_path / "demo" / "trajectory.png").exists()
    assert (tmp_path / "demo" / "learning_curves.png").exists()


def test_help_lists_the_learning_commands(cli: RunCli) -> None:
    proc = cli("--help")
    assert "train" in proc.stdout and "demo" in proc.stdout
    train_help = cli("train", "--help").stdout
    for option in ("--episodes", "--seed", "--reward", "--beta", "--out", "--force", "--no-progress"):
        assert option in train_help


def test_run_folder_provenance_logging_and_no_bars_in_logs(cli: RunCli, tmp_path: Path) -> None:
    # stderr is a pipe here: no progress bar (no \r), although --no-progress is not given.
    proc = cli("train", "case1", "--episodes", "50", "--out", "r", "-v")
    assert proc.returncode == 0, proc.stderr
    assert "\r" not in proc.stderr
    assert "ldgba-rl: INFO: case1: " in proc.stderr and "exact analysis" in proc.stderr
    report = json.loads((tmp_path / "r" / "report.json").read_text())
    prov = report["provenance"]
    assert set(prov) >= {"package", "version", "command", "utc", "python"}
    assert prov["command"].startswith("ldgba-rl train case1 --episodes 50")
    assert prov["utc"].endswith("+00:00")
    with np.load(tmp_path / "r" / "stats.npz") as stats:
        assert len(stats["return"]) == 50
    assert not [p for p in (tmp_path / "r").iterdir() if p.name.startswith(".")]
    quiet = cli("-q", "train", "case1", "--episodes", "50", "--out", "r", "--force")
    assert quiet.returncode == 0 and quiet.stderr == ""
    debug = cli("-vv", "train", "case1", "--episodes", "50", "--out", "r", "--force")
    assert "DEBUG: parameters:" in debug.stderr
