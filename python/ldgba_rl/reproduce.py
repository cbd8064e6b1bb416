"""Reproduction of the paper's comparisons with exact metrics: E-LDGBA against its baselines
on every case study, both reward modes, many seeds; learning curves; Table I.

Every run is a chunked Q-learning run whose greedy policy is evaluated exactly (on the known
model) every ``every`` episodes. A run *succeeds* from the first evaluation after which every
evaluated policy meets the criterion of :meth:`Reference.success`: exact satisfaction ≥ 0.99
where the optimum of the default objective satisfies the task, else relaxed acceptance ≥ 0.99
with no more violation than that optimum (plus 0.01 per step), i.e. "least violation".
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ldgba_rl import scenarios
from ldgba_rl._ldgba import RelaxedProduct, Trainer, evaluate, optimal_policy
from ldgba_rl.scenario import Scenario

VARIANTS = ("e-ldgba", "ldgba", "ldba", "dra")
"""E-LDGBA (relaxed product with frontier), plain LDGBA (no frontier), LDBA (degeneralized),
DRA (Rabin automaton with the reward of Sadigh et al.)."""

REWARDS = ("multi-discount", "paper")
CASES = ("case1", "case2", "case3a", "case3b", "case4a", "case4b")
SUCCESS_P = 0.99


class ReproduceError(Exception):
    """A bad option of ``ldgba-rl reproduce`` (one line, exit code 2)."""

SUCCESS_SLACK = 0.01


def build(sc: Scenario, variant: str, reward: str) -> RelaxedProduct:
    """The product of a variant: automaton and mode, the scenario's parameters for `reward`."""
    params = sc.product_params(reward)
    aut = sc.automaton()
    if variant == "ldba":
        aut = aut.to_ldba()
    elif variant == "ldgba":
        params["mode"] = "plain"
    elif variant == "dra":
        aut = aut.to_dra()
        params["mode"] = "rabin"
    elif variant != "e-ldgba":
        raise ValueError(f"unknown variant {variant!r}; the variants are {', '.join(VARIANTS)}")
    if sc.hard is None:
        return RelaxedProduct(sc.mdp(), aut, **params)
    penalty = sc.train_params.get("hard_penalty")
    return RelaxedProduct(sc.mdp(), aut, **params, hard=sc.hard, hard_penalty=penalty)


@dataclass
class Reference:
    """What success is measured against: the default objective's optimum on E-LDGBA."""

    violation_rate: float
    p_accept: float
    p_exact: float

    @classmethod
    def of(cls, sc: Scenario) -> Reference:
        product = build(sc, "e-ldgba", "multi-discount")
        ev = evaluate(product, optimal_policy(product))
        return cls(ev.violation_rate, ev.p_accept, ev.p_exact)

    def success(self, p_accept: float, p_exact: float, violation_rate: float) -> bool:
        """Exact satisfaction ≥ 0.99 where the optimum satisfies the task; else relaxed
        acceptance ≥ 0.99 with at most the optimum's violation rate + 0.01."""
        if self.p_exact >= SUCCESS_P:
            return p_exact >= SUCCESS_P
        return p_accept >= SUCCESS_P and violation_rate <= self.violation_rate + SUCCESS_SLACK


@dataclass
class Curve:
    """One run: exact figures of the greedy policy every `every` episodes, and the returns."""

    case: str
    variant: str
    reward: str
    seed: int
    episodes: list[int] = field(default_factory=list)
    p_exact: list[float] = field(default_factory=list)
    p_accept: list[float] = field(default_factory=list)
    violation_rate: list[float] = field(default_factory=list)
    returns: np.ndarray = field(default_factory=lambda: np.zeros(0))
    success_episode: int | None = None
    seconds: float = 0.0
    steps: int = 0


