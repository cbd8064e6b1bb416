"""Scenario files: an MDP, an LTL task and its hyper-parameters in one TOML file.

The format is described in ``docs/learning.md``; the shipped scenarios are in
:mod:`ldgba_rl.scenarios`. Every problem with a file raises :class:`ScenarioError` naming the
file, the line where known, and the key.
"""

from __future__ import annotations

import copy
import math
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from ldgba_rl._ldgba import (
    MDP,
    Automaton,
    LdgbaError,
    RelaxedProduct,
    TrainError,
    check_params,
    param_specs,
)
from ldgba_rl._located import located
from ldgba_rl.task import is_hoa_path, load_task, refuse_epsilon_label
from ldgba_rl.training import TrainResult, train

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib


class ScenarioError(LdgbaError):
    """A scenario file is malformed; ``path``, ``line`` (1-based, or None) and ``key`` (the
    dotted key, or None) locate the problem."""

    def __init__(
        self, message: str, path: str = "<string>", line: int | None = None, key: str | None = None
    ) -> None:
        where = f"{path}:{line}" if line is not None else path
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line
        self.key = key


ScenarioError.__module__ = "ldgba_rl"

MDP_KINDS = ("unicycle", "slippery", "csrl", "region_graph", "office", "json", "drn", "explicit",
             "prism", "jani")
_FILE_KINDS = ("drn", "explicit", "prism", "jani")
_SPECS = {s["name"]: s for s in param_specs()}
REWARDS = tuple(_SPECS["reward"]["choices"])


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool)) and math.isfinite(v)


def _int_at_least(lo: int) -> tuple[Callable[[Any], bool], str]:
    return (lambda v: _is_int(v) and v >= lo), f"an integer >= {lo}"


_STR = (lambda v: isinstance(v, str)), "a string"
_BOOL = (lambda v: isinstance(v, bool)), "true or false"
_PROB = (lambda v: _is_num(v) and 0 <= v <= 1), "a number in [0, 1]"
_OPEN01 = (lambda v: _is_num(v) and 0 < v < 1), "a number in (0, 1)"
_NONNEG = (lambda v: _is_num(v) and v >= 0), "a finite number >= 0"
_FINITE = _is_num, "a finite number"
_TABLE = (lambda v: isinstance(v, dict)), "a table"
_STR_LIST = (lambda v: isinstance(v, list) and all(isinstance(x, str) for x in v)), "a list of strings"
_EDGES = (
    lambda v: isinstance(v, list)
    and all(isinstance(e, list) and len(e) == 2 and all(isinstance(x, str) for x in e) for e in v),
    "a list of [region, region] pairs",
)
_CELL = (lambda v: isinstance(v, list) and len(v) == 2 and all(_is_int(x) and x >= 0 for x in v),
         "[row, col] with integers >= 0")
_POSE = (lambda v: isinstance(v, list) and len(v) in (2, 3) and all(_is_int(x) and x >= 0 for x in v),
         "[row, col] or [row, col, heading] with integers >= 0")
_LABELS = (
    lambda v: isinstance(v, dict)
    and all(isinstance(e, dict) and all(_is_num(p) for p in e.values()) for e in v.values()),
    "a table of {ap = probability} tables",
)

_CONSTANTS = (
    lambda v: isinstance(v, str)
    or (isinstance(v, dict) and all(isinstance(x, (bool, int, float, str)) for x in v.values())),
    "a table {NAME = value} or a string 'N=4,K=2'",
)

Rule = tuple[Callable[[Any], bool], str]

_TOP: dict[str, Rule] = {"name": _STR, "description": _STR, "formula": _STR, "hard": _STR,
                         "formula_index": _int_at_least(0), "mdp": _TABLE, "train": _TABLE,
                         "paper": _TABLE}
