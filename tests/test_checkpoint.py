"""Resumable training: checkpoints on schedule, on Ctrl-C and at the end; a resumed run ends
bit-identical to an uninterrupted one, also after the process was killed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from learn_fixtures import corridor_product

import ldgba_rl as L
from ldgba_rl.cli import main

ARGS = {"episodes": 3000, "horizon": 50, "seed": 4, "progress": False}


def test_resume_from_a_checkpoint_is_bit_identical(tmp_path: Path) -> None:
    product = corridor_product()
    whole = L.train(product, **ARGS)
    ck = tmp_path / "run.ckpt"
    t = L.Trainer(product, episodes=3000, horizon=50, seed=4)
    t.run(1234)
    t.save_checkpoint(ck)
    resumed = L.train(product, **ARGS, resume=ck)
    assert np.array_equal(resumed.q.view(np.uint64), whole.q.view(np.uint64))
    for key in whole.stats:
        assert np.array_equal(resumed.stats[key], whole.stats[key])
    assert resumed.steps == whole.steps and resumed.episodes == 3000


def test_checkpoint_every_and_final(tmp_path: Path) -> None:
    product = corridor_product()
    ck = tmp_path / "run.ckpt"
    result = L.train(product, **ARGS, checkpoint=ck, checkpoint_every=700)
    final = L.Trainer.load_checkpoint(ck)
    assert final.episodes_done == 3000 and final.finished
    assert np.array_equal(final.q, result.q)
    assert [p.name for p in tmp_path.iterdir()] == ["run.ckpt"]


def test_resume_refuses_other_parameters_and_bad_files(tmp_path: Path) -> None:
    product = corridor_product()
    ck = tmp_path / "run.ckpt"
    t = L.Trainer(product, episodes=3000, horizon=50, seed=4)
    t.run(10)
    t.save_checkpoint(ck)
    with pytest.raises(L.TrainError, match="other parameters.*seed"):
        L.train(product, **{**ARGS, "seed": 5}, resume=ck)
    with pytest.raises(L.TrainError, match="another product"):
        L.train(corridor_product(beta=3.0), **ARGS, resume=ck)
    ck.write_bytes(ck.read_bytes()[:-3])
    with pytest.raises(L.CheckpointError, match="damaged or truncated") as info:
        L.train(product, **ARGS, resume=ck)
    assert info.value.path == str(ck)
    with pytest.raises(L.CheckpointError, match="cannot access"):
        L.Trainer.load_checkpoint(tmp_path / "missing.ckpt")
    with pytest.raises(L.TrainError, match="checkpoint_every"):
        L.train(product, **ARGS, checkpoint=ck, checkpoint_every=0)


KILLED = """
import sys, time
from learn_fixtures import corridor_product
import ldgba_rl as L
L.train(corridor_product(), episodes=400000, horizon=50, seed=4, progress=False,
        checkpoint=sys.argv[1], checkpoint_every=20000, chunk_episodes=2000)
"""


def test_kill_and_resume(tmp_path: Path) -> None:
    ck = tmp_path / "run.ckpt"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parent)}
    proc = subprocess.Popen([sys.executable, "-c", KILLED, str(ck)], env=env)
    deadline = time.monotonic() + 120
    while not ck.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ck.exists(), "no checkpoint was written before the kill"
    killed_at = L.Trainer.load_checkpoint(ck).episodes_done
    assert 0 < killed_at < 400000 and killed_at % 20000 == 0
    product = corridor_product()
    args = {**ARGS, "episodes": 400000}
    resumed = L.train(product, **args, resume=ck)
    whole = L.train(product, **args)
    assert np.array_equal(resumed.q.view(np.uint64), whole.q.view(np.uint64))


def test_cli_checkpoint_and_resume(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ck = tmp_path / "c.ckpt"
    out = tmp_path / "run"
    assert main(["train", "case4b", "--episodes", "60", "--out", str(out), "--no-progress",
                 "--exact", "never", "--checkpoint", str(ck), "--checkpoint-every", "20"]) == 0
    assert L.Trainer.load_checkpoint(ck).episodes_done == 60
    assert main(["train", "case4b", "--episodes", "60", "--out", str(out), "--no-progress",
                 "--exact", "never", "--resume", str(ck)]) == 0
    capsys.readouterr()
    with pytest.raises(SystemExit) as info:
        main(["train", "case4b", "--episodes", "61", "--out", str(out), "--no-progress",
              "--resume", str(ck)])
    assert info.value.code == 2
    assert "other parameters (episodes)" in capsys.readouterr().err
