"""Training from Python: Q-learning on a product in chunks, with progress and Ctrl-C.

The Rust trainer runs each chunk of episodes with the GIL released; between chunks this module
updates a tqdm progress bar and lets Python handle Ctrl-C. An interrupted run raises
:class:`TrainingInterrupted` (a ``KeyboardInterrupt``) whose ``result`` holds what was learned
until then, so ``except KeyboardInterrupt`` still stops a script while the partial result
stays available.
"""

from __future__ import annotations

import copy
import os
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from tqdm.auto import tqdm

from ldgba_rl._ldgba import (
    Policy,
    RelaxedProduct,
    Trainer,
    TrainerGroup,
    TrainError,
    evaluate,
    param_specs,
)

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from ldgba_rl._ldgba import _TrainParams

Schedule = Mapping[str, Any]

DEFAULTS: dict[str, Any] = {spec["name"]: spec["default"] for spec in param_specs()}
"""Every parameter's default, from the core's one table (docs/learning.md)."""

DEFAULT_EXPLORATION: dict[str, Any] = DEFAULTS["exploration"]
"""ε falls linearly from 1 to 0.05 over the first half of training (measured on case 1)."""

DEFAULT_LEARNING_RATE: dict[str, Any] = DEFAULTS["learning_rate"]
"""α = N(x, u)^-0.5 (measured on case 1 against the exact optimum, docs/learning.md)."""


def progress_bar(progress: bool, **kwargs: Any) -> Any:
    """A ``tqdm.auto`` bar, shown when `progress` is true and stderr is a terminal or a
    notebook: redirected logs get no ``\\r`` bars."""
    shown = progress and (_isatty(sys.stderr) or "ipykernel" in sys.modules)
    return tqdm(disable=not shown, **kwargs)


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False

def defaults() -> dict[str, Any]:
    """Every parameter's default (a fresh copy of :data:`DEFAULTS`)."""
    return copy.deepcopy(DEFAULTS)


PAPER_EXPLORATION: dict[str, Any] = {"kind": "inverse"}
"""The paper's ε_k = 1/k."""

PAPER_LEARNING_RATE: dict[str, Any] = {"kind": "inverse"}
"""The paper's α = 1/N(x, u)."""

CHUNK_SECONDS = 0.1
"""Aimed wall time of one chunk: short enough for a responsive Ctrl-C and progress bar."""

_FIRST_CHUNK_STEPS = 20_000
"""Steps of the first chunk, which measures the speed that sizes the later ones."""


@dataclass
class TrainResult:
    """What a training run produced."""

    q: np.ndarray
    """The Q-table (float64), indexed by ``product.row(x)[0] + u``."""
    stats: dict[str, np.ndarray]
    """Per-episode ``return``, ``accepting``, ``violation`` and ``rounds``."""
    policy: Policy
    """The greedy policy of ``q``."""
    steps: int
    """Steps taken."""
    episodes: int
    """Episodes completed (fewer than configured if interrupted)."""
    seconds: float
    """Wall time of the training loop (of the whole group for ``train_many``)."""
    config: dict[str, Any]
    """Every parameter used: the trainer's and the product's."""
    interrupted: bool = False
    """Whether Ctrl-C stopped the run early."""
    product: RelaxedProduct | None = field(default=None, repr=False)
    """The product learned on."""
    updates: int = 0
    """Q-updates made: the steps, plus the counterfactual ones when enabled."""
    q_sat: np.ndarray | None = field(default=None, repr=False)
    """The satisfaction Q-table of the lexicographic reward (``None`` for the others)."""
    exact_curve: dict[str, np.ndarray] | None = None
    """With ``exact_points``: ``episode``, ``steps``, ``p_exact``, ``value`` and ``residual``
    of the greedy policy evaluated exactly at each point (:class:`ExactCurve`)."""

    @property
    def steps_per_second(self) -> float:
        """Training throughput."""
        return self.steps / self.seconds if self.seconds > 0 else 0.0


class TrainingInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped training; ``result`` (or ``results`` for ``train_many``) is the partial
    outcome, a complete :class:`TrainResult` of the episodes that did run."""

    def __init__(self, results: list[TrainResult]) -> None:
        super().__init__("training interrupted")
        self.results = results
        self.result = results[0] if results else None


def product_config(product: RelaxedProduct) -> dict[str, Any]:
    """The product's parameters, for ``TrainResult.config`` and reports."""
    return {
        "mode": product.mode,
        "reward": product.reward,
        "beta": product.beta,
        "gamma": product.gamma,
        "gamma_b": product.gamma_b,
        "r_acc": product.r_acc,
        "sat_gamma": product.params["sat_gamma"],
        "sat_gamma_b": product.params["sat_gamma_b"],
    }


CURVE_TOLERANCE = 1e-9
"""Tolerance of the evaluations behind :class:`ExactCurve` (a plot's resolution is coarser)."""

