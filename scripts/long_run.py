"""A long run (default 10^9 steps) on case 1: Q stays finite, counters do not overflow (visit
counts saturate at 2^32 − 1, steps are 64-bit), and the policy still reaches the optimum.

    python scripts/long_run.py [STEPS]
"""

from __future__ import annotations

import sys
import time

import numpy as np

import ldgba_rl as L
from ldgba_rl import scenarios


def main(steps: int) -> None:
    sc = L.Scenario.from_toml(scenarios.path("case1"))
    product = sc.product()
    horizon = 1000
    episodes = steps // horizon
    start = time.perf_counter()
    result = L.train(product, episodes=episodes, horizon=horizon, seed=0, progress=True)
    seconds = time.perf_counter() - start
    q = result.q
    ev = L.evaluate(product, result.policy)
    print({"steps": result.steps, "seconds": round(seconds, 1),
           "steps_per_second": round(result.steps / seconds), "q_finite": bool(np.isfinite(q).all()),
           "q_min": float(q.min()), "q_max": float(q.max()), "p_exact": ev.p_exact,
           "violation_rate": ev.violation_rate})
    assert np.isfinite(q).all() and result.steps == episodes * horizon


if __name__ == "__main__":
    main(int(float(sys.argv[1])) if len(sys.argv) > 1 else 10**9)
