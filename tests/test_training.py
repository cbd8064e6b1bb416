"""Training: reproducibility, chunking, parallel runs, statistics and hyper-parameter errors."""

from __future__ import annotations

import _thread
import threading
from typing import Any

import numpy as np
import pytest

from learn_fixtures import corridor_product
from ldgba_rl import (
    Trainer,
    TrainerGroup,
    TrainError,
    TrainingInterrupted,
    TrainResult,
    train,
    train_many,
)
from ldgba_rl._ldgba import normalize_schedule
from ldgba_rl.training import DEFAULT_EXPLORATION, DEFAULT_LEARNING_RATE

SMALL: dict[str, Any] = {"episodes": 300, "horizon": 40, "progress": False}


def same(a: TrainResult, b: TrainResult) -> None:
    assert np.array_equal(a.q, b.q)
    for key in ("return", "accepting", "violation", "rounds"):
        assert np.array_equal(a.stats[key], b.stats[key]), key
    assert np.array_equal(a.policy.actions, b.policy.actions)
    assert a.steps == b.steps


def test_result_fields() -> None:
    p = corridor_product()
    r = train(p, seed=3, **SMALL)
    assert r.q.dtype == np.float64 and r.q.shape == (p.num_pairs,)
    assert set(r.stats) == {"return", "accepting", "violation", "rounds"}
    assert all(len(v) == 300 for v in r.stats.values())
    assert r.stats["return"].dtype == np.float64
    assert r.steps == 300 * 40 and r.episodes == 300 and not r.interrupted
    assert r.seconds > 0 and r.steps_per_second > 0
    assert r.config["seed"] == 3 and r.config["episodes"] == 300
    assert r.config["exploration"] == DEFAULT_EXPLORATION
    assert r.config["learning_rate"] == DEFAULT_LEARNING_RATE
    assert r.config["reward"] == "lexicographic" and r.config["beta"] == 1.0
    assert r.policy.actions.shape == (p.num_states,)


def test_same_seed_same_result_whatever_the_chunks() -> None:
    p = corridor_product()
    a = train(p, seed=5, **SMALL)
    b = train(p, seed=5, chunk_episodes=7, **SMALL)
    same(a, b)
    c = train(p, seed=6, **SMALL)
    assert not np.array_equal(a.q, c.q)


def test_train_many_equals_sequential_and_ignores_thread_count() -> None:
    p = corridor_product()
    seeds = [0, 1, 2, 3]
    sequential = [train(p, seed=s, **SMALL) for s in seeds]
    for threads in (1, 2, 3):
        group = train_many(p, seeds=seeds, threads=threads, chunk_episodes=50, **SMALL)
        assert [r.config["seed"] for r in group] == seeds
        for a, b in zip(sequential, group):
            same(a, b)
    assert train_many(p, seeds=[], **SMALL) == []


def test_trainer_chunks_and_counters() -> None:
    p = corridor_product()
    t = Trainer(p, episodes=10, horizon=5, seed=1, counterfactual=False)
    assert t.run(4) == 4 and t.episodes_done == 4 and t.steps_done == 20 and not t.finished
    assert t.run(100) == 6 and t.finished and t.run(5) == 0
    assert len(t.stats(start=8)["return"]) == 2
    assert t.visits.sum() == 50 == t.updates_done
    # The default's counterfactual updates count as visits too, beyond the steps.
    c = Trainer(p, episodes=10, horizon=5, seed=1)
    c.run(10)
    assert c.steps_done == 50 and c.visits.sum() == c.updates_done > 50
    assert t.config["horizon"] == 5
    q = t.q
    q[:] = 99.0  # a copy: the trainer is unaffected
    assert not np.array_equal(t.q, q)
    with pytest.raises(ValueError):
        t.run(-1)


def test_trainer_group_counters() -> None:
    g = TrainerGroup(corridor_product(), seeds=[1, 2], episodes=10, horizon=5)
    assert len(g) == 2 and g.run(3, threads=2) == 3 and g.steps_done == 30
    assert g.run(100) == 7 and g.finished
    trainers = g.take_trainers()
    assert len(g) == 0 and [t.config["seed"] for t in trainers] == [1, 2]
    with pytest.raises(TrainError, match="threads"):
        TrainerGroup(corridor_product(), seeds=[1], episodes=1, horizon=1).run(1, threads=0)


def test_ctrl_c_keeps_the_partial_result() -> None:
    p = corridor_product()
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(TrainingInterrupted) as info:
            train(p, episodes=10**9, horizon=50, progress=False)
    finally:
        timer.cancel()
    r = info.value.result
    assert isinstance(info.value, KeyboardInterrupt)
    assert r is not None and r.interrupted
    assert 0 < r.episodes < 10**9
    assert len(r.stats["return"]) == r.episodes and r.steps == r.episodes * 50


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"exploration": {"kind": "lin"}}, "unknown kind 'lin'"),
        ({"exploration": {"start": 1.0}}, "missing key 'kind'"),
        ({"exploration": {"kind": "linear", "start": 1.0, "end": 0.1}}, "missing key 'fraction'"),
        ({"exploration": {"kind": "linear", "start": 1.5, "end": 0.1, "fraction": 0.5}},
         r"'start' must be in \[0, 1\], got 1.5"),
        ({"exploration": {"kind": "constant", "value": 0.1, "extra": 1}}, "unknown key 'extra'"),
        ({"exploration": {"kind": "exponential", "start": 1, "end": 0, "rate": "fast"}},
         "'rate' must be a number"),
        ({"exploration": [1, 2]}, "exploration must be a dict"),
        ({"learning_rate": {"kind": "polynomial", "omega": 0.0}}, r"'omega' must be in \(0, 1\]"),
        ({"learning_rate": {"kind": "polynomial"}}, "missing key 'omega'"),
        ({"learning_rate": {"kind": "adam"}}, "unknown kind 'adam'"),
        ({"episodes": 0}, "episodes must be an integer >= 1, got 0"),
        ({"horizon": -3}, "horizon must be an integer >= 1"),
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"zero_cost_exploration": 2.0}, "zero_cost_exploration must be a number in"),
    ],
)
def test_bad_hyper_parameters(kwargs: dict[str, Any], match: str) -> None:
    args: dict[str, Any] = {"episodes": 10, "horizon": 5, "progress": False, **kwargs}
    with pytest.raises(TrainError, match=match):
        train(corridor_product(), **args)


@pytest.mark.parametrize(
    "spec",
    [
        {"kind": "inverse"},
        {"kind": "constant", "value": 0.1},
        {"kind": "linear", "start": 1.0, "end": 0.05, "fraction": 0.5},
        {"kind": "exponential", "start": 1.0, "end": 0.01, "rate": 0.999},
    ],
)
def test_every_exploration_schedule_trains(spec: dict[str, Any]) -> None:
    assert normalize_schedule("exploration", spec) == spec
    r = train(corridor_product(), exploration=spec, learning_rate={"kind": "inverse"}, **SMALL)
    assert r.config["exploration"] == spec and r.config["learning_rate"] == {"kind": "inverse"}


def test_paper_schedules_as_strings() -> None:
    assert normalize_schedule("exploration", "inverse") == {"kind": "inverse"}
    assert normalize_schedule("learning_rate", {"kind": "constant", "value": 0.5}) == {
        "kind": "constant", "value": 0.5}


def test_chunk_size_must_be_positive() -> None:
    with pytest.raises(ValueError, match="chunk_episodes"):
        train(corridor_product(), chunk_episodes=0, **SMALL)