CURVE_MAX_SWEEPS = 20_000
"""Sweeps per component of those evaluations: an early greedy policy can induce a chain that
converges slowly (20 s at the default 2 000 000 on the office), so a point stops there and
records its ``residual``."""


class ExactCurve:
    """The greedy policy's exact Pr(task) and value at `points` evenly spaced episode counts
    of a run of `episodes` (``ldgba_rl.evaluate`` on the known model): the learning curve of
    what the policy achieves, not of what the exploring agent collected."""

    def __init__(self, episodes: int, points: int, seed: int) -> None:
        if isinstance(points, bool) or not isinstance(points, int) or points < 0:
            raise TrainError(f"exact_points must be a non-negative integer, got {points!r}")
        marks = {max(1, round(episodes * k / points)) for k in range(1, points + 1)}
        self.marks = sorted(marks) if points else []
        self.seed = seed
        self.rows: list[tuple[int, int, float, float, float]] = []
        self.seconds = 0.0
        """Time spent evaluating (not counted as training time)."""

    def room(self, done: int) -> int | None:
        """Episodes until the next point after `done` (None: no point left)."""
        later = [m - done for m in self.marks if m > done]
        return later[0] if later else None

    def record(self, trainer: Trainer, product: RelaxedProduct) -> None:
        """Evaluate the greedy policy if the trainer stands at a point."""
        done = trainer.episodes_done
        if done in self.marks and (not self.rows or self.rows[-1][0] != done):
            t0 = time.perf_counter()
            ev = evaluate(product, trainer.greedy_policy(self.seed),
                          tolerance=CURVE_TOLERANCE, max_sweeps=CURVE_MAX_SWEEPS)
            self.rows.append((done, trainer.steps_done, ev.p_exact, ev.value, ev.residual))
            self.seconds += time.perf_counter() - t0

    def arrays(self) -> dict[str, np.ndarray] | None:
        """The points as arrays, or None without points."""
        if not self.marks:
            return None
        cols = list(zip(*self.rows)) if self.rows else [()] * 5
        return {"episode": np.array(cols[0], dtype=np.int64),
                "steps": np.array(cols[1], dtype=np.int64),
                "p_exact": np.array(cols[2], dtype=np.float64),
                "value": np.array(cols[3], dtype=np.float64),
                "residual": np.array(cols[4], dtype=np.float64)}


def _result(
    trainer: Trainer, product: RelaxedProduct, seconds: float, interrupted: bool,
    curve: ExactCurve | None = None,
) -> TrainResult:
    config = {**trainer.config, **product_config(product)}
    if curve is not None:
        seconds -= curve.seconds
    return TrainResult(
        q=trainer.q,
        stats=trainer.stats(),
        policy=trainer.greedy_policy(config["seed"]),
        steps=trainer.steps_done,
        episodes=trainer.episodes_done,
        seconds=seconds,
        config=config,
        interrupted=interrupted,
        product=product,
        updates=trainer.updates_done,
        q_sat=trainer.q_sat if len(trainer.q_sat) else None,
        exact_curve=curve.arrays() if curve is not None else None,
    )


