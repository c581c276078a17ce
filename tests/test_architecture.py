"""The house rules the code keeps: layered imports, no cycles, imports at module level, small functions,
one home per pluggable piece."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("symbolic", "scenarios", "optimise", "reports")
#: what each package must never import (style.md: arrows point down only; reports beside)
FORBIDDEN = {"symbolic": ("scenarios", "optimise", "reports"), "optimise": ("scenarios", "reports"),
             "reports": ("scenarios", "optimise")}
#: the one module of a forbidden package a package may still import (the optimisers' typed records)
ALLOWED = {"reports": ("crosswind.optimise.results",)}
MAX_FUNCTION_LINES = 60


def _modules(package: str):
    return sorted((ROOT / package).rglob("*.py"))


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    if parts[:2] == ["scenarios", "package_root"]:
        return "crosswind" + "".join(f".{p}" for p in parts[2:])
    return "crosswind." + ".".join(parts)


def _resolve(node: ast.ImportFrom, module: str, is_package: bool) -> list[str]:
    """The absolute module names an ImportFrom refers to (``from . import x`` may name a submodule x)."""
    if node.level == 0:
        base = node.module or ""
    else:
        parts = module.split(".")
        keep = len(parts) - node.level + (1 if is_package else 0)
        base = ".".join(parts[:keep] + ([node.module] if node.module else []))
    return [base] + [f"{base}.{a.name}" for a in node.names]


def _imports(path: Path, top_level_only: bool = False):
    """(absolute module name, lineno, inside a function) of every import of ``path``."""
    tree = ast.parse(path.read_text())
    module, is_package = _module_name(path), path.name == "__init__.py"
    functions = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
    inside = {id(n) for f in functions for n in ast.walk(f)} - {id(f) for f in functions}
    for node in ast.walk(tree):
        if top_level_only and id(node) in inside:
            continue
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno, id(node) in inside
        elif isinstance(node, ast.ImportFrom):
            for name in _resolve(node, module, is_package):
                yield name, node.lineno, id(node) in inside


@pytest.mark.parametrize("package", list(FORBIDDEN))
def test_imports_point_one_way(package):
    bad = []
    for path in _modules(package):
        for name, line, _ in _imports(path):
            if any(name == a or name.startswith(a + ".") for a in ALLOWED.get(package, ())):
                continue
            for other in FORBIDDEN[package]:
                if name == f"crosswind.{other}" or name.startswith(f"crosswind.{other}."):
                    bad.append(f"{path.relative_to(ROOT)}:{line} imports {name}")
    assert not bad, bad


def test_project_modules_are_imported_at_module_level_only():
    bad = [f"{path.relative_to(ROOT)}:{line} imports {name} inside a function"
           for package in PACKAGES for path in _modules(package)
           for name, line, inside in _imports(path) if inside and name.startswith("crosswind")]
    assert not bad, bad


def _graph(package: str) -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in _modules(package)}
    graph = {m: set() for m in modules}
    for m, path in modules.items():
        for name, _, _ in _imports(path, top_level_only=True):
            if name in modules and name != m:
                graph[m].add(name)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                return stack[stack.index(n):] + [n]
            if n not in state and (found := visit(n)):
                return found
        state[m] = "done"
        stack.pop()
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycle_inside_a_package(package):
    graph = _graph(package)
    # a package's __init__ re-exporting its modules is not a cycle of the modules themselves
    for m in graph:
        graph[m] = {n for n in graph[m] if not any(o.startswith(n + ".") for o in graph)}
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_nothing_imports_the_command_line():
    bad = [f"{path.relative_to(ROOT)}:{line}" for package in PACKAGES for path in _modules(package)
           if "cli" not in path.relative_to(ROOT).parts
           for name, line, _ in _imports(path) if name.startswith("crosswind.scenarios.cli")]
    assert not bad, bad


def test_no_function_is_longer_than_60_lines():
    long = []
    for package in PACKAGES:
        for path in _modules(package):
            rel = str(path.relative_to(ROOT))
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    n = node.end_lineno - node.lineno + 1
                    if n > MAX_FUNCTION_LINES:
                        long.append(f"{rel}:{node.lineno} {node.name} ({n} lines)")
    assert not long, long


def test_a_subcommand_lives_in_one_module_named_after_it():
    from crosswind.scenarios.cli.root import SUBCOMMANDS

    for name, module, _ in SUBCOMMANDS:
        path = ROOT / "scenarios" / "cli" / f"{module}.py"
        assert path.is_file(), f"subcommand {name}: no {path.relative_to(ROOT)}"
        assert "def register(" in path.read_text(), f"{path.relative_to(ROOT)} registers no flags"


def test_only_the_wind_package_names_the_chinese_hat():
    outside = []
    for package in PACKAGES:
        for path in _modules(package):
            rel = path.relative_to(ROOT)
            if rel.parts[:2] == ("symbolic", "wind"):
                continue
            text = path.read_text()
            if "ChineseHat" in text or "chinese-hat" in text or "chinese_hat" in text:
                outside.append(str(rel))
    assert not outside, outside
