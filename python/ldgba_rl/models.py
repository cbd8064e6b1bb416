"""Model files in, whatever their format: our JSON, Storm's DRN and PRISM's explicit files
(read natively by the core), and the PRISM language and JANI (built by Storm through
``stormpy``, the optional extra ``prism``, then handed to the core as arrays read from Storm's
binary UMB export; as one DRN file where that export holds something the array reader does not
decode).

:func:`load_model` chooses the reader by the file's extension; :func:`save_model` writes the
formats ``convert`` offers. Every failure is an :class:`~ldgba_rl.MdpError` whose message
starts with the file (and line and column where the reader knows them).
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, Union

from ldgba_rl._ldgba import MDP, MdpError, export_mdp
from ldgba_rl._located import located

__all__ = [
    "EXTENSIONS",
    "FORMATS",
    "format_of",
    "from_jani",
    "from_prism",
    "load_model",
    "parse_constants",
    "save_model",
]

#: The input formats, as ``load_model(format=...)`` and ``--model-format`` name them.
FORMATS = ("json", "drn", "explicit", "prism", "jani")

#: The file extensions :func:`format_of` knows, and the format of each.
EXTENSIONS = {
    ".json": "json",
    ".drn": "drn",
    ".tra": "explicit",
    ".prism": "prism",
    ".nm": "prism",
    ".pm": "prism",
    ".jani": "jani",
}

#: Constants as ``{"N": 4}`` or ``"N=4,K=2"``.
Constants = Union[Mapping[str, Union[bool, int, float]], str, None]

_INSTALL = "pip install 'ldgba-rl[prism]'"


def format_of(path: str | os.PathLike[str], format: str | None = None) -> str:
    """The format of ``path``: ``format`` if given, else by extension."""
    if format is not None:
        if format not in FORMATS:
            raise MdpError(f"unknown model format {format!r}; the formats are {', '.join(FORMATS)}")
        return format
    suffix = Path(path).suffix.lower()
    if suffix not in EXTENSIONS:
        known = ", ".join(EXTENSIONS)
        raise MdpError(f"{os.fspath(path)}: cannot tell the model format from the extension "
                       f"{suffix or '(none)'!r} (known: {known}); give it with --model-format")
    return EXTENSIONS[suffix]


def load_model(path: str | os.PathLike[str], format: str | None = None,
               constants: Constants = None, labels: Sequence[str] | None = None,
               build_only: Sequence[str] | None = None,
               build_if_declared: Sequence[str] = ()) -> MDP:
    """Read the model in ``path``; ``format`` overrides the extension (one of :data:`FORMATS`).

    ``constants`` (PRISM and JANI only) gives values to undefined constants; ``labels`` keeps
    only those labels as APs (for models with more than 64 labels; DRN, explicit, PRISM, JANI).
    A ``.tra`` file needs its ``.lab`` beside it; a ``.sta`` there names the states.

    ``build_only`` (PRISM; ignored for the other formats): Storm builds only these
    labels (and ``init``), without state valuations and choice labels, as Storm itself builds
    a model for one property, so states and actions get generic names. It is what ``check``
    needs (max Pr reads labels only) and saves Storm about a quarter of its build on a large
    model. A name that is not one of the model's labels builds every label instead, so that
    the unknown-AP error can list them. ``build_if_declared`` names labels built too where the
    program declares them, and otherwise not needed.
    """
    fmt = format_of(path, format)
    p = Path(path)
    if constants and fmt not in ("prism", "jani"):
        raise MdpError(f"{p}: constants apply to PRISM and JANI models only, not to {fmt}")
    if fmt == "json":
        if labels is not None:
            raise MdpError(f"{p}: a label filter applies to DRN, explicit, PRISM and JANI models")
        try:
            with located(str(p)):
                return MDP.from_json(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError) as e:
            raise MdpError(f"cannot read {str(p)!r}: {getattr(e, 'strerror', None) or e}") from None
    label_list = list(labels) if labels is not None else None
    if fmt == "drn":
        return _native(lambda: MDP.from_drn(os.fspath(p), labels=label_list), p)
    if fmt == "explicit":
        lab = p.with_suffix(".lab")
        if not lab.is_file():
            raise MdpError(f"{p}: PRISM explicit files need the labels file {str(lab)!r} beside it")
        if _storm_explicit(p):
            return _storm_explicit_model(p, lab, label_list)
        sta = p.with_suffix(".sta")
        sta_arg = os.fspath(sta) if sta.is_file() else None
        return _native(lambda: MDP.from_explicit(os.fspath(p), os.fspath(lab), sta_arg,
                                                 labels=label_list), p)
    return _through_storm(p, fmt, constants, label_list, build_only, build_if_declared)


_STORM_EXPLICIT_TYPES = ("dtmc", "mdp", "ctmc", "ma")
"""The first line of a ``.tra`` file in Storm's explicit format (PRISM's starts with counts)."""


def _storm_explicit(tra: Path) -> bool:
    """Whether `tra` is in Storm's explicit format rather than PRISM's."""
    try:
        with open(tra, encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.strip():
                    return line.split()[0].lower() in _STORM_EXPLICIT_TYPES
    except OSError:
        return False
    return False


def _storm_explicit_model(tra: Path, lab: Path, labels: list[str] | None) -> MDP:
    """A model in Storm's explicit format (first line ``mdp`` or ``dtmc``, a ``#DECLARATION``
    labels file), built by Storm and handed over like a PRISM model."""
    storm = _stormpy()
    try:
        with _quiet(storm):
            built = storm.build_model_from_explicit(os.fspath(tra), os.fspath(lab))
    except Exception as e:
        raise MdpError(f"{tra}: Storm cannot read its explicit format: {_storm_message(e)}") \
            from None
    return _hand_over(storm, tra, built, labels)


def _native(read: Any, path: Path) -> MDP:
    try:
        mdp: MDP = read()
        return mdp
    except OSError as e:
        raise MdpError(str(e)) from None


def from_prism(path: str | os.PathLike[str], constants: Constants = None,
               labels: Sequence[str] | None = None) -> MDP:
    """Build a PRISM-language MDP or DTMC with Storm (all labels, choice labels)."""
    return _through_storm(Path(path), "prism", constants, list(labels) if labels else None)


def from_jani(path: str | os.PathLike[str], constants: Constants = None,
              labels: Sequence[str] | None = None) -> MDP:
    """Build a JANI MDP or DTMC with Storm (all labels, choice labels)."""
    return _through_storm(Path(path), "jani", constants, list(labels) if labels else None)


def parse_constants(constants: Constants) -> dict[str, str]:
    """``{"N": 4}`` or ``"N=4,K=2"`` as ``{name: value text}``; raises ``MdpError``."""
    if constants is None:
        return {}
    if isinstance(constants, Mapping):
        out: dict[str, str] = {}
        for k, v in constants.items():
            if not isinstance(k, str) or not k:
                raise MdpError(f"constant names must be non-empty strings, not {k!r}")
            if isinstance(v, bool):
                out[k] = "true" if v else "false"
            elif isinstance(v, (int, float)):
                out[k] = repr(v)
            elif isinstance(v, str) and v.strip():
                out[k] = v.strip()
            else:
                raise MdpError(f"constant {k}: expected a number or boolean, not {v!r}")
        return out
    if isinstance(constants, str):
        out = {}
        for part in filter(None, (p.strip() for p in constants.split(","))):
            name, eq, value = part.partition("=")
            if not eq or not name.strip() or not value.strip():
                raise MdpError(f"constant {part!r}: expected NAME=VALUE")
            name = name.strip()
            if name in out:
                raise MdpError(f"constant {name} given twice ({out[name]} and {value.strip()})")
            out[name] = value.strip()
        return out
    raise MdpError(f"constants must be a dict or 'N=4,K=2', not {type(constants).__name__}")


def _stormpy() -> Any:
    try:
        import stormpy
    except ImportError:
        raise MdpError(f"reading PRISM and JANI models needs Storm's Python API: "
                       f"{_INSTALL}") from None
    return stormpy


def _storm_message(e: Exception) -> str:
    """The first line of a Storm exception, without Storm's exception-class prefix."""
    text = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
    return re.sub(r"^\w+(Exception|Error): ", "", text).strip()


