"""``ldgba-rl train MODEL --formula PHI``: training straight on a model file, through a
scenario built in memory (``[mdp] kind`` by the file's format)."""

from __future__ import annotations

import json
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from ldgba_rl.learn_cli import model_scenario

DRN = """@type: MDP
@parameters

@reward_models

@nr_states
3
@nr_choices
4
@model
state 0 init
\taction a
\t\t1 : 0.5
\t\t2 : 0.5
\taction b
\t\t0 : 1
state 1 goal
\taction a
\t\t1 : 1
state 2 bad
\taction a
\t\t2 : 1
"""

PRISM = """mdp
const int N;
module m
  s : [0..N] init 0;
  [up] s < N -> 0.9 : (s'=s+1) + 0.1 : (s'=s);
  [stay] true -> (s'=s);
endmodule
label "top" = s = N;
"""


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_model_scenario_fills_the_mdp_table(tmp_path: Path) -> None:
    sc = model_scenario(_write(tmp_path, "m.drn", DRN), "F goal", labels=["goal", "bad"])
    assert sc.name == "m" and sc.formula == "F goal"
    assert sc.mdp_spec["kind"] == "drn" and Path(sc.mdp_spec["file"]).is_absolute()
    assert sc.mdp_spec["labels"] == ["goal", "bad"]
    assert sc.train_params["episodes"] >= 1 and sc.train_params["horizon"] >= 1
    assert sc.mdp().num_states == 3


def test_train_on_a_drn_file(tmp_path: Path, cli: Callable[..., Any]) -> None:
    model = _write(tmp_path, "m.drn", DRN)
    r = cli("train", str(model), "--formula", "F goal", "--episodes", "200", "--no-progress",
            "--out", "run")
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "run" / "report.json").read_text())
    assert report["scenario"] == "m" and report["formula"] == "F goal"
    assert report["exact"]["max_p_phi"] == pytest.approx(0.5)
    assert report["exact_skipped"] is None
    assert set(report["timings"]) == {"load", "product", "train", "exact", "report", "plots"}
    assert all(v >= 0 for v in report["timings"].values())
    assert report["plots"]["trajectory_kind"] == "regions" or "skipped" in report["plots"]
    config = tomllib.loads((tmp_path / "run" / "config.toml").read_text())
    assert config["mdp"]["kind"] == "drn" and config["train"]["episodes"] == 200
    # The run folder's config.toml reruns the run.
    again = cli("train", "run/config.toml", "--no-progress", "--out", "again")
    assert again.returncode == 0, again.stderr


def test_train_on_a_prism_file_with_a_constant(tmp_path: Path, cli: Callable[..., Any]) -> None:
    pytest.importorskip("stormpy", reason="stormpy (Storm's Python API) is not installed")
    model = _write(tmp_path, "counter.prism", PRISM)
    r = cli("train", str(model), "--formula", "F top", "--const", "N=3", "--episodes", "300",
            "--no-progress", "--out", "run")
    assert r.returncode == 0, r.stderr
    config = tomllib.loads((tmp_path / "run" / "config.toml").read_text())
    assert config["mdp"] == {"kind": "prism", "file": str(model.resolve()), "constants": "N=3"}
    report = json.loads((tmp_path / "run" / "report.json").read_text())
    assert report["exact"]["max_p_phi"] == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["m.drn"], "needs --formula"),
        (["m.drn", "--formula", "F nowhere"], "nowhere"),
        (["missing.drn", "--formula", "F goal"], "no such model file"),
        (["m.txt", "--formula", "F goal"], "cannot tell the model format"),
        (["case1", "--formula", "F goal"], "only for a model file"),
        (["case1", "--const", "N=2"], "only for a model file"),
    ],
)
def test_train_errors_are_one_line(tmp_path: Path, cli: Callable[..., Any], args: list[str],
                                   message: str) -> None:
    _write(tmp_path, "m.drn", DRN)
    _write(tmp_path, "m.txt", DRN)
    r = cli("train", *args, "--episodes", "10", "--no-progress")
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "runs").exists()


def test_report_says_why_the_exact_block_is_missing(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    from ldgba_rl import run

    sc = model_scenario(_write(tmp_path, "m.drn", DRN), "F goal").with_overrides(episodes=20)
    result = sc.train(progress=False)
    monkeypatch.setattr(run, "EXACT_AUTO_LIMIT", 1)
    folder = tmp_path / "run"
    folder.mkdir()
    rep = run.write(folder, sc, result, say=lambda _: None, exact="auto", timings={"train": 1.0})
    assert rep["exact"] is None and "more than the automatic limit of 1" in rep["exact_skipped"]
    on_disk = json.loads((folder / "report.json").read_text())
    assert on_disk["exact_skipped"] == rep["exact_skipped"]
    assert on_disk["timings"]["train"] == 1.0 and "plots" in on_disk["timings"]
    assert run.exact_skipped(result, "never") == "--exact never"
    assert run.exact_skipped(result, "always") is None
