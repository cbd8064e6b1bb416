"""RelaxedProduct: sizes, numbering, modes, and the errors of bad tasks and parameters."""

from __future__ import annotations

import pytest

from learn_fixtures import PHI1, case1_mdp, corridor_product
from ldgba_rl import Automaton, ProductError, RelaxedProduct, TrainError, UnknownApError


@pytest.fixture(scope="module")
def case1() -> RelaxedProduct:
    return RelaxedProduct(case1_mdp(), Automaton.from_ltl(PHI1))


def test_case1_sizes(case1: RelaxedProduct) -> None:
    # 200 MDP states, of which 8 (supply) + 8 (obs 0.1) have two labels; 1 automaton state;
    # 3 acceptance sets give 7 non-empty frontiers.
    assert case1.num_mdp_states == 200
    assert case1.num_automaton_states == 1
    assert case1.num_acceptance_sets == 3
    assert case1.num_states == (200 + 16) * 1 * 7
    assert case1.num_pairs > case1.num_states
    assert (case1.mode, case1.reward, case1.beta, case1.gamma, case1.gamma_b, case1.r_acc) == (
        "relaxed", "lexicographic", 1.0, 0.999, 0.9, 10.0)
    assert case1.mdp.num_states == 200
    assert case1.automaton.num_acceptance_sets == 3


def test_plain_mode_has_no_frontier() -> None:
    p = corridor_product(mode="plain", reward="multi-discount")
    assert p.num_states == 4 * p.num_automaton_states
    # The lexicographic reward counts frontier rounds: refused without a frontier.
    with pytest.raises(TrainError, match="counts frontier rounds"):
        corridor_product(mode="plain")
    assert corridor_product(mode="standard").num_states == corridor_product().num_states


def test_decode_encode_round_trip(case1: RelaxedProduct) -> None:
    for x in range(0, case1.num_states, 37):
        assert case1.encode(*case1.decode(x)) == x
    s, label, q, frontier = case1.decode(0)
    assert 0 <= frontier < 8 and q == 0
    with pytest.raises(IndexError):
        case1.encode(0, 0, 0, 0)
    with pytest.raises(IndexError):
        case1.decode(case1.num_states)


def test_rows_and_actions(case1: RelaxedProduct) -> None:
    off, n = case1.row(0)
    assert off == 0 and n > 0
    kind, action, _, cost = case1.action_info(0, 0)
    assert kind == "move" and action in case1.mdp.action_names and cost >= 0
    with pytest.raises(IndexError):
        case1.action_info(0, n)


def test_label_names() -> None:
    p = corridor_product()
    assert p.label_names(0, 0) == ["a"]
    assert sorted(map(tuple, [p.label_names(1, 0), p.label_names(1, 1)])) == [(), ("obs",)]


def test_unknown_ap_lists_the_mdp_aps() -> None:
    with pytest.raises(UnknownApError) as info:
        RelaxedProduct(case1_mdp(), Automaton.from_ltl("GF b1 & GF base4"))
    err = info.value
    assert err.ap == "base4"
    assert err.aps == ["b1", "b2", "b3", "sply", "obs"]
    assert "'base4'" in str(err) and "'sply'" in str(err)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"beta": -1.0}, "beta must be a finite number >= 0, got -1"),
        ({"beta": float("nan")}, "beta"),
        ({"gamma": 1.0}, r"gamma must be a number in \(0, 1\), got 1"),
        ({"gamma": 0.0}, "gamma"),
        ({"gamma_b": 1.5}, "gamma_b"),
        ({"r_acc": float("inf")}, "r_acc"),
    ],
)
def test_bad_reward_parameters_raise_train_error(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(TrainError, match=match):
        corridor_product(**kwargs)


def test_bad_mode_names() -> None:
    # Mode and reward names are parameters of the one table: TrainError names the key.
    with pytest.raises(TrainError, match="relaxed.*standard.*plain"):
        corridor_product(mode="fancy")
    with pytest.raises(TrainError, match="multi-discount.*paper"):
        corridor_product(reward="bonus")


def test_too_large_product() -> None:
    with pytest.raises(ProductError, match="too large"):
        RelaxedProduct(case1_mdp(), Automaton.from_ltl(PHI1), max_pairs=100)


def test_buchi_automaton_from_hoa() -> None:
    # A Büchi automaton from HOA works as a generalized Büchi one with one set.
    hoa = ('HOA: v1\nStates: 1\nStart: 0\nAP: 1 "a"\nacc-name: Buchi\nAcceptance: 1 Inf(0)\n'
           "--BODY--\nState: 0\n[0] 0 {0}\n[!0] 0\n--END--\n")
    from ldgba_rl import MDP

    m = MDP.from_json('{"aps": ["a"], "num_states": 1, "transitions": [[0, "stay", 0, 1]]}')
    p = RelaxedProduct(m, Automaton.from_hoa(hoa))
    assert p.num_acceptance_sets == 1