@contextlib.contextmanager
def _quiet(storm: Any) -> Iterator[None]:
    """Storm's C++ log off meanwhile: its errors come back as exceptions, and the CLI prints
    one line per error."""
    dev = storm.developer
    level = dev.get_log_level()
    dev.set_log_level(dev.LogLevel.OFF)
    try:
        yield
    finally:
        dev.set_log_level(level)


def not_a_file(path: Path) -> str:
    """Why `path` cannot be read as a file: "no such file" or "a directory, not a file"."""
    return "a directory, not a file" if path.is_dir() else "no such file"


def _parse(storm: Any, path: Path, fmt: str) -> Any:
    if not path.is_file():
        raise MdpError(f"cannot read {str(path)!r}: {not_a_file(path)}")
    try:
        with _quiet(storm):
            if fmt == "prism":
                # PRISM's own reading of the language (e.g. CTMC commands with rates).
                return storm.parse_prism_program(os.fspath(path), prism_compatibility=True)
            return storm.parse_jani_model(os.fspath(path))[0]
    except Exception as e:  # Storm raises RuntimeError subclasses of its own
        message = _storm_message(e)
        at = re.match(r"Parsing error at (\d+):(\d+):\s*(.*)", message)
        if at:
            what = re.sub(r",?\s*here:\s*$", "", at[3])
            raise MdpError(f"{path}:{at[1]}:{at[2]}: {what}") from None
        raise MdpError(f"{path}: {message}") from None


