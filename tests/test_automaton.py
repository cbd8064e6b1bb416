"""Automaton: translation, lasso acceptance, structure, HOA and DOT."""

from __future__ import annotations

import pytest

from ldgba_rl import Automaton, LdgbaError, parse_ltl

PHI1 = "GF b1 & GF b2 & GF b3 & G !obs"
TOUR = [{"b1"}, set(), {"b2"}, {"b3"}]


@pytest.fixture(scope="module")
def phi1() -> Automaton:
    return Automaton.from_ltl(PHI1)


def test_case1_is_limit_deterministic_with_three_sets(phi1: Automaton) -> None:
    assert phi1.is_limit_deterministic()
    assert phi1.num_acceptance_sets == 3
    assert sorted(phi1.aps) == ["b1", "b2", "b3", "obs"]
    assert 1 <= phi1.num_states <= 2  # docs/translator.md: no larger than Owl's 2 states
    assert 1 <= phi1.deterministic_states() <= phi1.num_states
    assert all(0 <= q < phi1.num_states for q in phi1.initial_states)
    assert phi1.initial_states


def test_case1_accepts_touring_the_bases(phi1: Automaton) -> None:
    assert phi1.accepts([], TOUR)
    assert phi1.accepts([set(), {"b3"}], [["b1", "b2", "b3"]])
    assert phi1.accepts([], [frozenset({"b1"}), ("b2",), ["b3"]])


def test_case1_rejects_obstacles_and_missed_bases(phi1: Automaton) -> None:
    assert not phi1.accepts([], [{"b1"}, {"b2"}, {"b3", "obs"}])
    assert not phi1.accepts([{"obs"}], TOUR)
    assert not phi1.accepts([], [{"b1"}, {"b2"}])
    assert not phi1.accepts(TOUR, [set()])


def test_formula_object_and_text_give_the_same_automaton() -> None:
    a = Automaton.from_ltl(parse_ltl(PHI1))
    b = Automaton.from_ltl(PHI1)
    assert (a.aps, a.num_states, a.num_acceptance_sets) == (b.aps, b.num_states, b.num_acceptance_sets)


@pytest.mark.parametrize(
    ("formula", "prefix", "loop", "verdict"),
    [
        ("a U b", [{"a"}, {"b"}], [set()], True),
        ("a U b", [], [{"a"}], False),
        ("X a", [set(), {"a"}], [set()], True),
        ("X a", [{"a"}], [set()], False),
        ("FG a", [set(), set()], [{"a"}], True),
        ("FG a", [], [{"a"}, set()], False),
        ("GF a & FG b", [], [{"b"}, {"a", "b"}], True),
        ("GF a & FG b", [], [{"a"}, {"b"}], False),
        ("G (a -> F b)", [{"a"}], [{"b"}, set()], True),
        ("G (a -> F b)", [{"b"}], [{"a"}], False),
        ("true", [], [set()], True),
        ("false", [], [set()], False),
    ],
)
@pytest.mark.parametrize("construction", ["auto", "symmetric", "asymmetric"])
def test_lasso_verdicts(
    formula: str, prefix: list[set[str]], loop: list[set[str]], verdict: bool, construction: str
) -> None:
    aut = Automaton.from_ltl(formula, construction=construction)
    assert aut.is_limit_deterministic()
    assert aut.accepts(prefix, loop) is verdict


def test_fg_needs_an_epsilon_jump_kept_in_hoa() -> None:
    # FG a has no deterministic Büchi automaton, so the jump into Q_D must be an ε-edge.
    aut = Automaton.from_ltl("FG a")
    assert aut.num_epsilon_edges >= 1
    assert sum(len(aut.epsilon_targets(q)) for q in range(aut.num_states)) == aut.num_epsilon_edges
    kept = aut.to_hoa(epsilon="keep")
    folded = aut.to_hoa(epsilon="fold")
    assert '"epsilon"' in kept
    assert "epsilon" not in folded


def test_hoa_header(phi1: Automaton) -> None:
    hoa = phi1.to_hoa()
    assert hoa.startswith("HOA: v1")
    assert "acc-name: generalized-Buchi 3" in hoa
    assert "Acceptance: 3 Inf(0)&Inf(1)&Inf(2)" in hoa.replace(" & ", "&")
    assert hoa.rstrip().endswith("--END--")


@pytest.mark.parametrize("formula", [PHI1, "FG a", "a U (b U c)", "GF a & FG b", "G (a -> X b)"])
def test_hoa_round_trip_preserves_verdicts(formula: str) -> None:
    aut = Automaton.from_ltl(formula)
    back = Automaton.from_hoa(aut.to_hoa(epsilon="fold"))
    assert sorted(back.aps) == sorted(aut.aps)
    aps = aut.aps
    # Every lasso with a prefix of length ≤ 1 and a loop of length ≤ 2 over these APs.
    letters = [{ap for i, ap in enumerate(aps) if m >> i & 1} for m in range(2 ** len(aps))]
    prefixes = [[]] + [[x] for x in letters]
    loops = [[x] for x in letters] + [[x, y] for x in letters[:4] for y in letters[:4]]
    for p in prefixes:
        for lp in loops:
            assert back.accepts(p, lp) == aut.accepts(p, lp), (p, lp)