_GRID: dict[str, Rule] = {"kind": _STR, "map": _STR, "legend": _LABELS, "refine": _int_at_least(1)}
_MDP: dict[str, dict[str, Rule]] = {
    "unicycle": {**_GRID, "start": _POSE},
    "slippery": {**_GRID, "start": _CELL, "p": _PROB},
    "csrl": {**_GRID, "start": _CELL, "p": _PROB},
    "region_graph": {"kind": _STR, "regions": _LABELS, "edges": _EDGES, "start": _STR,
                     "success": _PROB},
    "office": {"kind": _STR, "doors_closed": _STR_LIST},
    "json": {"kind": _STR, "file": _STR, "text": _STR},
    **{k: {"kind": _STR, "file": _STR, "labels": _STR_LIST} for k in ("drn", "explicit")},
    **{k: {"kind": _STR, "file": _STR, "labels": _STR_LIST, "constants": _CONSTANTS}
       for k in ("prism", "jani")},
}
_MDP_REQUIRED = {
    "unicycle": ("map", "start"), "slippery": ("map", "start", "p"), "csrl": ("map", "start", "p"),
    "region_graph": ("regions", "edges", "start"), "office": (), "json": (),
    **{k: ("file",) for k in _FILE_KINDS},
}
TRAIN_KEYS = tuple(s["name"] for s in param_specs() if s["group"] == "train")
"""The ``[train]`` keys that configure the learner (the rest configure the product)."""
PRODUCT_KEYS = tuple(s["name"] for s in param_specs() if s["group"] == "product")
"""The ``[train]`` keys that configure the product and its reward."""
_PAPER: dict[str, Rule] = {"beta": _NONNEG, "gamma": _OPEN01, "r_acc": _FINITE,
                           "horizon": _int_at_least(1), "episodes": _int_at_least(1)}


def _locate(text: str, table: str, key: str) -> int | None:
    """1-based line of `key = ...` inside `[table]` ("" for the top level), if found."""
    current = ""
    header = re.compile(r"^\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$")
    assign = re.compile(rf"^\s*(\"{re.escape(key)}\"|'{re.escape(key)}'|{re.escape(key)})\s*=")
    for number, line in enumerate(text.splitlines(), start=1):
        m = header.match(line)
        if m:
            current = m.group(1).replace(" ", "")
            if current == f"{table}.{key}".lstrip("."):
                return number
        elif current == table and assign.match(line):
            return number
    return None