_TYPES_OK = ("MDP", "DTMC")


def _type_name(t: Any) -> str:
    return str(t).rsplit(".", 1)[-1].upper()


def _instantiate(storm: Any, path: Path, model: Any, constants: Constants) -> Any:
    values = parse_constants(constants)
    known = [c.name for c in model.constants]
    unknown = [k for k in values if k not in known]
    if unknown:
        raise MdpError(f"{path}: unknown constant {', '.join(unknown)}; the model's constants "
                       f"are {', '.join(known) or '(none)'}")
    if values:
        try:
            with _quiet(storm):
                text = ",".join(f"{k}={v}" for k, v in values.items())
                model = storm.instantiate_constants(model, text)[0]
        except Exception as e:
            raise MdpError(f"{path}: cannot set the constants: {_storm_message(e)}") from None
    if model.has_undefined_constants:
        missing = [c.name for c in model.constants if not c.defined]
        example = ",".join(f"{n}=..." for n in missing)
        raise MdpError(f"{path}: undefined constant{'s' if len(missing) > 1 else ''} "
                       f"{', '.join(missing)}: give values with constants={{...}} or "
                       f"--const NAME=VALUE (e.g. {example})")
    return model


def _builder_options(storm: Any, model: Any = None, only: Sequence[str] | None = None) -> Any:
    """What the core reads of Storm's model: every label, the choice labels (action names) and
    the state valuations (state names).  Not ``build_full``, whose choice origins and the rest
    double the build and export time of a large model (516k states: 22 s against 13 s).

    With ``only`` (labels all of which ``model`` declares): those labels alone, through
    properties that name them (Storm keeps the labels its formulas read). Two of them: for a
    single reachability property Storm also makes the target states absorbing (its "terminal
    states"), which would change the model for any other formula."""
    if only is not None:
        atoms = " | ".join(f'"{name}"' for name in only) or "true"
        props = storm.parse_properties(f"P=? [F ({atoms})]; P=? [G ({atoms})]", model)
        return storm.BuilderOptions(props)
    options = storm.BuilderOptions()
    options.set_build_all_labels()
    options.set_build_choice_labels()
    options.set_build_state_valuations()
    return options


def _only_labels(model: Any, fmt: str, build_only: Sequence[str] | None,
                 if_declared: Sequence[str] = ()) -> list[str] | None:
    """The labels to build for ``build_only``: None (every label) unless the model is a PRISM
    program that declares each of them (``init`` is built anyway; ``deadlock`` and a name the
    program lacks need the full build), with those of ``if_declared`` that it declares."""
    if build_only is None or fmt != "prism":
        return None
    wanted = set(build_only) - {"init"}
    declared = {label.name for label in model.labels}
    return sorted(wanted | (set(if_declared) & declared)) if wanted <= declared else None


