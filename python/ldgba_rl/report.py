"""Summaries of rollouts and training runs, as plain dicts that serialise to JSON."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ldgba_rl._ldgba import Policy


def step_labels(policy: Policy, rollout: Mapping[str, np.ndarray]) -> list[frozenset[str]]:
    """The real label (the set of AP names that held) at every step of a rollout."""
    return [frozenset(names) for names in policy.step_labels(dict(rollout))]


def real_rounds(rollout: Mapping[str, np.ndarray]) -> int:
    """How many of the rollout's completed rounds are **real**: no move of the round paid
    violation cost, so every acceptance set of it was earned on a label that truly held. The
    others are relaxed: the relaxed product let some move read a label that did not hold (a
    faked visit), at a cost.

    A round runs from the move that completed the previous round (included: the frontier
    restarts without the sets that move marked, so its marks count for the new round too)
    to the move that completes it."""
    ends = np.flatnonzero(np.asarray(rollout["round"], dtype=bool))
    if ends.size == 0:
        return 0
    starts = np.concatenate(([0], ends[:-1]))
    bad = np.concatenate(([0], np.cumsum(np.asarray(rollout["cost"]) > 0)))
    return int(np.sum(bad[ends + 1] - bad[starts] == 0))


def rollout_summary(policy: Policy, rollout: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """``{"steps", "accepting_rounds", "real_rounds", "relaxed_rounds", "violation_cost",
    "violating_steps", "earning_moves", "epsilon_moves", "ap_visits"}``. ``accepting_rounds``
    = ``real_rounds`` (no move of the round violated, see :func:`real_rounds`) +
    ``relaxed_rounds``; ``ap_visits`` counts, for every AP of the MDP, the steps whose real
    label contains it (so a task violation shows up as visits of the AP it forbids)."""
    aps = policy.product.mdp.aps
    visits = dict.fromkeys(aps, 0)
    for label in step_labels(policy, rollout):
        for ap in label:
            visits[ap] += 1
    rounds = int(np.sum(rollout["round"]))
    real = real_rounds(rollout)
    return {
        "steps": int(len(rollout["s"])),
        "accepting_rounds": rounds,
        "real_rounds": real,
        "relaxed_rounds": rounds - real,
        "violation_cost": int(np.sum(rollout["cost"])),
        "violating_steps": int(np.sum(np.asarray(rollout["cost"]) > 0)),
        "earning_moves": int(np.sum(rollout["earned"])),
        "epsilon_moves": int(np.sum(rollout["epsilon"])),
        "ap_visits": visits,
    }


def trajectory_rows(
    policy: Policy, rollout: Mapping[str, np.ndarray], limit: int | None = None
) -> list[dict[str, Any]]:
    """The rollout as readable rows: state and action names, label APs, automaton state,
    frontier (as a list of acceptance sets), reward and cost."""
    states = policy.state_names
    actions = policy.action_names
    labels = step_labels(policy, rollout)
    n = len(labels) if limit is None else min(limit, len(labels))
    rows = []
    for i in range(n):
        a = int(rollout["action"][i])
        frontier = int(rollout["frontier"][i])
        rows.append(
            {
                "state": states[int(rollout["s"][i])],
                "label": sorted(labels[i]),
                "q": int(rollout["q"][i]),
                "frontier": [b for b in range(64) if frontier >> b & 1],
                "action": "ε" if a < 0 else actions[a],
                "move": int(rollout["move"][i]),
                "reward": float(rollout["reward"][i]),
                "cost": int(rollout["cost"][i]),
                "round": bool(rollout["round"][i]),
            }
        )
    return rows


def rolling_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Mean over the last `window` values at every index (shorter at the start)."""
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        return x
    window = max(1, min(window, x.size))
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.empty_like(x)
    head = min(window, x.size)
    out[:head] = c[1 : head + 1] / np.arange(1, head + 1)
    out[head:] = (c[head + 1 :] - c[1 : x.size - head + 1]) / window
    return out
