"""Agreement with Storm on the public PRISM pairs of ``benchmarks/manifest.toml`` (issue 13).

For every pair, ``max Pr(φ)`` as ``ldgba-rl check MODEL FORMULA --const ...`` computes it
must equal Storm's sound ``Pmax=? [φ]`` (the manifest's ``pmax``) within 1e-6, reading the
model three ways: the ``.prism``/``.nm`` file, the DRN file Storm writes of it, and the PRISM
explicit files of Storm's built model.  The default run takes the models of at most
:data:`SMALL` states (about a hundred models, a few seconds); ``pytest -m slow`` runs every
pair (``benchmarks/check_suite.py`` prints the same comparison as a table).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("stormpy", reason="stormpy (Storm's Python API) is not installed: "
                    "pip install 'ldgba-rl[prism]'")

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
sys.path.insert(0, str(BENCH))

import check_suite as S  # noqa: E402

SMALL = 50
"""Largest model (states) of the default run."""

MANIFEST = S.R.load_manifest()
MODELS = S.R.models_by_id(MANIFEST)
PAIRS = S.prism_pairs(MANIFEST)
PUBLIC = [m for m in PAIRS if not m.startswith("random/")]
SMALL_MODELS = [m for m in PAIRS if MODELS[m]["states"] <= SMALL]
LARGE_MODELS = [m for m in PAIRS if MODELS[m]["states"] > SMALL]


def _assert_agrees(model_id: str, exports: Path) -> None:
    outcomes = S.run_model(MODELS[model_id], PAIRS[model_id], S.ROUTES, exports, BENCH)
    assert len(outcomes) == 3 * len(PAIRS[model_id])
    bad = [f"{o.pair} ({o.route}): Storm {o.storm!r}, ours {o.error or repr(o.ours)}"
           for o in outcomes if not o.ok]
    assert not bad, "\n".join(bad)
    for o in outcomes:
        if o.expected is not None:  # only a DRN file may lack a label, and then says so
            assert o.route == "drn" and o.error and "UnknownApError" in o.error, o


def test_the_default_run_covers_at_least_40_public_models() -> None:
    public_small = [m for m in SMALL_MODELS if m in PUBLIC]
    assert len(public_small) >= 40
    assert sum(len(PAIRS[m]) for m in SMALL_MODELS) >= 100


@pytest.mark.parametrize("model_id", SMALL_MODELS)
def test_agrees_with_storm(model_id: str, tmp_path: Path) -> None:
    _assert_agrees(model_id, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("model_id", LARGE_MODELS)
def test_agrees_with_storm_on_the_larger_models(model_id: str, tmp_path: Path) -> None:
    _assert_agrees(model_id, tmp_path)


def test_a_label_that_holds_nowhere_is_missing_from_storms_drn(tmp_path: Path) -> None:
    # The one way the DRN route can fail: Storm's DRN export lists the labels of states only.
    model = MODELS["mungojerrie/formulae"]
    outcomes = S.run_model(model, PAIRS[model["id"]], ["drn", "prism", "explicit"], tmp_path,
                           BENCH)
    by_route = {o.route: o for o in outcomes}
    assert by_route["drn"].expected and "'q'" in by_route["drn"].expected
    assert by_route["prism"].ok and by_route["explicit"].ok
    assert by_route["prism"].expected is None and by_route["explicit"].expected is None


@pytest.mark.parametrize("route", S.ROUTES)
def test_the_check_command_with_constants(route: str, tmp_path: Path,
                                          cli: Callable[..., Any]) -> None:
    # The command line itself, on a model with a constant (K) given on the command line.
    model = MODELS["prism/coin2"]
    path = S.model_file(model, route, tmp_path, BENCH)
    consts = [a for k, v in model["constants"].items() for a in ("--const", f"{k}={v}")]
    for pair in PAIRS[model["id"]]:
        args = ["check", str(path), pair["formula"], *(consts if route == "prism" else [])]
        r = cli(*args)
        assert r.returncode == 0, r.stderr
        got = json.loads(r.stdout)["max_p_phi"]
        assert abs(got - pair["pmax"]) <= S.TOLERANCE, (pair["id"], got, pair["pmax"])


def test_the_check_command_needs_the_constant(tmp_path: Path, cli: Callable[..., Any]) -> None:
    r = cli("check", str(BENCH / MODELS["prism/coin2"]["file"]), "F \"finished\"")
    assert r.returncode == 2
    assert "undefined constant K" in r.stderr and len(r.stderr.strip().splitlines()) == 1