def _through_storm(path: Path, fmt: str, constants: Constants, labels: list[str] | None,
                   build_only: Sequence[str] | None = None,
                   build_if_declared: Sequence[str] = ()) -> MDP:
    """Build the explicit model with Storm and hand it to the core as arrays."""
    storm = _stormpy()
    model = _parse(storm, path, fmt)
    kind = _type_name(model.model_type)
    if kind not in _TYPES_OK:
        raise MdpError(f"{path}: a {kind} model; ldgba-rl needs an MDP or DTMC (for a CTMC, "
                       f"use its embedded DTMC if the timing does not matter to the task)")
    model = _instantiate(storm, path, model, constants)
    # A label filter names labels to keep, which the model must then have: every label.
    only = _only_labels(model, fmt, build_only, build_if_declared) if labels is None else None
    try:
        with _quiet(storm):
            built = storm.build_model(model, options=_builder_options(storm, model, only))
    except Exception as e:
        raise MdpError(f"{path}: Storm cannot build the model: {_storm_message(e)}") from None
    return _hand_over(storm, path, built, labels)


def _hand_over(storm: Any, path: Path, built: Any, labels: list[str] | None) -> MDP:
    """Storm's built model `built` of `path`, handed to the core as arrays (or through DRN)."""
    kind = _type_name(built.model_type)
    if kind not in _TYPES_OK:
        raise MdpError(f"{path}: Storm built a {kind}; ldgba-rl needs an MDP or DTMC")
    if len(built.initial_states) != 1:
        how = ("give the start with 'init ... endinit' for a single state, or add"
               if EXTENSIONS.get(path.suffix.lower()) == "prism" else "add")
        raise MdpError(f"{path}: {len(built.initial_states)} initial states; ldgba-rl needs one: "
                       f"{how} a start state that moves to the others")
    names = set(built.labeling.get_labels())
    declared = [n for n in ("init", "deadlock") if n in names]
    declared += sorted(names - {"init", "deadlock"})
    with tempfile.TemporaryDirectory(prefix="ldgba-rl-") as tmp:
        arrays = _umb_arrays(storm, built, declared, os.path.join(tmp, "model.umb"))
        if arrays is None:
            return _through_drn(storm, path, built, labels, declared, tmp)
        try:
            return MDP.from_arrays(*arrays, keep_labels=labels, declared_labels=declared)
        except MdpError as e:
            raise MdpError(f"{path} (as Storm built it): {e}") from None


def _through_drn(storm: Any, path: Path, built: Any, labels: list[str] | None,
                 declared: list[str], tmp: str) -> MDP:
    """Storm's DRN export of ``built``, read by the core (models UMB cannot carry)."""
    options = storm.io.DirectEncodingExporterOptions()
    options.allow_placeholders = False
    drn = os.path.join(tmp, "model.drn")
    storm.io.export_to_drn(built, drn, options=options)
    try:
        return MDP.from_drn(drn, labels=labels, declared_labels=declared)
    except MdpError as e:
        raise MdpError(f"{path} (through Storm's DRN): {e}") from None


_Arrays = tuple[Any, Any, Any, Any, Any, list[str], list[Any], list[Any]]


def _umb_arrays(storm: Any, built: Any, declared: list[str], file: str) -> _Arrays | None:
    """The arguments of ``MDP.from_arrays`` from Storm's binary UMB export of ``built`` (bulk
    arrays, no loop per state or transition in Python), or ``None`` where the export holds
    something this reader does not decode (then the caller goes through DRN)."""
    import tarfile

    st = storm.developer.storage
    options = st.UmbExportOptions()
    options.allow_choice_labeling_as_actions = True
    options.compression = st.CompressionMode.NO_COMPRESSION
    try:
        with _quiet(storm):
            st.to_archive(st.sparse_model_to_umb(built, options), file, options)
    except Exception:
        return None
    try:
        return _read_umb(file, declared)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, tarfile.TarError):
        return None  # a layout this reader does not know: the DRN route


def _read_umb(file: str, declared: list[str]) -> _Arrays | None:
    """:func:`_umb_arrays` of an exported archive."""
    import json
    import tarfile

    import numpy as np

    with tarfile.open(file) as tar:
        members = {m.name: m for m in tar.getmembers() if m.isfile()}

        def array(name: str, dtype: Any) -> Any:
            f = tar.extractfile(members[name]) if name in members else None
            return None if f is None else np.frombuffer(f.read(), dtype=dtype)

        f = tar.extractfile(members["index.json"])
        if f is None:
            return None
        index = json.load(f)
        system = index.get("transition-system", {})
        if system.get("branch-probability-type") != {"size": 64, "type": "double"}:
            return None
        n = int(system["#states"])
        state_choices = array("state-to-choices.bin", np.uint64)
        if state_choices is None:  # a DTMC: one choice per state
            state_choices = np.arange(n + 1, dtype=np.uint64)
        branches = array("choice-to-branches.bin", np.uint64)
        targets = array("branch-to-target.bin", np.uint64)
        probs = array("branch-to-probability.bin", np.float64)
        if branches is None or targets is None or probs is None:
            return None
        choice_actions, strings = _umb_actions(array)
        label_bits = _umb_labels(array, index, n, declared)
        variables = _umb_valuations(array, index, n)
        if label_bits is None or variables is None:
            return None
    return (state_choices, branches, targets, probs, choice_actions, strings, label_bits,
            variables)


