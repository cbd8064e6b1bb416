"""ldgba-rl against Mungojerrie's Q-learning on the same PRISM models and HOA automata (not CI).

Usage: ``python benches/compare_mungojerrie.py [--quick] [--pairs 3] [--sizes small,medium,large]
[--json OUT.json]`` with ldgba_rl (and stormpy, for ``.prism`` input) in the running interpreter.

Mungojerrie (psg-mit/mungojerrie, C++; Hahn et al.) is taken from ``--mungojerrie PATH`` or
the environment variable ``MUNGOJERRIE`` (a built binary); otherwise it is built into
``--build-dir`` (default: a folder in the temp directory, reused by later runs) from the source
tree in ``MUNGOJERRIE_SRC``, or from a clone of its public repository at the commit our
benchmark manifest records. The build needs Debian's bison, flex, autoconf, automake,
libtool and libboost-{program-options,serialization,filesystem,system}-dev.

Both learners get the same model file and the same HOA automaton from Mungojerrie's examples
(benchmarks/models/mungojerrie/), the same episodes × episode length, the multi-discount reward
with the same discounts (γ = 0.99999 for non-accepting moves, γ_B = 0.99 for accepting ones:
Mungojerrie's defaults), a constant learning rate α = 0.1 (its default), exploration ε from 0.1
(its default) linearly down to 0 over the run (its ``--linear-explore-decay 0``: with a
constant ε neither side's greedy policy reaches the frozen lake's goal within 20 000 episodes),
Q = 0 initially (``--q-init``) and every episode from the initial state. Our product is the
standard one by default (``--mode``): like Mungojerrie's, a move its automaton rejects leads to
a rejecting sink, where the episode ends. (The relaxed product lets such a move through at a
cost β·(1 − γ_B) instead; on the frozen lake, whose holes do not stop the walker, at β = 1 that
buys a shorter walk to the goal through the holes, and ``p_exact`` stays 0.) Mungojerrie runs
``-l Q --reward-type multi-discount --learn-stats``; ours ``ldgba-rl train`` with ``--set
reward="multi-discount"`` and the rest spelled out as ``--set``, so neither side depends on a
default. Episodes end early when the automaton enters its trap (Mungojerrie) or the standard
product's sink (ours), so each side's steps/s counts the steps it really took: Mungojerrie's
``Number of steps`` over the time between its "automaton built" and "learning complete" stamps,
ours ``steps`` over ``seconds`` of report.json (the training loop alone).

Quality: the exact satisfaction probability of each side's learned policy. Mungojerrie prints
its own ("Probability for tol 0": the Markov chain of its greedy strategy, ties mixed, model
checked; on larger models this check can take far longer than the learning, so it is stopped
``--verify-limit`` seconds after the learning and its p is then missing); ours is ``p_exact``,
the exact analysis of the greedy policy in our product (as in report.json's exact block).

Each run is its own process; peak RSS is that process's own (``wait4``). Runs alternate
(Mungojerrie, ours, Mungojerrie, ours, ...) and the table shows medians over the pairs.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
MODELS = REPO / "benchmarks" / "models" / "mungojerrie"
UPSTREAM = "https://github.com/psg-mit/mungojerrie"
COMMIT = "16aac17f2146dad0fae204dbff962ef14ac8e0ff"
"""The commit of Mungojerrie's examples in benchmarks/manifest.toml."""
LIBS = "-lboost_program_options -lboost_serialization -lboost_filesystem -lboost_system"
GAMMA, GAMMA_B, ALPHA, EPSILON = 0.99999, 0.99, 0.1, 0.1
Q_INIT = [0.0]
"""Initial Q value of both sides (``--q-init``; Mungojerrie's ``--init-value``)."""


@dataclass(frozen=True)
class Case:
    """One model and automaton with its budget (full and quick)."""

    name: str
    model: str
    hoa: str
    episodes: int
    horizon: int
    quick_episodes: int
    quick_horizon: int


