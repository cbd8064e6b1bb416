"""Scenario files: the shipped ones, overrides, writing back, and errors naming the key."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ldgba_rl import (
    MdpError,
    ParseError,
    Scenario,
    ScenarioError,
    TrainError,
    UnknownApError,
    scenarios,
)
from ldgba_rl.scenario import MDP_KINDS

SHIPPED = ["case1", "case2", "case3a", "case3a_hard", "case3b", "case3b_hard", "case4a", "case4b",
           "table1_15", "table1_25", "table1_40"]
REPO = Path(__file__).resolve().parent.parent


def test_every_case_of_spec_9_ships() -> None:
    assert scenarios.names() == sorted(SHIPPED)
    with pytest.raises(FileNotFoundError, match="case1"):
        scenarios.path("case9")


def test_examples_links_to_the_shipped_scenarios() -> None:
    examples = REPO / "examples"
    if not examples.exists():
        pytest.skip("not run from a source checkout")
    assert examples.is_symlink()
    assert os.readlink(examples) == "python/ldgba_rl/scenarios"
    assert (examples / "case1.toml").read_text() == scenarios.path("case1").read_text()


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_build(name: str) -> None:
    sc = Scenario.from_toml(scenarios.path(name))
    assert sc.name == name
    t = sc.train_params
    # Table I's refined grids use β = 3: at β = 1 Q-learning settles on faking bases there
    # (docs/reproduction.md); the exact optimum satisfies φ1 at either β.
    beta = 3.0 if name.startswith("table1") else 1.0
    assert (t["reward"], t["beta"], t["gamma"], t["gamma_b"]) == ("multi-discount", beta, 0.999, 0.9)
    assert t["exploration"] == {"kind": "linear", "start": 1.0, "end": 0.05, "fraction": 0.5}
    assert t["learning_rate"] == {"kind": "polynomial", "omega": 0.5}
    assert t["zero_cost_exploration"] == 0.5
    assert sc.paper["horizon"] == t["horizon"]
    product = sc.product()
    assert product.num_states > 0
    assert sc.product(reward="paper").beta == sc.paper["beta"]
    assert Scenario.from_text(sc.to_toml(), name=name) == Scenario.from_text(
        sc.to_toml(), name=name)


def test_paper_parameters_of_spec_9() -> None:
    expected = {"case1": (100, 8.0), "case2": (1000, 5.0), "case3a": (1000, 5.0),
                "case3b": (1000, 5.0), "case4a": (150, 4.0), "case4b": (150, 4.0)}
    for name, (tau, beta) in expected.items():
        sc = Scenario.from_toml(scenarios.path(name))
        assert (sc.train_params["horizon"], sc.paper["beta"]) == (tau, beta), name


def test_case_layouts() -> None:
    m = Scenario.from_toml(scenarios.path("case1")).mdp()
    def cell_aps(mdp, r, c):  # type: ignore[no-untyped-def]
        s = mdp.state_names.index(f"r{r}c{c}h0")
        return {ap: p for names, p in mdp.labels(s) for ap in names}
    assert cell_aps(m, 4, 0) == {"b1": 1.0} and cell_aps(m, 4, 4) == {"b2": 1.0}
    assert cell_aps(m, 0, 4) == {"b3": 1.0} and cell_aps(m, 2, 2) == {"sply": 0.8}
    assert cell_aps(m, 1, 1) == {"obs": 1.0} and cell_aps(m, 3, 3) == pytest.approx({"obs": 0.1})
    for name, p in (("case3a", 0.1), ("case3b", 0.9)):
        m3 = Scenario.from_toml(scenarios.path(name)).mdp()
        for r, c in ((3, 3), (3, 4), (4, 3)):
            assert cell_aps(m3, r, c) == pytest.approx({"obs": p})
    office = Scenario.from_toml(scenarios.path("case4b")).mdp()
    assert office.actions(office.state_names.index("S10")) == ["stay"]
    big = Scenario.from_toml(scenarios.path("table1_40")).mdp()
    assert big.num_states == 40 * 40 * 8


def test_overrides_round_trip_through_toml() -> None:
    sc = Scenario.from_toml(scenarios.path("case1"))
    paper = sc.with_overrides(episodes=7, seed=3, reward="paper", beta=20.0)
    back = Scenario.from_text(paper.to_toml(), name="x")
    assert back.train_params["episodes"] == 7 and back.train_params["seed"] == 3
    assert back.product_params() == paper.product_params()
    assert back.product_params()["beta"] == 20.0 and back.product_params()["reward"] == "paper"
    md = sc.with_overrides(beta=0.5)
    assert Scenario.from_text(md.to_toml()).product_params()["beta"] == 0.5
    assert sc.train_params["episodes"] == 300000  # unchanged


def test_scenario_train_small() -> None:
    sc = Scenario.from_toml(scenarios.path("case4a"))
    r = sc.train(episodes=20, seed=1, progress=False)
    assert r.episodes == 20 and r.config["horizon"] == 150 and r.config["seed"] == 1


GOOD = """
formula = "GF a & G !obs"
[mdp]
kind = "slippery"
map = '''
A . .
. O .
'''
start = [0, 2]
p = 0.1
[mdp.legend]
A = { a = 1.0 }
O = { obs = 0.5 }
[train]
episodes = 10
horizon = 20
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_minimal_file_gets_defaults(tmp_path: Path) -> None:
    sc = Scenario.from_toml(write(tmp_path, GOOD))
    assert sc.name == "s" and sc.train_params["seed"] == 0 and sc.paper == {}
    assert sc.mdp().num_states == 6
    assert sc.product(reward="paper").beta == 1.0  # no [paper]: the [train] β


