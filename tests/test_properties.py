"""Language preservation end to end: constructions, simplification and HOA agree on lassos."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from itertools import product

from hypothesis import HealthCheck, given, settings

from ldgba_rl import Automaton, parse_ltl
from ltl_strategies import formula_text

LETTERS: list[set[str]] = [set(), {"a"}, {"b"}, {"a", "b"}]
# Every lasso with a prefix of length ≤ 1 and a loop of length ≤ 2 over {a, b}.
LASSOS = [
    (prefix, loop)
    for prefix in [[]] + [[x] for x in LETTERS]
    for loop in [[x] for x in LETTERS] + [list(p) for p in product(LETTERS, repeat=2)]
]


def verdicts(aut: Automaton) -> list[bool]:
    # An automaton may drop APs its language does not depend on (e.g. `a | !a`); it then
    # reads the projection of each letter onto its own APs.
    known = set(aut.aps)
    assert known <= {"a", "b"}

    def project(word: list[set[str]]) -> list[set[str]]:
        return [x & known for x in word]

    return [aut.accepts(project(p), project(lp)) for p, lp in LASSOS]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formula_text(["a", "b"], max_leaves=6))
def test_constructions_simplification_and_hoa_agree(text: str) -> None:
    reference = Automaton.from_ltl(text, construction="symmetric", simplify=False)
    expected = verdicts(reference)
    f = parse_ltl(text)
    candidates = [
        Automaton.from_ltl(text, construction="asymmetric", simplify=False),
        Automaton.from_ltl(text),
        Automaton.from_ltl(f.nnf(), simplify=False),
        Automaton.from_ltl(f.simplify(), simplify=False),
        Automaton.from_hoa(reference.to_hoa(epsilon="fold")),
    ]
    for aut in candidates:
        assert verdicts(aut) == expected
    for aut in candidates[:4]:
        assert aut.is_limit_deterministic()


def test_translation_from_threads_matches_sequential() -> None:
    # Translation runs with the GIL released; results must not depend on that.
    formulas = ["GF a & GF b", "FG a | GF b", "a U (b U a)", "G (a -> X F b)"] * 4
    sequential = [Automaton.from_ltl(f).to_hoa() for f in formulas]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda f: Automaton.from_ltl(f).to_hoa(), formulas))
    assert threaded == sequential
