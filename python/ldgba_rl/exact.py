"""Exact figures of a learned policy on the known model (docs/analysis.md), as ``report.json`` and the
``check`` and ``evaluate`` commands print them."""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from contextlib import AbstractContextManager, nullcontext
from typing import Any

from ldgba_rl._ldgba import (
    MDP,
    Automaton,
    Policy,
    compare_optimum,
    evaluate,
    feasibility,
    feasibility_of,
)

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


def exact(
    policy: Policy,
    *,
    optimum: bool = True,
    phase: Callable[[str], AbstractContextManager[Any]] | None = None,
) -> dict[str, Any]:
    """Exact evaluation of `policy`, the optimum of its training objective (unless not
    `optimum`: its keys are then None and ``optimum_skipped`` says why) and max Pr(φ).

    `phase(description)`, when given, is entered around each of the three analyses (for
    progress output)."""
    start = time.perf_counter()
    step = phase or (lambda _what: nullcontext())
    product = policy.product
    n = product.num_states
    with ThreadPoolExecutor(max_workers=1) as pool:
        # The optimum first, on another Python thread: the core's analyses release the GIL and
        # run on its thread pool, whose threads finish the optimum's split first and take the
        # two calls started after it in its sequential part (docs/performance.md, "The exact
        # phase on the pool"). With a hard task, max Pr of both tasks (its monitor is the
        # product's). `feasibility_of` reads the product's MDP where `product.mdp` would copy it.
        compared = pool.submit(compare_optimum, product, policy=policy) if optimum else None
        with step(f"evaluating the policy exactly ({n} product states)"):
            ev = evaluate(product, policy)
        with step("computing max Pr(phi) (end components, interval iteration)"):
            feas = feasibility_of(product)
        if compared is not None:
            with step(f"comparing with the optimum (value iteration on {n} product states)"):
                opt: dict[str, Any] = compared.result()
        else:
            opt = {"optimal_value": None, "gap": None, "fraction_optimal_actions": None}
    extra: dict[str, Any] = {} if product.hard is None else {
        "p_hard_violation": ev.p_hard_violation}
    if not optimum:
        extra["optimum_skipped"] = "--no-optimum"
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
        "product_states": n,
        **extra,
        "seconds": round(time.perf_counter() - start, 4),
    }
