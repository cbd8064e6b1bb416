"""``ldgba-rl benchmark DIR``: every (model, formula) pair of a folder, trained with the
library's defaults and evaluated exactly (docs/benchmark.md).

    from ldgba_rl.benchmark import run_benchmark
    results = run_benchmark("benchmarks", "runs/bench", steps=10**6, seeds=3, workers=2)
"""

from ldgba_rl.benchmark.folder import BenchmarkError, Pair, read_folder
from ldgba_rl.benchmark.pair_run import Budget, Task, run_task
from ldgba_rl.benchmark.runner import BenchmarkInterrupted, load_records, run_benchmark

__all__ = [
    "BenchmarkError",
    "BenchmarkInterrupted",
    "Budget",
    "Pair",
    "Task",
    "load_records",
    "read_folder",
    "run_benchmark",
    "run_task",
]
