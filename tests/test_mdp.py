"""MDP builders, JSON round trips and the errors of bad models."""

from __future__ import annotations

import json
import pickle

import pytest

from learn_fixtures import CASE1_LEGEND, CASE1_MAP, CORRIDOR_JSON, case1_mdp
from ldgba_rl import MDP, LdgbaError, MdpError, UnknownApError


def test_case1_unicycle_grid() -> None:
    m = case1_mdp()
    assert (m.num_states, m.num_choices) == (200, 1000)
    assert m.aps == ["b1", "b2", "b3", "sply", "obs"]
    assert m.action_names == ["FR", "BK", "TR", "TL", "ST"]
    assert m.state_names[m.initial_state] == "r0c0h0"
    s = m.state_names.index("r2c2h0")
    assert sorted(m.labels(s)) == sorted([([], pytest.approx(0.2)), (["sply"], 0.8)])
    assert m.actions(s) == ["FR", "BK", "TR", "TL", "ST"]
    assert sum(p for _, p in m.successors(s, "TR")) == pytest.approx(1.0)


def test_refine_scales_map_and_start() -> None:
    m = MDP.unicycle_grid(CASE1_MAP, CASE1_LEGEND, (1, 0), refine=3)
    assert m.num_states == 15 * 15 * 8
    assert m.state_names[m.initial_state] == "r3c0h0"


@pytest.mark.parametrize("builder", [MDP.slippery_grid, MDP.csrl_grid])
def test_four_way_grids(builder: object) -> None:
    m = builder(CASE1_MAP, CASE1_LEGEND, (0, 0), 0.8)  # type: ignore[operator]
    assert m.num_states == 25
    assert len(m.action_names) == 5
    assert m.state_names[m.initial_state] == "r0c0"


def test_office_and_region_graph() -> None:
    assert MDP.office().num_states == 12
    closed = MDP.office(["S5", "S10"])
    s5 = closed.state_names.index("S5")
    assert closed.actions(s5) == ["stay"]
    g = MDP.region_graph({"A": {"a": 1.0}, "B": {}}, [("A", "B")], "B", success=1.0)
    assert g.state_names == ["A", "B"] and g.initial_state == 1
    assert g.successors(0, "go_B") == [(1, 1.0)]


def test_json_round_trip_and_pickle() -> None:
    m = MDP.from_json(CORRIDOR_JSON)
    assert (m.num_states, m.aps, m.state_names) == (3, ["a", "b", "obs"], ["left", "middle", "right"])
    again = MDP.from_json(m.to_json())
    assert again.to_json() == m.to_json()
    assert json.loads(m.to_json())["num_states"] == 3
    assert pickle.loads(pickle.dumps(m)).to_json() == m.to_json()
    grid = case1_mdp()
    assert MDP.from_json(grid.to_json()).to_json() == grid.to_json()


def test_repr() -> None:
    assert repr(MDP.from_json(CORRIDOR_JSON)).startswith("<MDP: 3 states")


# --- bad input ------------------------------------------------------------------------------


def test_invalid_transition_probability_names_state_and_action() -> None:
    text = CORRIDOR_JSON.replace('[0, "right", 1, 0.9]', '[0, "right", 1, 1.5]')
    with pytest.raises(MdpError, match=r"probability 1\.5 in state 'left', action 'right'"):
        MDP.from_json(text)


def test_distribution_not_summing_to_one() -> None:
    text = CORRIDOR_JSON.replace('[1, [], 0.8]', '[1, [], 0.5]')
    with pytest.raises(MdpError, match="label distribution of state 'middle' sum to 0.7"):
        MDP.from_json(text)


def test_invalid_legend_probability_names_symbol_and_ap() -> None:
    with pytest.raises(MdpError, match=r"probability 1\.2 of AP 'obs' in 'X'"):
        MDP.unicycle_grid(CASE1_MAP, {**CASE1_LEGEND, "X": {"obs": 1.2}}, (0, 0))


def test_malformed_json_has_line_and_column() -> None:
    with pytest.raises(MdpError) as info:
        MDP.from_json('{"aps": [],\n "num_states": }')
    assert (info.value.line, info.value.column) == (2, 16)
    assert "line 2" in str(info.value)


def test_json_schema_errors() -> None:
    with pytest.raises(MdpError, match="unknown field"):
        MDP.from_json('{"aps": [], "num_states": 1, "transitions": [], "colour": 1}')
    with pytest.raises(MdpError, match="state 's0' has no actions"):
        MDP.from_json('{"aps": [], "num_states": 1, "transitions": []}')


def test_unknown_ap_in_json_labels() -> None:
    text = CORRIDOR_JSON.replace('[2, ["b"], 1]', '[2, ["c"], 1]')
    with pytest.raises(UnknownApError) as info:
        MDP.from_json(text)
    assert info.value.ap == "c" and info.value.aps == ["a", "b", "obs"]


def test_map_errors_have_row_and_column() -> None:
    with pytest.raises(MdpError) as info:
        MDP.unicycle_grid(". .\n. Q", {}, (0, 0))
    assert (info.value.row, info.value.column) == (1, 1)
    assert "symbol 'Q' is not in the legend" in str(info.value)


@pytest.mark.parametrize(
    ("start", "match"),
    [((9, 0), "outside the 5×5 map"), ((0, 0, 8), "heading"), ((-1, 0), "start row")],
)
def test_bad_start(start: tuple[int, ...], match: str) -> None:
    with pytest.raises(MdpError, match=match):
        MDP.unicycle_grid(CASE1_MAP, CASE1_LEGEND, start)


def test_bad_parameters() -> None:
    with pytest.raises(MdpError, match="slip probability p = 1.5"):
        MDP.slippery_grid(CASE1_MAP, CASE1_LEGEND, (0, 0), 1.5)
    with pytest.raises(MdpError, match="refine must be at least 1"):
        MDP.unicycle_grid(CASE1_MAP, CASE1_LEGEND, (0, 0), refine=0)
    with pytest.raises(MdpError, match="'S4' is not a room"):
        MDP.office(["S4"])
    with pytest.raises(MdpError, match="edge end 'Z'"):
        MDP.region_graph({"A": {}}, [("A", "Z")], "A")
    with pytest.raises(TypeError, match="legend"):
        MDP.unicycle_grid(CASE1_MAP, ["B1"], (0, 0))  # type: ignore[arg-type]
    with pytest.raises(MdpError, match="not enabled"):
        case1_mdp().successors(0, "JUMP")
    with pytest.raises(IndexError):
        case1_mdp().labels(200)


def test_errors_are_ldgba_errors() -> None:
    assert issubclass(MdpError, LdgbaError)