CASES = {
    "small": Case("small", "frozenLarge.prism", "frozen.hoa", 20_000, 100, 2_000, 50),
    "medium": Case("medium", "doublegrid.prism", "doublegrid.hoa", 20_000, 200, 2_000, 100),
    "large": Case("large", "durable.prism", "durable.hoa", 2_000, 1_000, 100, 500),
}
"""≈10² states (64, an 8×8 frozen lake), 10³–10⁴ (1296, two robots on a grid), ≥ 5·10⁵
(516,106, shirts to wear out)."""


# ---------------------------------------------------------------- the Mungojerrie binary


def build_mungojerrie(build_dir: Path) -> Path:
    """Build Mungojerrie into `build_dir` (source from MUNGOJERRIE_SRC, else a clone)."""
    binary = build_dir / "build" / "mungojerrie"
    if binary.exists():
        return binary
    src = Path(os.environ["MUNGOJERRIE_SRC"]) if os.environ.get("MUNGOJERRIE_SRC") else None
    if src is None:
        src = build_dir / "src"
        if not (src / "configure.ac").exists():
            print(f"cloning {UPSTREAM} at {COMMIT[:12]} ...", file=sys.stderr)
            subprocess.run(["git", "clone", "-q", UPSTREAM, str(src)], check=True)
            subprocess.run(["git", "-C", str(src), "checkout", "-q", COMMIT], check=True)
    for tool in ("autoreconf", "bison", "flex", "libtoolize", "make"):
        if shutil.which(tool) is None:
            sys.exit(f"building Mungojerrie needs '{tool}' (Debian: bison flex autoconf automake "
                     "libtool libboost-{program-options,serialization,filesystem,system}-dev); "
                     "or point MUNGOJERRIE at a built binary")
    if not (src / "configure").exists():
        # autoreconf writes into the source tree: work on a copy of a foreign one.
        if os.environ.get("MUNGOJERRIE_SRC"):
            shutil.copytree(src, build_dir / "src", dirs_exist_ok=True)
            src = build_dir / "src"
        subprocess.run(["autoreconf", "-fi"], cwd=src, check=True, capture_output=True)
    out = build_dir / "build"
    out.mkdir(parents=True, exist_ok=True)
    print(f"building Mungojerrie in {out} (a few minutes) ...", file=sys.stderr)
    subprocess.run([str(src / "configure"), "--enable-silent-rules", "--with-or-tools=no",
                    "--with-spot=no", "--with-owl=no", "--with-epmc-mj=no", "--disable-shared",
                    "CXXFLAGS=-O3 -DNDEBUG", "CFLAGS=-O3 -DNDEBUG"],
                   cwd=out, check=True, capture_output=True)
    subprocess.run(["make", f"-j{os.cpu_count() or 1}", f"LIBS={LIBS}"], cwd=out, check=True,
                   capture_output=True)
    return binary


def find_mungojerrie(arg: str | None, build_dir: Path) -> Path:
    """The binary: `arg`, else $MUNGOJERRIE, else one built into `build_dir`."""
    given = arg or os.environ.get("MUNGOJERRIE")
    if given:
        path = Path(given)
        if not path.is_file():
            sys.exit(f"no Mungojerrie binary at {path}")
        return path
    return build_mungojerrie(build_dir)


# ---------------------------------------------------------------- one run in its own process


