"""A run folder's ``policy.json``: the policy with its product embedded, or, for a large model
read from a file, by reference to that file (docs/formats.md, "Policy files").

Embedding a model of 10⁶ states writes and reads hundreds of MB of JSON; a run folder holds
the scenario (``config.toml``) that rebuilds the product from the model file, so above
:data:`EMBED_LIMIT` MDP states ``policy.json`` stores only the model file's path and SHA-256,
and the actions go to ``policy_actions.npy``. Reading it checks the hash (a model that
changed is refused, never silently used), rebuilds the product from ``config.toml`` and
checks that the actions fit it.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ldgba_rl import _files
from ldgba_rl._ldgba import Policy, PolicyFileError
from ldgba_rl.scenario import Scenario

EMBED_LIMIT = 100_000
"""Most MDP states whose model ``policy.json`` embeds; above, a model read from a file is
stored by reference (path and SHA-256)."""

REF_FORMAT = "ldgba-rl-policy-ref"
"""The ``format`` of a policy file that references its model."""

REF_VERSION = 1
"""Current version of :data:`REF_FORMAT`."""

ACTIONS_FILE = "policy_actions.npy"
"""Where a by-reference policy keeps its actions (beside ``policy.json``)."""

_FILE_KINDS = ("drn", "explicit", "prism", "jani")


def model_files(scenario: Scenario) -> list[Path] | None:
    """The files the scenario's model is read from (the ``.lab`` and ``.sta`` of a ``.tra``
    too), or None when the model is not read from a file (then it must be embedded)."""
    m = scenario.mdp_spec
    if m.get("kind") not in _FILE_KINDS:
        return None
    main = Path(m["file"]).resolve()
    files = [main]
    if m["kind"] == "explicit":
        files += [p for p in (main.with_suffix(".lab"), main.with_suffix(".sta")) if p.is_file()]
    return files


def digest(files: list[Path]) -> str:
    """SHA-256 over the files' contents, in order (each one's length first)."""
    h = hashlib.sha256()
    for f in files:
        with open(f, "rb") as fh:
            h.update(f"{os.path.getsize(f)}:".encode())
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()


def by_reference(scenario: Scenario, num_mdp_states: int) -> bool:
    """Whether a run's policy file references its model instead of embedding it."""
    return num_mdp_states > EMBED_LIMIT and model_files(scenario) is not None


def save(folder: Path, scenario: Scenario, policy: Policy, num_mdp_states: int) -> str:
    """Write ``folder/policy.json`` (and ``policy_actions.npy`` when by reference); the run
    folder's ``config.toml`` must be written already. Returns how the model is stored
    (``"embedded"`` or ``"by reference"``), what ``report.json`` says."""
    files = model_files(scenario)
    if not by_reference(scenario, num_mdp_states) or files is None:
        policy.save(folder / "policy.json")
        return "embedded"
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(policy.actions, dtype=np.uint32))
    _files.write_bytes(folder / ACTIONS_FILE, buf.getvalue())
    product = policy.product
    head = {
        "format": REF_FORMAT,
        "version": REF_VERSION,
        "scenario": "config.toml",
        "model": {"files": [str(f) for f in files], "sha256": digest(files)},
        "actions": ACTIONS_FILE,
        "product": {"states": product.num_states, "pairs": product.num_pairs},
    }
    _files.write_text(folder / "policy.json", json.dumps(head, indent=2) + "\n")
    return "by reference"


def load(path: str | os.PathLike[str]) -> Policy:
    """Read a policy file of either kind; raises ``PolicyFileError`` naming the file (a
    referenced model that is missing or changed, a missing ``config.toml``, actions that do
    not fit the rebuilt product)."""
    p = Path(path)
    head = _head(p)
    if head is None or head.get("format") != REF_FORMAT:
        return Policy._load_embedded(p)
    version = head.get("version")
    if version != REF_VERSION:
        raise PolicyFileError(f"{p} is not a valid policy file: {REF_FORMAT} version {version!r} "
                              f"is not supported (this build reads version {REF_VERSION})")
    try:
        files = [Path(f) for f in head["model"]["files"]]
        expected = head["model"]["sha256"]
        config = p.parent / head["scenario"]
        actions_file = p.parent / head["actions"]
    except (KeyError, TypeError) as e:
        raise PolicyFileError(f"{p} is not a valid policy file: missing {e}") from None
    for f in files:
        if not f.is_file():
            raise PolicyFileError(f"{p}: the model file {str(f)!r} it references is missing")
    if digest(files) != expected:
        raise PolicyFileError(f"{p}: the model file {str(files[0])!r} changed since the policy "
                              f"was written (SHA-256 differs); train again on the new model")
    scenario = Scenario.from_toml(config)
    product = scenario.product()
    try:
        actions = np.load(actions_file, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise PolicyFileError(f"{actions_file}: cannot read the policy's actions: {e}") from None
    return Policy.from_actions(product, np.ascontiguousarray(actions, dtype=np.uint32),
                               origin=str(p))


def _head(p: Path) -> dict[str, Any] | None:
    """The JSON object of a small policy file (a by-reference one is a few hundred bytes);
    None for a large file, which is an embedded policy (the Rust reader reads it)."""
    try:
        if p.stat().st_size > 1 << 16:
            return None
        value = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return None  # the Rust reader gives the precise error
    return value if isinstance(value, dict) else None
