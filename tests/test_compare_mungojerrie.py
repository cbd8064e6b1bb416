"""benches/compare_mungojerrie.py in its quick mode, on the smallest model only.

Runs only where a Mungojerrie binary is at hand ($MUNGOJERRIE, or the one the script built
into its default build folder): building it takes minutes and needs Debian packages that CI
does not install.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "benches" / "compare_mungojerrie.py"


def _binary() -> Path | None:
    """The binary the script would use without building one, if there is one."""
    given = os.environ.get("MUNGOJERRIE")
    if given:
        return Path(given) if Path(given).is_file() else None
    built = Path(tempfile.gettempdir()) / "ldgba-mungojerrie" / "build" / "mungojerrie"
    return built if built.is_file() else None


def test_help_names_the_budgets() -> None:
    out = subprocess.run([sys.executable, str(SCRIPT), "--help"], capture_output=True,
                         text=True, check=True).stdout
    assert "--quick" in out and "frozenLarge.prism" in out and "durable.prism" in out


@pytest.mark.skipif(_binary() is None, reason="no Mungojerrie binary: set MUNGOJERRIE or run "
                    "benches/compare_mungojerrie.py once to build it")
def test_quick_mode_on_the_frozen_lake(tmp_path: Path) -> None:
    pytest.importorskip("stormpy")
    binary = _binary()
    out = tmp_path / "mj.json"
    subprocess.run([sys.executable, str(SCRIPT), "--quick", "--sizes", "small",
                    "--mungojerrie", str(binary), "--json", str(out)],
                   capture_output=True, text=True, check=True)
    data = json.loads(out.read_text())
    (row,) = data["rows"]
    assert row["model"] == "frozenLarge.prism" and row["model_states"] == 64
    (mj,), (ours,) = row["mungojerrie"], row["ours"]
    # Both products end an episode in the automaton's trap (ours: the standard product's sink).
    assert row["mode"] == "standard"
    for side in (mj, ours):
        assert 0 < side["steps"] <= row["episodes"] * row["horizon"]
        assert side["seconds"] > 0 and side["peak_rss_mb"] > 1
        assert 0.0 <= side["p"] <= 1.0
    assert ours["max_p_phi"] == pytest.approx(1.0)
