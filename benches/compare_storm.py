"""``ldgba-rl check`` against Storm's ``Pmax=? [φ]`` on the same models, side by side, from the
PRISM file and from Storm's DRN export of it.

Each side runs in its own process, one after the other (never two at once), and reports its
model build (or read) time, its check time, its value and its peak RSS:

- Storm, PRISM row (stormpy): parse, ``build_model`` with the property (Storm builds only the
  labels it needs, as its command line does, and makes a reachability target absorbing),
  ``model_checking`` in sound mode with precision 1e-10 (as ``benchmarks/storm_reference.py``;
  LTL through Storm's automaton pipeline, a plain ``F`` through its reachability engine);
- ours, PRISM row: what ``ldgba-rl check`` does, ``ldgba_rl.models.load_model`` with
  ``build_only`` the formula's labels (Storm builds those labels alone, no state valuations,
  no choice labels, then hands the model to the core as arrays), then ``check`` (LTL to
  LDGBA, product, maximal end components, interval iteration);
- Storm, DRN row: ``build_model_from_drn`` of Storm's own DRN export, then the same check;
- ours, DRN row: ``MDP.from_drn`` (the core's reader) of the same file, then ``check``.

The DRN files are Storm's export of each model with every label, the choice labels and the
state valuations (what ``MDP.from_prism`` builds), written once into ``--drn-dir`` (a
temporary directory by default; an existing file there is reused) and not timed.

    python benches/compare_storm.py                  # every model below
    python benches/compare_storm.py --models durable --pairs 3 --drn-dir /tmp/drn

The models: ``durable`` (516,217 states, psg-mit/mungojerrie ``examples/durable.prism``) and
``durable-1m`` (the same file with more uses per shirt, ``benchmarks/models/scale/``; see
``benchmarks/README.md``). Results are in ``docs/performance.md`` ("At scale").
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "benchmarks" / "models"

# name: (file, [(our formula, Storm's formula)])
CASES = {
    "durable": (MODELS / "mungojerrie" / "durable.prism",
                [("F stop", 'F "stop"'), ("FG stop", 'F (G "stop")')]),
    "durable-1m": (MODELS / "scale" / "durable-1m.prism",
                   [("F stop", 'F "stop"'), ("FG stop", 'F (G "stop")')]),
}

STORM = """
import json, resource, sys, time
import stormpy
path, formula = sys.argv[1], sys.argv[2]
t = time.perf_counter()
program = stormpy.parse_prism_program(path, prism_compatibility=True)
props = stormpy.parse_properties(f"Pmax=? [{formula}]", program)
model = stormpy.build_model(program, props)
build = time.perf_counter() - t
env = stormpy.environments.sound()  # as benchmarks/storm_reference.py
for solver in (env.solver().min_max(), env.solver().native()):
    solver.precision = stormpy.Rational("1/10000000000")
    solver.relative_termination_criterion = False
