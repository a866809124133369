"""The house by layer: every import (function-level ones included) runs down the layers, no circle of
imports anywhere, the two imports up are lazy and documented, and the modules and functions stay a size
a reader can hold (docs/architecture.md)."""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "polevault"
#: the layers, bottom to top; the generated kernels lie below them, the front ends' top modules above
LAYERS = ("runtime", "model", "athlete", "uncertainty", "maps", "design", "plots")
#: the imports that run back up: (importer, imported) -> why (each a lazy delegation inside a function)
UP = {
    ("polevault.model.physical", "polevault.athlete.units"): "a model result in SI: the athlete converts it",
    ("polevault.design.sweeps", "polevault.plots.sweep"): "SweepResult.heatmap draws with the plots",
}
MODULE_LINES = 800
FUNCTION_LINES = 100
LONG_FUNCTION = 60
LONG_FUNCTIONS_ALLOWED = 8


def _modules() -> dict[str, Path]:
    out = {"polevault.generated": ROOT / "generated" / "__init__.py"}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> list[tuple[str, ast.AST, bool]]:
    """(imported module, the import node, whether it sits inside a function) of every import in ``path``."""
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(node, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.ImportFrom):
                base = package.split(".")[: len(package.split(".")) - (child.level - 1)] if child.level else []
                target = ".".join(base + ([child.module] if child.module else []))
                subs = [f"{target}.{a.name}" for a in child.names if f"{target}.{a.name}" in MODULES]
                for module in subs or [target]:
                    if module in MODULES and module != name:
                        found.append((module, child, in_function))
            elif isinstance(child, ast.Import):
                for a in child.names:
                    if a.name in MODULES and a.name != name:
                        found.append((a.name, child, in_function))
            visit(child, inner)

    visit(tree, False)
    return found


def _layer(name: str) -> int:
    if name == "polevault.generated":
        return -1
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else len(LAYERS)


GRAPH = {name: _imports(name, path) for name, path in MODULES.items() if name != "polevault.generated"}


def test_every_import_runs_down_the_layers():
    up = sorted(
        f"{a} -> {b}" for a, edges in GRAPH.items() for b, _, _ in edges if _layer(b) > _layer(a) and (a, b) not in UP
    )
    assert not up, "imports that run up the layers:\n" + "\n".join(up)


def test_the_imports_up_are_lazy_delegations():
    for (a, b), why in UP.items():
        found = [(node, lazy) for module, node, lazy in GRAPH[a] if module == b]
        assert found, f"{a} no longer imports {b}: drop it from UP ({why})"
        assert all(lazy for _, lazy in found), f"{a} imports {b} at module level: it must stay inside a function"


def test_no_circle_of_imports_anywhere():
    edges = defaultdict(set)
    for a, found in GRAPH.items():
        edges[a].update(b for b, _, _ in found if (a, b) not in UP)
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def walk(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := walk(nxt)):
                return cycle
        state[node] = 2
        path.pop()
        return None

    for start in sorted(GRAPH):
        if start not in state and (cycle := walk(start)):
            pytest.fail("a circle of imports: " + " -> ".join(cycle))


def test_import_polevault_loads_no_numba_until_a_kernel_is_needed():
    code = (
        "import sys, polevault as pv\n"
        "before = sorted(m for m in sys.modules if m.startswith(('numba', 'polevault.')))\n"
        "pv.Vaulter\n"
        "print(before, 'numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("] ")
    loaded = set(out[0].strip("[").replace("'", "").split(", "))
    assert loaded <= {"polevault._moved", "polevault.runtime", "polevault.runtime.environment"}, out
    assert out[1].strip() == "True"  # the Vaulter's module reaches the kernels: loaded on first use


def _function_lengths(path: Path) -> list[tuple[int, str]]:
    """(lines of code, name) of every function in ``path``, its docstring not counted."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            lines = node.end_lineno - node.lineno + 1
            first = node.body[0]
            if (
                isinstance(first, ast.Expr)
                and isinstance(first.value, ast.Constant)
                and isinstance(first.value.value, str)
            ):
                lines -= first.end_lineno - first.lineno + 1
            out.append((lines, f"{path.relative_to(ROOT)}:{node.lineno} {node.name}"))
    return out


def test_modules_and_functions_stay_readable():
    big = [
        f"{p.relative_to(ROOT)}: {n}"
        for p in PACKAGE.rglob("*.py")
        if (n := len(p.read_text().splitlines())) > MODULE_LINES
    ]
    assert not big, f"modules over {MODULE_LINES} lines: {big}"
    lengths = sorted((length for p in PACKAGE.rglob("*.py") for length in _function_lengths(p)), reverse=True)
    assert not [w for n, w in lengths if n > FUNCTION_LINES], f"functions over {FUNCTION_LINES} lines: {lengths[:5]}"
    long = [f"{w} ({n})" for n, w in lengths if n > LONG_FUNCTION]
    assert len(long) <= LONG_FUNCTIONS_ALLOWED, f"{len(long)} functions over {LONG_FUNCTION} lines: {long}"
