"""Our ``max Pr(φ)`` against Storm's on every PRISM pair of the manifest, three ways in.

For every PRISM pair of ``manifest.toml`` this reads the model the way ``ldgba-rl check
MODEL FORMULA --const ...`` does (:func:`ldgba_rl.models.load_model`, then
:func:`ldgba_rl.exact.check`), by three routes:

* ``prism``: the ``.prism``/``.nm`` file itself (built by Storm, handed to the core as DRN);
* ``drn``: the DRN file Storm writes of the model (``stormpy.io.export_to_drn``);
* ``explicit``: the PRISM explicit files (``.tra``/``.lab``/``.sta``) of Storm's built model
  (``storm_reference.write_explicit``),

and compares the value with the manifest's ``pmax`` (Storm's sound ``Pmax=? [φ]``).

    python3 benchmarks/check_suite.py                  # every pair, every route: the table
    python3 benchmarks/check_suite.py --max-states 100 # the small models only
    python3 benchmarks/check_suite.py --only prism/robot mungojerrie/craps --verbose

Exit status 1 when a pair differs by more than the tolerance (1e-6) or fails.
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import storm_reference as R  # noqa: E402

ROUTES = ("prism", "drn", "explicit")
TOLERANCE = 1e-6


@dataclass
class Outcome:
    """One (pair, route): our value, Storm's, or the error that stopped us."""

    pair: str
    route: str
    storm: float
    ours: float | None = None
    error: str | None = None
    seconds: float = 0.0
    expected: str | None = None
    """Why this route cannot check the pair, when that is the format's doing, not ours."""

    @property
    def diff(self) -> float | None:
        """``|ours − Storm|``, or ``None`` when we have no value."""
        return None if self.ours is None else abs(self.ours - self.storm)

    @property
    def ok(self) -> bool:
        """Our value is within :data:`TOLERANCE` of Storm's (or the refusal is expected)."""
        if self.expected is not None:
            return True
        return self.diff is not None and self.diff <= TOLERANCE


