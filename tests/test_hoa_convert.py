"""HOA files of any acceptance: reading (v1.1, streams) and conversion to an LDGBA."""

from __future__ import annotations

import itertools
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

from ldgba_rl import Automaton, HoaError, StateLimitError

RunCli = Callable[..., subprocess.CompletedProcess[str]]

# FG a as a deterministic parity automaton (v1.1 header items).
DPA = """HOA: v1.1
States: 1
Start: 0
AP: 1 "a"
acc-name: parity min odd 2
Acceptance: 2 Fin(0) & Inf(1)
properties: trans-labels explicit-labels !complete
--BODY--
State: 0
[0] 0 {1}
[!0] 0 {0}
--END--
"""

# GF a as a nondeterministic Büchi automaton that is not limit-deterministic.
NBA = """HOA: v1
States: 2
Start: 0
AP: 1 "a"
Acceptance: 1 Inf(0)
--BODY--
State: 0
[t] 0
[t] 1
State: 1
[0] 0 {0}
[t] 1
--END--
"""

LETTERS: list[list[str]] = [[], ["a"]]


def words() -> list[tuple[list[list[str]], list[list[str]]]]:
    """Every lasso with a prefix of at most 2 and a loop of 1–2 letters over {a}."""
    out = []
    for n in range(3):
        for m in (1, 2):
            for p in itertools.product(LETTERS, repeat=n):
                for c in itertools.product(LETTERS, repeat=m):
                    out.append((list(p), list(c)))
    return out


@pytest.mark.parametrize("text", [DPA, NBA])
def test_conversion_keeps_the_language(text: str) -> None:
    aut = Automaton.from_hoa(text)
    conv = aut.to_ldgba()
    assert conv.is_limit_deterministic()
    assert conv.is_product_ready()
    assert len(conv.initial_states) == 1
    for prefix, loop in words():
        assert aut.accepts(prefix, loop) == conv.accepts(prefix, loop), (prefix, loop)


def test_product_ready_input_is_kept() -> None:
    aut = Automaton.from_ltl("GF a & GF b")
    assert aut.is_product_ready()
    assert aut.to_ldgba().to_hoa() == aut.to_hoa()
    assert not Automaton.from_hoa(NBA).is_product_ready()


def test_state_limit() -> None:
    with pytest.raises(StateLimitError):
        Automaton.from_hoa(DPA).to_ldgba(max_states=1)
    with pytest.raises(ValueError, match="max_states"):
        Automaton.from_hoa(DPA).to_ldgba(max_states=0)


def test_streams_need_an_index() -> None:
    text = DPA + NBA + DPA
    assert Automaton.hoa_count(text) == 3
    with pytest.raises(HoaError, match="holds 3 automata"):
        Automaton.from_hoa(text)
    assert Automaton.from_hoa(text, index=1).num_states == 2
    with pytest.raises(HoaError, match="index 3 out of range"):
        Automaton.from_hoa(text, index=3)
    with pytest.raises(ValueError, match="index"):
        Automaton.from_hoa(text, index=-1)


def test_ap_named_epsilon_round_trips() -> None:
    aut = Automaton.from_ltl("GF epsilon")
    back = Automaton.from_hoa(aut.to_hoa(epsilon="fold"))
    assert back.aps == ["epsilon"]
    for prefix, loop in [([], [["epsilon"]]), ([], [[]]), ([["epsilon"]], [[], ["epsilon"]])]:
        assert back.accepts(prefix, loop) == aut.accepts(prefix, loop)


def test_cli_translate_hoa(cli: RunCli, tmp_path: Path) -> None:
    (tmp_path / "three.hoa").write_text(DPA + NBA + DPA, encoding="utf-8")
    proc = cli("translate", "--hoa", "three.hoa", "--index", "1")
    assert proc.returncode == 0, proc.stderr
    conv = Automaton.from_hoa(proc.stdout)
    assert conv.is_limit_deterministic()
    assert "semi-deterministic" in proc.stdout
    proc = cli("translate", "--hoa", "three.hoa")
    assert proc.returncode == 2
    assert "holds 3 automata" in proc.stderr
    proc = cli("translate", "--hoa", "-", "--format", "summary", stdin=DPA)
    assert proc.returncode == 0, proc.stderr
    assert '"acceptance_sets": 1' in proc.stdout
    proc = cli("translate", "GF a", "--index", "0")
    assert proc.returncode == 2
    assert "--index needs --hoa" in proc.stderr
    proc = cli("translate", "GF a", "--hoa", "three.hoa")
    assert proc.returncode == 2
