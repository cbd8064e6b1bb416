"""The benchmark folder (benchmarks/manifest.toml): it parses, every file it names exists, every
pair has a formula and (PRISM pairs) Storm's reference value in [0, 1]; for the smallest
models Storm's value is recomputed and compared, and Storm's DRN export of one model reads back
with the same value."""

from __future__ import annotations

import json
import math
import sys
import tomllib
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
sys.path.insert(0, str(BENCH))

import ltl_syntax  # noqa: E402

TOLERANCE = 1e-6
SMALLEST = 10


def manifest() -> dict[str, Any]:
    with open(BENCH / "manifest.toml", "rb") as fh:
        return tomllib.load(fh)


M = manifest()
MODELS = {m["id"]: m for m in M["model"]}
PRISM_PAIRS = [p for p in M["pair"] if p["kind"] == "prism"]


def test_ids_are_unique() -> None:
    assert len(MODELS) == len(M["model"])
    ids = [p["id"] for p in M["pair"]]
    assert len(ids) == len(set(ids))


def test_sizes() -> None:
    assert len(MODELS) >= 45
    assert len(PRISM_PAIRS) >= 70
    scenarios = [p for p in M["pair"] if p["kind"] == "scenario"]
    assert {p["scenario"] for p in scenarios} == {
        f"examples/{c}.toml" for c in ("case1", "case2", "case3a", "case3b", "case4a", "case4b")}


@pytest.mark.parametrize("model", M["model"], ids=lambda m: m["id"])
def test_model_files_exist(model: dict[str, Any]) -> None:
    assert (BENCH / model["file"]).is_file()
    if "original_file" in model:
        assert (BENCH / model["original_file"]).is_file()
        assert model["added_labels"], "a labelled copy names the labels it adds"
    assert model["source"] and model["source_path"]
    assert isinstance(model["constants"], dict)
    assert 0 < model["states"] <= 200_000


def test_pairs() -> None:
    for pair in M["pair"]:
        assert pair["formula"].strip(), pair["id"]
        ltl_syntax.parse(pair["formula"])
        if pair["kind"] == "scenario":
            assert (ROOT / pair["scenario"]).is_file(), pair["id"]
            continue
        assert pair["kind"] == "prism", pair["id"]
        assert pair["model"] in MODELS, pair["id"]
        value = pair["pmax"]
        assert isinstance(value, float) and not math.isnan(value), pair["id"]
        assert -1e-9 <= value <= 1 + 1e-9, pair["id"]


def test_storm_agrees_with_the_values_the_sources_state() -> None:
    stated = [p for p in PRISM_PAIRS if "source_result" in p]
    assert len(stated) >= 20
    for pair in stated:
        assert abs(float(Fraction(pair["source_result"])) - pair["pmax"]) <= TOLERANCE, pair["id"]


def test_spread_of_values() -> None:
    values = [p["pmax"] for p in PRISM_PAIRS]
    assert any(v > 1 - 1e-9 for v in values)
    assert any(v < 1e-9 for v in values)
    assert any(1e-9 < v < 1 - 1e-9 for v in values)


def test_some_optima_need_memory() -> None:
    reference = json.loads((BENCH / "reference.json").read_text(encoding="utf-8"))
    needs = [k for k, v in reference["pairs"].items() if v.get("needs_memory")]
    assert len(needs) >= 5
    for pid in needs:
        assert reference["pairs"][pid]["md_max"] < reference["pairs"][pid]["pmax"] - TOLERANCE


def test_formula_translation() -> None:
    # Spot's precedence, made explicit for Storm (whose precedence differs).
    assert ltl_syntax.to_storm("GF a & FG !b") == '((G (F "a")) & (F (G (! "b"))))'
    assert ltl_syntax.to_storm("F a U b") == '((F "a") U "b")'
    assert ltl_syntax.to_storm("a U b & c") == '(("a" U "b") & "c")'
    assert ltl_syntax.to_storm("FGp") == '(F (G "p"))'
    assert ltl_syntax.to_storm('"Goal" R x') == '(!((!"Goal") U (!"x")))'
    assert ltl_syntax.aps(ltl_syntax.parse("G(a -> X b) & F c")) == {"a", "b", "c"}


def _smallest() -> list[str]:
    return sorted((m for m in MODELS.values() if not m["id"].startswith("random/")),
                  key=lambda m: (m["states"], m["id"]))[:SMALLEST]


@pytest.mark.parametrize("model", [m["id"] for m in _smallest()])
def test_storm_values_of_the_smallest_models(model: str) -> None:
    pytest.importorskip("stormpy", reason="stormpy (Storm's Python API) is not installed")
    import storm_reference as R

    results = R.compute(M, only={model}, base=BENCH, verbose=False)
    pairs = [p for p in PRISM_PAIRS if p["model"] == model]
    assert pairs
    for pair in pairs:
        got = results["pairs"][pair["id"]]
        assert "error" not in got, got
        assert abs(got["pmax"] - pair["pmax"]) <= TOLERANCE, pair["id"]
    info = results["models"][model]
    assert (info["states"], info["choices"], info["transitions"]) == (
        MODELS[model]["states"], MODELS[model]["choices"], MODELS[model]["transitions"])


def test_export_reads_back(tmp_path: Path) -> None:
    stormpy = pytest.importorskip("stormpy", reason="stormpy (Storm's Python API) is not installed")
    import storm_reference as R

    model = MODELS["mungojerrie/frozenSmall"]
    pair = next(p for p in PRISM_PAIRS if p["model"] == model["id"])
    info = R.export_model(model, tmp_path, base=BENCH)
    back = stormpy.build_model_from_drn(str(info["drn"]))
    assert back.nr_states == model["states"] and back.nr_choices == model["choices"]
    prop = stormpy.parse_properties(R.storm_property(pair["formula"], False))[0]
    result = stormpy.model_checking(back, prop, only_initial_states=True,
                                    environment=R.sound_environment())
    assert abs(result.get_value(back.initial_states[0]) - pair["pmax"]) <= TOLERANCE
    # PRISM explicit files: header counts and one line per transition.
    lines = info["tra"].read_text().splitlines()
    assert lines[0] == "# Transitions (MDP)"
    states, choices, transitions = map(int, lines[1].split())
    assert (states, choices, transitions) == (model["states"], model["choices"],
                                              model["transitions"])
    assert len(lines) == 2 + transitions
    assert info["lab"].read_text().splitlines()[1].startswith('0="init"')


def test_hoa_entries() -> None:
    # Mungojerrie's automata: each file exists, names its source, and its pair is of its model.
    pairs = {p["id"]: p for p in M["pair"]}
    assert len(M["hoa"]) == 124
    for h in M["hoa"]:
        assert (BENCH / h["file"]).is_file(), h
        assert h["source_path"] == "examples/" + Path(h["file"]).name
        assert pairs[h["pair"]]["model"] == h["model"], h
        assert h.get("name", pairs[h["pair"]]["formula"]) == pairs[h["pair"]]["formula"], h


@pytest.mark.parametrize("model", ["mungojerrie/bfm2", "mungojerrie/bfm7", "mungojerrie/knuthYao",
                                   "mungojerrie/strat1", "mungojerrie/headstails"])
def test_check_hoa_agrees_on_small_models(model: str) -> None:
    pytest.importorskip("ldgba_rl")
    import check_hoa

    entries, models, pairs = check_hoa.load()
    results = [check_hoa.check_one(e, models, pairs) for e in entries if e["model"] == model]
    assert results and all(r["status"] == "agree" for r in results), results
