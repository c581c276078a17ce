"""Step one of code generation: CasADi Functions -> C sources in a folder.

The compile cache and the C export share this step, so the C a downstream
tool builds is the C the workbench runs.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca

SOURCE_STEM = "crosswind_model"


def generate_sources(functions: list[ca.Function], directory: Path, stem: str = SOURCE_STEM,
                     with_header: bool = True) -> list[Path]:
    """Write ``stem.c`` (and ``stem.h``) for ``functions`` into ``directory``; no change of working directory."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    gen = ca.CodeGenerator(f"{stem}.c", {"with_header": with_header})
    for f in functions:
        gen.add(f)
    gen.generate(str(directory) + "/")
    out = [directory / f"{stem}.c"]
    if with_header:
        out.append(directory / f"{stem}.h")
    return out
