"""The (model, formula) pairs of a benchmark folder: a ``manifest.toml`` (the format of
``benchmarks/manifest.toml``), or, without one, every model file with a formula file beside it.

Folder convention without a manifest (docs/benchmark.md): ``NAME.EXT`` with ``EXT`` a model
extension of :data:`ldgba_rl.models.EXTENSIONS` and ``NAME.ltl`` beside it, one formula per
line (blank lines and lines starting with ``#`` skipped), gives the pairs ``NAME#1``,
``NAME#2``, … in line order; ``NAME.hoa`` beside it gives the pair ``NAME#hoa`` (the automaton
of any acceptance as the task). Sub-folders are read too; ``NAME`` is then the path relative
to the folder (``grids/lake8#1``); two model files of one stem (``m.prism``, ``m.drn``) keep
their extension in the name (``m.prism#1``). A model without a formula file is not a pair.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ldgba_rl import models, scenarios
from ldgba_rl._ldgba import LdgbaError

__all__ = ["BenchmarkError", "Pair", "read_folder"]

MANIFEST = "manifest.toml"
"""The manifest's file name inside a benchmark folder."""

FORMULA_SUFFIX = ".ltl"
"""The formula file beside a model in a folder without a manifest."""


class BenchmarkError(LdgbaError):
    """A benchmark folder or output folder that cannot be used (one line, exit code 2)."""


@dataclass(frozen=True)
class Pair:
    """One (model, formula) pair of a benchmark folder, as the runner needs it."""

    id: str
    """Unique name: the manifest's ``id``, or ``NAME#k`` in a plain folder."""
    formula: str
    """The task: LTL text, or the resolved path of a ``.hoa`` file."""
    model: str
    """The model's name (manifest ``model`` id, the file's relative path, or the scenario)."""
    model_file: str | None = None
    """The model file (absolute), for a model pair."""
    model_format: str | None = None
    """The format of :data:`ldgba_rl.models.FORMATS`; ``None``: by extension."""
    constants: dict[str, Any] | None = None
    """PRISM/JANI constants."""
    labels: tuple[str, ...] | None = None
    """Only these labels as APs (DRN, explicit, PRISM, JANI)."""
    scenario_file: str | None = None
    """The scenario file (absolute), for a scenario pair: its MDP and hard task are used."""
    storm_pmax: float | None = None
    """Storm's Pmax=? [φ] from the manifest, where present."""
    mdp_states: int | None = None
    """The model's states as the manifest states them (lets ``max_states`` skip before loading)."""
    extra: dict[str, Any] = field(default_factory=dict, compare=False)
    """Manifest keys kept for the results (``ours``, ``property_source``)."""


def read_folder(folder: str | Path) -> list[Pair]:
    """Every pair of `folder`, in manifest (or sorted file) order; raises
    :class:`BenchmarkError` for a folder or manifest that cannot be read."""
    root = Path(folder)
    if not root.is_dir():
        raise BenchmarkError(f"{root}: no such folder")
    manifest = root / MANIFEST
    pairs = _from_manifest(manifest) if manifest.is_file() else _from_files(root)
    seen: set[str] = set()
    for p in pairs:
        if p.id in seen:
            raise BenchmarkError(f"{root}: the pair id {p.id!r} appears twice")
        seen.add(p.id)
    return pairs


def _task(text: str, base: Path) -> str:
    """A formula, or a ``.hoa`` path resolved against `base`."""
    stripped = text.strip()
    if stripped.lower().endswith(".hoa") and not Path(stripped).is_absolute():
        return str((base / stripped).resolve())
    return stripped


