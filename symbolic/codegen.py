"""C code generation, gcc compilation and an on-disk cache of shared libraries.

The cache key is a hash of the serialised Functions (plus compiler and CasADi
versions), so a library is rebuilt exactly when the model changes.  Builds
write to a private temporary file and ``os.replace`` it into place: concurrent
processes building the same library both succeed, an interrupted build never
leaves a half-written library, and an entry that fails to load is rebuilt.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

CFLAGS = ("-O3", "-fPIC", "-shared", "-march=native", "-fno-math-errno")


class CompilerUnavailable(RuntimeError):
    pass


def cache_dir() -> Path:
    root = os.environ.get("CROSSWIND_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "crosswind")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")


def library_key(functions: list[ca.Function]) -> str:
    h = hashlib.sha256()
    h.update(ca.__version__.encode())
    h.update(" ".join(CFLAGS).encode())
    for f in functions:
        h.update(f.name().encode())
        h.update(f.serialize().encode())
    return h.hexdigest()[:20]


def _build(functions: list[ca.Function], target: Path, cc: str) -> None:
    with tempfile.TemporaryDirectory(prefix="crosswind-build-", dir=target.parent) as tmp:
        source_name = "crosswind_model.c"
        gen = ca.CodeGenerator(source_name, {"with_header": False})
        for f in functions:
            gen.add(f)
        cwd = os.getcwd()
        try:
            os.chdir(tmp)
            gen.generate()
        finally:
            os.chdir(cwd)
        partial = Path(tmp) / "lib.so"
        cmd = [cc, *CFLAGS, str(Path(tmp) / source_name), "-o", str(partial), "-lm"]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            raise RuntimeError(f"C compilation failed ({' '.join(cmd)}):\n{run.stderr[-2000:]}")
        os.replace(partial, target)  # atomic on POSIX: readers see old or new, never half


def _load(names: list[str], path: Path) -> dict[str, ca.Function]:
    return {n: ca.external(n, str(path)) for n in names}


def compiled_functions(functions: list[ca.Function], directory: Path | None = None) -> tuple[dict[str, ca.Function], Path]:
    """Compile (or fetch from the cache) and load ``functions`` as external C code.

    Raises CompilerUnavailable when there is no C compiler.
    """
    cc = compiler()
    if cc is None:
        raise CompilerUnavailable("no C compiler (gcc/cc) found")
    directory = directory or cache_dir()
    names = [f.name() for f in functions]
    path = directory / f"crosswind_{library_key(functions)}.so"
    if path.exists():
        try:
            return _load(names, path), path
        except Exception:  # corrupted or foreign entry: rebuild it
            path.unlink(missing_ok=True)
    _build(functions, path, cc)
    return _load(names, path), path


def load_or_vm(functions: list[ca.Function], backend: str = "compiled") -> tuple[dict[str, ca.Function], str, Path | None]:
    """Compiled functions when asked and possible; CasADi's VM otherwise (with a warning)."""
    if backend == "compiled":
        try:
            loaded, path = compiled_functions(functions)
            return loaded, "compiled", path
        except CompilerUnavailable as exc:
            warnings.warn(f"crosswind: {exc}; using CasADi's virtual machine (slower)", RuntimeWarning, stacklevel=2)
    return {f.name(): f for f in functions}, "vm", None
