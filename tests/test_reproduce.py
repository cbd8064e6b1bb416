"""The reproduction machinery on a tiny budget: variants, exact checkpoints, success, report."""

from __future__ import annotations

from pathlib import Path

import pytest

from ldgba_rl import reproduce as R
from ldgba_rl import scenarios
from ldgba_rl.scenario import Scenario


@pytest.mark.parametrize("variant", R.VARIANTS)
def test_variants_build_products_of_the_same_task(variant: str) -> None:
    sc = Scenario.from_toml(scenarios.path("case1"))
    product = R.build(sc, variant, "multi-discount")
    assert product.num_mdp_states == 200
    if variant == "ldba":
        assert product.automaton.num_acceptance_sets == 1
    with pytest.raises(ValueError, match="unknown variant"):
        R.build(sc, "nba", "paper")


def test_curve_checkpoints_and_stable_success() -> None:
    sc = Scenario.from_toml(scenarios.path("case1"))
    ref = R.Reference.of(sc)
    assert ref.p_exact == pytest.approx(1.0) and ref.violation_rate == 0.0
    c = R.run_curve(sc, "e-ldgba", "multi-discount", seed=0, episodes=600, every=200, ref=ref)
    assert c.episodes == [200, 400, 600] and len(c.p_exact) == 3 and len(c.returns) == 600
    last_fail = max((i for i, (p, e, v) in enumerate(zip(c.p_accept, c.p_exact, c.violation_rate))
                     if not ref.success(p, e, v)), default=-1)
    expected = c.episodes[last_fail + 1] if last_fail + 1 < len(c.episodes) else None
    assert c.success_episode == expected


def test_reproduce_cli_writes_the_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ldgba_rl import reproduce_cli
    from ldgba_rl.cli import main

    monkeypatch.setitem(reproduce_cli.QUICK, "seeds", 1)
    monkeypatch.setitem(reproduce_cli.QUICK, "episodes", 200)
    monkeypatch.setitem(reproduce_cli.QUICK, "checkpoints", 2)
    monkeypatch.setitem(reproduce_cli.QUICK, "table1", ())
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--cases", "case4b",
                 "--workers", "2"]) == 0
    text = (tmp_path / "reproduction.md").read_text(encoding="utf-8")
    assert "| case4b | e-ldgba | multi-discount |" in text and "| case4b | ldba | paper |" in text
    assert (tmp_path / "reproduction" / "case4b.png").is_file()
