"""Hard + soft constraints from Python: errors, terminal states, training, exact figures,
files and scenarios."""

from __future__ import annotations

from pathlib import Path

import pytest
from learn_fixtures import PHI1, case1_mdp

import ldgba_rl as L
from ldgba_rl import Automaton, RelaxedProduct

SOFT = "GF b1 & GF b2 & GF b3"


@pytest.fixture(scope="module")
def product() -> RelaxedProduct:
    return RelaxedProduct(case1_mdp(), soft=Automaton.from_ltl(SOFT), hard="G !obs")


def test_terminal_states_are_those_showing_obs(product: RelaxedProduct) -> None:
    assert product.hard is not None and product.hard.num_states == 1
    assert product.hard_penalty is not None and product.hard_penalty > 0
    terminal = [x for x in range(product.num_states) if product.is_terminal(x)]
    assert terminal
    for x in range(product.num_states):
        s, label, _, _ = product.decode(x)
        assert product.is_terminal(x) == ("obs" in product.label_names(s, label))
        assert product.hard_state(x) == 0


@pytest.mark.parametrize(
    ("hard", "error", "text"),
    [
        ("GF obs", L.ProductError, "not a safety property"),
        ("F obs", L.ProductError, "not a safety property"),
        ("obs & !obs", L.ProductError, "no label sequence"),
        ("G !wall", L.UnknownApError, "'wall'"),
        ("G (!obs", L.ParseError, "expected"),
    ],
)
def test_bad_hard_tasks_are_clear_errors(hard: str, error: type, text: str) -> None:
    with pytest.raises(error, match=text):
        RelaxedProduct(case1_mdp(), Automaton.from_ltl(SOFT), hard=hard)


def test_argument_errors() -> None:
    aut = Automaton.from_ltl(SOFT)
    with pytest.raises(TypeError, match="once"):
        RelaxedProduct(case1_mdp(), aut, soft=aut)
    with pytest.raises(TypeError, match="needs the soft task"):
        RelaxedProduct(case1_mdp())
    with pytest.raises(TypeError, match="hard_penalty needs a hard task"):
        RelaxedProduct(case1_mdp(), aut, hard_penalty=3.0)
    with pytest.raises(L.TrainError, match="hard_penalty"):
        RelaxedProduct(case1_mdp(), aut, hard="G !obs", hard_penalty=-1.0)
    with pytest.raises(TypeError, match="hard must be"):
        RelaxedProduct(case1_mdp(), aut, hard=3)  # type: ignore[arg-type]


def test_hard_formula_object_and_monitor_automaton_give_the_same_product(
    product: RelaxedProduct,
) -> None:
    aut = Automaton.from_ltl(SOFT)
    by_formula = RelaxedProduct(case1_mdp(), aut, hard=L.parse_ltl("G !obs"))
    by_monitor = RelaxedProduct(case1_mdp(), aut, hard=product.hard)
    for p in (by_formula, by_monitor):
        assert p.num_states == product.num_states
        assert p.hard is not None and p.hard.to_hoa() == product.hard.to_hoa()  # type: ignore[union-attr]


def test_learned_policy_never_violates_the_hard_task(product: RelaxedProduct) -> None:
    result = L.train(product, episodes=30_000, horizon=100, seed=1, progress=False)
    ev = L.evaluate(product, result.policy)
    assert ev.p_hard_violation < 1e-9
    assert ev.p_accept > 0.99
    assert ev.to_dict()["p_hard_violation"] == ev.p_hard_violation
    # The exact optimum of the product agrees, and so does max Pr(φ1) with G !obs soft.
    assert L.evaluate(product, L.optimal_policy(product)).p_hard_violation < 1e-9
    f_hard = L.feasibility(case1_mdp(), Automaton.from_ltl(SOFT), hard="G !obs")
    f_soft = L.feasibility(case1_mdp(), Automaton.from_ltl(PHI1))
    assert f_hard.max_p_phi == pytest.approx(f_soft.max_p_phi, abs=1e-6)
    # From the product itself (its MDP, automaton and monitor, not copied): the same bounds.
    f_of = L.feasibility_of(product)
    assert (f_of.lower, f_of.upper) == (f_hard.lower, f_hard.upper)
    assert f_of.product_states == f_hard.product_states


