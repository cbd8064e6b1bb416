"""The hand-written stubs `_ldgba.pyi` describe what the extension really exports."""

from __future__ import annotations

import ast
from importlib import resources

import pytest

from ldgba_rl import _ldgba


def _stub_tree() -> ast.Module:
    text = resources.files("ldgba_rl").joinpath("_ldgba.pyi").read_text(encoding="utf-8")
    return ast.parse(text)


def _public(names: set[str]) -> set[str]:
    return {n for n in names if not n.startswith("_") or n == "__version__"}


def _stub_top_level() -> dict[str, ast.stmt]:
    out: dict[str, ast.stmt] = {}
    for node in _stub_tree().body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = node
    return out


def test_package_ships_stubs_and_py_typed() -> None:
    assert resources.files("ldgba_rl").joinpath("py.typed").is_file()
    assert resources.files("ldgba_rl").joinpath("_ldgba.pyi").is_file()


def test_stubs_list_exactly_the_module_names() -> None:
    runtime = _public({n for n in dir(_ldgba) if not n.startswith("__") or n == "__version__"})
    assert _public(set(_stub_top_level())) == runtime


@pytest.mark.parametrize(
    "cls",
    [
        "Formula",
        "Automaton",
        "MDP",
        "RelaxedProduct",
        "Trainer",
        "TrainerGroup",
        "Policy",
        "Feasibility",
        "Evaluation",
        "Guidance",
        "EnvBatch",
    ],
)
def test_stub_members_exist_at_runtime(cls: str) -> None:
    node = _stub_top_level()[cls]
    assert isinstance(node, ast.ClassDef)
    members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    runtime = getattr(_ldgba, cls)
    missing = {m for m in members if not hasattr(runtime, m)}
    assert not missing
    public_runtime = {m for m in dir(runtime) if not m.startswith("_")}
    assert public_runtime <= members


def test_mypy_stubtest_passes() -> None:
    # stubtest imports the extension and compares every signature with the stub.
    pytest.importorskip("mypy")
    import subprocess
    import sys
    from pathlib import Path

    allowlist = Path(__file__).with_name("stubtest_allowlist.txt")
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "ldgba_rl._ldgba", "--allowlist", str(allowlist)],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