def run_curve(sc: Scenario, variant: str, reward: str, seed: int, episodes: int, every: int,
              ref: Reference) -> Curve:
    """Train one run in chunks of `every` episodes, evaluating the greedy policy after each."""
    product = build(sc, variant, reward)
    trainer = Trainer(product, **{**sc.learner_params(), "episodes": episodes, "seed": seed})
    curve = Curve(sc.name, variant, reward, seed)
    while not trainer.finished:
        start = time.perf_counter()
        trainer.run(every)
        curve.seconds += time.perf_counter() - start
        ev = evaluate(product, trainer.greedy_policy())
        curve.episodes.append(trainer.episodes_done)
        curve.p_exact.append(ev.p_exact)
        curve.p_accept.append(ev.p_accept)
        curve.violation_rate.append(ev.violation_rate)
        # Success counts from the evaluation after which the policy never fails again.
        if not ref.success(ev.p_accept, ev.p_exact, ev.violation_rate):
            curve.success_episode = None
        elif curve.success_episode is None:
            curve.success_episode = trainer.episodes_done
    curve.returns = trainer.stats()["return"]
    curve.steps = trainer.steps_done
    return curve


def curves_json(curves: Sequence[Curve], refs: dict[str, Reference]) -> dict[str, Any]:
    """The raw measurements (without per-episode returns), so tables can be recomputed."""
    return {
        "references": {k: vars(r) for k, r in refs.items()},
        "runs": [{k: v for k, v in vars(c).items() if k != "returns"} for c in curves],
    }


def run_all(cases: Sequence[str], variants: Sequence[str], rewards: Sequence[str],
            seeds: Sequence[int], episodes: Callable[[Scenario], int], every: Callable[[int], int],
            workers: int, say: Callable[[str], None] = print) -> tuple[list[Curve], dict[str, Reference]]:
    """Every case × variant × reward × seed, `workers` at a time (training releases the GIL)."""
    jobs = []
    refs: dict[str, Reference] = {}
    for name in cases:
        sc = Scenario.from_toml(scenarios.path(name))
        refs[name] = Reference.of(sc)
        n = episodes(sc)
        jobs += [(sc, v, r, s, n, every(n)) for v in variants for r in rewards for s in seeds]
    say(f"{len(jobs)} runs on {workers} threads")
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_curve, *job, refs[job[0].name]) for job in jobs]
        curves = []
        for i, f in enumerate(futures, 1):
            curves.append(f.result())
            c = curves[-1]
            say(f"  [{i}/{len(jobs)}] {c.case} {c.variant} {c.reward} seed {c.seed}: "
                f"p_exact {c.p_exact[-1]:.4f}, violation rate {c.violation_rate[-1]:.4f}, "
                f"success at {c.success_episode}, {c.seconds:.1f} s")
    return curves, refs


def table1(sizes: Sequence[str], seeds: Sequence[int], episodes: int, every: int,
           workers: int, say: Callable[[str], None] = print,
           counterfactual: bool = False) -> list[dict[str, Any]]:
    """Table I: φ1 on the larger grids, E-LDGBA with the default objective (and, with
    `counterfactual`, counterfactual updates)."""
    rows = []
    for name in sizes:
        sc = Scenario.from_toml(scenarios.path(name))
        if counterfactual:
            sc = replace(sc, train_params={**sc.train_params, "counterfactual": True})
        product = build(sc, "e-ldgba", "multi-discount")
        ref = Reference(0.0, 1.0, 1.0)
        with ThreadPoolExecutor(max_workers=workers) as pool:
            curves = list(pool.map(
                lambda s: run_curve(sc, "e-ldgba", "multi-discount", s, episodes, every, ref),
                seeds))
        done = [c.success_episode for c in curves if c.success_episode is not None]
        rows.append({
            "scenario": name,
            "counterfactual": counterfactual,
            "episodes": episodes,
            "mdp_states": product.num_mdp_states,
            "product_states": product.num_states,
            "pairs": product.num_pairs,
            "automaton_states": sc.automaton().num_states,
            "succeeded": f"{len(done)}/{len(curves)}",
            "episodes_median": float(np.median(done)) if done else None,
            "episodes_max": max(done) if done else None,
            "seconds_mean": float(np.mean([c.seconds for c in curves])),
            "final_p_exact_mean": float(np.mean([c.p_exact[-1] for c in curves])),
        })
        say(f"  {name}: {rows[-1]}")
    return rows