def run_child(cmd: list[str], cwd: Path, marker: str | None = None,
              limit: float | None = None) -> tuple[str, float, float, float, bool]:
    """Run `cmd`; its stdout, wall seconds, the peak RSS (MiB) and CPU seconds of that
    process alone, and whether it was stopped: `limit` seconds after `marker` appeared in
    its output (None: no limit)."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=err, text=True)
        since, stopped = None, False
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG if limit else 0)
            if pid:
                break
            time.sleep(0.2)
            if since is None:
                out.seek(0)
                since = time.perf_counter() if (marker or "") in out.read() else None
            elif time.perf_counter() - since > (limit or 0.0):
                os.kill(proc.pid, signal.SIGKILL)  # not proc.kill(): it would reap the pid
                stopped = True
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    if proc.returncode != 0 and not stopped:
        raise RuntimeError(f"{cmd[0]} exited with {proc.returncode}:\n{stdout[-2000:]}"
                           f"\n{stderr[-2000:]}")
    return stdout, wall, usage.ru_maxrss / 1024, usage.ru_utime + usage.ru_stime, stopped


STAMP = re.compile(r"^@ ([0-9.eE+-]+) s: (.*)$", re.M)


def grab(pattern: str, text: str) -> str:
    """The first group of `pattern` in Mungojerrie's output; a clear error if it is missing."""
    found = re.search(pattern, text, re.M)
    if found is None:
        raise RuntimeError(f"Mungojerrie's output has no line matching {pattern!r}:\n{text}")
    return found.group(1)


def mungojerrie_run(binary: Path, case: Case, episodes: int, horizon: int, seed: int,
                    limit: float, work: Path) -> dict[str, Any]:
    """One Mungojerrie Q-learning run: steps, learning seconds, peak RSS, its probability."""
    cmd = [str(binary), str(MODELS / case.model), "--parity", str(MODELS / case.hoa),
           "-l", "Q", "--reward-type", "multi-discount", "--ep-number", str(episodes),
           "--ep-length", str(horizon), "--learn-stats", "--discount", str(GAMMA),
           "--gammaB", str(GAMMA_B), "--alpha", str(ALPHA), "--explore", str(EPSILON),
           "--linear-explore-decay", "0",
           "--init-value", str(Q_INIT[0]), "--tolerance", "0", "--seed", str(seed + 1)]
    stdout, wall, rss, cpu, stopped = run_child(cmd, work, "learning complete", limit)
    stamps = STAMP.findall(stdout)
    # The last stamp before learning is the automaton's; then "learning complete".
    done = next(i for i, (_, what) in enumerate(stamps) if "learning complete" in what)
    seconds = float(stamps[done][0]) - float(stamps[done - 1][0])
    return {"steps": int(grab(r"^Number of steps: (\d+)", stdout)), "seconds": seconds,
            "wall": wall, "cpu": cpu, "peak_rss_mb": rss,
            "p": None if stopped else float(grab(r"^Probability for tol 0 is: (\S+)", stdout)),
            "verification_stopped_after": limit if stopped else None,
            "model_states": int(grab(r"the environment has \d+ nodes, (\d+) of which", stdout))}


def ours_run(case: Case, episodes: int, horizon: int, seed: int, mode: str,
             work: Path) -> dict[str, Any]:
    """One ``ldgba-rl train`` run on the same model and HOA file, same budget and reward."""
    folder = work / f"ours-{case.name}-{seed}"
    sets = {"reward": '"multi-discount"', "mode": f'"{mode}"', "episodes": episodes,
            "horizon": horizon, "seed": seed, "gamma": GAMMA, "gamma_b": GAMMA_B,
            "learning_rate": f"{{kind=\"constant\",value={ALPHA}}}",
            "exploration": f"{{kind=\"linear\",start={EPSILON},end=0.0,fraction=1.0}}",
            "zero_cost_exploration": 0.0, "random_start": "false", "q_init": Q_INIT[0],
            # One update per step, as Mungojerrie's learner does.
            "counterfactual": "false"}
    cmd = [sys.executable, "-m", "ldgba_rl", "train", str(MODELS / case.model),
           "--formula", str(MODELS / case.hoa), "--out", str(folder), "--force",
           "--no-progress", "--exact", "never"]
    for key, value in sets.items():
        cmd += ["--set", f"{key}={value}"]
    _, wall, rss, cpu, _ = run_child(cmd, work)
    rep = json.loads((folder / "report.json").read_text())
    assert rep["reward_mode"] == "multi-discount", rep["reward_mode"]
    # p_exact apart (the same figure as report.json's exact block, without its optimum of the
    # discounted objective, which value iteration at γ = 0.99999 takes minutes to reach).
    out, _, _, _, _ = run_child([sys.executable, __file__, "--evaluate", str(folder)], work)
    shutil.rmtree(folder, ignore_errors=True)
    return {"steps": rep["steps"], "seconds": rep["seconds"], "wall": wall, "cpu": cpu,
            "peak_rss_mb": rss,
            **json.loads(out.splitlines()[-1]), "product_states": rep["product"]["states"],
            "timings": rep.get("timings")}


