"""The benchmark loop: every (pair, seed) of a folder, resumable, on worker processes.

The output folder holds ``settings.json`` (the budget and the library's defaults the runs were
made with), ``results.jsonl`` (one line per finished (pair, seed), appended and flushed as each
finishes, so Ctrl-C or a crash loses at most the runs in progress) and, at the end (and on
Ctrl-C), ``results.json`` and ``results.md`` over every run recorded there.
"""

from __future__ import annotations

import json
import logging
import multiprocessing as mp
import os
import signal
import threading
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from ldgba_rl.benchmark import tables
from ldgba_rl.benchmark.folder import BenchmarkError, read_folder, select
from ldgba_rl.benchmark.pair_run import CHECKPOINTS, Budget, Task, run_task
from ldgba_rl.training import defaults, progress_bar

__all__ = ["BenchmarkInterrupted", "run_benchmark"]

log = logging.getLogger(__name__)

RESULTS = "results.jsonl"
SETTINGS = "settings.json"
DEFAULT_STEPS = 1_000_000
"""The training budget per run when neither steps nor episodes is given."""


class BenchmarkInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped the benchmark; the runs that finished are recorded (rerun to resume)."""

    def __init__(self, out: Path, done: int, total: int) -> None:
        super().__init__(f"interrupted after {done} of {total} runs; the finished ones are in "
                         f"{out / RESULTS}, rerun the same command to continue")
        self.out, self.done, self.total = out, done, total


def _settings(budget: Budget) -> dict[str, Any]:
    from ldgba_rl import __version__

    # A JSON round trip, so that a comparison with the file's copy compares like with like.
    settings: dict[str, Any] = json.loads(json.dumps(
        {"budget": budget.to_dict(), "defaults": defaults(), "version": __version__}))
    return settings


def _prepare(out: Path, settings: dict[str, Any], force: bool) -> None:
    """Create `out`, or check that its runs were made with the same budget and defaults."""
    path = out / SETTINGS
    if force and out.is_dir():
        for name in (RESULTS, SETTINGS, tables.JSON, tables.MARKDOWN):
            (out / name).unlink(missing_ok=True)
    if path.is_file():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            raise BenchmarkError(f"{path}: cannot read: {e}") from None
        advice = "use another output folder, or --force to start over"
        if old.get("budget") != settings["budget"]:
            raise BenchmarkError(f"{out}: its runs were made with other budget "
                                 f"({old.get('budget')} instead of {settings['budget']}); {advice}")
        before, now = old.get("defaults") or {}, settings["defaults"]
        changed = sorted(k for k in set(before) | set(now) if before.get(k) != now.get(k))
        if changed:
            raise BenchmarkError(f"{out}: its runs were made with other library defaults "
                                 f"(ldgba-rl {old.get('version')}: {', '.join(changed)} "
                                 f"differ); {advice}")
        return
    if out.exists() and not out.is_dir():
        raise BenchmarkError(f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    tables.write_atomic(path, json.dumps(settings, indent=1) + "\n")


def load_records(out: Path) -> list[dict[str, Any]]:
    """The records of ``results.jsonl``, the last one of each (pair, seed) (a torn last line,
    from a kill during the write, is dropped with a warning)."""
    path = out / RESULTS
    if not path.is_file():
        return []
    latest: dict[tuple[str, int], dict[str, Any]] = {}
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            latest[(rec["pair"], rec["seed"])] = rec
        except (ValueError, KeyError, TypeError):
            log.warning("%s:%d: not a record, ignored (an interrupted write?)", path, number)
    return list(latest.values())


def _end_torn_line(path: Path) -> None:
    """End a last line cut short by a kill, so that the next record starts a line of its own."""
    if path.is_file() and path.stat().st_size > 0:
        with open(path, "rb+") as f:
            f.seek(-1, os.SEEK_END)
            if f.read(1) != b"\n":
                f.write(b"\n")


def _finished(rec: dict[str, Any], retry_errors: bool) -> bool:
    """Whether a recorded run is not run again: skipped ones are (the cap may have changed),
    errors with `retry_errors`."""
    return rec.get("status") == "ok" or (rec.get("status") == "error" and not retry_errors)


def _ignore_sigint() -> None:
    # The main process handles Ctrl-C and ends the workers; they must not die half-way alone.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _context() -> Any:
    """forkserver where it exists (no fork of a process running Rust threads), else spawn."""
    return mp.get_context("forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn")


def _terminate(executor: ProcessPoolExecutor) -> None:
    """End the worker processes now (``shutdown`` alone waits for the running tasks)."""
    # The executor has no public way to stop running workers before Python 3.14.
    for process in list(getattr(executor, "_processes", {}).values()):
        process.terminate()
    executor.shutdown(wait=False, cancel_futures=True)


Run = Callable[[Task], dict[str, Any]]
"""What a worker does with a task (:func:`run_task`; a module-level function, for pickling)."""


def _sigterm_as_interrupt(signum: int, frame: Any) -> None:
    # `kill` ends the run like Ctrl-C: the workers are ended too, not left running alone.
    raise KeyboardInterrupt


def _in_pool(tasks: Sequence[Task], workers: int, record: Callable[[dict[str, Any]], None],
             run: Run) -> list[Task]:
    """Run `tasks` on `workers` processes; returns those lost to a dead worker process."""
    executor = ProcessPoolExecutor(workers, mp_context=_context(), initializer=_ignore_sigint)
    lost: list[Task] = []
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _sigterm_as_interrupt) if main else None
    try:
        futures: dict[Future[dict[str, Any]], Task] = {
            executor.submit(run, t): t for t in tasks}
        for future in as_completed(futures):
            try:
                record(future.result())
            except BrokenProcessPool:
                lost.append(futures[future])
    except BaseException:
        _terminate(executor)
        raise
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
    executor.shutdown(wait=True)
    return lost


def execute(tasks: Sequence[Task], workers: int, record: Callable[[dict[str, Any]], None],
            run: Run = run_task) -> None:
    """`run` every task, on `workers` processes (0: here), handing each record to `record`
    as it comes; a task whose process dies is recorded as an error."""
    if workers == 0 or not tasks:
        for task in tasks:
            record(run(task))
        return
    # Even one worker is a process of its own: the Rust calls do not check for Ctrl-C (an
    # exact evaluation can take minutes), the main process does at once.
    lost = _in_pool(tasks, min(workers, len(tasks)), record, run)
    # A dead worker breaks the whole pool: run what it took down alone, one process each, so
    # that only the run that kills its process is recorded as an error.
    for task in lost:
        if _in_pool([task], 1, record, run):
            record({"pair": task.pair.id, "seed": task.seed, "model": task.pair.model,
                    "formula": task.pair.formula, "budget": task.budget.to_dict(),
                    "status": "error", "storm_pmax": task.pair.storm_pmax,
                    "error": "the worker process died (killed, or out of memory?)"})


def _seed_list(seeds: int | Iterable[int]) -> list[int]:
    if isinstance(seeds, bool):
        raise ValueError(f"seeds must be a count or a list of seeds, got {seeds!r}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise ValueError(f"seeds must be at least 1, got {seeds}")
        return list(range(seeds))
    out = list(seeds)
    if not out or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in out):
        raise ValueError(f"seeds must be non-negative integers, got {out!r}")
    return out


def run_benchmark(
    folder: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    steps: int | None = None,
    episodes: int | None = None,
    seeds: int | Iterable[int] = 1,
    workers: int = 1,
    filter: str | None = None,
    max_states: int | None = None,
    checkpoints: int = CHECKPOINTS,
    force: bool = False,
    retry_errors: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Train and evaluate every (model, formula) pair of `folder` with the library's defaults.

    Each pair runs once per seed (`seeds`: a count, seeds 0…n−1, or a list), for `steps`
    steps (episodes = ⌈steps / horizon⌉; default 10⁶) or `episodes`, on `workers` processes
    (0: in this process, where Ctrl-C waits for the running Rust call).
    `filter` (a regular expression, ``re.search``) selects pair ids; pairs whose model or
    product has more than `max_states` states are skipped with a note; the greedy policy is
    evaluated exactly at `checkpoints` log-spaced points of each run. Results go to `out`
    (default ``runs/benchmark-<folder name>``): runs recorded there already are skipped
    (``retry_errors`` reruns the failed ones; `force` starts over). Returns the content of
    ``results.json``. Ctrl-C raises :class:`BenchmarkInterrupted` after writing the tables.
    """
    if steps is None and episodes is None:
        steps = DEFAULT_STEPS
    budget = Budget(steps=steps, episodes=episodes)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers must be a non-negative integer, got {workers!r}")
    for name, value in (("max_states", max_states), ("checkpoints", checkpoints)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                  or value < 1):
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    seed_list = _seed_list(seeds)
    root = Path(folder)
    every = read_folder(root)
    pairs = select(every, filter)
    if not pairs:
        raise BenchmarkError(f"no pair id of {root} matches --filter {filter!r} "
                             f"(the folder has {len(every)} pairs)")
    target = Path(out) if out is not None else Path("runs") / f"benchmark-{root.resolve().name}"
    settings = _settings(budget)
    _prepare(target, settings, force)
    done = {(r["pair"], r["seed"]) for r in load_records(target) if _finished(r, retry_errors)}
    tasks = [Task(p, s, budget, max_states, checkpoints) for s in seed_list for p in pairs
             if (p.id, s) not in done]
    total = len(pairs) * len(seed_list)
    log.info("%d pairs x %d seeds: %d runs recorded already, %d to run", len(pairs),
             len(seed_list), total - len(tasks), len(tasks))
    order = {p.id: i for i, p in enumerate(pairs)}
    _end_torn_line(target / RESULTS)
    with open(target / RESULTS, "a", encoding="utf-8") as sink, \
            progress_bar(progress, total=total, initial=total - len(tasks), unit="run",
                         desc="benchmark") as bar:
        def record(rec: dict[str, Any]) -> None:
            sink.write(json.dumps(rec) + "\n")
            sink.flush()
            os.fsync(sink.fileno())
            bar.update(1)
            log.info("%s", tables.one_line(rec))

        try:
            execute(tasks, workers, record)
        except KeyboardInterrupt:
            tables.write(target, load_records(target), settings, order)
            keys = {(p.id, s) for p in pairs for s in seed_list}
            finished = sum(1 for r in load_records(target)
                           if (r["pair"], r["seed"]) in keys and _finished(r, retry_errors))
            raise BenchmarkInterrupted(target, finished, total) from None
    return tables.write(target, load_records(target), settings, order)
