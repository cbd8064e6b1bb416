"""``check MODEL FILE.hoa`` on Mungojerrie's own automata against Storm's Pmax of their formulas.

Every ``[[hoa]]`` entry of ``manifest.toml`` pairs a PRISM model of ``models/mungojerrie/``
with a HOA file of Mungojerrie's ``examples/`` (as its ``examples/catalog.txt`` pairs them).
This reads the model (``ldgba_rl.models.load_model``) and the automaton
(``Automaton.from_hoa``), computes max Pr(L(automaton)) with ``ldgba_rl.feasibility`` — the
conversion to an LDGBA happens there — and compares it with the reference: Storm's
``Pmax=? [φ]`` of the pair whose formula is the HOA file's ``name:`` (the manifest's ``pmax``),
and with ``check MODEL FORMULA``: the same on our own translation of that formula (handed
over fully parenthesised, as Spot's precedence reads it).

    python3 benchmarks/check_hoa.py              # one line per pair, then the summary
    python3 benchmarks/check_hoa.py --json OUT   # ... and every result as JSON
    python3 benchmarks/check_hoa.py --only mungojerrie/bfm2

Exit code 1 when a pair is refused or disagrees by more than the tolerance.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ltl_syntax import aps, parse, to_storm  # noqa: E402

MANIFEST = HERE / "manifest.toml"
TOLERANCE = 1e-6


def load(path: Path = MANIFEST) -> tuple[list[dict[str, Any]], dict[str, Any], dict[str, Any]]:
    """The ``[[hoa]]`` entries, the models by id and the pairs by id."""
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    models = {m["id"]: m for m in data.get("model", [])}
    pairs = {p["id"]: p for p in data.get("pair", [])}
    return data.get("hoa", []), models, pairs


def check_one(entry: dict[str, Any], models: dict[str, Any], pairs: dict[str, Any],
              base: Path = HERE) -> dict[str, Any]:
    """Check one (model, HOA file) entry: ``status`` is ``agree`` (Storm's value and the
    formula's, within the tolerance), ``differ`` or ``refused``."""
    import ldgba_rl as L
    from ldgba_rl.models import load_model

    model = models[entry["model"]]
    pair = pairs[entry["pair"]]
    out: dict[str, Any] = {"model": entry["model"], "file": entry["file"], "pair": pair["id"],
                           "formula": pair["formula"], "pmax": pair["pmax"]}
    t0 = time.perf_counter()
    try:
        text = (base / entry["file"]).read_text(encoding="utf-8")
        aut = L.Automaton.from_hoa(text)
        out["automaton"] = {"states": aut.num_states, "sets": aut.num_acceptance_sets,
                            "limit_deterministic": aut.is_limit_deterministic()}
        tree = parse(pair["formula"])
        ours = L.Automaton.from_ltl(to_storm(tree).replace('"', ""))
        labels = sorted(set(aut.aps) | aps(tree))
        mdp = load_model(base / model["file"], constants=model.get("constants") or None,
                         labels=labels)
        f = L.feasibility(mdp, aut)
        g = L.feasibility(mdp, ours)
    except L.LdgbaError as e:
        out.update(status="refused", error=f"{type(e).__name__}: {e}",
                   seconds=round(time.perf_counter() - t0, 3))
        return out
    diff = abs(f.max_p_phi - pair["pmax"])
    diff_formula = abs(f.max_p_phi - g.max_p_phi)
    ok = diff <= TOLERANCE and diff_formula <= TOLERANCE
    out.update(value=f.max_p_phi, diff=diff, formula_value=g.max_p_phi,
               diff_formula=diff_formula, product_states=f.product_states,
               status="agree" if ok else "differ",
               seconds=round(time.perf_counter() - t0, 3))
    return out


def summary(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Pairs, files, refused, agreeing, differing and the largest differences (from Storm's
    value, and from our value of the formula)."""
    checked = [r for r in results if "diff" in r]
    return {
        "pairs": len(results),
        "files": len({r["file"] for r in results}),
        "refused": sum(r["status"] == "refused" for r in results),
        "agree": sum(r["status"] == "agree" for r in results),
        "differ": sum(r["status"] == "differ" for r in results),
        "max_diff": max((r["diff"] for r in checked), default=0.0),
        "max_diff_formula": max((r["diff_formula"] for r in checked), default=0.0),
        "seconds": round(sum(r["seconds"] for r in results), 2),
    }


def main(argv: list[str] | None = None) -> int:
    """Run every entry (or those of ``--only`` models) and print one line each."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", default=[], metavar="MODEL_ID")
    ap.add_argument("--json", type=Path, metavar="OUT", help="write every result here")
    args = ap.parse_args(argv)
    entries, models, pairs = load()
    if args.only:
        entries = [e for e in entries if e["model"] in set(args.only)]
    results = []
    for entry in entries:
        r = check_one(entry, models, pairs)
        results.append(r)
        got = (f"{r['value']:.9f} diff {r['diff']:.1e} (formula {r['diff_formula']:.1e})"
               if "value" in r else r["error"])
        print(f"{r['status']:8} {Path(r['file']).name:28} {r['model']:30} "
              f"pmax {r['pmax']:.9f}  {got}", flush=True)
    s = summary(results)
    print(json.dumps(s))
    if args.json:
        args.json.write_text(json.dumps({"summary": s, "results": results}, indent=1) + "\n",
                             encoding="utf-8")
    return 0 if s["refused"] == 0 and s["differ"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
