"""Policies: greedy from Q, files, pickling and rollouts."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from learn_fixtures import corridor_product
from ldgba_rl import Policy, PolicyFileError, TrainResult, rollout_summary, train
from ldgba_rl.report import step_labels, trajectory_rows

COLUMNS = {"s", "label", "q", "frontier", "action", "move", "epsilon", "reward", "cost",
           "earned", "round", "terminal"}


@pytest.fixture(scope="module")
def trained() -> TrainResult:
    return train(corridor_product(), episodes=2000, horizon=50, seed=1, progress=False)


def test_rollout_columns(trained: TrainResult) -> None:
    roll = trained.policy.rollout(500, seed=2)
    assert set(roll) == COLUMNS
    assert all(len(v) == 500 for v in roll.values())
    assert roll["reward"].dtype == np.float64 and roll["round"].dtype == np.bool_
    assert (roll["action"] >= -1).all()
    assert ((roll["action"] == -1) == roll["epsilon"]).all()
    names = trained.policy.state_names
    assert names == ["left", "middle", "right"]
    assert set(trained.policy.action_names) == {"right", "stay", "left"}
    assert int(roll["s"][0]) == 0  # from the start state


def test_learned_corridor_policy_tours_without_violation(trained: TrainResult) -> None:
    roll = trained.policy.rollout(1000, seed=0)
    summary = rollout_summary(trained.policy, roll)
    assert summary["accepting_rounds"] >= 100
    assert summary["ap_visits"]["a"] > 100 and summary["ap_visits"]["b"] > 100


def test_save_load_same_rollouts(trained: TrainResult, tmp_path: Path) -> None:
    path = tmp_path / "policy.json"
    trained.policy.save(path)
    back = Policy.load(path)
    assert np.array_equal(back.actions, trained.policy.actions)
    a, b = trained.policy.rollout(300, 4), back.rollout(300, 4)
    assert all(np.array_equal(a[k], b[k]) for k in COLUMNS)
    assert back.product.beta == trained.policy.product.beta
    assert not list(tmp_path.glob(".*tmp*"))


def test_pickle_and_json(trained: TrainResult) -> None:
    back = pickle.loads(pickle.dumps(trained.policy))
    assert np.array_equal(back.actions, trained.policy.actions)
    assert Policy.from_json(trained.policy.to_json()).to_json() == trained.policy.to_json()


def test_labels_per_step(trained: TrainResult) -> None:
    roll = trained.policy.rollout(50, 0)
    labels = step_labels(trained.policy, roll)
    assert len(labels) == 50 and labels[0] == frozenset({"a"})
    rows = trajectory_rows(trained.policy, roll, limit=5)
    assert len(rows) == 5 and rows[0]["state"] == "left" and rows[0]["label"] == ["a"]
    assert trained.policy.label_names(0, 0) == ["a"]
    with pytest.raises(IndexError):
        trained.policy.label_names(0, 5)


def test_bad_policy_files(tmp_path: Path) -> None:
    with pytest.raises(PolicyFileError) as info:
        Policy.load(tmp_path / "missing.json")
    assert info.value.path.endswith("missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(PolicyFileError, match="not a valid policy file"):
        Policy.load(bad)
    bad.write_text('{"format": "ldgba-rl-policy", "version": 99}', encoding="utf-8")
    with pytest.raises(PolicyFileError, match="version 99"):
        Policy.load(bad)
    with pytest.raises(PolicyFileError):
        Policy.from_json('{"format": "something-else"}')