def test_dot_output(phi1: Automaton) -> None:
    dot = phi1.to_dot()
    assert "digraph" in dot
    assert dot.rstrip().endswith("}")


def test_edges_are_well_formed(phi1: Automaton) -> None:
    seen_marks: set[int] = set()
    for q in range(phi1.num_states):
        for target, guard, marks in phi1.edges(q):
            assert 0 <= target < phi1.num_states
            # Guards are LTL text over the automaton's APs.
            assert set(parse_ltl(guard).aps) <= set(phi1.aps)
            assert all(0 <= m < phi1.num_acceptance_sets for m in marks)
            seen_marks.update(marks)
        assert all(0 <= t < phi1.num_states for t in phi1.epsilon_targets(q))
    assert seen_marks == {0, 1, 2}


def test_repr_shows_size_and_aps(phi1: Automaton) -> None:
    r = repr(phi1)
    assert f"{phi1.num_states} states" in r
    assert "3 acceptance sets" in r
    assert "'obs'" in r


def test_state_cap_raises() -> None:
    from ldgba_rl import StateLimitError

    with pytest.raises(StateLimitError):
        Automaton.from_ltl("a U (b U (c U d))", max_states=1)
    assert Automaton.from_ltl("a U (b U (c U d))", max_states=1000).num_states > 1


# --- argument validation (needs no translation) -------------------------------------------


def test_unknown_construction_names_the_allowed_values() -> None:
    with pytest.raises(ValueError, match="auto.*symmetric.*asymmetric"):
        Automaton.from_ltl("a", construction="fastest")


@pytest.mark.parametrize("cap", [0, -1])
def test_max_states_must_be_positive(cap: int) -> None:
    with pytest.raises(ValueError, match="max_states"):
        Automaton.from_ltl("a", max_states=cap)


@pytest.mark.parametrize("bad", [3, None, b"a", ["a"]])
def test_formula_must_be_str_or_formula(bad: object) -> None:
    with pytest.raises(TypeError, match="str or a Formula"):
        Automaton.from_ltl(bad)  # type: ignore[arg-type]


def test_bad_epsilon_mode(phi1: Automaton) -> None:
    with pytest.raises(ValueError, match="fold.*keep"):
        phi1.to_hoa(epsilon="drop")  # type: ignore[arg-type]


def test_letters_must_not_be_bare_strings(phi1: Automaton) -> None:
    # "b1" would otherwise be read as the letter {"b", "1"}.
    with pytest.raises(TypeError, match="not a str"):
        phi1.accepts([], ["b1"])
    with pytest.raises(TypeError):
        phi1.accepts([], [{1}])
    with pytest.raises(TypeError):
        phi1.accepts([], [5])
    with pytest.raises(TypeError):
        phi1.accepts("b1", [set()])


def test_empty_loop_is_an_ldgba_error(phi1: Automaton) -> None:
    with pytest.raises(LdgbaError, match="loop"):
        phi1.accepts(TOUR, [])


@pytest.mark.parametrize("state", [-1, 10**6])
def test_state_index_out_of_range(phi1: Automaton, state: int) -> None:
    with pytest.raises(IndexError):
        phi1.edges(state)
    with pytest.raises(IndexError):
        phi1.epsilon_targets(state)


def test_baseline_automata_accept_the_same_words() -> None:
    aut = Automaton.from_ltl("GF a & GF b & G !c")
    ldba = aut.to_ldba()
    dra = aut.to_dra()
    assert ldba.num_acceptance_sets == 1 and ldba.is_limit_deterministic()
    assert "acc-name: Rabin" in dra.to_hoa() and not dra.is_limit_deterministic()
    words = [([], [{"a"}, {"b"}]), ([], [{"a"}]), ([{"c"}], [{"a", "b"}]), ([], [{"a", "b", "c"}])]
    for prefix, loop in words:
        expected = aut.accepts(prefix, loop)
        assert ldba.accepts(prefix, loop) == expected
        assert dra.accepts(prefix, loop) == expected
    assert Automaton.from_hoa(dra.to_hoa()).accepts([], [{"a"}, {"b"}])


def test_cli_translate_baselines(capsys: pytest.CaptureFixture[str]) -> None:
    from ldgba_rl.cli import main

    assert main(["translate", "GF a & GF b", "--automaton", "dra"]) == 0
    assert "acc-name: Rabin" in capsys.readouterr().out
    assert main(["translate", "GF a & GF b", "--automaton", "ldba"]) == 0
    assert "acc-name: Buchi" in capsys.readouterr().out