def _from_manifest(path: Path) -> list[Pair]:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise BenchmarkError(f"{path}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise BenchmarkError(f"{path}: invalid TOML: {e}") from None
    base = path.parent
    model_list = data.get("model", [])
    if not isinstance(model_list, list) or not all(isinstance(m, dict) for m in model_list):
        raise BenchmarkError(f"{path}: [[model]] must be an array of tables")
    by_id: dict[str, dict[str, Any]] = {}
    for m in model_list:
        if "id" not in m or "file" not in m:
            raise BenchmarkError(f"{path}: a [[model]] needs 'id' and 'file' (got {sorted(m)})")
        by_id[str(m["id"])] = m
    pairs = []
    for number, entry in enumerate(data.get("pair", []), start=1):
        if not isinstance(entry, dict):
            raise BenchmarkError(f"{path}: [[pair]] must be an array of tables")
        pairs.append(_manifest_pair(entry, number, by_id, base, path))
    return pairs


def _manifest_pair(entry: dict[str, Any], number: int, by_id: dict[str, dict[str, Any]],
                   base: Path, path: Path) -> Pair:
    where = f"{path}: pair {entry.get('id', f'number {number}')!r}"
    for key in ("id", "formula"):
        if key not in entry:
            raise BenchmarkError(f"{where}: missing key '{key}'")
    extra = {k: entry[k] for k in ("ours", "property_source") if k in entry}
    pmax = entry.get("pmax")
    if pmax is not None and not isinstance(pmax, (int, float)):
        raise BenchmarkError(f"{where}: pmax must be a number, got {pmax!r}")
    common: dict[str, Any] = {
        "id": str(entry["id"]),
        "formula": _task(str(entry["formula"]), base),
        "storm_pmax": None if pmax is None else float(pmax),
        "extra": extra,
    }
    if entry.get("kind") == "scenario" or "scenario" in entry:
        if "scenario" not in entry:
            raise BenchmarkError(f"{where}: a scenario pair needs the key 'scenario'")
        return Pair(model=str(entry["scenario"]),
                    scenario_file=str(_scenario_path(str(entry["scenario"]), base)), **common)
    if "model" not in entry:
        raise BenchmarkError(f"{where}: needs 'model' (a [[model]] id) or 'scenario'")
    model = by_id.get(str(entry["model"]))
    if model is None:
        raise BenchmarkError(f"{where}: no [[model]] with id {entry['model']!r}")
    labels = model.get("labels")
    return Pair(
        model=str(model["id"]),
        model_file=str((base / str(model["file"])).resolve()),
        model_format=model.get("format"),
        constants=dict(model.get("constants") or {}) or None,
        labels=tuple(labels) if labels else None,
        mdp_states=model.get("states"),
        **common,
    )


def _scenario_path(name: str, base: Path) -> Path:
    """A scenario file relative to the manifest's folder, else the shipped scenario of the
    file's stem (``examples/case1.toml`` → ``case1``: the repository's ``examples/`` are the
    shipped files)."""
    p = Path(name)
    local = p if p.is_absolute() else base / p
    if local.is_file():
        return local.resolve()
    stem = p.name.removesuffix(".toml")
    if stem in scenarios.names():
        return scenarios.path(stem)
    raise BenchmarkError(f"{base / MANIFEST}: no scenario file {name!r} (relative to the "
                         f"manifest's folder) nor a shipped scenario {stem!r}")


def _formula_lines(path: Path) -> list[str]:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise BenchmarkError(f"{path}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    return [t for t in (line.strip() for line in lines) if t and not t.startswith("#")]


def _from_files(root: Path) -> list[Pair]:
    pairs: list[Pair] = []
    files = [f for f in sorted(root.rglob("*"))
             if f.is_file() and f.suffix.lower() in models.EXTENSIONS]
    stems = [f.with_suffix("") for f in files]
    for model, stem in zip(files, stems):
        # Two formats of one model (m.prism, m.drn) keep their extension in the name.
        shared = stems.count(stem) > 1
        name = (model if shared else stem).relative_to(root).as_posix()
        common: dict[str, Any] = {"model": name, "model_file": str(model.resolve())}
        ltl = stem.with_suffix(FORMULA_SUFFIX)
        if ltl.is_file():
            for k, text in enumerate(_formula_lines(ltl), start=1):
                pairs.append(Pair(id=f"{name}#{k}", formula=text, **common))
        hoa = stem.with_suffix(".hoa")
        if hoa.is_file():
            pairs.append(Pair(id=f"{name}#hoa", formula=str(hoa.resolve()), **common))
    if not pairs:
        raise BenchmarkError(f"{root}: no {MANIFEST} and no model file with a {FORMULA_SUFFIX} "
                             f"(or .hoa) file beside it (model extensions: "
                             f"{', '.join(models.EXTENSIONS)})")
    return pairs


def select(pairs: list[Pair], pattern: str | None) -> list[Pair]:
    """The pairs whose id matches `pattern` (``re.search``); all without one."""
    if pattern is None:
        return pairs
    try:
        rx = re.compile(pattern)
    except re.error as e:
        raise BenchmarkError(f"--filter {pattern!r}: not a regular expression ({e})") from None
    return [p for p in pairs if rx.search(p.id)]
