"""The scenario loader on mangled input: every failure is an ``LdgbaError`` that names the
file (never a KeyError, TypeError or a crash), and what loads also builds or fails cleanly."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ldgba_rl import LdgbaError, Scenario, scenarios

SEEDS = [scenarios.path(n).read_text(encoding="utf-8") for n in ("case1", "case4b", "case3b")]


@st.composite
def mangled(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, max(0, len(text) - 1)))
        j = min(len(text), i + draw(st.integers(0, 40)))
        insert = draw(st.sampled_from(["", "0", "-1", "1e400", "nan", "[", "]", "{", "}", "\"", "=",
                                       "\n", "x = 1\n", "[train]\n", "kind = \"json\"\n", "é"]))
        text = text[:i] + insert + text[j:]
    return text


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mangled())
def test_mangled_scenarios_fail_cleanly(text: str) -> None:
    try:
        sc = Scenario.from_text(text, source="fuzz.toml")
    except LdgbaError as e:
        assert "fuzz.toml" in str(e)
        return
    try:
        sc.product()
    except LdgbaError:
        pass


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=300))
def test_arbitrary_text_fails_cleanly(text: str) -> None:
    try:
        Scenario.from_text(text, source="fuzz.toml")
    except LdgbaError:
        pass
