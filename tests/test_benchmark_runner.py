"""``ldgba-rl benchmark``: a tiny folder of pairs, run with few steps — the JSON and Markdown
outputs, resuming, a bad pair recorded as an error, manifests, --filter and --max-states."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from ldgba_rl.benchmark import BenchmarkError, read_folder, run_benchmark
from ldgba_rl.benchmark.pair_run import checkpoints

RunCli = Callable[..., subprocess.CompletedProcess[str]]
ROOT = Path(__file__).resolve().parent.parent

# From "start", "left" reaches a (absorbing) and "right" reaches obs (absorbing).
CHOICE = {"aps": ["a", "obs"], "num_states": 3, "initial_state": 0,
          "transitions": [[0, "left", 1, 1.0], [0, "right", 2, 1.0],
                          [1, "stay", 1, 1.0], [2, "stay", 2, 1.0]],
          "labels": [[1, ["a"], 1.0], [2, ["obs"], 1.0]]}
# One state, always obs: G !obs is infeasible.
TRAP = {"aps": ["obs"], "num_states": 1, "initial_state": 0,
        "transitions": [[0, "stay", 0, 1.0]], "labels": [[0, ["obs"], 1.0]]}
STEPS = 3000


def _folder(tmp_path: Path) -> Path:
    folder = tmp_path / "bench"
    (folder / "sub").mkdir(parents=True)
    (folder / "choice.json").write_text(json.dumps(CHOICE))
    # A comment, a blank line, two good formulas and a malformed one.
    (folder / "choice.ltl").write_text("# tasks\nF a\n\nG !obs\nF (a\n")
    (folder / "sub" / "trap.json").write_text(json.dumps(TRAP))
    (folder / "sub" / "trap.ltl").write_text("G !obs\n")
    (folder / "notes.json").write_text("{}")  # no formula file beside it: not a pair
    return folder


def _lines(out: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


def test_plain_folder_pairs(tmp_path: Path) -> None:
    ids = [p.id for p in read_folder(_folder(tmp_path))]
    assert ids == ["choice#1", "choice#2", "choice#3", "sub/trap#1"]


def test_plain_folder_hoa_task_and_two_formats_of_one_model(tmp_path: Path) -> None:
    from ldgba_rl import MDP, Automaton
    from ldgba_rl.models import save_model

    folder = _folder(tmp_path)
    (folder / "choice.hoa").write_text(Automaton.from_ltl("F a").to_hoa())
    (folder / "sub" / "trap.drn").write_text(save_model(MDP.from_json(json.dumps(TRAP)), "drn")[0])
    pairs = read_folder(folder)
    assert [p.id for p in pairs] == ["choice#1", "choice#2", "choice#3", "choice#hoa",
                                     "sub/trap.drn#1", "sub/trap.json#1"]
    doc = run_benchmark(folder, tmp_path / "out", steps=STEPS, filter="hoa|drn",
                        progress=False, workers=0)
    hoa, drn = doc["results"]
    assert hoa["formula"] == "choice.hoa" and hoa["max_p_phi"] == pytest.approx(1.0)
    assert drn["status"] == "ok" and drn["feasible"] is False


def test_run_writes_json_and_markdown(tmp_path: Path) -> None:
    out = tmp_path / "out"
    doc = run_benchmark(_folder(tmp_path), out, steps=STEPS, progress=False, workers=0)
    by_id = {r["pair"]: r for r in doc["results"]}
    assert list(by_id) == ["choice#1", "choice#2", "choice#3", "sub/trap#1"]
    reach = by_id["choice#1"]
    assert reach["status"] == "ok" and reach["max_p_phi"] == pytest.approx(1.0)
    assert reach["optimum"]["p_exact"] == pytest.approx(1.0) and reach["faithful"] is True
    assert reach["steps"] == STEPS and reach["horizon"] * reach["episodes"] == STEPS
    assert [c["episodes"] for c in reach["curve"]] == checkpoints(reach["episodes"])
    # Learned means p_exact within 0.01 of max Pr; steps to target is a checkpoint's steps.
    assert reach["success"] == (reach["learned"]["p_exact"] >= 0.99)
    if reach["success"]:
        assert reach["steps_to_target"] in [c["steps"] for c in reach["curve"]]
    bad = by_id["choice#3"]
    assert bad["status"] == "error" and bad["error"].startswith("ParseError")
    trap = by_id["sub/trap#1"]
    assert trap["status"] == "ok" and trap["feasible"] is False
    least = trap["least_violation"]
    assert least["p_accept"] == pytest.approx(1.0) and least["violation_rate"] >= 0.0
    opt = trap["optimum"]
    assert trap["faithful"] == (opt["p_accept"] >= least["p_accept"] - 1e-6
                                and opt["violation_rate"] <= least["violation_rate"] + 1e-6)
    assert trap["success"] == (trap["learned"]["p_accept"] >= least["p_accept"] - 0.01
                               and trap["learned"]["violation_rate"]
                               <= least["violation_rate"] + 0.01)
    s = doc["summary"]
    assert (s["runs"], s["ok"], s["errors"], s["skipped"]) == (4, 3, 1, 0)
    assert s["faithful"]["feasible_pairs"] == 2 and s["faithful"]["infeasible_pairs"] == 1
    assert s["learned"]["runs"] == 4
    assert json.loads((out / "results.json").read_text()) == doc
    md = (out / "results.md").read_text()
    assert "| pair | seed | formula |" in md and "error: ParseError" in md
    rows = [line for line in md.splitlines() if line.startswith(("| choice#", "| sub/"))]
    assert len(rows) == 4
    assert "`F a`" in md


def test_resume_skips_finished_runs(tmp_path: Path) -> None:
    folder, out = _folder(tmp_path), tmp_path / "out"
    run_benchmark(folder, out, steps=STEPS, filter="choice#1", progress=False, workers=0)
    assert len(_lines(out)) == 1
    run_benchmark(folder, out, steps=STEPS, progress=False, workers=0)
    assert [r["pair"] for r in _lines(out)] == ["choice#1", "choice#2", "choice#3", "sub/trap#1"]
    first = _lines(out)
    run_benchmark(folder, out, steps=STEPS, progress=False, workers=0)
    assert _lines(out) == first  # nothing ran again, errors included
    doc = run_benchmark(folder, out, steps=STEPS, seeds=2, progress=False, workers=0)
    assert len(_lines(out)) == 8 and doc["summary"]["runs"] == 8
    assert sorted(doc["summary"]["learned"]["per_seed"]) == ["0", "1"]
    run_benchmark(folder, out, steps=STEPS, seeds=2, retry_errors=True, progress=False, workers=0)
    assert [r["pair"] for r in _lines(out)[8:]] == ["choice#3", "choice#3"]
    with pytest.raises(BenchmarkError, match="other budget"):
        run_benchmark(folder, out, steps=2 * STEPS, progress=False, workers=0)
    run_benchmark(folder, out, episodes=10, filter="trap", force=True, progress=False, workers=0)
    assert [(r["pair"], r["budget"]) for r in _lines(out)] == [("sub/trap#1", {"episodes": 10})]


def test_torn_last_line_is_dropped(tmp_path: Path) -> None:
    folder, out = _folder(tmp_path), tmp_path / "out"
    run_benchmark(folder, out, steps=STEPS, filter="trap", progress=False, workers=0)
    with open(out / "results.jsonl", "a") as f:
        f.write('{"pair": "choice#1", "se')  # a kill during the write
    doc = run_benchmark(folder, out, steps=STEPS, filter="choice#1", progress=False, workers=0)
    assert [r["pair"] for r in doc["results"]] == ["choice#1", "sub/trap#1"]


def test_max_states_skips_with_a_note(tmp_path: Path) -> None:
    doc = run_benchmark(_folder(tmp_path), tmp_path / "out", steps=STEPS, max_states=2,
                        filter="choice#1|trap", progress=False, workers=0)
    by_id = {r["pair"]: r for r in doc["results"]}
    assert by_id["choice#1"]["status"] == "skipped"
    assert by_id["choice#1"]["note"] == "3 model states > max_states 2"
    assert by_id["sub/trap#1"]["status"] == "ok"
    assert doc["summary"]["skipped"] == 1 and doc["summary"]["learned"]["runs"] == 1


def test_manifest_folder_with_storm_value_and_scenario(tmp_path: Path) -> None:
    folder = tmp_path / "m"
    (folder / "models").mkdir(parents=True)
    (folder / "models" / "choice.json").write_text(json.dumps(CHOICE))
    (folder / "manifest.toml").write_text(
        '[[model]]\nid = "choice"\nfile = "models/choice.json"\n\n'
        '[[pair]]\nid = "choice#1"\nkind = "prism"\nmodel = "choice"\nformula = "F a"\n'
        'pmax = 1.0\nours = true\n\n'
        '[[pair]]\nid = "case1"\nkind = "scenario"\nscenario = "examples/case1.toml"\n'
        "formula = 'GF b1 & GF b2 & GF b3 & G !obs'\n")
    pairs = read_folder(folder)
    assert [p.id for p in pairs] == ["choice#1", "case1"] and pairs[0].storm_pmax == 1.0
    doc = run_benchmark(folder, tmp_path / "out", steps=2000, progress=False, workers=0)
    choice, case1 = doc["results"]
    assert choice["storm_pmax"] == 1.0 and choice["status"] == "ok" and choice["ours"] is True
    assert case1["kind"] == "scenario" and case1["status"] == "ok"
    assert case1["max_p_phi"] == pytest.approx(1.0) and case1["product_states"] > 100
    assert case1["product"]["reward"] == choice["product"]["reward"]  # the defaults, not [train]


def test_repository_benchmark_folder_reads() -> None:
    pairs = read_folder(ROOT / "benchmarks")
    assert len(pairs) >= 200
    assert all(Path(p.model_file or p.scenario_file or "").is_file() for p in pairs)
    assert sum(p.scenario_file is not None for p in pairs) == 6
    assert sum(p.storm_pmax is not None for p in pairs) == len(pairs) - 6


def test_bad_folders_are_errors(tmp_path: Path) -> None:
    with pytest.raises(BenchmarkError, match="no such folder"):
        read_folder(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BenchmarkError, match="no manifest.toml"):
        read_folder(tmp_path / "empty")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "manifest.toml").write_text('[[pair]]\nid = "x"\nformula = "F a"\n'
                                                    'model = "missing"\n')
    with pytest.raises(BenchmarkError, match="no \\[\\[model\\]\\] with id 'missing'"):
        read_folder(tmp_path / "bad")


def test_cli_benchmark_two_workers(cli: RunCli, tmp_path: Path) -> None:
    folder = _folder(tmp_path)
    proc = cli("benchmark", str(folder), "--steps", str(STEPS), "--workers", "2", "--out", "o",
               "--filter", "choice#[12]|trap")
    assert proc.returncode == 0, proc.stderr
    assert "3 runs over 3 pairs: 3 evaluated, 0 errors, 0 skipped" in proc.stdout
    records = _lines(tmp_path / "o")
    assert sorted(r["pair"] for r in records) == ["choice#1", "choice#2", "sub/trap#1"]
    proc = cli("benchmark", str(folder), "--steps", "7", "--out", "o")
    assert proc.returncode == 2 and proc.stderr.startswith("ldgba-rl: error: ")
    assert "other budget" in proc.stderr and len(proc.stderr.splitlines()) == 1
    proc = cli("benchmark", str(folder), "--filter", "(")
    assert proc.returncode == 2 and "not a regular expression" in proc.stderr
    proc = cli("benchmark", str(folder), "--filter", "nothing")
    assert proc.returncode == 2 and "matches --filter 'nothing' (the folder has 4" in proc.stderr


def test_other_defaults_refuse_the_folder(tmp_path: Path) -> None:
    folder, out = _folder(tmp_path), tmp_path / "out"
    run_benchmark(folder, out, steps=STEPS, filter="trap", progress=False, workers=0)
    settings = json.loads((out / "settings.json").read_text())
    settings["defaults"]["beta"] = 7.0
    (out / "settings.json").write_text(json.dumps(settings))
    with pytest.raises(BenchmarkError, match="other library defaults .*: beta differ"):
        run_benchmark(folder, out, steps=STEPS, filter="trap", progress=False, workers=0)


def test_a_dead_worker_is_recorded_as_an_error(tmp_path: Path) -> None:
    from benchmark_helpers import die_on_pair_named_die

    from ldgba_rl.benchmark import Budget, Pair, Task
    from ldgba_rl.benchmark.runner import execute

    model = tmp_path / "choice.json"
    model.write_text(json.dumps(CHOICE))
    pairs = [Pair(id=name, formula="F a", model="choice", model_file=str(model))
             for name in ("ok1", "die", "ok2")]
    tasks = [Task(p, 0, Budget(steps=STEPS)) for p in pairs]
    records: list[dict[str, Any]] = []
    execute(tasks, 2, records.append, run=die_on_pair_named_die)
    by_id = {r["pair"]: r for r in records}
    assert sorted(by_id) == ["die", "ok1", "ok2"] and len(records) == 3
    assert by_id["die"]["status"] == "error" and "worker process died" in by_id["die"]["error"]
    assert by_id["ok1"]["status"] == by_id["ok2"]["status"] == "ok"


def _alive(pid: int) -> bool:
    """Whether process `pid` still runs (a zombie waiting to be reaped does not)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "\nState:\tZ" not in status


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads process states from /proc")
def test_sigterm_ends_the_workers_too(tmp_path: Path) -> None:
    import signal
    import sys
    import time

    model = tmp_path / "choice.json"
    model.write_text(json.dumps(CHOICE))
    script = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from benchmark_helpers import note_pid_and_sleep\n"
        "from ldgba_rl.benchmark import Budget, Pair, Task\n"
        "from ldgba_rl.benchmark.runner import execute\n"
        "pairs = [Pair(id=f'p{i}', formula='F a', model='choice', model_file=sys.argv[2])"
        " for i in range(2)]\n"
        "try:\n"
        "    execute([Task(p, 0, Budget(steps=10)) for p in pairs], 2, print,"
        " run=note_pid_and_sleep)\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(130)\n")
    proc = subprocess.Popen([sys.executable, "-c", script, str(ROOT / "tests"), str(model)])
    deadline = time.monotonic() + 60
    while len(list(tmp_path.glob("pid-*"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    pids = [int(p.name[4:]) for p in tmp_path.glob("pid-*")]
    assert len(pids) == 2 and all(_alive(pid) for pid in pids)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 130
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_alive(pid) for pid in pids)
