"""The exact-analysis subcommands of ``ldgba-rl``: ``check`` and ``evaluate``."""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from contextlib import nullcontext
from pathlib import Path
from typing import Any, TextIO

from ldgba_rl import exact, model_cli, models, policy_file, scenarios
from ldgba_rl._ldgba import MDP, Automaton, StateLimitError, TranslateError, UnknownApError
from ldgba_rl._located import located
from ldgba_rl.scenario import Scenario
from ldgba_rl.task import EPSILON_AP, is_hoa_path, load_task, refuse_epsilon_label

__all__ = ["Phase", "add_check", "add_evaluate", "non_negative_int"]

PROG = "ldgba-rl"


class AnalysisCliError(Exception):
    """A user-facing failure of ``check`` or ``evaluate`` (one line, exit code 2)."""


def add_check(sub: Any) -> None:
    """Register ``check``."""
    p = sub.add_parser(
        "check",
        help="decide whether a task is feasible on an MDP (max Pr(phi))",
        description="Compute max Pr(φ) over all policies on a known MDP (maximal end "
        "components, then interval iteration) and print it as one JSON line.",
    )
    p.add_argument("model", metavar="MODEL",
                   help="a model file (.json, .drn, .tra with .lab beside it, .prism/.nm/.pm, "
                   ".jani), or a scenario (TOML file or shipped name)")
    p.add_argument("formula", nargs="?", metavar="FORMULA",
                   help="the LTL formula, or a .hoa file of any acceptance (default: the "
                   "scenario's formula)")
    p.add_argument("--index", type=non_negative_int, metavar="K",
                   help="the K-th automaton (0-based) of a .hoa file holding several")
    p.add_argument("--hard", metavar="FORMULA",
                   help="a hard safety task too: max Pr of both (default: the scenario's)")
    model_cli.add_model_options(p)
    p.set_defaults(run=_run_check)