class _Chunks:
    """Chunk sizes in episodes: fixed if given, else sized from the measured speed."""

    def __init__(self, fixed: int | None, horizon: int) -> None:
        if fixed is not None and (isinstance(fixed, bool) or not isinstance(fixed, int) or fixed < 1):
            raise ValueError(f"chunk_episodes must be a positive integer, got {fixed!r}")
        self.fixed = fixed
        self.size = fixed or max(1, _FIRST_CHUNK_STEPS // max(1, horizon))

    def update(self, episodes: int, seconds: float) -> None:
        if self.fixed is None and episodes > 0 and seconds > 0:
            rate = episodes / seconds
            # Grow at most 8× per chunk, so one slow measurement cannot make a huge chunk.
            self.size = max(1, min(int(rate * CHUNK_SECONDS), self.size * 8))


def _loop(run: Any, total: int, done: int, chunks: _Chunks, bar: Any) -> None:
    """Advance `run(n)` to `total` episodes, chunk by chunk."""
    while done < total:
        start = time.perf_counter()
        ran = run(min(chunks.size, total - done))
        chunks.update(ran, time.perf_counter() - start)
        if ran == 0:
            break
        done += ran
        bar.update(ran)


def train(
    product: RelaxedProduct,
    *,
    progress: bool = True,
    chunk_episodes: int | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    checkpoint_every: int | None = None,
    resume: str | os.PathLike[str] | None = None,
    exact_points: int = 0,
    **params: Unpack[_TrainParams],
) -> TrainResult:
    """Q-learning (paper Alg. 3) on `product`, reproducible from `seed`.

    `params` are the training parameters of :func:`ldgba_rl.param_specs` (``episodes`` and
    ``horizon`` required; docs/learning.md lists them with defaults and ranges). Schedules
    are dicts: exploration ``{"kind": "linear", "start", "end", "fraction"}``,
    ``{"kind": "exponential", "start", "end", "rate"}``, ``{"kind": "constant", "value"}`` or
    ``{"kind": "inverse"}``; learning rate ``{"kind": "polynomial", "omega"}``,
    ``{"kind": "constant", "value"}`` or ``{"kind": "inverse"}``. Bad values raise
    ``TrainError``. Ctrl-C raises :class:`TrainingInterrupted` carrying the partial result.

    With `checkpoint`, the run's complete state is written there (atomically) every
    `checkpoint_every` episodes (default: a tenth of the run), on Ctrl-C and at the end;
    `resume` continues from such a file, and the final Q-table is then bit-identical to an
    uninterrupted run with the same seed. The other arguments must match the checkpoint's.

    With `counterfactual`, every real move also updates the other automaton states,
    frontiers and edges with the same MDP action and sampled successor.

    With `exact_points` > 0, the greedy policy is evaluated exactly (``ldgba_rl.evaluate``)
    at that many evenly spaced episode counts; ``TrainResult.exact_curve`` holds the figures.
    """
    if checkpoint_every is not None and (
        isinstance(checkpoint_every, bool) or not isinstance(checkpoint_every, int)
        or checkpoint_every < 1
    ):
        raise TrainError(f"checkpoint_every must be a positive integer, got {checkpoint_every!r}")
    trainer = Trainer(product, **params)
    episodes, horizon, seed = (trainer.config[k] for k in ("episodes", "horizon", "seed"))
    if resume is not None:
        trainer = _resumed(Path(resume), trainer, product)
    every = checkpoint_every or max(1, episodes // 10)
    chunks = _Chunks(chunk_episodes, horizon)
    curve = ExactCurve(episodes, exact_points, seed)
    start = time.perf_counter()

    def save() -> None:
        if checkpoint is not None:
            trainer.save_checkpoint(checkpoint)

    def run(n: int) -> int:
        done = trainer.episodes_done
        limits = [n, curve.room(done) or n]
        if checkpoint is not None:
            limits.append(every - done % every)
        ran = int(trainer.run(min(limits)))
        if checkpoint is not None and (done + ran) % every == 0:
            save()
        curve.record(trainer, product)
        return ran

    done = trainer.episodes_done
    with progress_bar(progress, total=episodes, initial=done, unit="ep",
                      desc=f"seed {seed}") as bar:
        try:
            _loop(run, episodes, done, chunks, bar)
        except KeyboardInterrupt:
            # The chunk that was running completed: the checkpoint is a consistent state.
            save()
            partial = _result(trainer, product, time.perf_counter() - start, True, curve)
            raise TrainingInterrupted([partial]) from None
    save()
    return _result(trainer, product, time.perf_counter() - start, False, curve)


def _resumed(path: Path, fresh: Trainer, product: RelaxedProduct) -> Trainer:
    """The trainer of a checkpoint, checked against the run it is meant to continue."""
    trainer = Trainer.load_checkpoint(path)
    if trainer.config != fresh.config:
        diff = sorted(k for k in fresh.config if trainer.config.get(k) != fresh.config[k])
        raise TrainError(f"{path}: the checkpoint was made with other parameters "
                         f"({', '.join(diff)}); resume with the same ones")
    if trainer.product != product:
        raise TrainError(f"{path}: the checkpoint was made on another product (MDP, "
                         "automaton, hard task, mode or reward parameters differ)")
    return trainer


def train_many(
    product: RelaxedProduct,
    *,
    seeds: Iterable[int],
    threads: int | None = None,
    progress: bool = True,
    chunk_episodes: int | None = None,
    **params: Unpack[_TrainParams],
) -> list[TrainResult]:
    """Independent runs of :func:`train`, one per seed, on `threads` threads (default: one
    per core). Each result equals ``train(..., seed=s)``, whatever the thread count.

    Rayon's threads do not survive ``fork``: in a forked child, use ``threads=1`` or train
    before forking only in the parent.
    """
    seed_list: Sequence[int] = list(seeds)
    if not seed_list:
        return []
    group = TrainerGroup(product, seeds=list(seed_list), **params)
    episodes, horizon = (params.get(k, 0) for k in ("episodes", "horizon"))
    workers = threads if threads is not None else (os.cpu_count() or 1)
    # The speed measured is that of the whole group: scale the chunk so each takes the same time.
    chunks = _Chunks(chunk_episodes, horizon * max(1, len(seed_list) // max(1, workers)))
    start = time.perf_counter()
    desc = f"{len(seed_list)} seeds"
    interrupted = False
    with progress_bar(progress, total=episodes, unit="ep", desc=desc) as bar:
        try:
            _loop(lambda n: group.run(n, threads), episodes, 0, chunks, bar)
        except KeyboardInterrupt:
            interrupted = True
    seconds = time.perf_counter() - start
    results = [_result(t, product, seconds, interrupted) for t in group.take_trainers()]
    if interrupted:
        raise TrainingInterrupted(results) from None
    return results