def _umb_actions(array: Any) -> tuple[Any, list[str]]:
    """Per choice an index into the action names (``None``: no choice labels); the empty
    name is an unlabeled choice."""
    import numpy as np

    values = array("actions/choices/values.bin", np.uint32)
    if values is None:
        return None, []
    offsets = array("actions/choices/string-mapping.bin", np.uint64)
    text = array("actions/choices/strings.bin", np.uint8)
    raw = bytes(text) if text is not None else b""
    strings = [raw[int(a):int(b)].decode("utf-8") for a, b in zip(offsets[:-1], offsets[1:])]
    return values, strings


def _umb_labels(array: Any, index: dict[str, Any], n: int,
                declared: list[str]) -> list[tuple[str, Any]] | None:
    """Each label's states as 64-bit words; ``init`` from the initial-state bit set."""
    import numpy as np

    words = (n + 63) // 64
    aps = index.get("annotations", {}).get("aps", {})
    by_alias = {str(v.get("alias", k)): k for k, v in aps.items()}
    out = []
    for name in declared:
        if name == "init":
            bits = array("state-is-initial.bin", np.uint64)
        elif name in by_alias:
            bits = array(f"annotations/aps/{by_alias[name]}/states/values.bin", np.uint64)
        else:
            return None
        if bits is None or bits.size < words:
            return None
        out.append((name, bits))
    return out


def _umb_valuations(array: Any, index: dict[str, Any], n: int) -> list[Any] | None:
    """The state variables as ``(name, boolean, values)``: each state's valuation is a
    fixed-width little-endian bit record, one field per variable, stored minus its
    ``offset``."""
    import numpy as np

    states = index.get("valuations", {}).get("states")
    if states is None:
        return []
    classes = states.get("classes", [])
    if len(classes) != 1:
        return None
    fields, width = [], 0
    for v in classes[0]["variables"]:
        if "padding" in v:
            width += int(v["padding"])
            continue
        # Reals, arrays and other types have no fixed-width integer field: the DRN route.
        typ = v.get("type")
        kind = typ.get("type") if isinstance(typ, dict) else None
        size = typ.get("size") if isinstance(typ, dict) else None
        if kind not in ("bool", "uint", "int") or not isinstance(size, int) or size > 62 \
                or "name" not in v:
            return None
        fields.append((str(v["name"]), kind, size, width, int(v.get("offset", 0))))
        width += size
    if width % 8:
        return None
    raw = array("valuations/states/valuations.bin", np.uint8)
    if raw is None or raw.size != n * width // 8:
        return None
    bits = np.unpackbits(raw.reshape(n, width // 8), axis=1, bitorder="little")
    out = []
    for name, kind, size, start, offset in fields:
        weights = np.left_shift(np.int64(1), np.arange(size, dtype=np.int64))
        value = bits[:, start:start + size].astype(np.int64) @ weights
        if kind == "int":  # two's complement
            value = np.where(value >= 1 << (size - 1), value - (1 << size), value)
        value += offset
        out.append((name, kind == "bool", np.ascontiguousarray(value, dtype=np.int64)))
    return out


def save_model(mdp: MDP, to: Literal["json", "drn", "prism"]) -> tuple[str, dict[str, Any]]:
    """The text of ``mdp`` in format ``to`` and, for DRN and PRISM, the export's notes
    (``pseudo_start``, ``labels``, ``absent``; see :func:`ldgba_rl.export_mdp`)."""
    if to == "json":
        return mdp.to_json(), {}
    if to not in ("drn", "prism"):
        raise MdpError(f"unknown output format {to!r}; choose json, drn or prism")
    ex = export_mdp(mdp, to)
    text = ex.pop("text")
    return text, ex
