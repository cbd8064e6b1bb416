"""Which pairs need memory: the best memoryless deterministic policy, by enumeration.

For every MDP pair whose model has at most ``--limit`` memoryless deterministic policies
(the product of the numbers of choices over the reachable states), each policy's induced
Markov chain is checked by Storm (``P=? [φ]``, sound mode) and the best value is compared
with Storm's ``Pmax``.  A pair *needs memory* when the best memoryless value is below Pmax by
more than 1e-6.  Results go to ``reference.json`` (``md_max``, ``md_policies``,
``needs_memory`` per pair); pairs over the limit get ``needs_memory = null``.

    python3 benchmarks/memoryless.py --write
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import storm_reference as R  # noqa: E402

TOLERANCE = 1e-6


def induced_drn(built: Any, rows: list[int]) -> str:
    """Storm's DRN text of the Markov chain induced by choosing row ``rows[s]`` in state s."""
    m = built.transition_matrix
    # A last, unreachable state carries every label, so that labels no state has still exist.
    n = built.nr_states
    out = ["@type: DTMC", "@parameters", "", "@reward_models", "", "@nr_states",
           str(n + 1), "@nr_choices", str(n + 1), "@model"]
    init = set(built.initial_states)
    for s in range(built.nr_states):
        labels = sorted(built.labeling.get_labels_of_state(s))
        if s in init and "init" not in labels:
            labels.insert(0, "init")
        out.append(f"state {s} " + " ".join(labels))
        out.append("\taction 0")
        for e in m.get_row(rows[s]):
            out.append(f"\t\t{e.column} : {float(e.value)!r}")
    every = sorted(set(built.labeling.get_labels()) - {"init"})
    out += [f"state {n} " + " ".join(every), "\taction 0", f"\t\t{n} : 1"]
    return "\n".join(out) + "\n"


def best_memoryless(model: dict[str, Any], formulas: list[str], limit: int,
                    base: Path = HERE) -> tuple[int, list[float]] | None:
    import stormpy

    _, built, _ = R.build(model, base)
    if not built.is_nondeterministic_model:
        return None
    m = built.transition_matrix
    ranges = [range(m.get_row_group_start(s), m.get_row_group_end(s))
              for s in range(built.nr_states)]
    count = math.prod(len(r) for r in ranges)
    if count > limit:
        return None
    props = [stormpy.parse_properties(R.storm_property(f, True))[0] for f in formulas]
    env = R.sound_environment()
    best = [0.0] * len(formulas)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "induced.drn"
        for rows in itertools.product(*ranges):
            path.write_text(induced_drn(built, list(rows)), encoding="utf-8")
            chain = stormpy.build_model_from_drn(str(path))
            for i, prop in enumerate(props):
                res = stormpy.model_checking(chain, prop, only_initial_states=True, environment=env)
                best[i] = max(best[i], float(res.get_value(chain.initial_states[0])))
    return count, best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limit", type=int, default=50_000, help="most policies to enumerate")
    ap.add_argument("--write", action="store_true", help="add the results to reference.json")
    ap.add_argument("--only", nargs="*", help="model ids")
    args = ap.parse_args(argv)
    manifest = R.load_manifest()
    pairs_of: dict[str, list[dict[str, Any]]] = {}
    for pair in manifest["pair"]:
        if pair["kind"] == "prism":
            pairs_of.setdefault(pair["model"], []).append(pair)
    results: dict[str, Any] = {}
    for model in manifest["model"]:
        pairs = pairs_of.get(model["id"], [])
        if not pairs or (args.only and model["id"] not in args.only):
            continue
        got = best_memoryless(model, [p["formula"] for p in pairs], args.limit)
        for i, pair in enumerate(pairs):
            if got is None:
                results[pair["id"]] = {"md_max": None, "md_policies": None, "needs_memory": None}
                continue
            count, best = got
            needs = best[i] < pair["pmax"] - TOLERANCE
            results[pair["id"]] = {"md_max": best[i], "md_policies": count, "needs_memory": needs}
            print(f"{pair['id']:40s} pmax {pair['pmax']:.6f}  best memoryless {best[i]:.6f}"
                  f"  ({count} policies){'  NEEDS MEMORY' if needs else ''}", flush=True)
    if args.write:
        ref = json.loads(R.REFERENCE.read_text())
        for pid, r in results.items():
            ref["pairs"].setdefault(pid, {}).update(r)
        R.REFERENCE.write_text(json.dumps(ref, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
