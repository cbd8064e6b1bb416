"""A run folder's policy file by reference (``ldgba_rl.policy_file``): a large model read from
a file is stored as its path and SHA-256, and reading it back gives the same policy."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ldgba_rl import PolicyFileError, policy_file, run
from ldgba_rl._ldgba import Policy
from ldgba_rl.learn_cli import model_scenario
from test_train_model import DRN


def _run_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, limit: int) -> Path:
    model = tmp_path / "m.drn"
    model.write_text(DRN, encoding="utf-8")
    sc = model_scenario(model, "F goal").with_overrides(episodes=50)
    result = sc.train(progress=False)
    monkeypatch.setattr(policy_file, "EMBED_LIMIT", limit)
    folder = tmp_path / "run"
    folder.mkdir()
    rep = run.write(folder, sc, result, say=lambda _: None, exact="always")
    assert rep["policy_file"]["model"] == ("by reference" if limit < 3 else "embedded")
    return folder


def test_a_policy_by_reference_reads_back_as_the_same_policy(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = _run_folder(tmp_path, monkeypatch, limit=1)
    head = json.loads((folder / "policy.json").read_text())
    assert head["format"] == policy_file.REF_FORMAT
    assert (folder / policy_file.ACTIONS_FILE).is_file()
    back = policy_file.load(folder / "policy.json")
    saved = np.load(folder / policy_file.ACTIONS_FILE)
    np.testing.assert_array_equal(back.actions, saved)
    assert back.product.num_states == head["product"]["states"]
    assert back.product.num_pairs == head["product"]["pairs"]
    # Policy.load reads it too; the core's reader of embedded files refuses it by name.
    np.testing.assert_array_equal(Policy.load(folder / "policy.json").actions, saved)
    with pytest.raises(PolicyFileError, match=policy_file.REF_FORMAT):
        Policy._load_embedded(folder / "policy.json")


def test_an_embedded_policy_still_reads(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = _run_folder(tmp_path, monkeypatch, limit=100)
    assert not (folder / policy_file.ACTIONS_FILE).exists()
    back = policy_file.load(folder / "policy.json")
    np.testing.assert_array_equal(back.actions, Policy.load(folder / "policy.json").actions)


def test_a_changed_or_missing_model_is_refused(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    folder = _run_folder(tmp_path, monkeypatch, limit=1)
    model = tmp_path / "m.drn"
    model.write_text(DRN.replace("0.5", "0.25").replace("1 : 0.25", "1 : 0.75", 1),
                     encoding="utf-8")
    with pytest.raises(PolicyFileError, match="changed since the policy was written"):
        policy_file.load(folder / "policy.json")
    model.unlink()
    with pytest.raises(PolicyFileError, match="is missing"):
        policy_file.load(folder / "policy.json")


def test_actions_that_do_not_fit_the_product_are_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    folder = _run_folder(tmp_path, monkeypatch, limit=1)
    product = policy_file.load(folder / "policy.json").product
    with pytest.raises(PolicyFileError, match="actions for a product of"):
        Policy.from_actions(product, np.zeros(product.num_states + 1, dtype=np.uint32), "x")
    np.save(folder / policy_file.ACTIONS_FILE, np.zeros(product.num_states - 1, dtype=np.uint32))
    with pytest.raises(PolicyFileError, match="policy.json"):
        policy_file.load(folder / "policy.json")
    head = json.loads((folder / "policy.json").read_text())
    head["version"] = 99
    (folder / "policy.json").write_text(json.dumps(head))
    with pytest.raises(PolicyFileError, match="version 99 is not supported"):
        policy_file.load(folder / "policy.json")


def test_evaluate_reads_a_run_folder_by_reference(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from ldgba_rl.cli import main

    folder = _run_folder(tmp_path, monkeypatch, limit=1)
    assert main(["evaluate", str(folder), "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_p_phi"] == pytest.approx(0.5)