t = time.perf_counter()
result = stormpy.model_checking(model, props[0], only_initial_states=True, environment=env)
value = float(result.get_value(model.initial_states[0]))
check = time.perf_counter() - t
print(json.dumps({"states": model.nr_states, "transitions": model.nr_transitions,
                  "build": build, "check": check, "value": value,
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

OURS = """
import json, resource, sys, time
from ldgba_rl import Automaton, exact, models
path, formula = sys.argv[1], sys.argv[2]
aut = Automaton.from_ltl(formula)
t = time.perf_counter()
mdp = models.load_model(path, build_only=list(aut.aps))
build = time.perf_counter() - t
t = time.perf_counter()
result = exact.check(mdp, aut)
check = time.perf_counter() - t
print(json.dumps({"states": mdp.num_states, "transitions": mdp.num_transitions,
                  "product_states": result["product_states"], "build": build, "check": check,
                  "value": result["max_p_phi"],
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

STORM_DRN = """
import json, resource, sys, time
import stormpy
path, formula = sys.argv[1], sys.argv[2]
t = time.perf_counter()
model = stormpy.build_model_from_drn(path)
build = time.perf_counter() - t
props = stormpy.parse_properties(f"Pmax=? [{formula}]")
env = stormpy.environments.sound()
for solver in (env.solver().min_max(), env.solver().native()):
    solver.precision = stormpy.Rational("1/10000000000")
    solver.relative_termination_criterion = False
t = time.perf_counter()
result = stormpy.model_checking(model, props[0], only_initial_states=True, environment=env)
value = float(result.get_value(model.initial_states[0]))
check = time.perf_counter() - t
print(json.dumps({"states": model.nr_states, "transitions": model.nr_transitions,
                  "build": build, "check": check, "value": value,
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

OURS_DRN = """
import json, resource, sys, time
from ldgba_rl import MDP, Automaton, exact
path, formula = sys.argv[1], sys.argv[2]
aut = Automaton.from_ltl(formula)
t = time.perf_counter()
mdp = MDP.from_drn(path)
build = time.perf_counter() - t
t = time.perf_counter()
result = exact.check(mdp, aut)
check = time.perf_counter() - t
print(json.dumps({"states": mdp.num_states, "transitions": mdp.num_transitions,
                  "product_states": result["product_states"], "build": build, "check": check,
                  "value": result["max_p_phi"],
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""

# Storm's DRN export of a PRISM model, as MDP.from_prism builds it (not timed).
EXPORT = """
import sys
import stormpy
from ldgba_rl import models
path, out = sys.argv[1], sys.argv[2]
program = stormpy.parse_prism_program(path, prism_compatibility=True)
model = stormpy.build_model(program, options=models._builder_options(stormpy))
options = stormpy.io.DirectEncodingExporterOptions()
options.allow_placeholders = False
stormpy.io.export_to_drn(model, out, options=options)
"""


def run(code: str, path: Path, formula: str) -> dict[str, float]:
    """One side in a fresh process; its JSON line."""
    out = subprocess.run([sys.executable, "-c", code, str(path), formula], check=True,
                         capture_output=True, text=True)
    result: dict[str, float] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def median(rows: list[dict[str, float]], key: str) -> float:
    return statistics.median(r[key] for r in rows)


def drn_of(path: Path, directory: Path) -> Path:
    """Storm's DRN export of ``path`` in ``directory`` (written once, in its own process)."""
    out = directory / f"{path.stem}.drn"
    if not out.exists():
        subprocess.run([sys.executable, "-c", EXPORT, str(path), str(out)], check=True)
    return out


def row(name: str, source: str, formula: str, storm_rows: list[dict[str, float]],
        our_rows: list[dict[str, float]]) -> str:
    """One table row: medians of each side's runs."""
    s, o = storm_rows[0], our_rows[0]
    if abs(s["value"] - o["value"]) > 1e-6:
        print(f"DISAGREE on {name} ({source}) {formula}: Storm {s['value']}, ours {o['value']}",
              file=sys.stderr)
    return (f"| {name} | {source} | {int(o['states']):,} | `{formula}` | "
            f"{median(storm_rows, 'build'):.2f} | {median(storm_rows, 'check'):.2f} | "
            f"{median(storm_rows, 'rss_mb'):.0f} | {median(our_rows, 'build'):.2f} | "
            f"{median(our_rows, 'check'):.2f} | {median(our_rows, 'rss_mb'):.0f} | "
            f"{int(o['product_states']):,} | {s['value']:.6f} | {o['value']:.6f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", nargs="*", default=list(CASES), choices=list(CASES))
    ap.add_argument("--pairs", type=int, default=1, help="runs of each side (medians shown)")
    ap.add_argument("--inputs", nargs="*", default=["prism", "drn"], choices=["prism", "drn"],
                    help="which rows: from the PRISM file, from Storm's DRN export")
    ap.add_argument("--drn-dir", type=Path, help="where the DRN exports are kept (default: a "
                    "temporary directory)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="compare-storm-") as tmp:
        drn_dir = args.drn_dir or Path(tmp)
        drn_dir.mkdir(parents=True, exist_ok=True)
        print("| model | input | states | formula | Storm build s | Storm check s | "
              "Storm RSS MB | ours build s | ours check s | ours RSS MB | product states | "
              "Storm value | our value |")
        print("| --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | "
              "---: | ---: |")
        for name in args.models:
            path, pairs = CASES[name]
            for source in args.inputs:
                model = path if source == "prism" else drn_of(path, drn_dir)
                storm_code, our_code = (STORM, OURS) if source == "prism" else (STORM_DRN,
                                                                                 OURS_DRN)
                for ours_f, storm_f in pairs:
                    storm_rows, our_rows = [], []
                    for _ in range(args.pairs):
                        storm_rows.append(run(storm_code, model, storm_f))
                        our_rows.append(run(our_code, model, ours_f))
                    print(row(name, source, ours_f, storm_rows, our_rows), flush=True)


if __name__ == "__main__":
    main()
