"""Storm's reference values for the benchmark manifest.

For every PRISM pair of ``manifest.toml`` this builds the model with stormpy (all labels and
choice labels, the manifest's constants), computes ``Pmax=? [φ]`` from the initial state in
Storm's sound mode (LTL through Storm's Spot support; for a DTMC ``P=? [φ]``), and writes the
value into the manifest (``pmax``) and, with the model's size and the build/check times, into
``reference.json`` beside it.

    python3 benchmarks/storm_reference.py            # check, print, change nothing
    python3 benchmarks/storm_reference.py --write    # ... and update manifest + reference.json
    python3 benchmarks/storm_reference.py --only mungojerrie/frozenSmall --write
    python3 benchmarks/storm_reference.py --export OUTDIR   # DRN (+ explicit) files of the models
    python3 benchmarks/storm_reference.py --table   # the README's table of pairs
    python3 benchmarks/storm_reference.py --update-readme   # ... written into README.md

:func:`export_model` writes a built model as Storm's DRN (``stormpy.io.export_to_drn``) and as
PRISM explicit files.  stormpy has no explicit-file exporter (only Storm's command line has
``--exportexplicit``), so ``.tra``/``.lab``/``.sta`` are written here, in PRISM's format, from
the matrix and labelling of the model Storm built; the returned dict says so
(``explicit_writer = "storm_reference.py"``).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ltl_syntax import aps, parse, to_storm  # noqa: E402

MANIFEST = HERE / "manifest.toml"
REFERENCE = HERE / "reference.json"
PRECISION = "1/10000000000"  # absolute precision of Storm's sound solvers


def load_manifest(path: Path = MANIFEST) -> dict[str, Any]:
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    data.setdefault("model", [])
    data.setdefault("pair", [])
    return data


def models_by_id(manifest: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {m["id"]: m for m in manifest["model"]}


def sound_environment() -> Any:
    import stormpy

    env = stormpy.environments.sound()
    for solver in (env.solver().min_max(), env.solver().native()):
        solver.precision = stormpy.Rational(PRECISION)
        solver.relative_termination_criterion = False
    return env


def storm_property(formula: str, deterministic: bool) -> str:
    op = "P=?" if deterministic else "Pmax=?"
    return f"{op} [ {to_storm(parse(formula))} ]"


def build(model: dict[str, Any], base: Path = HERE) -> tuple[Any, Any, float]:
    """(program, sparse model, build seconds) of a manifest model entry."""
    import stormpy

    t0 = time.perf_counter()
    # PRISM allows a constant to be used before its definition; Storm only in compatibility mode.
    program = stormpy.parse_prism_program(str(base / model["file"]), prism_compatibility=True)
    constants = model.get("constants", {})
    if constants:
        program, _ = stormpy.instantiate_constants(program, dict(constants))
    options = stormpy.BuilderOptions()
    options.set_build_all_labels()
    options.set_build_choice_labels()
    options.set_build_state_valuations()
    built = stormpy.build_model(program, options=options)
    return program, built, time.perf_counter() - t0


def check(program: Any, built: Any, formula: str, env: Any = None) -> tuple[float, float, str]:
    """(value at the initial state, check seconds, Storm property text)."""
    import stormpy

    labels = set(built.labeling.get_labels())
    missing = aps(parse(formula)) - labels
    if missing:
        raise ValueError(f"formula APs {sorted(missing)} are not labels of the model ({sorted(labels)})")
    if len(built.initial_states) != 1:
        raise ValueError(f"{len(built.initial_states)} initial states")
    deterministic = not built.is_nondeterministic_model
    text = storm_property(formula, deterministic)
    props = stormpy.parse_properties(text, program)
    t0 = time.perf_counter()
    result = stormpy.model_checking(built, props[0], only_initial_states=True,
                                    environment=env or sound_environment())
    value = float(result.get_value(built.initial_states[0]))
    return value, time.perf_counter() - t0, text


def export_model(model: dict[str, Any], outdir: Path, base: Path = HERE,
                 precision: int = 17) -> dict[str, Any]:
    """Export a manifest model, as Storm builds it, to ``outdir``: ``<name>.drn`` written by
    Storm, and ``<name>.tra``/``.lab``/``.sta`` (PRISM explicit format) written from Storm's
    built model.  Returns the paths and the model's size."""
    import stormpy

    _, built, _ = build(model, base)
    outdir.mkdir(parents=True, exist_ok=True)
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", model["id"])
    drn = outdir / f"{name}.drn"
    opts = stormpy.io.DirectEncodingExporterOptions()
    opts.output_precision = precision
    stormpy.io.export_to_drn(built, drn, options=opts)
    tra, lab, sta = (outdir / f"{name}.{ext}" for ext in ("tra", "lab", "sta"))
    write_explicit(built, tra, lab, sta)
    return {"drn": drn, "tra": tra, "lab": lab, "sta": sta, "explicit_writer": "storm_reference.py",
            "states": built.nr_states, "choices": built.nr_choices,
            "transitions": built.nr_transitions,
            "type": "mdp" if built.is_nondeterministic_model else "dtmc"}


