"""``results.json`` and ``results.md`` of a benchmark: every run recorded, and a summary of how
many pairs the default objective is faithful on and how many were learned (docs/benchmark.md)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ldgba_rl._files import write_text
from ldgba_rl.benchmark.pair_run import FAITHFUL_TOLERANCE, TOLERANCE

__all__ = ["JSON", "MARKDOWN", "one_line", "summary", "write"]

JSON = "results.json"
MARKDOWN = "results.md"

COLUMNS = ("pair", "seed", "formula", "states (MDP / product)", "max Pr(φ)", "Storm",
           "optimum p_exact", "optimum violation", "least violation", "faithful",
           "learned p_exact",
           "learned violation", "steps to 0.01", "steps", "seconds", "learned", "note")
"""The columns of the Markdown table (docs/benchmark.md says what each holds)."""

_LEFT = ("pair", "formula", "note")


def write_atomic(path: Path, text: str) -> None:
    """Write `text` to `path` atomically."""
    write_text(path, text)


def _num(x: Any) -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    return f"{x:.6g}"


def one_line(rec: Mapping[str, Any]) -> str:
    """A one-line account of a record, for the log."""
    head = f"{rec['pair']} seed {rec['seed']}"
    if rec.get("status") != "ok":
        return f"{head}: {rec.get('status')}: {rec.get('error') or rec.get('note')}"
    learned = rec["learned"]
    return (f"{head}: p_exact {learned['p_exact']:.4f} (max {rec['max_p_phi']:.4f}, optimum "
            f"{rec['optimum']['p_exact']:.4f}), violation {learned['violation_rate']:.4g}, "
            f"{'learned' if rec['success'] else 'not learned'} in {rec['seconds']['total']:.1f} s")


def _pct(k: int, n: int) -> str:
    return f"{k} of {n}" + (f" ({100 * k / n:.1f} %)" if n else "")


def summary(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Counts: runs by status; faithful over feasible and over infeasible pairs (per pair: the
    optimum does not depend on the seed); learned per seed, errors counted as not learned."""
    ok = [r for r in records if r.get("status") == "ok"]
    by_pair = {r["pair"]: r for r in ok}
    feasible = [r for r in by_pair.values() if r["feasible"]]
    infeasible = [r for r in by_pair.values() if not r["feasible"]]
    seeds: dict[str, dict[str, int]] = {}
    for r in records:
        if r.get("status") == "skipped":
            continue
        s = seeds.setdefault(str(r["seed"]), {"learned": 0, "runs": 0, "errors": 0})
        s["runs"] += 1
        s["learned"] += bool(r.get("success"))
        s["errors"] += r.get("status") == "error"
    return {
        "runs": len(records),
        "ok": len(ok),
        "errors": sum(r.get("status") == "error" for r in records),
        "skipped": sum(r.get("status") == "skipped" for r in records),
        "pairs": len({r["pair"] for r in records}),
        "faithful": {"feasible_pairs": len(feasible),
                     "faithful": sum(bool(r["faithful"]) for r in feasible),
                     "unfaithful": sorted(r["pair"] for r in feasible if not r["faithful"]),
                     "infeasible_pairs": len(infeasible),
                     "infeasible_faithful": sum(bool(r["faithful"]) for r in infeasible),
                     "infeasible_unfaithful": sorted(r["pair"] for r in infeasible
                                                     if not r["faithful"]),
                     # Of those, the ones where a memoryless policy attains the least
                     # violation (elsewhere it is an infimum no memoryless policy reaches).
                     "infeasible_unfaithful_attainable": sorted(
                         r["pair"] for r in infeasible if not r["faithful"]
                         and (r.get("least_violation") or {}).get("memoryless"))},
        "learned": {"per_seed": seeds,
                    "learned": sum(s["learned"] for s in seeds.values()),
                    "runs": sum(s["runs"] for s in seeds.values())},
    }


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _row(r: Mapping[str, Any]) -> list[str]:
    formula = f"`{_cell(r['formula'])}`"
    base = [_cell(r["pair"]), str(r["seed"]), formula]
    if r.get("status") != "ok":
        states = _num(r.get("mdp_states")) + " / " + _num(r.get("product_states"))
        note = f"{r.get('status')}: {r.get('error') or r.get('note') or ''}"
        # The figure columns stay empty; an error counts as not learned.
        blank = ["–"] * (len(COLUMNS) - len(base) - 3)
        return [*base, states, *blank, "no" if r.get("status") == "error" else "–", _cell(note)]
    opt, learned = r["optimum"], r["learned"]
    least = r.get("least_violation") or {}
    return [
        *base,
        f"{r['mdp_states']} / {r['product_states']}",
        _num(r["max_p_phi"]), _num(r.get("storm_pmax")),
        _num(opt["p_exact"]), _num(opt["violation_rate"]), _num(least.get("violation_rate")),
        _num(r["faithful"]),
        _num(learned["p_exact"]), _num(learned["violation_rate"]),
        _num(r["steps_to_target"]), _num(r["steps"]), f"{r['seconds']['total']:.1f}",
        _num(r["success"]), _cell(r.get("note", "")),
    ]


