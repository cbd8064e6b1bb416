"""A model Storm builds reaches the core as arrays (Storm's binary UMB export read with numpy,
``MDP.from_arrays``); on benchmark models of every kind it equals the same model read through
Storm's DRN export: the same states, names, actions, labels and transitions, probabilities
within 1e-9 (DRN prints ten digits, the arrays carry Storm's doubles)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ldgba_rl import MDP, MdpError, models

stormpy = pytest.importorskip("stormpy", reason="stormpy (extra 'prism') is not installed")

MODELS = Path(__file__).resolve().parent.parent / "benchmarks" / "models"

# DTMCs, unlabeled choices, variables with a lower bound (UMB stores them shifted), Boolean
# variables, labels no state carries, several modules.
CASES = [
    "prism/jaeger-dtmc.prism", "prism/jaeger-mdp.prism", "prism/leader3_2.pm",
    "prism/rabin3.nm", "prism/simple_ltl.nm", "prism/mutual3.nm", "storm/two_dice.nm",
    "storm/scheduler_generation.nm", "mungojerrie/crapsMk2.prism",
    "mungojerrie/multiVars.prism", "mungojerrie/twoModules.prism", "random/rand_08.prism",
]


def built(path: Path) -> tuple[Any, list[str]]:
    storm = models._stormpy()
    program = models._instantiate(storm, path, models._parse(storm, path, "prism"), None)
    model = storm.build_model(program, options=models._builder_options(storm))
    names = set(model.labeling.get_labels())
    declared = [n for n in ("init", "deadlock") if n in names]
    return model, declared + sorted(names - {"init", "deadlock"})


def same(a: MDP, b: MDP) -> None:
    ja, jb = json.loads(a.to_json()), json.loads(b.to_json())
    ta, tb = ja.pop("transitions"), jb.pop("transitions")
    assert ja == jb
    assert [t[:3] for t in ta] == [t[:3] for t in tb]
    assert max((abs(x[3] - y[3]) for x, y in zip(ta, tb)), default=0.0) < 1e-9


@pytest.mark.parametrize("name", CASES)
def test_arrays_equal_drn(name: str, tmp_path: Path) -> None:
    path = MODELS / name
    model, declared = built(path)
    arrays = models._umb_arrays(models._stormpy(), model, declared, os.fspath(tmp_path / "m.umb"))
    assert arrays is not None, "the UMB export should be decoded, not fall back to DRN"
    via_arrays = MDP.from_arrays(*arrays, declared_labels=declared)
    via_drn = models._through_drn(models._stormpy(), path, model, None, declared,
                                  os.fspath(tmp_path))
    same(via_arrays, via_drn)
    same(models.load_model(path), via_drn)


def test_label_filter_through_arrays() -> None:
    mdp = models.load_model(MODELS / "prism/jaeger-mdp.prism", labels=["o_000"])
    assert mdp.aps == ["o_000"]


def test_undecodable_export_falls_back_to_drn(monkeypatch: pytest.MonkeyPatch) -> None:
    path = MODELS / "storm/two_dice.nm"
    direct = models.load_model(path)
    monkeypatch.setattr(models, "_umb_arrays", lambda *a: None)
    same(models.load_model(path), direct)


def test_malformed_arrays_are_mdp_errors() -> None:
    u64 = np.uint64
    good: list[Any] = [np.array([0, 1, 2], u64), np.array([0, 1, 2], u64),
                       np.array([1, 1], u64), np.array([1.0, 1.0]), None, [],
                       [("init", np.array([1], u64))], []]
    assert MDP.from_arrays(*good).num_states == 2
    bad = list(good)
    bad[2] = np.array([1, 5], u64)
    with pytest.raises(MdpError, match="state"):
        MDP.from_arrays(*bad)
    bad = list(good)
    bad[0] = np.array([0, 2, 1], u64)
    with pytest.raises(MdpError, match="state_choices"):
        MDP.from_arrays(*bad)
    bad = list(good)
    bad[3] = np.array([0.5, 1.0])
    with pytest.raises(MdpError, match="sum"):
        MDP.from_arrays(*bad)


@pytest.mark.parametrize("name", CASES)
def test_build_only_the_task_labels(name: str) -> None:
    """``check``'s build (only the task's labels, no valuations, no choice labels) is the
    same model: the same states and transitions, and the same max Pr of reachability (for
    which Storm would make a single property's targets absorbing) and of recurrence."""
    from ldgba_rl import Automaton, exact

    path = MODELS / name
    full = models.load_model(path)
    label = next((a for a in full.aps if a not in ("init", "deadlock")), "init")
    lean = models.load_model(path, build_only=[label])
    assert label in lean.aps
    assert (lean.num_states, lean.num_transitions) == (full.num_states, full.num_transitions)
    for formula in (f"F {label}", f"GF {label}", f"F G !{label}"):
        aut = Automaton.from_ltl(formula)
        a, b = exact.check(full, aut), exact.check(lean, aut)
        assert a["product_states"] == b["product_states"], formula
        assert abs(a["max_p_phi"] - b["max_p_phi"]) < 1e-12, formula