@dataclass
class Summary:
    """The figures of a suite run, per route and in all."""

    outcomes: list[Outcome] = field(default_factory=list)

    def failures(self) -> list[Outcome]:
        """The outcomes off by more than the tolerance, or with an error."""
        return [o for o in self.outcomes if not o.ok]

    def table(self) -> str:
        """A Markdown table: per route the pairs, models, max |ours − Storm| and failures."""
        rows = ["| route | pairs | models | max \\|ours − Storm\\| | failures | not checkable | "
                "seconds |", "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for route in ROUTES:
            outs = [o for o in self.outcomes if o.route == route]
            if not outs:
                continue
            diffs = [o.diff for o in outs if o.diff is not None]
            models = {o.pair.rsplit("#", 1)[0] for o in outs}
            rows.append(f"| {route} | {len(outs)} | {len(models)} | "
                        f"{max(diffs, default=0.0):.2e} | {sum(not o.ok for o in outs)} | "
                        f"{sum(o.expected is not None for o in outs)} | "
                        f"{sum(o.seconds for o in outs):.1f} |")
        return "\n".join(rows)


def prism_pairs(manifest: dict[str, Any]) -> dict[str, list[dict[str, Any]]]:
    """The manifest's PRISM pairs, grouped by model id (manifest order)."""
    out: dict[str, list[dict[str, Any]]] = {}
    for pair in manifest["pair"]:
        if pair.get("kind", "prism") == "prism":
            out.setdefault(pair["model"], []).append(pair)
    return out


def model_file(model: dict[str, Any], route: str, exports: Path, base: Path = HERE) -> Path:
    """The file ``ldgba-rl check`` reads for ``model`` by ``route`` (exports written on demand)."""
    if route == "prism":
        return base / model["file"]
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", model["id"])
    drn, tra = exports / f"{name}.drn", exports / f"{name}.tra"
    if not (drn.is_file() and tra.is_file()):
        R.export_model(model, exports, base)
    return drn if route == "drn" else tra


def load(model: dict[str, Any], route: str, exports: Path, base: Path = HERE) -> Any:
    """The model as ``ldgba-rl check FILE --const ...`` reads it."""
    from ldgba_rl.models import load_model

    path = model_file(model, route, exports, base)
    constants = model.get("constants") or None
    return load_model(path, constants=constants if route == "prism" else None)


def _dropped_label(e: Exception, route: str, model: dict[str, Any], exports: Path) -> str | None:
    """A DRN file lists only the labels some state carries: Storm's export drops a declared
    label that holds nowhere, so a formula over it cannot be checked on the DRN file (Storm's
    own DRN parser does not know the label either).  Such an ``UnknownApError`` is expected."""
    from ldgba_rl import UnknownApError

    if route != "drn" or not isinstance(e, UnknownApError):
        return None
    lab = model_file(model, "explicit", exports).with_suffix(".lab")
    declared = re.findall(r'="([^"]*)"', lab.read_text(encoding="utf-8").splitlines()[1])
    if e.ap in declared:
        return f"label {e.ap!r} holds in no state: Storm's DRN export leaves it out"
    return None


def ours(mdp: Any, formula: str) -> float:
    """``max_p_phi`` as ``ldgba-rl check`` prints it for ``formula`` (Spot syntax)."""
    from ldgba_rl import Automaton
    from ldgba_rl.analysis_cli import _check_aps
    from ldgba_rl.exact import check

    aut = Automaton.from_ltl(formula)
    _check_aps(aut, mdp)
    return float(check(mdp, aut)["max_p_phi"])


def run_model(model: dict[str, Any], pairs: list[dict[str, Any]], routes: Iterable[str],
              exports: Path, base: Path = HERE) -> list[Outcome]:
    """Every pair of one model by every route."""
    out: list[Outcome] = []
    for route in routes:
        t0 = time.perf_counter()
        try:
            mdp = load(model, route, exports, base)
        except Exception as e:  # reported per pair: a reader failure is a suite failure
            msg = f"{type(e).__name__}: {e}"
            out += [Outcome(p["id"], route, p["pmax"], error=msg) for p in pairs]
            continue
        load_s = time.perf_counter() - t0
        for pair in pairs:
            t1 = time.perf_counter()
            o = Outcome(pair["id"], route, pair["pmax"])
            try:
                o.ours = ours(mdp, pair["formula"])
            except Exception as e:
                o.error = f"{type(e).__name__}: {e}"
                o.expected = _dropped_label(e, route, model, exports)
            o.seconds = time.perf_counter() - t1 + load_s / len(pairs)
            out.append(o)
    return out


def run(manifest: dict[str, Any], routes: Iterable[str] = ROUTES, max_states: int | None = None,
        only: set[str] | None = None, verbose: bool = False, base: Path = HERE) -> Summary:
    """The suite over the manifest's PRISM pairs (models up to ``max_states``, or ``only``)."""
    models = R.models_by_id(manifest)
    summary = Summary()
    with tempfile.TemporaryDirectory(prefix="ldgba-suite-") as tmp:
        for mid, pairs in prism_pairs(manifest).items():
            model = models[mid]
            if only and mid not in only:
                continue
            if max_states is not None and model["states"] > max_states:
                continue
            outs = run_model(model, pairs, routes, Path(tmp), base)
            summary.outcomes += outs
            if verbose:
                for o in outs:
                    flag = "ok " if o.ok else "BAD"
                    got = o.error or f"{o.ours:.10f}"
                    print(f"{flag} {o.pair:40s} {o.route:8s} storm {o.storm:.10f} ours {got}",
                          flush=True)
    return summary


def main(argv: list[str] | None = None) -> int:
    """Run the suite and print the table (and every failure)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--manifest", type=Path, default=R.MANIFEST)
    ap.add_argument("--only", nargs="*", help="model ids")
    ap.add_argument("--routes", nargs="*", choices=ROUTES, default=list(ROUTES))
    ap.add_argument("--max-states", type=int, help="skip models with more states")
    ap.add_argument("--verbose", action="store_true", help="one line per pair and route")
    args = ap.parse_args(argv)
    manifest = R.load_manifest(args.manifest)
    t0 = time.perf_counter()
    summary = run(manifest, args.routes, args.max_states, set(args.only) if args.only else None,
                  args.verbose, args.manifest.resolve().parent)
    print(summary.table())
    for o in summary.outcomes:
        if o.expected is not None:
            print(f"not checkable: {o.pair} ({o.route}): {o.expected}")
    for o in summary.failures():
        print(f"FAIL {o.pair} ({o.route}): storm {o.storm!r}, ours {o.error or repr(o.ours)}")
    print(f"{len(summary.outcomes)} checks, {len(summary.failures())} failures, "
          f"{time.perf_counter() - t0:.1f} s")
    return 1 if summary.failures() else 0


if __name__ == "__main__":
    raise SystemExit(main())