def evaluate_worker(folder: Path) -> dict[str, Any]:
    """Exact Pr(φ) of a run folder's greedy policy, and the model's max Pr(φ)."""
    from ldgba_rl import Policy, evaluate, feasibility

    policy = Policy.load(folder / "policy.json")
    product = policy.product
    ev = evaluate(product, policy)
    return {"p": ev.p_exact, "max_p_phi": feasibility(product.mdp, product.automaton).max_p_phi}


# ---------------------------------------------------------------- driver


def median(runs: list[dict[str, Any]], key: str) -> float | None:
    """The median of `key` over the `runs` that have it (None if none has)."""
    values = [r[key] for r in runs if r[key] is not None]
    return statistics.median(values) if values else None


def probs(runs: list[dict[str, Any]]) -> str:
    """Each run's probability, "—" where Mungojerrie's verification was stopped."""
    return ", ".join("—" if r["p"] is None else f"{r['p']:.3f}" for r in runs)


def rate(run: dict[str, Any]) -> float:
    """Steps per second of the learning loop."""
    return float(run["steps"] / run["seconds"])


def compare(binary: Path, case: Case, pairs: int, quick: bool, mode: str, limit: float,
            work: Path) -> dict[str, Any]:
    """Alternate Mungojerrie and ours `pairs` times on `case`; every run and the medians."""
    episodes = case.quick_episodes if quick else case.episodes
    horizon = case.quick_horizon if quick else case.horizon
    mj, ours = [], []
    for k in range(pairs):
        mj.append(mungojerrie_run(binary, case, episodes, horizon, k, limit, work))
        ours.append(ours_run(case, episodes, horizon, k, mode, work))
        print(f"  {case.name} pair {k + 1}: Mungojerrie {rate(mj[-1]):,.0f} steps/s "
              f"p={probs(mj[-1:])}; ours {rate(ours[-1]):,.0f} steps/s p={probs(ours[-1:])}",
              file=sys.stderr, flush=True)
    for r in mj + ours:
        r["steps_per_second"] = rate(r)
    ratios = [o["steps_per_second"] / m["steps_per_second"] for m, o in zip(mj, ours)]
    return {
        "case": case.name, "model": case.model, "hoa": case.hoa,
        "model_states": mj[0]["model_states"], "product_states": ours[0]["product_states"],
        "episodes": episodes, "horizon": horizon, "mode": mode,
        "mungojerrie": mj, "ours": ours, "ratios": ratios,
        "median": {
            "mungojerrie_steps_per_second": median(mj, "steps_per_second"),
            "ours_steps_per_second": median(ours, "steps_per_second"),
            "ratio": statistics.median(ratios),
            "mungojerrie_peak_rss_mb": median(mj, "peak_rss_mb"),
            "ours_peak_rss_mb": median(ours, "peak_rss_mb"),
            "mungojerrie_p": median(mj, "p"), "ours_p": median(ours, "p"),
            "mungojerrie_steps": median(mj, "steps"), "ours_steps": median(ours, "steps"),
        },
    }