def write_explicit(built: Any, tra: Path, lab: Path, sta: Path | None = None) -> None:
    """PRISM's explicit files for a sparse MDP/DTMC built by Storm.

    ``.tra``: an MDP has the header ``states choices transitions`` and lines
    ``s c t p [action]``; a DTMC has ``states transitions`` and lines ``s t p``.
    ``.lab``: ``0="init" 1="deadlock" 2="goal" ...`` then ``s: i j ...`` for labelled states.
    ``.sta``: ``(x,y)`` then ``s:(1,2)``.  Each file starts with the ``# Transitions (MDP)`` /
    ``# Labels`` / ``# States`` comment line of current PRISM exports.
    """
    m = built.transition_matrix
    mdp = built.is_nondeterministic_model
    choice_labels = built.choice_labeling if built.has_choice_labeling() else None
    lines = []
    for s in range(built.nr_states):
        start, end = m.get_row_group_start(s), m.get_row_group_end(s)
        for c, row in enumerate(range(start, end)):
            action = ""
            if choice_labels is not None:
                names = sorted(choice_labels.get_labels_of_choice(row))
                action = " " + names[0] if names else ""
            for e in m.get_row(row):
                p = repr(float(e.value))
                if mdp:
                    lines.append(f"{s} {c} {e.column} {p}{action}")
                else:
                    lines.append(f"{s} {e.column} {p}")
    header = (f"{built.nr_states} {built.nr_choices} {len(lines)}" if mdp
              else f"{built.nr_states} {len(lines)}")
    kind = "MDP" if mdp else "DTMC"
    tra.write_text(f"# Transitions ({kind})\n{header}\n" + "\n".join(lines) + "\n", encoding="utf-8")

    names = sorted(built.labeling.get_labels())
    names = [n for n in ("init", "deadlock") if n in names] + [n for n in names if n not in ("init", "deadlock")]
    index = {n: i for i, n in enumerate(names)}
    out = ["# Labels", " ".join(f'{i}="{n}"' for n, i in index.items())]
    for s in range(built.nr_states):
        ls = sorted(index[n] for n in built.labeling.get_labels_of_state(s))
        if ls:
            out.append(f"{s}: " + " ".join(map(str, ls)))
    lab.write_text("\n".join(out) + "\n", encoding="utf-8")

    if sta is not None and built.has_state_valuations():
        vals = built.state_valuations
        pairs = [re.findall(r"([A-Za-z_][A-Za-z0-9_]*)=([^\s&\]]+)", vals.to_string(s))
                 for s in range(built.nr_states)]
        var_names = [k for k, _ in pairs[0]] if pairs else []
        text = ["# States", "(" + ",".join(var_names) + ")"]
        for s, row in enumerate(pairs):
            text.append(f"{s}:(" + ",".join(v for _, v in row) + ")")
        sta.write_text("\n".join(text) + "\n", encoding="utf-8")


def compute(manifest: dict[str, Any], only: set[str] | None = None,
            base: Path = HERE, verbose: bool = True) -> dict[str, Any]:
    """Storm's value for every PRISM pair (of the models in ``only``, if given)."""
    models = models_by_id(manifest)
    env = sound_environment()
    pairs_of: dict[str, list[dict[str, Any]]] = {}
    for pair in manifest["pair"]:
        if pair.get("kind", "prism") != "prism":
            continue
        if only and pair["model"] not in only and pair["id"] not in only:
            continue
        pairs_of.setdefault(pair["model"], []).append(pair)
    out: dict[str, Any] = {"models": {}, "pairs": {}}
    for mid, pairs in pairs_of.items():
        model = models[mid]
        try:
            program, built, build_s = build(model, base)
        except Exception as exc:  # refused by Storm: every pair of the model is reported
            for pair in pairs:
                out["pairs"][pair["id"]] = {"error": f"{type(exc).__name__}: {exc}"}
            if verbose:
                print(f"{mid:45s} REFUSED {exc}", flush=True)
            continue
        out["models"][mid] = {"type": "mdp" if built.is_nondeterministic_model else "dtmc",
                              "states": built.nr_states, "choices": built.nr_choices,
                              "transitions": built.nr_transitions, "build_s": round(build_s, 4)}
        for pair in pairs:
            try:
                value, check_s, text = check(program, built, pair["formula"], env)
            except Exception as exc:  # refused by Storm: reported, no value
                out["pairs"][pair["id"]] = {"error": f"{type(exc).__name__}: {exc}"}
                if verbose:
                    print(f"{pair['id']:45s} REFUSED {exc}", flush=True)
                continue
            out["pairs"][pair["id"]] = {"pmax": value, "check_s": round(check_s, 4),
                                        "storm_property": text}
            if verbose:
                print(f"{pair['id']:45s} {built.nr_states:7d} states  pmax {value:.10f}  "
                      f"({build_s:.2f}+{check_s:.2f} s)", flush=True)
    return out


