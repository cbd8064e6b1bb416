"""Small models shared by the learning tests."""

from __future__ import annotations

from ldgba_rl import MDP, Automaton, RelaxedProduct

CASE1_MAP = """
.  .  .  .  B3
.  X  .  .  .
.  .  S  .  .
.  .  .  O  .
B1 .  .  .  B2
"""
CASE1_LEGEND = {
    "B1": {"b1": 1.0},
    "B2": {"b2": 1.0},
    "B3": {"b3": 1.0},
    "S": {"sply": 0.8},
    "X": {"obs": 1.0},
    "O": {"obs": 0.1},
}
PHI1 = "GF b1 & GF b2 & GF b3 & G !obs"

CORRIDOR_JSON = """{
  "aps": ["a", "b", "obs"], "num_states": 3, "initial_state": 0,
  "state_names": ["left", "middle", "right"],
  "transitions": [[0, "right", 1, 0.9], [0, "right", 0, 0.1], [0, "stay", 0, 1],
                  [1, "left", 0, 0.9], [1, "left", 1, 0.1], [1, "right", 2, 0.9],
                  [1, "right", 1, 0.1], [2, "left", 1, 1], [2, "stay", 2, 1]],
  "labels": [[0, ["a"], 1], [1, ["obs"], 0.2], [1, [], 0.8], [2, ["b"], 1]]
}"""
"""Three cells: a at the left, b at the right, a risky middle."""


def case1_mdp() -> MDP:
    return MDP.unicycle_grid(CASE1_MAP, CASE1_LEGEND, (0, 0, 0))


def corridor_product(**kwargs: object) -> RelaxedProduct:
    return RelaxedProduct(
        MDP.from_json(CORRIDOR_JSON), Automaton.from_ltl("GF a & GF b & G !obs"), **kwargs
    )