def table(rows: list[dict[str, Any]]) -> str:
    """The Markdown table of the medians."""
    head = ("model", "states", "episodes × L", "MJ steps/s", "ours steps/s", "ratio",
            "ratios of the pairs", "MJ peak MiB", "ours peak MiB", "MJ p (pairs)",
            "ours p_exact (pairs)")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        m = r["median"]
        lines.append("| " + " | ".join((
            r["model"], f"{r['model_states']:,}", f"{r['episodes']:,} × {r['horizon']:,}",
            f"{m['mungojerrie_steps_per_second']:,.0f}", f"{m['ours_steps_per_second']:,.0f}",
            f"**{m['ratio']:.0f}×**", ", ".join(f"{x:.0f}" for x in r["ratios"]),
            f"{m['mungojerrie_peak_rss_mb']:.1f}", f"{m['ours_peak_rss_mb']:.1f}",
            probs(r["mungojerrie"]), probs(r["ours"]))) + " |")
    return "\n".join(lines)


def main() -> None:
    """Find or build Mungojerrie, run the pairs per size, print the table, write the JSON."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Budgets (episodes × length; quick in brackets): " + "; ".join(
            f"{c.name} {c.model} + {c.hoa}: {c.episodes} × {c.horizon} "
            f"[{c.quick_episodes} × {c.quick_horizon}]" for c in CASES.values()))
    parser.add_argument("--sizes", default="small,medium,large",
                        help="comma-separated among " + ", ".join(CASES))
    parser.add_argument("--pairs", type=int, default=3, help="alternating runs per size")
    parser.add_argument("--quick", action="store_true",
                        help="small budgets, one pair (unless --pairs), small and medium only "
                        "(unless --sizes)")
    parser.add_argument("--mungojerrie", metavar="PATH",
                        help="a built Mungojerrie binary (default: $MUNGOJERRIE, else build it)")
    parser.add_argument("--build-dir", type=Path,
                        default=Path(tempfile.gettempdir()) / "ldgba-mungojerrie",
                        help="where Mungojerrie is built and kept")
    parser.add_argument("--mode", default="standard", choices=("standard", "relaxed"),
                        help="our product (default standard: like Mungojerrie's, a move "
                        "the automaton rejects ends in a sink; relaxed: it costs β instead)")
    parser.add_argument("--verify-limit", type=float, default=180.0, metavar="S",
                        help="stop Mungojerrie's check of its learned strategy S seconds after "
                        "its learning (its p is then missing; default 180)")
    parser.add_argument("--q-init", type=float, default=0.0, metavar="Q",
                        help="initial Q value of both sides (default 0, Mungojerrie's default)")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write every run here")
    parser.add_argument("--evaluate", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.evaluate:
        print(json.dumps(evaluate_worker(args.evaluate)))
        return
    argv = sys.argv[1:]
    if args.quick and "--pairs" not in argv:
        args.pairs = 1
    if args.quick and "--sizes" not in argv:
        args.sizes = "small,medium"
    names = [s.strip() for s in args.sizes.split(",") if s.strip()]
    unknown = [n for n in names if n not in CASES]
    if unknown:
        parser.error(f"unknown size(s) {', '.join(unknown)}; choose among {', '.join(CASES)}")
    Q_INIT[0] = args.q_init
    binary = find_mungojerrie(args.mungojerrie, args.build_dir)
    load_before = os.getloadavg()
    print(f"load average before: {load_before[0]:.2f} on {os.cpu_count()} cores", file=sys.stderr)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            rows.append(compare(binary, CASES[name], args.pairs, args.quick, args.mode,
                                args.verify_limit, Path(tmp)))
    load_after = os.getloadavg()
    print(table(rows))
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps({"quick": args.quick, "pairs": args.pairs,
                                         "q_init": args.q_init, "mode": args.mode,
                                         "load_before": load_before[0],
                                         "load_after": load_after[0], "rows": rows},
                                        indent=2) + "\n")


if __name__ == "__main__":
    main()
