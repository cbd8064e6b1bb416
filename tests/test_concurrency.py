"""Training from several Python threads at once gives the results of sequential runs: each
run's state is its own, and the GIL is released only around work on that state."""

from __future__ import annotations

import threading

import numpy as np
from learn_fixtures import corridor_product

import ldgba_rl as L


def test_threads_equal_sequential_runs() -> None:
    product = corridor_product()
    seeds = [0, 1, 2, 3, 4, 5]
    args = {"episodes": 4000, "horizon": 60, "progress": False, "chunk_episodes": 97}
    sequential = {s: L.train(product, seed=s, **args).q for s in seeds}
    concurrent: dict[int, np.ndarray] = {}
    errors: list[BaseException] = []

    def work(s: int) -> None:
        try:
            concurrent[s] = L.train(product, seed=s, **args).q
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(s,)) for s in seeds]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for s in seeds:
        assert np.array_equal(concurrent[s].view(np.uint64), sequential[s].view(np.uint64)), s
