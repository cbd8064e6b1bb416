"""Exact figures of a learned policy on the known model (docs/analysis.md), as ``report.json`` and the
``check`` and ``evaluate`` commands print them."""

from __future__ import annotations

import time
from typing import Any

from ldgba_rl._ldgba import MDP, Automaton, Policy, compare_optimum, evaluate, feasibility

EXACT_KEYS = (
    "p_accept",
    "p_exact",
    "discounted_violation",
    "violation_rate",
    "value",
    "optimal_value",
    "max_p_phi",
    "feasible",
)
"""The keys of the ``exact`` block of ``report.json`` (the issue fixes them)."""


def check(mdp: MDP, automaton: Automaton, hard: str | None = None) -> dict[str, Any]:
    """Feasibility of the task (and the hard task, if any) on the MDP: what ``ldgba-rl
    check`` prints."""
    f = feasibility(mdp, automaton, hard=hard)
    return {
        "max_p_phi": f.max_p_phi,
        "feasible": f.feasible,
        "accepting_mecs": f.accepting_mecs,
        "product_states": f.product_states,
        "lower": f.lower,
        "upper": f.upper,
        "converged": f.converged,
    }


def exact(policy: Policy) -> dict[str, Any]:
    """Exact evaluation of `policy`, the optimum of its training objective and max Pr(φ)."""
    start = time.perf_counter()
    product = policy.product
    ev = evaluate(product, policy)
    opt = compare_optimum(product, policy=policy)
    # With a hard task, max Pr of both tasks (its monitor is the product's).
    feas = feasibility(product.mdp, product.automaton, hard=product.hard)
    extra = {} if product.hard is None else {"p_hard_violation": ev.p_hard_violation}
    return {
        "p_accept": ev.p_accept,
        "p_exact": ev.p_exact,
        "discounted_violation": ev.discounted_violation,
        "violation_rate": ev.violation_rate,
        "value": ev.value,
        "optimal_value": opt["optimal_value"],
        "max_p_phi": feas.max_p_phi,
        "feasible": feas.feasible,
        "gap": opt["gap"],
        "fraction_optimal_actions": opt["fraction_optimal_actions"],
        "chain_states": ev.states,
        "product_states": product.num_states,
        **extra,
        "seconds": round(time.perf_counter() - start, 4),
    }
