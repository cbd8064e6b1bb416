"""The ``ldgba-rl`` command line: ``translate``, ``train``, ``demo``, ``check``, ``evaluate``,
``convert``, ``reproduce``, ``bench`` and ``benchmark``.

Every failure the user can cause (bad option, unreadable or malformed file, malformed formula,
state cap, bad hyper-parameter, occupied run folder) ends with exit code 2 and one line
``ldgba-rl: error: ...`` on stderr, never a traceback. Ctrl-C ends with exit code 130.
"""

from __future__ import annotations

import argparse
import csv
import json
import logging
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import NoReturn, TextIO

from ldgba_rl import Automaton, LdgbaError, __version__
from ldgba_rl import analysis_cli, bench_cli, learn_cli, model_cli, reproduce_cli
from ldgba_rl import run as run_mod
from ldgba_rl.benchmark import command as benchmark_command

PROG = "ldgba-rl"
EXIT_USAGE = 2


class CliError(Exception):
    """A user-facing failure: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors on one line (its default also prints the usage)."""

    def error(self, message: str) -> NoReturn:
        _fail(message)


def _fail(message: str) -> NoReturn:
    # Only the first line: multi-line messages (a parse error's caret excerpt) would be
    # misaligned behind the prefix anyway, and scripts expect one line per error.
    first = message.strip().splitlines()[0] if message.strip() else "unknown error"
    print(f"{PROG}: error: {first}", file=sys.stderr)
    sys.exit(EXIT_USAGE)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _add_translate(sub: argparse._SubParsersAction[_Parser]) -> None:
    p = sub.add_parser(
        "translate",
        help="translate LTL to an LDGBA",
        description="Translate LTL formulas to limit-deterministic generalized Büchi automata.",
    )
    p.add_argument("formula", nargs="?", help="the LTL formula (quote it for the shell)")
    p.add_argument(
        "-f",
        "--formula",
        dest="inputs",
        action="append",
        type=lambda text: ("f", text),
        metavar="F",
        help="translate formula F (repeatable, as in Spot)",
    )
    p.add_argument(
        "-F",
        "--file",
        dest="inputs",
        action="append",
        type=lambda text: ("F", text),
        metavar="FILE[/COL]",
        help="read formulas from FILE ('-' for stdin), one per line, blank lines and lines "
        "starting with # skipped; with /COL (as in Spot), FILE is CSV and column COL "
        "(1-based) holds the formulas, a negative COL also skips the header line (repeatable)",
    )
    p.add_argument(
        "--hoa",
        metavar="FILE",
        help="instead of a formula, read an automaton of any acceptance from a HOA file "
        "('-' for stdin) and print its equivalent LDGBA",
    )
    p.add_argument(
        "--index",
        type=int,
        metavar="K",
        help="with --hoa: which automaton of a file holding several (0-based)",
    )
    p.add_argument(
        "--format",
        choices=["hoa", "dot", "json", "summary"],
        default="hoa",
        help="json: the exact automaton (Automaton.to_json), one object per line; summary: "
        "one line of sizes per automaton",
    )
    p.add_argument(
        "--epsilon",
        choices=["fold", "keep"],
        default="fold",
        help="HOA only: fold ε-jumps away (standard HOA) or keep them as edges on AP 'epsilon'",
    )
    p.add_argument(
        "--construction", choices=["auto", "symmetric", "asymmetric"], default="auto"
    )
    p.add_argument("--max-states", type=_positive_int, default=100_000, metavar="N")
    p.add_argument(
        "--automaton",
        choices=["ldgba", "ldba", "dra"],
        default="ldgba",
        help="the LDGBA, its degeneralized LDBA, or a deterministic Rabin automaton (baselines)",
    )
    p.set_defaults(run=_run_translate)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = _Parser(
        prog=PROG,
        description="LTL to LDGBA translation and learning under soft LTL constraints (ldgba-rl).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    _add_verbosity(parser, 0)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    _add_translate(sub)
    learn_cli.add_train(sub, _positive_int)
    learn_cli.add_demo(sub, _positive_int)
    analysis_cli.add_check(sub)
    analysis_cli.add_evaluate(sub)
    model_cli.add_convert(sub)
    reproduce_cli.add_reproduce(sub)
    bench_cli.add_bench(sub, _positive_int)
    benchmark_command.add_benchmark(sub, _positive_int)
    for p in sub.choices.values():
        # Also after the subcommand; SUPPRESS keeps a count given before it.
        _add_verbosity(p, argparse.SUPPRESS)
    return parser


def _read_lines(path: str) -> list[str]:
    try:
        if path == "-":
            return sys.stdin.read().splitlines()
        with open(path, encoding="utf-8") as f:
            return f.read().splitlines()
    except OSError as e:
        raise CliError(f"cannot read {path!r}: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise CliError(f"cannot read {path!r}: not UTF-8 text ({e.reason})") from None


def _split_column(spec: str) -> tuple[str, int | None]:
    """``FILE/COL`` → (FILE, COL) when COL is a non-zero integer and FILE/COL is no file."""
    head, sep, tail = spec.rpartition("/")
    if sep and head and tail.lstrip("-").isdigit() and int(tail) != 0 and not os.path.exists(spec):
        return head, int(tail)
    return spec, None


def _file_formulas(spec: str) -> Iterator[tuple[str, str]]:
    path, column = _split_column(spec)
    name = "<stdin>" if path == "-" else path
    lines = _read_lines(path)
    if column is None:
        for number, line in enumerate(lines, start=1):
            text = line.strip()
            if text and not text.startswith("#"):
                yield f"{name}:{number}: ", text
        return
    col = abs(column) - 1
    for number, row in enumerate(csv.reader(lines), start=1):
        if (column < 0 and number == 1) or not row:
            continue
        if col >= len(row):
            raise CliError(f"{name}:{number}: no column {abs(column)} (the row has {len(row)})")
        if row[col].strip():
            yield f"{name}:{number}: ", row[col].strip()


def _formulas(args: argparse.Namespace) -> Iterator[tuple[str, str]]:
    """(where, formula) pairs in command-line order; `where` prefixes error messages."""
    inputs = ([("f", args.formula)] if args.formula is not None else []) + (args.inputs or [])
    if not inputs:
        raise CliError("translate needs a FORMULA, -f F or -F FILE")
    for kind, text in inputs:
        if kind == "f":
            yield "", text
        else:
            yield from _file_formulas(text)


def _render(aut: Automaton, args: argparse.Namespace) -> str:
    if args.format == "json":
        return aut.to_json() + "\n"
    if args.format == "summary":
        summary = {
            "states": aut.num_states,
            "acceptance_sets": aut.num_acceptance_sets,
            "aps": aut.aps,
            "epsilon_edges": aut.num_epsilon_edges,
            "deterministic_states": aut.deterministic_states(),
        }
        return json.dumps(summary) + "\n"
    text = aut.to_dot() if args.format == "dot" else aut.to_hoa(epsilon=args.epsilon)
    return text if text.endswith("\n") else text + "\n"


def _read_text(path: str) -> str:
    return "\n".join(_read_lines(path)) + "\n"


def _converted_hoa(args: argparse.Namespace) -> Automaton:
    """The LDGBA of the automaton in ``--hoa FILE`` (``--index K`` of several)."""
    if args.formula is not None or args.inputs:
        raise CliError("translate takes formulas (FORMULA, -f, -F) or --hoa FILE, not both")
    if args.index is not None and args.index < 0:
        raise CliError(f"--index must be at least 0, got {args.index}")
    name = "<stdin>" if args.hoa == "-" else args.hoa
    try:
        aut = Automaton.from_hoa(_read_text(args.hoa), index=args.index)
        return aut.to_ldgba(max_states=args.max_states)
    except LdgbaError as e:
        raise CliError(f"{name}: {e}") from None


def _run_translate(args: argparse.Namespace, out: TextIO) -> None:
    if args.hoa is not None:
        aut = _converted_hoa(args)
        try:
            if args.automaton == "ldba":
                aut = aut.to_ldba()
            elif args.automaton == "dra":
                aut = aut.to_dra(max_states=args.max_states)
        except LdgbaError as e:
            raise CliError(str(e)) from None
        out.write(_render(aut, args))
        return
    if args.index is not None:
        raise CliError("--index needs --hoa FILE")
    for where, formula in _formulas(args):
        try:
            aut = Automaton.from_ltl(
                formula, construction=args.construction, max_states=args.max_states
            )
            if args.automaton == "ldba":
                aut = aut.to_ldba()
            elif args.automaton == "dra":
                aut = aut.to_dra(max_states=args.max_states)
        except LdgbaError as e:
            raise CliError(f"{where}{e}") from None
        out.write(_render(aut, args))
        # Flush per formula so that output already produced survives a later error.
        out.flush()


def _add_verbosity(p: argparse.ArgumentParser, default: object) -> None:
    p.add_argument("-v", "--verbose", action="count", default=default,
                   help="log more (-v: what is done, -vv: debugging detail) on stderr")
    p.add_argument("-q", "--quiet", action="count", default=default,
                   help="log errors only, and no progress bars")


def _setup_logging(verbose: int, quiet: int) -> None:
    level = logging.WARNING - 10 * verbose + 10 * quiet
    logging.basicConfig(
        level=max(logging.DEBUG, min(logging.CRITICAL, level)),
        format=f"{PROG}: %(levelname)s: %(message)s",
        stream=sys.stderr,
        force=True,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    run_mod.command_line = [PROG, *args_list]
    args = build_parser().parse_args(args_list)
    _setup_logging(args.verbose, args.quiet)
    if args.quiet and hasattr(args, "no_progress"):
        args.no_progress = True
    run: Callable[[argparse.Namespace, TextIO], int | None] = args.run
    try:
        code = run(args, sys.stdout)
    except (CliError, LdgbaError, learn_cli.RunFolderError, analysis_cli.AnalysisCliError,
            reproduce_cli.R.ReproduceError) as e:
        _fail(str(e))
    except BrokenPipeError:
        # The reader (e.g. `head`) went away: not an error of ours. Point stdout at devnull
        # so the interpreter's final flush does not raise again. (Before OSError, its base.)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as e:
        where = f"{e.filename}: " if e.filename else ""
        _fail(f"{where}{e.strerror or e}")
    except KeyboardInterrupt:
        return 130
    return code or 0
