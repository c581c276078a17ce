"""The house rules the code keeps: layered imports, small functions, one home per pluggable piece."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("symbolic", "scenarios", "optimise", "reports")
#: what each package must never import (style.md: arrows point down only; reports beside)
FORBIDDEN = {"symbolic": ("scenarios", "optimise", "reports"), "optimise": ("scenarios", "reports"),
             "reports": ("scenarios", "optimise")}
MAX_FUNCTION_LINES = 90
EXEMPT = {("scenarios/cli.py", "build_parser")}


def _modules(package: str):
    return sorted((ROOT / package).rglob("*.py"))


def _imports(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


@pytest.mark.parametrize("package", list(FORBIDDEN))
def test_imports_point_one_way(package):
    bad = []
    for path in _modules(package):
        for name in _imports(ast.parse(path.read_text())):
            for other in FORBIDDEN[package]:
                if name == f"crosswind.{other}" or name.startswith(f"crosswind.{other}."):
                    bad.append(f"{path.relative_to(ROOT)} imports {name}")
    assert not bad, bad


def test_no_function_is_longer_than_90_lines():
    long = []
    for package in PACKAGES:
        for path in _modules(package):
            rel = str(path.relative_to(ROOT))
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and (rel, node.name) not in EXEMPT:
                    n = node.end_lineno - node.lineno + 1
                    if n > MAX_FUNCTION_LINES:
                        long.append(f"{rel}:{node.lineno} {node.name} ({n} lines)")
    assert not long, long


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
