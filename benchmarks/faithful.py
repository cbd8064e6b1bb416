"""Is the training objective faithful?  Its exact optimum against max Pr(φ) on every pair.

For every pair of ``manifest.toml`` (PRISM pairs and the paper's case studies) this builds
the product with the default parameters (or those given with ``--set KEY=VALUE``), computes
the exact optimal policy of its training objective (:func:`ldgba_rl.optimal_policy`: for the
default lexicographic reward, max satisfaction first, the multi-discount value second,
docs/objective.md), evaluates that policy exactly and compares its ``p_exact`` with max
Pr(φ) (our exact value, which agrees with Storm's on every pair, ``check_suite.py``).

A pair is faithful when ``p_exact ≥ max Pr(φ) − 1e-6``; where max Pr(φ) = 0, when the
optimum's ``p_accept`` is within 1e-6 of the maximal relaxed acceptance and its violation
rate at most 1e-6 (absolute) above the exact least violation (:func:`ldgba_rl.least_violation`,
the paper's Problem 2; the definition is the benchmark runner's, docs/benchmark.md).

    python3 benchmarks/faithful.py                          # the default objective
    python3 benchmarks/faithful.py --set reward=multi-discount   # the former default
    python3 benchmarks/faithful.py --max-states 2000 --json out.json

Exit status 1 when a pair is unfaithful or fails.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import storm_reference as R  # noqa: E402

from ldgba_rl.benchmark.pair_run import FAITHFUL_TOLERANCE as TOLERANCE  # noqa: E402
from ldgba_rl.benchmark.pair_run import faithful  # noqa: E402


def pairs(manifest: dict[str, Any], max_states: int | None) -> list[dict[str, Any]]:
    """The manifest's pairs (PRISM ones on models up to ``max_states``), manifest order."""
    models = R.models_by_id(manifest)
    out = []
    for p in manifest["pair"]:
        if p.get("kind", "prism") == "prism":
            m = models[p["model"]]
            if max_states is not None and m.get("states", 0) > max_states:
                continue
        out.append(p)
    return out


def product_of(pair: dict[str, Any], models: dict[str, Any], params: dict[str, Any]) -> Any:
    """The pair's product with the default parameters updated by ``params``."""
    import ldgba_rl as L
    from ldgba_rl.models import load_model

    if pair.get("kind") == "scenario":
        # The case's MDP and task with the library's defaults, as for every other pair.
        sc = L.Scenario.from_toml(HERE.parent / pair["scenario"])
        return L.Product(sc.mdp(), sc.automaton(), **params)
    m = models[pair["model"]]
    mdp = load_model(HERE / m["file"], constants=m.get("constants") or None)
    aut = L.Automaton.from_ltl(pair["formula"])
    return L.Product(mdp, aut, **params)


def check_pair(pair: dict[str, Any], models: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """One pair: max Pr(φ), the optimum's p_exact and violation rate, faithful or not."""
    import ldgba_rl as L

    t0 = time.perf_counter()
    row: dict[str, Any] = {"pair": pair["id"]}
    try:
        product = product_of(pair, models, params)
        feas = L.feasibility(product.mdp, product.automaton, hard=product.hard)
        opt = L.optimal_policy(product)
        ev = L.evaluate(product, opt)
        row.update(
            max_p=feas.max_p_phi,
            storm=pair.get("pmax"),
            p_exact=ev.p_exact,
            violation_rate=ev.violation_rate,
            product_states=product.num_states,
        )
        least = None
        if not feas.feasible:
            lv = L.least_violation(product)
            least = {k: lv[k] for k in ("p_accept", "violation_rate", "memoryless",
                                        "policy_violation_rate")}
            row.update(p_accept=ev.p_accept, least=least)
        fig = {"p_exact": ev.p_exact, "p_accept": ev.p_accept,
               "violation_rate": ev.violation_rate}
        row["faithful"] = faithful(fig, feas.max_p_phi, least)
        if product.reward == "lexicographic":
            # How close the learner's discounted target is to the objective it stands for.
            lev = L.evaluate(product, L.optimal_policy(product, learned=True))
            row["learned_target_p_exact"] = lev.p_exact
    except Exception as e:  # recorded per pair: the table shows every failure
        row["error"] = f"{type(e).__name__}: {e}"
        row["faithful"] = False
    row["seconds"] = round(time.perf_counter() - t0, 3)
    return row


def parse_set(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` pairs, values read as JSON where they parse (else as text)."""
    out: dict[str, Any] = {}
    for it in items:
        k, _, v = it.partition("=")
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            out[k] = v
    return out


def main(argv: list[str] | None = None) -> int:
    """Check every pair and print the unfaithful ones and the counts."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--max-states", type=int, default=None)
    ap.add_argument("--only", nargs="*", default=None, help="pair ids")
    ap.add_argument("--json", type=Path, default=None, help="write every row here")
    ap.add_argument("--verbose", action="store_true")
    args = ap.parse_args(argv)
    manifest = R.load_manifest()
    models = R.models_by_id(manifest)
    params = parse_set(args.set)
    rows = []
    for pair in pairs(manifest, args.max_states):
        if args.only and pair["id"] not in args.only:
            continue
        row = check_pair(pair, models, params)
        rows.append(row)
        if args.verbose or not row["faithful"]:
            shown = row.get("error") or (
                f"max {row['max_p']:.6f} optimum {row['p_exact']:.6f} "
                f"violation {row['violation_rate']:.5f} ({row['product_states']} states)"
            )
            if "least" in row:
                lv = row["least"]
                shown += (f"; p_accept {row['p_accept']:.6f} vs {lv['p_accept']:.6f}, least "
                          f"violation {lv['violation_rate']:.5f} (memoryless "
                          f"{'yes' if lv['memoryless'] else 'no'}, its policy "
                          f"{lv['policy_violation_rate']:.5f})")
            flag = "ok " if row["faithful"] else "BAD"
            print(f"{flag} {row['pair']:40s} {shown} {row['seconds']}s", flush=True)
    bad = [r for r in rows if not r["faithful"]]
    print(f"{len(rows) - len(bad)} of {len(rows)} pairs faithful ({params or 'defaults'})")
    zero = [r for r in rows if "least" in r]
    if zero:
        ok = [r for r in zero if r["faithful"]]
        print(f"max Pr(φ) = 0: {len(ok)} of {len(zero)} pairs faithful to the least violation; "
              f"{sum(r['least']['memoryless'] for r in zero)} of {len(zero)} have a "
              "memoryless least-violation policy")
    target = [r for r in rows if "learned_target_p_exact" in r]
    if target:
        for tol in (TOLERANCE, 0.01):
            ok = sum(r["learned_target_p_exact"] >= r["max_p"] - tol for r in target)
            print(f"the learner's discounted target: {ok} of {len(target)} within {tol} of max Pr")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
