"""Model-file options shared by the subcommands that take a model (``check``), and the
``convert`` subcommand."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from ldgba_rl import _files, models
from ldgba_rl._ldgba import MDP

__all__ = ["add_convert", "add_model_options", "load"]


def add_model_options(p: argparse.ArgumentParser) -> None:
    """``--model-format``, ``--const NAME=VALUE`` (repeatable) and ``--labels a,b``."""
    p.add_argument("--model-format", choices=models.FORMATS, metavar="FORMAT",
                   help=f"the model's format ({', '.join(models.FORMATS)}; default: by extension)")
    p.add_argument("--const", action="append", default=[], metavar="NAME=VALUE",
                   help="a value for an undefined constant of a PRISM or JANI model (repeatable)")
    p.add_argument("--labels", metavar="A,B",
                   help="keep only these labels as APs (for models with more than 64 labels)")


def load(path: str | Path, args: argparse.Namespace,
         build_only: list[str] | None = None, build_if_declared: Sequence[str] = ()) -> MDP:
    """The model in ``path`` read with the options of :func:`add_model_options`; through Storm,
    with only the labels ``build_only`` names if given, and those of ``build_if_declared``
    the model declares (see :func:`models.load_model`)."""
    constants = ",".join(args.const) if args.const else None
    labels = [a.strip() for a in args.labels.split(",") if a.strip()] if args.labels else None
    return models.load_model(path, args.model_format, constants, labels, build_only,
                             build_if_declared)


def add_convert(sub: Any) -> None:
    """Register ``convert``."""
    p = sub.add_parser(
        "convert",
        help="convert a model file (JSON, DRN, PRISM explicit, PRISM, JANI) to json, drn or prism",
        description="Read a model in any format ldgba-rl takes and write it as our JSON, "
        "Storm's DRN or the PRISM language. DRN and PRISM fold our probabilistic labels into "
        "the state (see docs/formats.md).",
    )
    p.add_argument("model", metavar="MODEL", help="the model file")
    p.add_argument("--to", required=True, choices=("json", "drn", "prism"),
                   help="the output format")
    p.add_argument("-o", "--output", metavar="OUT", help="the output file (default: stdout)")
    add_model_options(p)
    p.set_defaults(run=_run_convert)


def _run_convert(args: argparse.Namespace, out: TextIO) -> int:
    mdp = load(args.model, args)
    text, notes = models.save_model(mdp, args.to)
    if notes.get("pseudo_start"):
        print("ldgba-rl: note: the start state has several labels; the export adds a start "
              "state, so check X phi there", file=sys.stderr)
    if args.output is None:
        out.write(text)
    else:
        _files.write_text(args.output, text)
    return 0