@dataclass
class Scenario:
    """A learning problem: MDP description, formula, training and paper parameters."""

    name: str
    """Short name (the file's stem unless the file sets ``name``)."""
    formula: str
    """The task: an LTL formula, or the path of a ``.hoa`` file (any acceptance condition;
    relative to the scenario file, kept resolved)."""
    mdp_spec: dict[str, Any]
    """The ``[mdp]`` table; a JSON model is kept inline as ``text``."""
    train_params: dict[str, Any]
    """The ``[train]`` table with every default filled in."""
    paper: dict[str, Any] = field(default_factory=dict)
    """The paper's parameters (``beta``, ``gamma``, ``r_acc``, ``horizon``, ``episodes``)."""
    description: str = ""
    """Free text."""
    hard: str | None = None
    """A hard safety task (LTL), never relaxed; ``None`` for none."""
    source: str = "<string>"
    """Where the scenario was read from, for messages."""
    formula_index: int | None = None
    """Which automaton of a ``.hoa`` file holding several (0-based); ``None`` for the only one."""

    # -- reading ---------------------------------------------------------------------------

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        """Read a scenario file; raises :class:`ScenarioError`."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as e:
            raise ScenarioError(f"cannot read the file: {e.strerror or e}", str(p)) from None
        except UnicodeDecodeError as e:
            raise ScenarioError(f"not UTF-8 text ({e.reason})", str(p)) from None
        return cls.from_text(text, source=str(p), name=p.stem, base=p.parent)

    @classmethod
    def from_text(
        cls, text: str, *, source: str = "<string>", name: str = "scenario", base: Path | None = None
    ) -> Scenario:
        """Read scenario TOML text; `base` resolves a JSON model's relative ``file``."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            line, msg = _decode_position(e)
            raise ScenarioError(f"invalid TOML: {msg}", source, line) from None

        def fail(message: str, table: str, key: str | None) -> ScenarioError:
            line = _locate(text, table, key) if key else None
            dotted = ".".join(x for x in (table, key) if x)
            return ScenarioError(message, source, line, dotted or None)

        def check(table: dict[str, Any], where: str, rules: Mapping[str, Rule]) -> None:
            shown = f"[{where}]" if where else "the top level"
            for key, value in table.items():
                if key not in rules:
                    known = ", ".join(sorted(rules))
                    raise fail(f"unknown key '{key}' in {shown}; the keys are {known}", where, key)
                ok, expected = rules[key]
                if not ok(value):
                    raise fail(f"{where + '.' if where else ''}{key} must be {expected}, "
                               f"got {value!r}", where, key)

        check(data, "", _TOP)
        for key, what in (("formula", "the key 'formula'"), ("mdp", "the table [mdp]"),
                          ("train", "the table [train]")):
            if key not in data:
                raise ScenarioError(f"missing {what}", source, None, key)
        mdp = dict(data["mdp"])
        kind = mdp.get("kind")
        if kind not in MDP_KINDS:
            raise fail(f"mdp.kind must be one of {', '.join(MDP_KINDS)}; got {kind!r}", "mdp", "kind")
        check(mdp, "mdp", _MDP[kind])
        for key in _MDP_REQUIRED[kind]:
            if key not in mdp:
                raise ScenarioError(f"[mdp] of kind '{kind}' needs the key '{key}'", source, None,
                                    f"mdp.{key}")
        if kind == "json":
            mdp = _inline_json(mdp, source, base, fail)
        elif kind in _FILE_KINDS and base is not None and not Path(mdp["file"]).is_absolute():
            # Kept as a path (the file may be large): relative to the scenario file.
            mdp["file"] = str(base / mdp["file"])
        params = _train_table(dict(data["train"]), source, fail)
        paper = dict(data.get("paper", {}))
        check(paper, "paper", _PAPER)
        if "hard_penalty" in params and "hard" not in data:
            raise fail("train.hard_penalty needs a hard task (the top-level key 'hard')",
                       "train", "hard_penalty")
        formula = data["formula"]
        if is_hoa_path(formula) and base is not None and not Path(formula).is_absolute():
            formula = str((base / formula).resolve())
        if "formula_index" in data and not is_hoa_path(formula):
            raise fail("formula_index applies to a .hoa file as formula", "", "formula_index")
        return cls(
            name=data.get("name", name),
            formula=formula,
            formula_index=data.get("formula_index"),
            mdp_spec=mdp,
            train_params=params,
            paper=paper,
            description=data.get("description", ""),
            hard=data.get("hard"),
            source=source,
        )

    # -- building --------------------------------------------------------------------------

    def mdp(self) -> MDP:
        """The MDP of ``[mdp]``; builder errors (``MdpError``) name the scenario."""
        m = self.mdp_spec
        kind = m["kind"]
        with _located(f"{self.source}: [mdp]"):
            if kind == "unicycle":
                return MDP.unicycle_grid(m["map"], m.get("legend", {}), tuple(m["start"]),
                                         m.get("refine", 1))
            if kind in ("slippery", "csrl"):
                build = MDP.slippery_grid if kind == "slippery" else MDP.csrl_grid
                return build(m["map"], m.get("legend", {}), tuple(m["start"]), m["p"],
                             m.get("refine", 1))
            if kind == "region_graph":
                edges = [(a, b) for a, b in m["edges"]]
                return MDP.region_graph(m["regions"], edges, m["start"], m.get("success", 0.9))
            if kind == "office":
                return MDP.office(m.get("doors_closed", []))
            if kind in _FILE_KINDS:
                from ldgba_rl import models

                return models.load_model(m["file"], kind, m.get("constants"), m.get("labels"))
            return MDP.from_json(m["text"])

    def automaton(self) -> Automaton:
        """The LDGBA of the formula, or the automaton of its ``.hoa`` file (products convert
        it); ``ParseError``/``HoaError`` name the scenario."""
        with _located(f"{self.source}: formula"):
            return load_task(self.formula, self.formula_index)

    def product_params(self, reward: str | None = None, beta: float | None = None) -> dict[str, Any]:
        """Product parameters: the ``[train]`` ones, or with ``reward="paper"`` the paper's β,
        γ and r_acc (from ``[paper]`` where given); an explicit `beta` wins."""
        t = self.train_params
        reward = reward or t["reward"]
        if reward not in REWARDS:
            raise TrainError(f"reward must be one of {', '.join(REWARDS)}, not {reward!r}")
        out = {k: t[k] for k in PRODUCT_KEYS if k in t and k != "hard_penalty"}
        out["reward"] = reward
        if reward == "paper":
            out.update({k: self.paper[k] for k in ("beta", "gamma", "r_acc") if k in self.paper})
        if beta is not None:
            out["beta"] = beta
        return out

    def product(
        self, reward: str | None = None, beta: float | None = None, mdp: MDP | None = None
    ) -> RelaxedProduct:
        """The product for training (see :meth:`product_params`)."""
        params = self.product_params(reward, beta)
        model = mdp or self.mdp()
        task = self.automaton()
        with _located(f"{self.source}: formula"):
            refuse_epsilon_label(self.formula, self.formula_index, model.aps, "the model")
        if self.hard is None:
            with _located(self.source):
                return RelaxedProduct(model, task, **params)
        with _located(f"{self.source}: hard"):
            penalty = self.train_params.get("hard_penalty")
            return RelaxedProduct(model, task, **params, hard=self.hard, hard_penalty=penalty)

    def train(
        self,
        episodes: int | None = None,
        seed: int | None = None,
        reward: str | None = None,
        beta: float | None = None,
        progress: bool = True,
        **options: Any,
    ) -> TrainResult:
        """Train with the scenario's parameters and these overrides; `options` go to
        :func:`ldgba_rl.train` (``checkpoint``, ``checkpoint_every``, ``resume``, ...)."""
        params = self.learner_params()
        if episodes is not None:
            params["episodes"] = episodes
        if seed is not None:
            params["seed"] = seed
        return train(self.product(reward, beta), progress=progress, **params, **options)

    def learner_params(self) -> dict[str, Any]:
        """The ``[train]`` parameters of the learner (keywords of :func:`ldgba_rl.train`)."""
        return {k: copy.deepcopy(self.train_params[k]) for k in TRAIN_KEYS}

    # -- writing ---------------------------------------------------------------------------

    def with_overrides(
        self,
        episodes: int | None = None,
        seed: int | None = None,
        reward: str | None = None,
        beta: float | None = None,
    ) -> Scenario:
        """A copy whose file form trains exactly as ``train(episodes, seed, reward, beta)``."""
        new = copy.deepcopy(self)
        t = new.train_params
        if episodes is not None:
            t["episodes"] = episodes
        if seed is not None:
            t["seed"] = seed
        if reward is not None:
            t["reward"] = reward
        if beta is not None:
            # With the paper's reward, β comes from [paper]: put the override where it is read.
            (new.paper if t["reward"] == "paper" else t)["beta"] = beta
        return new

    def with_params(self, params: Mapping[str, Any]) -> Scenario:
        """A copy with ``[train]`` values replaced (with the paper's reward, β, γ and r_acc go
        where that reward reads them, ``[paper]``), re-read so that a bad value raises
        :class:`ScenarioError` naming its key."""
        new = copy.deepcopy(self)
        t = new.train_params
        t.update({k: v for k, v in params.items() if k not in ("beta", "gamma", "r_acc")})
        for key in ("beta", "gamma", "r_acc"):
            if key in params:
                (new.paper if t["reward"] == "paper" else t)[key] = params[key]
        return Scenario.from_text(new.to_toml(), source=f"{self.source} with {dict(params)}",
                                  name=self.name)

    def to_toml(self) -> str:
        """TOML text that :meth:`from_text` reads back to an equal scenario."""
        doc: dict[str, Any] = {"name": self.name}
        if self.description:
            doc["description"] = self.description
        doc["formula"] = self.formula
        if self.formula_index is not None:
            doc["formula_index"] = self.formula_index
        if self.hard is not None:
            doc["hard"] = self.hard
        doc["mdp"] = self.mdp_spec
        doc["train"] = self.train_params
        if self.paper:
            doc["paper"] = self.paper
        # Multi-line strings as """ blocks, so that grid maps stay readable.
        return tomli_w.dumps(doc, multiline_strings=True)


