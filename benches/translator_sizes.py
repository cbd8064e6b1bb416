"""Compare our LDGBA sizes with Owl's on the 785 literature formulas.

Usage: python benches/translator_sizes.py [--construction auto|symmetric|asymmetric]

Prints our state total next to Owl's (symmetric and symmetric-portfolio, as recorded in
the benchmark file), then every formula where our automaton has more states than Owl's
symmetric construction.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

from ldgba_rl import Automaton

DATA = pathlib.Path(__file__).resolve().parent.parent / "crates/ldgba_core/tests/data/owl_ldgba_sizes.json"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--construction", default="auto", choices=["auto", "symmetric", "asymmetric"])
    args = ap.parse_args()
    formulas = json.loads(DATA.read_text())["formulas"]
    ours = owl = owl_portfolio = 0
    larger = []
    start = time.perf_counter()
    for item in formulas:
        aut = Automaton.from_ltl(item["formula"], construction=args.construction)
        o = item["owl_ldgba_symmetric"]["states"]
        ours += aut.num_states
        owl += o
        owl_portfolio += item["owl_ldgba_symmetric_portfolio"]["states"]
        if aut.num_states > o:
            larger.append((aut.num_states - o, aut.num_states, o, item["formula"]))
    seconds = time.perf_counter() - start
    print(f"formulas: {len(formulas)}  translation time: {seconds:.2f} s")
    print(f"states: ours ({args.construction}) {ours}, Owl symmetric {owl}, Owl symmetric portfolio {owl_portfolio}")
    print(f"larger than Owl symmetric on {len(larger)} formulas:")
    for diff, n, o, f in sorted(larger, reverse=True):
        print(f"  +{diff:3d} ({n} vs {o}): {f}")


if __name__ == "__main__":
    main()
