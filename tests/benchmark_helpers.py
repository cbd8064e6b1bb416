"""Worker functions for tests/test_benchmark_runner.py: module-level, so that a worker
process started by forkserver or spawn can import them."""

from __future__ import annotations

import os
from typing import Any

from ldgba_rl.benchmark import Task, run_task


def die_on_pair_named_die(task: Task) -> dict[str, Any]:
    """Kill the worker process for the pair ``die``; run the others."""
    if task.pair.id == "die":
        os._exit(3)
    return run_task(task)


def note_pid_and_sleep(task: Task) -> dict[str, Any]:
    """Write this worker's pid beside the pair's model file, then sleep (a run that would
    take minutes)."""
    import time
    from pathlib import Path

    (Path(task.pair.model_file).parent / f"pid-{os.getpid()}").write_text("")
    time.sleep(120)
    return run_task(task)
