"""Code generation in two steps — C sources, then a compiled library — and the cache that keeps both.

``load_or_vm`` is what the model calls: compiled functions from a valid
cache entry (built if needed), a private build when the cache folder cannot
be used, or CasADi's virtual machine with a one-line warning when no
compiler works.  Never a traceback for a cache or compiler problem.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import casadi as ca

from . import cache
from .cache import LIBRARY, cache_dir, cached_entry, library_key, private_entry, valid_entry
from .compiler import CFLAGS, LEGACY_CFLAGS, Compiler, CompilerUnavailable, compiler_path, find_compiler
from .generate import SOURCE_STEM, generate_sources


def _load(names: list[str], library: Path) -> dict[str, ca.Function]:
    return {n: ca.external(n, str(library)) for n in names}


def compiled_functions(functions: list[ca.Function], directory: Path | None = None,
                       flags: tuple[str, ...] | None = None) -> tuple[dict[str, ca.Function], Path]:
    """Compile (or fetch from the cache) and load ``functions``; returns them and the library path.

    Raises CompilerUnavailable when no compiler works, OSError when the cache folder cannot be used.
    """
    compiler = find_compiler() if flags is None else find_compiler().with_flags(flags)
    names = [f.name() for f in functions]
    entry = cached_entry(functions, compiler, Path(directory) if directory else cache_dir())
    return _load(names, entry / LIBRARY), entry / LIBRARY


def _warn(message: str) -> None:
    warnings.warn(f"crosswind: {message}", RuntimeWarning, stacklevel=3)


def one_line_warnings(message, category, filename, lineno, line=None) -> str:
    """``warnings.formatwarning`` for command-line processes: crosswind's warnings as the one line they say."""
    text = str(message)
    return f"{text}\n" if text.startswith("crosswind:") else f"{filename}:{lineno}: {category.__name__}: {text}\n"


def load_or_vm(functions: list[ca.Function], backend: str = "compiled", flags: tuple[str, ...] | None = None
               ) -> tuple[dict[str, ca.Function], str, Path | None]:
    """Compiled functions when asked and possible; CasADi's VM otherwise (with a warning)."""
    if backend == "compiled":
        try:
            loaded, path = compiled_functions(functions, flags=flags)
            return loaded, "compiled", path
        except CompilerUnavailable as exc:
            _warn(f"{exc}; using CasADi's virtual machine (slower)")
        except (OSError, RuntimeError) as exc:
            _warn(f"compile cache {cache_dir()} unusable ({exc}); building in a private temporary folder")
            try:
                compiler = find_compiler() if flags is None else find_compiler().with_flags(flags)
                entry = private_entry(functions, compiler)
                return _load([f.name() for f in functions], entry / LIBRARY), "compiled", entry / LIBRARY
            except (CompilerUnavailable, OSError, RuntimeError) as exc2:
                _warn(f"private build failed too ({exc2}); using CasADi's virtual machine (slower)")
    return {f.name(): f for f in functions}, "vm", None


__all__ = ["one_line_warnings", "CFLAGS", "LEGACY_CFLAGS", "Compiler", "CompilerUnavailable", "LIBRARY", "SOURCE_STEM", "cache", "cache_dir",
           "cached_entry", "compiled_functions", "compiler_path", "find_compiler", "generate_sources",
           "library_key", "load_or_vm", "private_entry", "valid_entry"]