def test_a_policy_that_walks_into_obs_is_caught(product: RelaxedProduct) -> None:
    # After one step of training Q is 0 nearly everywhere: the greedy policy (ties broken at
    # random) wanders, the exact evaluation reports its hard-violation probability, and a
    # rollout of the same policy stops at its terminal step.
    policy = L.train(product, episodes=1, horizon=1, seed=3, progress=False).policy
    ev = L.evaluate(product, policy)
    rollout = policy.rollout(5000, seed=0)
    assert 0.0 <= ev.p_hard_violation <= 1.0
    if rollout["terminal"].any():
        assert rollout["terminal"][-1] and rollout["terminal"].sum() == 1
        assert ev.p_hard_violation > 0
    reward = rollout["reward"][-1] if rollout["terminal"].any() else None
    if reward is not None:
        assert reward == pytest.approx(-product.hard_penalty)  # type: ignore[operator]


def test_policy_files_keep_the_hard_task(product: RelaxedProduct, tmp_path: Path) -> None:
    result = L.train(product, episodes=2000, horizon=50, seed=0, progress=False)
    path = tmp_path / "policy.json"
    result.policy.save(path)
    back = L.Policy.load(path)
    assert back.product.hard is not None
    assert back.product.hard_penalty == product.hard_penalty
    assert L.evaluate(back.product, back).to_dict() == L.evaluate(product, result.policy).to_dict()


def test_scenario_hard_key(tmp_path: Path) -> None:
    sc = L.Scenario.from_toml(L.scenarios.find("case3b_hard"))
    assert sc.hard == "G !obs"
    again = L.Scenario.from_text(sc.to_toml())
    assert again == L.Scenario.from_text(again.to_toml()) and again.hard == "G !obs"
    p = sc.product()
    assert p.hard is not None
    text = sc.to_toml().replace('hard = "G !obs"', 'hard = "GF obs"')
    with pytest.raises(L.ProductError, match="hard: .*not a safety property"):
        L.Scenario.from_text(text, source="x.toml").product()
    bad = sc.to_toml().replace('hard = "G !obs"\n', "").replace(
        "[train]\n", "[train]\nhard_penalty = 5.0\n"
    )
    with pytest.raises(L.ScenarioError, match="hard_penalty needs a hard task"):
        L.Scenario.from_text(bad)
    with_penalty = sc.to_toml().replace("[train]\n", "[train]\nhard_penalty = 5.0\n")
    assert L.Scenario.from_text(with_penalty).product().hard_penalty == 5.0


def test_cli_check_and_report_with_a_hard_task(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    from ldgba_rl.cli import main

    # φ1 with G !obs soft and with it hard have the same max Pr on case 1.
    assert main(["check", "case1", SOFT, "--hard", "G !obs"]) == 0
    both = json.loads(capsys.readouterr().out)
    assert main(["check", "case1"]) == 0
    assert both["max_p_phi"] == pytest.approx(json.loads(capsys.readouterr().out)["max_p_phi"])
    assert main(["check", "case3b_hard"]) == 0
    assert json.loads(capsys.readouterr().out)["max_p_phi"] == 0.0
    with pytest.raises(SystemExit) as stop:
        main(["check", "case1", "--hard", "GF obs"])
    assert stop.value.code == 2
    assert "not a safety property" in capsys.readouterr().err
    # A trained run's report carries the hard-violation probability of its policy.
    run = tmp_path / "run"
    assert main(["train", "case3b_hard", "--episodes", "3000", "--out", str(run),
                 "--no-progress"]) == 0
    block = json.loads((run / "report.json").read_text())["exact"]
    assert 0.0 <= block["p_hard_violation"] <= 1.0
