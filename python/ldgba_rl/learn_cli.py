"""The learning subcommands of ``ldgba-rl``: ``train SCENARIO.toml`` (or ``train MODEL
--formula PHI``) and ``demo``."""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

import tomli_w

from ldgba_rl import model_cli, models, run, scenarios
from ldgba_rl._ldgba import RelaxedProduct, param_specs
from ldgba_rl.analysis_cli import non_negative_int
from ldgba_rl.run import RunFolderError
from ldgba_rl.scenario import REWARDS, Scenario, ScenarioError
from ldgba_rl.training import TrainingInterrupted, TrainResult, train

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib

__all__ = ["RunFolderError", "add_demo", "add_train", "model_scenario"]

EXIT_INTERRUPTED = 130

log = logging.getLogger(__name__)


def _non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return value


EXACT_POINTS = 20
"""Points of the exact learning curve that ``train`` and ``demo`` draw by default."""


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}")
    return value


def _setting(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with VALUE read as a TOML value (a bare word is a string)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value
    return key.strip(), parsed


def add_train(sub: Any, positive_int: Callable[[str], int]) -> None:
    """Register ``train``."""
    p = sub.add_parser(
        "train",
        help="learn a policy for a scenario, or for a model file and a formula",
        description="Learn a policy for a scenario file (or for a model file and --formula) "
        "and write a run folder: config.toml, policy.json, stats.npz, report.json and PNG plots.",
    )
    p.add_argument("scenario", metavar="SCENARIO.toml|MODEL",
                   help="a scenario file, the name of a shipped one ("
                   + ", ".join(scenarios.names()) + "), or "
                   "a model file (.json, .drn, .tra, .prism/.nm/.pm, .jani) with --formula")
    p.add_argument("--formula", metavar="PHI",
                   help="the LTL task, for a model file (the scenario's [train] defaults apply)")
    p.add_argument("--hard", metavar="PHI", help="a hard safety task, for a model file")
    model_cli.add_model_options(p)
    p.add_argument("--episodes", type=positive_int, metavar="N", help="override [train] episodes")
    p.add_argument("--seed", type=_seed, metavar="S", help="override [train] seed")
    p.add_argument("--reward", choices=REWARDS,
                   help="override [train] reward; 'paper' also takes β, γ and r_acc from [paper]")
    p.add_argument("--beta", type=_non_negative_float, metavar="B", help="override β")
    p.add_argument("--set", action="append", type=_setting, default=[], metavar="KEY=VALUE",
                   help="override any [train] parameter (repeatable; VALUE in TOML syntax, "
                   "e.g. --set gamma=0.99 --set 'exploration={kind=\"constant\",value=0.1}'; "
                   "the keys are listed in docs/learning.md)")
    p.add_argument("--out", metavar="DIR", help="run folder (default runs/<scenario>-<seed>)")
    p.add_argument("--force", action="store_true", help="write into a non-empty run folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--checkpoint", metavar="PATH",
                   help="write the run's state there every --checkpoint-every episodes, on "
                   "Ctrl-C and at the end")
    p.add_argument("--checkpoint-every", type=positive_int, metavar="N",
                   help="episodes between checkpoints (default: a tenth of the run)")
    p.add_argument("--resume", metavar="PATH",
                   help="continue from a checkpoint of the same scenario and overrides "
                   "(the run folder may then exist)")
    p.add_argument("--exact", choices=["auto", "always", "never"], default="auto",
                   help="exact analysis of the learned policy for report.json (auto: products "
                   f"up to {run.EXACT_AUTO_LIMIT} states)")
    p.add_argument("--exact-points", type=non_negative_int, metavar="N",
                   help="evaluate the greedy policy exactly at N evenly spaced points of the "
                   f"run, for the learning curves (default {EXACT_POINTS} when the exact "
                   "analysis runs, else 0)")
    p.set_defaults(run=_run_train)


def add_demo(sub: Any, positive_int: Callable[[str], int]) -> None:
    """Register ``demo``."""
    p = sub.add_parser(
        "demo",
        help="train the paper's case 1 and report",
        description="Train the paper's case 1 with its scenario defaults, print a short report, "
        "and draw the greedy trajectory and the learning curves.",
    )
    p.add_argument("--episodes", type=positive_int, metavar="N", help="override the episodes")
    p.add_argument("--seed", type=_seed, metavar="S", help="override the seed")
    p.add_argument("--out", metavar="DIR", help="folder for the plots (default: a new temporary one)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=_run_demo)


def _load(name: str) -> Scenario:
    path = scenarios.find(name)
    if not path.exists():
        # Neither a file nor a shipped name: often a misspelt shipped name.
        raise ScenarioError(f"no such file, nor a shipped scenario; {scenarios.suggest(name)}",
                            name)
    return Scenario.from_toml(path)


def _is_model(name: str, args: argparse.Namespace) -> bool:
    """Whether the positional argument of ``train`` names a model file, not a scenario."""
    if args.model_format is not None:
        return True
    suffix = scenarios.find(name).suffix.lower()
    return suffix != ".toml" and (suffix in models.EXTENSIONS or args.formula is not None)


def model_scenario(path: str | Path, formula: str, *, format: str | None = None,
                   constants: str | None = None, labels: list[str] | None = None,
                   hard: str | None = None) -> Scenario:
    """A scenario built in memory for a model file and a formula: ``[mdp] kind`` by the file's
    format, ``file`` (absolute, so the run folder's ``config.toml`` reruns it), ``constants``
    and ``labels``; ``[train]`` at its defaults (``episodes`` and ``horizon`` included)."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError("no such model file", str(p))
    kind = models.format_of(p, format)
    mdp: dict[str, Any] = {"kind": kind, "file": str(p.resolve())}
    if constants:
        mdp["constants"] = constants
    if labels:
        mdp["labels"] = labels
    doc: dict[str, Any] = {"name": p.stem, "formula": formula}
    if hard is not None:
        doc["hard"] = hard
    # A scenario file must say how long it trains; here the parameter table's defaults.
    train = {s["name"]: s["default"] for s in param_specs() if s["name"] in ("episodes", "horizon")}
    doc.update({"mdp": mdp, "train": train})
    return Scenario.from_text(tomli_w.dumps(doc, multiline_strings=True), source=str(p), name=p.stem)


def _train_scenario(args: argparse.Namespace) -> Scenario:
    """The scenario ``train`` runs: the file or shipped name, or one built for a model file."""
    if not _is_model(args.scenario, args):
        extra = [f for f, v in (("--formula", args.formula), ("--hard", args.hard),
                                ("--const", args.const), ("--labels", args.labels)) if v]
        if extra:
            raise ScenarioError(f"{', '.join(extra)}: only for a model file; a scenario sets "
                                "its task and model in the file", args.scenario)
        return _load(args.scenario)
    if args.formula is None:
        raise ScenarioError("training on a model file needs --formula PHI", args.scenario)
    labels = [a.strip() for a in args.labels.split(",") if a.strip()] if args.labels else None
    return model_scenario(args.scenario, args.formula, format=args.model_format,
                          constants=",".join(args.const) or None, labels=labels, hard=args.hard)


def _train(scenario: Scenario, progress: bool, checkpoint: str | None = None,
           checkpoint_every: int | None = None, resume: str | None = None,
           product: RelaxedProduct | None = None, exact_points: int = 0,
           ) -> tuple[TrainResult, bool]:
    """Train with the scenario's parameters (on `product` if built already); (result,
    interrupted)."""
    try:
        if product is None:
            result = scenario.train(progress=progress, checkpoint=checkpoint,
                                    checkpoint_every=checkpoint_every, resume=resume,
                                    exact_points=exact_points)
        else:
            result = train(product, progress=progress, checkpoint=checkpoint,
                           checkpoint_every=checkpoint_every, resume=resume,
                           exact_points=exact_points, **scenario.learner_params())
    except TrainingInterrupted as e:
        assert e.result is not None
        return e.result, True
    return result, False


def _run_train(args: argparse.Namespace, out: TextIO) -> int:
    base = _train_scenario(args)
    scenario = base.with_overrides(args.episodes, args.seed, args.reward, args.beta)
    if args.set:
        scenario = scenario.with_params(dict(args.set))
    seed = scenario.train_params["seed"]
    folder = Path(args.out) if args.out else Path("runs") / f"{scenario.name}-{seed}"
    # The product is built before the folder is made, so a bad scenario leaves nothing behind.
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    mdp = scenario.mdp()
    timings["load"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    product = scenario.product(mdp=mdp)
    timings["product"] = time.perf_counter() - t0
    log.info("%s: %d product states, %d state-action pairs; training %d episodes into %s",
             scenario.name, product.num_states, product.num_pairs,
             scenario.train_params["episodes"], folder)
    log.debug("parameters: %s", scenario.train_params)
    run.prepare(folder, args.force or args.resume is not None)
    t0 = time.perf_counter()
    points = args.exact_points
    if points is None:
        points = EXACT_POINTS if run.exact_skipped_for(product, args.exact) is None else 0
    result, interrupted = _train(scenario, not args.no_progress, args.checkpoint,
                                 args.checkpoint_every, args.resume, product, points)
    timings["train"] = time.perf_counter() - t0
    rep = run.write(folder, scenario, result, say=lambda line: print(line, file=out),
                    exact=args.exact, timings=timings)
    roll = rep["rollout"]
    print(
        f"{scenario.name}: {result.episodes} episodes, {result.steps} steps in "
        f"{result.seconds:.1f} s ({result.steps_per_second / 1e6:.2f} M steps/s); greedy rollout "
        f"of {roll['steps']} steps: {roll['real_rounds']} real rounds "
        f"(+{roll['relaxed_rounds']} relaxed), "
        f"violation cost {roll['violation_cost']}",
        file=out,
    )
    if rep["exact"] is not None:
        print(_exact_line(rep["exact"]), file=out)
    else:
        print(f"exact analysis skipped: {rep['exact_skipped']}", file=out)
    print("times: " + ", ".join(f"{k} {v:.2f} s" for k, v in rep["timings"].items()), file=out)
    print(f"wrote {folder}", file=out)
    if interrupted:
        # config.toml keeps the configured total: the ε schedule depends on it.
        print(f"interrupted: the run folder holds the first {result.episodes} episodes", file=out)
        return EXIT_INTERRUPTED
    return 0


def _exact_line(e: dict[str, Any]) -> str:
    return (
        f"exact: the greedy policy satisfies the task with probability {e['p_exact']:.6f} "
        f"(max over all policies {e['max_p_phi']:.6f}), violation rate {e['violation_rate']:.4g}"
        f" per step; value {e['value']:.6f} of optimum {e['optimal_value']:.6f}"
    )


def _run_demo(args: argparse.Namespace, out: TextIO) -> int:
    scenario = Scenario.from_toml(scenarios.path("case1")).with_overrides(args.episodes, args.seed)
    if args.out:
        folder = Path(args.out)
        run.prepare(folder, force=True)
    else:
        folder = Path(tempfile.mkdtemp(prefix="ldgba-rl-demo-"))
    aut = scenario.automaton()
    result, interrupted = _train(scenario, not args.no_progress, exact_points=EXACT_POINTS)
    product = result.product
    assert product is not None
    rollout = result.policy.rollout(run.ROLLOUT_STEPS, scenario.train_params["seed"])
    summary = run.report(scenario, result, rollout)["rollout"]
    ex = run.exact_block(result, "always")
    assert ex is not None
    per_1000 = 1000 * summary["real_rounds"] / max(1, summary["steps"])
    visits = ", ".join(f"{ap} {n}" for ap, n in summary["ap_visits"].items())
    lines = [
        f"ldgba-rl demo: {scenario.description}",
        f"  task       {scenario.formula}",
        f"  automaton  {aut.num_states} state(s), {aut.num_acceptance_sets} acceptance sets",
        f"  MDP        {product.num_mdp_states} states (5x5 cells x 8 headings)",
        f"  product    {product.num_states} states, {product.num_pairs} state-action pairs",
        f"  training   {result.episodes} episodes, {result.steps} steps in {result.seconds:.1f} s "
        f"({result.steps_per_second / 1e6:.2f} M steps/s)"
        + (" - interrupted" if interrupted else ""),
        f"  greedy rollout of {summary['steps']} steps from the start:",
        f"    real rounds    {summary['real_rounds']} ({per_1000:.1f} per 1000 steps; b1, b2 "
        "and b3 each truly seen, no move of the round violating the task)",
        f"    relaxed rounds {summary['relaxed_rounds']} (some move of the round paid violation "
        "cost: a faked visit)",
        f"    violations {summary['violation_cost']} (cost summed over "
        f"{summary['violating_steps']} violating steps)",
        f"    AP visits  {visits}",
        f"  exact analysis on the known model ({ex['seconds']:.1f} s):",
        f"    Pr(task) of the greedy policy {ex['p_exact']:.6f} (best possible {ex['max_p_phi']:.6f})",
        f"    violation rate {ex['violation_rate']:.4g} per step; training value "
        f"{ex['value']:.6f} of optimum {ex['optimal_value']:.6f}",
    ]
    for line in lines:
        print(line, file=out)
    for line in run.plots(folder, scenario.name, result, rollout, ex):
        print(f"  {line}", file=out)
    return EXIT_INTERRUPTED if interrupted else 0
