"""The documentation stays true: the API reference is current, and the Python and JSON
examples of the README and docs/ run."""

from __future__ import annotations

import json
import os
import re
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", ROOT / "docs" / "README.md", ROOT / "docs" / "formats.md"]


def _blocks(path: Path, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", path.read_text(encoding="utf-8"), re.S)


def test_api_reference_is_current() -> None:
    script = ROOT / "scripts" / "api_reference.py"
    namespace = runpy.run_path(str(script))
    committed = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    assert namespace["reference"]() == committed, "run: python scripts/api_reference.py"


@pytest.mark.parametrize(
    ("path", "index"),
    [(p, i) for p in DOCS for i in range(len(_blocks(p, "python")))],
    ids=lambda v: v.name if isinstance(v, Path) else str(v),
)
def test_python_examples_run(path: Path, index: int, tmp_path: Path) -> None:
    code = _blocks(path, "python")[index]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{path.name} example {index}:\n{code}\n{proc.stderr}"


def test_json_examples_are_valid_mdps() -> None:
    import ldgba_rl as L

    blocks = _blocks(ROOT / "docs" / "formats.md", "json")
    assert blocks
    for text in blocks:
        mdp = L.MDP.from_json(text)
        assert json.loads(mdp.to_json())["num_states"] == json.loads(text)["num_states"]