def non_negative_int(text: str) -> int:
    """argparse type: an integer >= 0 (``--index``, ``train --exact-points``)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def add_evaluate(sub: Any) -> None:
    """Register ``evaluate``."""
    p = sub.add_parser(
        "evaluate",
        help="exact figures of a saved policy",
        description="Evaluate a policy file (or a run folder's policy.json) exactly on its "
        "known model and print the figures as one JSON line.",
    )
    p.add_argument("policy", metavar="POLICY", help="a policy file or a run folder")
    p.add_argument("--no-optimum", action="store_true",
                   help="skip the comparison with the optimum of the training objective "
                   "(value iteration over the whole product; optimal_value, gap and "
                   "fraction_optimal_actions are then null)")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress lines on stderr (-q also turns them off)")
    p.set_defaults(run=_run_evaluate)


def _model(name: str, args: argparse.Namespace) -> tuple[MDP, Scenario | None, Automaton]:
    """The MDP, the scenario for a scenario (its task and hard task are the defaults), and the
    task's automaton. A model file is read after the task, so that Storm builds only the
    labels the task and the hard task read (max Pr needs nothing else)."""
    path = scenarios.find(name)
    if path.suffix == ".toml" and args.model_format is None:
        sc = Scenario.from_toml(path)
        return sc.mdp(), sc, _task(args, sc)
    if not path.is_file():
        hint = f"; {scenarios.suggest(name)}" if path.suffix in ("", ".toml") else ""
        hint = "" if path.is_dir() else hint
        raise AnalysisCliError(f"cannot read MDP file {str(path)!r}: "
                               f"{models.not_a_file(path)}{hint}")
    aut = _task(args, None)
    needed = list(aut.aps)
    if args.hard is not None:
        needed += Automaton.from_ltl(args.hard).aps
    # The label "epsilon" where declared: refuse_epsilon_label reads it.
    return model_cli.load(path, args, build_only=needed, build_if_declared=[EPSILON_AP]), None, aut


def _task(args: argparse.Namespace, scenario: Scenario | None) -> Automaton:
    """The automaton of FORMULA (LTL or a .hoa file, ``--index``) or of the scenario."""
    if args.formula is None:
        if scenario is None:
            raise AnalysisCliError("check needs a FORMULA for an MDP file")
        if args.index is not None:
            if not is_hoa_path(scenario.formula):
                raise AnalysisCliError("--index applies to a .hoa file")
            return load_task(scenario.formula, args.index)
        return scenario.automaton()
    if args.index is not None and not is_hoa_path(args.formula):
        raise AnalysisCliError("--index applies to a .hoa file, not to an LTL formula")
    if is_hoa_path(args.formula) and not Path(args.formula).is_file():
        raise AnalysisCliError(f"cannot read HOA file {args.formula!r}: "
                               f"{models.not_a_file(Path(args.formula))}")
    return load_task(args.formula, args.index)


def _run_check(args: argparse.Namespace, out: TextIO) -> int:
    mdp, scenario, aut = _model(args.model, args)
    hard = args.hard if args.hard is not None else (scenario.hard if scenario else None)
    _check_aps(aut, mdp, args.model, args.formula)
    if args.formula is not None:
        refuse_epsilon_label(args.formula, args.index, mdp.aps, args.model)
    elif scenario is not None:
        index = args.index if args.index is not None else scenario.formula_index
        refuse_epsilon_label(scenario.formula, index, mdp.aps, args.model)
    # Converting a HOA task for the product can fail: name the file.
    hoa = args.formula.strip() if args.formula is not None and is_hoa_path(args.formula) else None
    with located(hoa, kinds=(TranslateError, StateLimitError)) if hoa else nullcontext():
        result = exact.check(mdp, aut, hard)
    print(json.dumps(result), file=out)
    return 0


def _check_aps(aut: Automaton, mdp: MDP, model: str = "the model",
               task: str | None = None) -> None:
    """A task AP that is not one of the model's labels is an ``UnknownApError`` naming
    the model file (and the task's HOA file)."""
    where = f"in {task.strip()}" if task is not None and is_hoa_path(task) else "in the formula"
    for ap in aut.aps:
        if ap not in mdp.aps:
            labels = ", ".join(f"'{a}'" for a in mdp.aps) or "(none)"
            err = UnknownApError(f"{model}: unknown atomic proposition '{ap}' {where}; "
                                 f"the model's labels are {labels}")
            err.ap, err.aps = ap, list(mdp.aps)
            raise err


def _run_evaluate(args: argparse.Namespace, out: TextIO) -> int:
    path = Path(args.policy)
    if path.is_dir():
        path = path / "policy.json"
    policy = policy_file.load(path)
    phase = None if args.no_progress else Phase
    print(json.dumps(exact.exact(policy, optimum=not args.no_optimum, phase=phase)), file=out)
    return 0


class Phase:
    """Feedback on stderr for a step that takes more than :data:`QUIET_SECONDS`: a line
    saying what runs (on a terminal updated every second with the time so far), then how long
    it took. Shorter steps print nothing."""

    QUIET_SECONDS = 1.0

    def __init__(self, what: str, stream: TextIO | None = None) -> None:
        self.what = what
        self.stream = stream if stream is not None else sys.stderr
        self.tty = _isatty(self.stream)
        self._done = threading.Event()
        self._shown = False
        self._thread = threading.Thread(target=self._tick, daemon=True)

    def __enter__(self) -> Phase:
        self._start = time.perf_counter()
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._done.set()
        self._thread.join()
        if self._shown:
            took = time.perf_counter() - self._start
            end = "\r" if self.tty else ""
            self.stream.write(f"{end}{PROG}: {self.what}: {took:.1f} s\n")
            self.stream.flush()

    def _tick(self) -> None:
        if self._done.wait(self.QUIET_SECONDS):
            return
        self._shown = True
        while True:
            took = time.perf_counter() - self._start
            if self.tty:
                self.stream.write(f"\r{PROG}: {self.what}... {took:.0f} s")
            else:
                self.stream.write(f"{PROG}: {self.what}...\n")
            self.stream.flush()
            if not self.tty or self._done.wait(1.0):
                return


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
