"""One parameter table: the core's definitions are what the docs, the stubs, the scenario
reader, the keywords and pickling see."""

from __future__ import annotations

import ast
import pickle
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
from learn_fixtures import PHI1, case1_mdp, corridor_product

import ldgba_rl as L
from ldgba_rl import scenario as S

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib

DOCS = Path(__file__).resolve().parents[1] / "docs" / "learning.md"
SPECS = {s["name"]: s for s in L.param_specs()}


def _docs_rows() -> dict[str, list[str]]:
    text = DOCS.read_text(encoding="utf-8")
    section = text.split("## Parameters", 1)[1].split("\n## ", 1)[0]
    rows = [r for r in section.splitlines() if r.startswith("| `")]
    out = {}
    for r in rows:
        cells = [c.strip() for c in r.strip("|").split("|")]
        out[cells[0].strip("`")] = cells[1:]
    return out


def _literal(cell: str) -> Any:
    text = cell.strip("`")
    return None if text == "unset" else tomllib.loads(f"v = {text}")["v"]


def test_docs_table_is_the_core_table() -> None:
    rows = _docs_rows()
    assert list(rows) == list(SPECS)
    for name, (group, default, allowed, doc) in rows.items():
        spec = SPECS[name]
        assert (group, allowed, doc) == (spec["group"], spec["range"], spec["doc"]), name
        assert _literal(default) == spec["default"], name


def _stub_typed_dict(name: str) -> list[str]:
    text = resources.files("ldgba_rl").joinpath("_ldgba.pyi").read_text(encoding="utf-8")
    for node in ast.parse(text).body:
        if isinstance(node, ast.ClassDef) and node.name == name:
            return [n.target.id for n in node.body
                    if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)]
    raise AssertionError(f"{name} missing from the stub")


@pytest.mark.parametrize(("typed_dict", "group"), [("_TrainParams", "train"),
                                                   ("_ProductParams", "product")])
def test_stub_keywords_are_the_core_table(typed_dict: str, group: str) -> None:
    assert _stub_typed_dict(typed_dict) == [n for n, s in SPECS.items() if s["group"] == group]


def test_scenario_keys_and_defaults_are_the_core_table() -> None:
    assert set(S.TRAIN_KEYS) | set(S.PRODUCT_KEYS) == set(SPECS)
    text = "formula = 'GF a'\n[mdp]\nkind = 'office'\n[train]\nepisodes = 7\nhorizon = 9\n"
    sc = S.Scenario.from_text(text)
    expected = {n: s["default"] for n, s in SPECS.items() if s["default"] is not None}
    assert sc.train_params == {**expected, "episodes": 7, "horizon": 9}
    assert L.defaults() == {n: s["default"] for n, s in SPECS.items()}


def test_trainer_config_is_the_train_group_with_defaults() -> None:
    trainer = L.Trainer(corridor_product(), episodes=3, horizon=4)
    train_defaults = {n: s["default"] for n, s in SPECS.items() if s["group"] == "train"}
    assert trainer.config == {**train_defaults, "episodes": 3, "horizon": 4}
    assert corridor_product().params == {
        n: s["default"] for n, s in SPECS.items() if s["group"] == "product"
    }


@pytest.mark.parametrize(
    ("table", "key", "match"),
    [
        ({"beta": -1.0}, "beta", "beta must be a finite number >= 0, got -1.0"),
        ({"episods": 3}, "episods", "unknown key 'episods'"),
        ({"mode": "fancy"}, "mode", "one of 'relaxed', 'standard', 'plain', 'rabin'"),
        ({"exploration": {"kind": "linear", "start": 1, "end": 0, "fraction": 2}},
         "exploration", r"'fraction' must be in \(0, 1\], got 2"),
        ({"horizon": 2**40}, "horizon", "horizon: invalid value"),
    ],
)
def test_bad_values_name_their_key(table: dict[str, Any], key: str, match: str) -> None:
    with pytest.raises(L.TrainError, match=match) as info:
        L.check_params(table)
    assert info.value.key == key  # type: ignore[attr-defined]


def test_groups_keep_their_keywords_apart() -> None:
    with pytest.raises(L.TrainError, match="'beta' is a product parameter"):
        L.Trainer(corridor_product(), episodes=3, horizon=4, beta=2.0)  # type: ignore[call-arg]
    with pytest.raises(L.TrainError, match="'episodes' is a training parameter"):
        corridor_product(episodes=3)
    with pytest.raises(TypeError, match="'horizon'"):
        L.Trainer(corridor_product(), episodes=3)  # type: ignore[call-arg]


def _products() -> dict[str, L.RelaxedProduct]:
    aut = L.Automaton.from_ltl(PHI1)
    mdp = case1_mdp()
    return {
        "relaxed": L.RelaxedProduct(mdp, aut, beta=2.5, gamma=0.99),
        "standard": L.RelaxedProduct(mdp, aut, mode="standard"),
        "plain": L.RelaxedProduct(mdp, aut, mode="plain", reward="paper"),
        "rabin": L.RelaxedProduct(mdp, aut.to_dra(), mode="rabin", reward="multi-discount"),
        "hard": L.RelaxedProduct(mdp, soft=L.Automaton.from_ltl("GF b1 & GF b2"),
                                 hard="G !obs", hard_penalty=7.0),
        "max_pairs": L.RelaxedProduct(mdp, aut, max_pairs=10**6),
    }


@pytest.mark.parametrize("kind", list(_products()))
def test_every_product_kind_pickles_to_an_equal_product(kind: str) -> None:
    product = _products()[kind]
    back = pickle.loads(pickle.dumps(product))
    assert back == product and back is not product
    assert back.params == product.params and back.num_pairs == product.num_pairs
    assert L.RelaxedProduct.from_json(product.to_json()) == product
    others = [p for k, p in _products().items() if k != kind]
    assert all(p != product for p in others)


def test_q_init_starts_every_entry_there_and_learning_moves_it() -> None:
    product = corridor_product()
    fresh = L.Trainer(product, episodes=50, horizon=20, q_init=5.0)
    assert (fresh.q == 5.0).all() and fresh.config["q_init"] == 5.0
    result = L.train(product, episodes=50, horizon=20, q_init=5.0, progress=False)
    assert (result.q < 5.0).any()
    same = L.train(product, episodes=50, horizon=20, q_init=5.0, progress=False)
    assert (same.q == result.q).all()
    assert (L.train(product, episodes=50, horizon=20, progress=False).q != result.q).any()
