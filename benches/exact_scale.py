"""The exact analysis at scale, call by call: the seconds of `evaluate`, `compare_optimum`,
`optimal_policy` and `feasibility` on one model (docs/performance.md, "At scale").

    python benches/exact_scale.py MODEL.drn --formula 'F stop' [--episodes 2000]

MODEL is read natively (`.drn`, `.json`) or through Storm (`.prism`); the policy compared
is the greedy policy of a short training run (the default product parameters), as in
`ldgba-rl train --exact always`. Prints one line per call and the load average.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from ldgba_rl import (
    MDP,
    Automaton,
    RelaxedProduct,
    compare_optimum,
    evaluate,
    feasibility,
    optimal_policy,
    train,
)


def load(path: Path) -> MDP:
    """The model of `path`, by its extension."""
    if path.suffix == ".drn":
        return MDP.from_drn(str(path))
    if path.suffix == ".json":
        return MDP.from_json(path.read_text())
    return MDP.from_prism(str(path))


T = TypeVar("T")


def timed(what: str, f: Callable[[], T]) -> T:
    """Run `f`, print its seconds, return its result."""
    t = time.perf_counter()
    out = f()
    print(f"{what:16s} {time.perf_counter() - t:8.3f} s", flush=True)
    return out


def main() -> None:
    """Parse the arguments and time each call."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model", type=Path)
    ap.add_argument("--formula", default="F stop")
    ap.add_argument("--episodes", type=int, default=2000)
    args = ap.parse_args()
    print("load average", " ".join(f"{x:.2f}" for x in os.getloadavg()))
    mdp = timed("load", lambda: load(args.model))
    aut = Automaton.from_ltl(args.formula)
    product = timed("product", lambda: RelaxedProduct(mdp, aut))
    result = timed(
        "train", lambda: train(product, episodes=args.episodes, horizon=100, progress=False)
    )
    policy = result.policy
    ev = timed("evaluate", lambda: evaluate(product, policy))
    opt = timed("compare_optimum", lambda: compare_optimum(product, policy=policy))
    best = timed("optimal_policy", lambda: optimal_policy(product))
    feas = timed("feasibility", lambda: feasibility(mdp, aut))
    print(
        f"product states {product.num_states}, p_exact {ev.p_exact:.12g}, "
        f"optimal_value {opt['optimal_value']:.12g}, gap {opt['gap']:.3g}, sweeps {opt['sweeps']}, "
        f"fraction_optimal {opt['fraction_optimal_actions']:.6g}, "
        f"max_p_phi {feas.max_p_phi:.12g}, optimal policy actions sum {int(sum(best.actions))}"
    )
    print("load average", " ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
