"""The documentation site's promises that a test can check without building it (``make docs`` builds it, executing
every notebook page; issue 28, issue 27 item 6): every public name has a docstring and an API entry, every input kind
and every output column is documented with its unit, and every command or code block the docs show is executed by
the build (a code cell of an executed page), not typed."""

from __future__ import annotations

import inspect
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_tools"))
import docs_tools  # noqa: E402

PAGES = sorted(p for p in DOCS.rglob("*.md") if "_build" not in p.parts and "_tools" not in p.parts)
FENCE = re.compile(r"^(`{3,}|~{3,})\s*(\S*)[^\n]*\n(.*?)^\1\s*$", re.M | re.S)
#: the one block shown without being run by the build: the two commands themselves, run by CI (.ci/run: make test,
#: make docs) and, for make run, by getting-started's first cell (checked below against the Makefile)
SHOWN_NOT_RUN = {"getting-started.md": ["make run", "make test"]}


def _blocks(page: Path) -> list[tuple[str, str]]:
    """(info string, body) of every fenced block of a page, nested directive bodies included."""
    found, todo = [], [page.read_text()]
    while todo:
        for _fence, info, body in FENCE.findall(todo.pop()):
            found.append((info, body))
            if info.startswith("{"):
                todo.append(body)
    return found


def _executed(page: Path) -> bool:
    return page.read_text().startswith("---\nfile_format: mystnb\n")


def _cells() -> str:
    """The text of every code cell of every executed page."""
    return "\n".join(body for page in PAGES if _executed(page) for info, body in _blocks(page)
                     if info == "{code-cell}")


def test_every_public_name_has_a_docstring_and_an_api_entry():
    import crosswind as cw

    api = (DOCS / "api.md").read_text()
    documented = set(re.findall(r"^\.\. auto(?:function|class|exception):: crosswind\.(\w+)\s*$", api, re.M))
    public = set(cw.__all__)
    assert public == documented, {"not in api.md": sorted(public - documented),
                                  "in api.md, not public": sorted(documented - public)}
    missing = [name for name in sorted(public) if not (inspect.getdoc(getattr(cw, name)) or "").strip()]
    assert not missing, f"public names without a docstring: {missing}"


def test_every_code_block_shown_is_a_cell_of_an_executed_page():
    """A fenced block that is not a code cell shows something the build never ran; the only one allowed is the
    two commands on the getting-started page.  Output-like blocks are not needed: the cells' outputs are shown."""
    stray = []
    for page in PAGES:
        for info, body in _blocks(page):
            if info == "{code-cell}":
                assert _executed(page), f"{page.relative_to(DOCS)}: code cells on a page that is not executed"
                continue
            if info.startswith("{"):  # a directive (toctree, autofunction, ...): not code
                continue
            allowed = SHOWN_NOT_RUN.get(str(page.relative_to(DOCS)), [])
            commands = [line.split("#")[0].strip() for line in body.splitlines() if line.split("#")[0].strip()]
            if not commands or any(c not in allowed for c in commands):
                stray.append((str(page.relative_to(DOCS)), info, body[:80]))
    assert not stray, stray


def test_make_run_is_the_command_getting_started_runs():
    make = (ROOT / "Makefile").read_text()
    recipe = re.search(r"^run: setup\n\t(.+)$", make, re.M).group(1)
    command = recipe.replace("$(VENV)/bin/", "").replace("$(OUT)", "out")
    assert command == "crosswind cwc --out out/cwc-baseline", recipe
    assert f"%%bash\n{command}\n" in _cells()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in ci and "make docs" in ci


def test_every_command_the_readme_shows_is_run_by_the_docs_build():
    readme = (ROOT / "README.md").read_text()
    cells = _cells()
    for _, info, body in FENCE.findall(readme):
        for line in body.splitlines():
            command = line.split("  #")[0].strip()
            if not command or command.startswith("#") or info == "python":
                continue
            command = command.replace(".venv/bin/", "")
            if command in ("make run", "make test", "make docs"):
                continue
            assert command in cells, f"README command not executed by the docs build: {command}"


@pytest.mark.parametrize("kind", docs_tools.kinds())
def test_every_input_kind_has_its_section_and_its_fields_their_units(kind):
    page = (DOCS / "guides" / "inputs.md").read_text()
    assert f"\n### {kind}\n" in page and f'docs_tools.schema_table("{kind}")' in page
    rows = docs_tools.schema_fields(kind)
    assert rows, kind
    for path, typ, unit, *_ in rows:
        if typ in ("number", "integer") or typ.startswith("list of number"):
            assert unit, f"{kind}: {path} has no unit"


@pytest.mark.parametrize("name", list(docs_tools.OUTPUTS))
def test_every_output_column_is_documented_with_its_unit(name):
    documented = tuple(c for c, _, _ in docs_tools.OUTPUTS[name]["columns"])
    assert documented == docs_tools.code_columns(name)
    assert all(meaning for _, _, meaning in docs_tools.OUTPUTS[name]["columns"])
    assert f'docs_tools.columns_table("{name}")' in (DOCS / "guides" / "outputs.md").read_text()