def markdown(records: list[dict[str, Any]], settings: Mapping[str, Any],
             summ: Mapping[str, Any]) -> str:
    """The Markdown report: settings, summary, one row per run."""
    budget = ", ".join(f"{k} {v}" for k, v in settings["budget"].items())
    d = settings["defaults"]
    faithful, learned = summ["faithful"], summ["learned"]
    lines = [
        "# Benchmark results", "",
        f"ldgba-rl {settings['version']}; every run with the library's defaults (reward "
        f"`{d.get('reward')}`, mode `{d.get('mode')}`) and a budget of {budget} per run.", "",
        "## Summary", "",
        f"- runs: {summ['runs']} over {summ['pairs']} pairs ({summ['ok']} evaluated, "
        f"{summ['errors']} errors, {summ['skipped']} skipped)",
        f"- faithful (the default objective's exact optimum has p_exact within "
        f"{FAITHFUL_TOLERANCE:g} of max Pr(φ)): "
        f"{_pct(faithful['faithful'], faithful['feasible_pairs'])} pairs with max Pr(φ) > 0",
        f"- faithful where max Pr(φ) = 0 (the optimum's p_accept within {FAITHFUL_TOLERANCE:g} "
        f"of the maximal relaxed acceptance and its violation rate at most "
        f"{FAITHFUL_TOLERANCE:g} above the exact least violation): "
        f"{_pct(faithful.get('infeasible_faithful', 0), faithful['infeasible_pairs'])} pairs",
    ]
    if faithful["unfaithful"]:
        lines.append(f"- unfaithful: {', '.join(faithful['unfaithful'])}")
    if faithful.get("infeasible_unfaithful"):
        lines.append("- unfaithful where max Pr(φ) = 0: "
                     + ", ".join(faithful["infeasible_unfaithful"]))
        lines.append("  - of which a memoryless policy attains the least violation: "
                     + (", ".join(faithful["infeasible_unfaithful_attainable"]) or "none"))
    lines.append(f"- learned (p_exact ≥ max Pr(φ) − {TOLERANCE:g}, or where max Pr(φ) = 0 "
                 f"p_accept ≥ the maximal relaxed acceptance − {TOLERANCE:g} and a violation "
                 f"rate ≤ the reference + {TOLERANCE:g}, the least violation where a "
                 f"memoryless policy attains it, docs/benchmark.md; errors count as not "
                 f"learned): "
                 f"{_pct(learned['learned'], learned['runs'])} runs")
    for seed, s in sorted(learned["per_seed"].items(), key=lambda kv: int(kv[0])):
        lines.append(f"  - seed {seed}: {_pct(s['learned'], s['runs'])}"
                     + (f", {s['errors']} errors" if s["errors"] else ""))
    lines += ["", "## Runs", "", "| " + " | ".join(COLUMNS) + " |",
              "| " + " | ".join("---" if c in _LEFT else "---:" for c in COLUMNS) + " |"]
    lines += ["| " + " | ".join(_row(r)) + " |" for r in records]
    return "\n".join(lines) + "\n"


def write(out: Path, records: list[dict[str, Any]], settings: Mapping[str, Any],
          order: Mapping[str, int]) -> dict[str, Any]:
    """Write ``results.json`` and ``results.md`` (runs in the folder's pair order, then by
    seed; runs of pairs not in `order` last) and return the JSON content."""
    last = len(order)
    ordered = sorted(records, key=lambda r: (order.get(r["pair"], last), r["pair"], r["seed"]))
    summ = summary(ordered)
    doc = {"settings": dict(settings), "summary": summ, "results": ordered}
    write_atomic(out / JSON, json.dumps(doc, indent=1) + "\n")
    write_atomic(out / MARKDOWN, markdown(ordered, settings, summ))
    return doc