def test_malformed_toml_names_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD.replace("horizon = 20", "horizon = = 20"))
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(path)
    assert info.value.line == 16
    assert "invalid TOML" in str(info.value) and str(info.value).startswith(f"{path}:16:")


@pytest.mark.parametrize(
    ("old", "new", "key", "line", "match"),
    [
        ("horizon = 20", "horizon = -20", "train.horizon", 16, "train.horizon must be an integer >= 1"),
        ("horizon = 20", "horizon = 20\nepisods = 5", "train.episods", 17, "unknown key 'episods'"),
        ('kind = "slippery"', 'kind = "maze"', "mdp.kind", 4, "mdp.kind must be one of"),
        ("p = 0.1", "p = 1.1", "mdp.p", 10, r"mdp.p must be a number in \[0, 1\]"),
        ("start = [0, 2]", 'start = "top"', "mdp.start", 9, "mdp.start must be"),
        ("horizon = 20", 'horizon = 20\nbeta = -1', "train.beta", 17, "train.beta must be a finite number >= 0"),
        ("horizon = 20", 'horizon = 20\ngamma = 1.0', "train.gamma", 17, r"train.gamma must be a number in \(0, 1\)"),
        ("horizon = 20", 'horizon = 20\nexploration = { kind = "lin" }', "train.exploration", 17,
         "unknown kind 'lin'"),
        ("horizon = 20", 'horizon = 20\nreward = "bonus"', "train.reward", 17, "train.reward must be one of"),
    ],
)
def test_bad_values_name_key_and_line(
    tmp_path: Path, old: str, new: str, key: str, line: int, match: str
) -> None:
    assert old in GOOD
    with pytest.raises(ScenarioError, match=match) as info:
        Scenario.from_toml(write(tmp_path, GOOD.replace(old, new)))
    assert (info.value.key, info.value.line) == (key, line)


def test_missing_parts(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="missing the key 'formula'"):
        Scenario.from_toml(write(tmp_path, GOOD.replace('formula = "GF a & G !obs"', "")))
    with pytest.raises(ScenarioError, match="needs the key 'p'"):
        Scenario.from_toml(write(tmp_path, GOOD.replace("p = 0.1", "")))
    with pytest.raises(ScenarioError, match="cannot read"):
        Scenario.from_toml(tmp_path / "nope.toml")


def test_errors_when_building_name_the_scenario(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD.replace('formula = "GF a & G !obs"', 'formula = "GF c"'))
    with pytest.raises(UnknownApError, match="'c'") as info:
        Scenario.from_toml(path).product()
    assert str(info.value).startswith(str(path)) and info.value.ap == "c"
    with pytest.raises(ParseError):
        Scenario.from_toml(write(tmp_path, GOOD.replace("GF a & G !obs", "GF (a"))).automaton()
    with pytest.raises(MdpError, match=r"\[mdp\].*not in the legend"):
        Scenario.from_toml(write(tmp_path, GOOD.replace("A . .", "A . Z"))).mdp()
    with pytest.raises(TrainError):
        Scenario.from_toml(write(tmp_path, GOOD)).product(reward="bonus")


def test_json_model_is_inlined(tmp_path: Path) -> None:
    (tmp_path / "m.json").write_text(
        '{"aps": ["a"], "num_states": 1, "transitions": [[0, "stay", 0, 1]], '
        '"labels": [[0, ["a"], 1]]}', encoding="utf-8")
    text = 'formula = "GF a"\n[mdp]\nkind = "json"\nfile = "m.json"\n[train]\nepisodes = 1\nhorizon = 1\n'
    sc = Scenario.from_toml(write(tmp_path, text))
    assert "file" not in sc.mdp_spec and sc.mdp().aps == ["a"]
    assert Scenario.from_text(sc.to_toml()).mdp().to_json() == sc.mdp().to_json()
    with pytest.raises(ScenarioError, match="cannot read mdp.file"):
        Scenario.from_toml(write(tmp_path, text.replace("m.json", "gone.json")))


def test_region_graph_and_office_kinds(tmp_path: Path) -> None:
    text = ('formula = "GF a"\n[mdp]\nkind = "region_graph"\nedges = [["A", "B"]]\nstart = "A"\n'
            '[mdp.regions]\nA = { a = 1.0 }\nB = {}\n[train]\nepisodes = 1\nhorizon = 1\n')
    sc = Scenario.from_toml(write(tmp_path, text))
    assert sc.mdp().state_names == ["A", "B"]
    assert Scenario.from_text(sc.to_toml()).mdp().to_json() == sc.mdp().to_json()
    assert "office" in MDP_KINDS