def _format_float(x: float) -> str:
    return "nan" if math.isnan(x) else repr(float(x))


def update_manifest(path: Path, results: dict[str, Any]) -> None:
    """Rewrite ``pmax`` of pairs and ``states``/``choices``/``transitions`` of models in place
    (the manifest keeps its comments and layout; each key must already be present)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    current: str | None = None
    for i, line in enumerate(lines):
        if line.startswith("[["):
            current = None
            continue
        m = re.match(r'id\s*=\s*"([^"]*)"', line)
        if m:
            current = m.group(1)
            continue
        if current is None:
            continue
        key = re.match(r"(pmax|states|choices|transitions)\s*=", line)
        if not key:
            continue
        k = key.group(1)
        if k == "pmax" and current in results["pairs"] and "pmax" in results["pairs"][current]:
            lines[i] = f"pmax = {_format_float(results['pairs'][current]['pmax'])}"
        elif k != "pmax" and current in results["models"]:
            lines[i] = f"{k} = {results['models'][current][k]}"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def markdown_table(manifest: dict[str, Any], reference: dict[str, Any] | None = None) -> str:
    """The README's table of pairs: model, states, formula, Storm's pmax, memory."""
    reference = reference or {"pairs": {}}
    models = models_by_id(manifest)
    rows = ["| pair | states | choices | formula (Spot) | pmax | memoryless best | ours |",
            "| --- | ---: | ---: | --- | ---: | ---: | :---: |"]
    for pair in manifest["pair"]:
        if pair["kind"] == "scenario":
            rows.append(f"| {pair['id']} | scenario | | `{pair['formula']}` | – | – | |")
            continue
        m = models[pair["model"]]
        ref = reference["pairs"].get(pair["id"], {})
        md = ref.get("md_max")
        md_text = "–" if md is None else f"{md:.6g}" + (" (memory needed)" if ref.get("needs_memory") else "")
        if reference.get("models", {}).get(pair["model"], {}).get("type") == "dtmc":
            md_text = "DTMC"
        formula = pair["formula"].replace("|", "\\|")
        rows.append(f"| {pair['id']} | {m['states']} | {m['choices']} | `{formula}` | "
                    f"{pair['pmax']:.6g} | {md_text} | {'yes' if pair.get('ours') else ''} |")
    return "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--manifest", type=Path, default=MANIFEST)
    ap.add_argument("--only", nargs="*", help="model or pair ids")
    ap.add_argument("--write", action="store_true", help="update the manifest and reference.json")
    ap.add_argument("--export", type=Path, metavar="DIR",
                    help="export the (selected) models to DRN and explicit files in DIR")
    ap.add_argument("--table", action="store_true", help="print the README's Markdown table")
    ap.add_argument("--update-readme", action="store_true",
                    help="replace the table between the markers of README.md")
    args = ap.parse_args(argv)
    manifest = load_manifest(args.manifest)
    base = args.manifest.resolve().parent
    only = set(args.only) if args.only else None
    if args.table or args.update_readme:
        ref_path = base / REFERENCE.name
        ref = json.loads(ref_path.read_text()) if ref_path.exists() else None
        table = markdown_table(manifest, ref)
        if args.table:
            print(table, end="")
        if args.update_readme:
            readme = base / "README.md"
            text = readme.read_text(encoding="utf-8")
            begin, end = "<!-- BEGIN table -->\n", "<!-- END table -->"
            i, j = text.index(begin) + len(begin), text.index(end)
            readme.write_text(text[:i] + table + text[j:], encoding="utf-8")
        return 0
    if args.export:
        for model in manifest["model"]:
            if only and model["id"] not in only:
                continue
            info = export_model(model, args.export, base)
            print(f"{model['id']:40s} -> {info['drn'].name}, {info['tra'].name}")
        return 0
    results = compute(manifest, only, base)
    refused = [k for k, v in results["pairs"].items() if "error" in v]
    if args.write:
        ref_path = base / REFERENCE.name
        old = json.loads(ref_path.read_text()) if ref_path.exists() else {"models": {}, "pairs": {}}
        import stormpy

        old["models"].update(results["models"])
        for pid, entry in results["pairs"].items():  # keep memoryless.py's fields
            kept = {k: v for k, v in old["pairs"].get(pid, {}).items()
                    if k in ("md_max", "md_policies", "needs_memory")}
            old["pairs"][pid] = {**entry, **kept}
        old["storm"] = {"stormpy": stormpy.__version__, "mode": "sound",
                        "precision": PRECISION, "relative": False}
        ref_path.write_text(json.dumps(old, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        update_manifest(args.manifest, results)
    print(f"{len(results['pairs']) - len(refused)} pairs checked, {len(refused)} refused")
    return 1 if refused else 0


if __name__ == "__main__":
    raise SystemExit(main())