def _train_table(table: dict[str, Any], source: str, fail: Any) -> dict[str, Any]:
    """The ``[train]`` table checked by the core's parameter table, defaults filled in
    (unset optional parameters left out, as TOML has no null)."""
    try:
        params = check_params(table)
    except TrainError as e:
        key = getattr(e, "key", None)
        text = str(e)
        message = f"train.{text}" if key and text.startswith(key) else f"[train]: {text}"
        raise fail(message, "train", key) from None
    for key in ("episodes", "horizon"):
        if key not in table:
            raise ScenarioError(f"[train] needs the key '{key}'", source, None, f"train.{key}")
    return {k: v for k, v in params.items() if v is not None}


def _decode_position(e: Exception) -> tuple[int | None, str]:
    """(line, message without its position) of a TOMLDecodeError."""
    text = str(e)
    m = re.search(r"\s*\(at line (\d+), column (\d+)\)\s*$", text)
    if m:
        return int(m.group(1)), f"{text[: m.start()]} (column {m.group(2)})"
    line = getattr(e, "lineno", None)
    return (line if isinstance(line, int) else None), text


def _inline_json(mdp: dict[str, Any], source: str, base: Path | None, fail: Any) -> dict[str, Any]:
    """Read a JSON model's ``file`` so the scenario (and a run's config.toml) holds it inline."""
    if ("file" in mdp) == ("text" in mdp):
        raise fail("[mdp] of kind 'json' needs exactly one of 'file' or 'text'", "mdp", "kind")
    if "file" in mdp:
        path = Path(mdp["file"])
        if not path.is_absolute() and base is not None:
            path = base / path
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise fail(f"cannot read mdp.file {mdp['file']!r}: {e}", "mdp", "file") from None
        mdp = {"kind": "json", "text": text}
    return mdp


def _located(where: str) -> located:
    """:func:`located` for a scenario's tables (a ``ScenarioError`` already names them)."""
    return located(where, unless=(ScenarioError,))
