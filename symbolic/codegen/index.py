"""A shortcut to a cached library without rebuilding the symbolic model (a worker's start).

The cache key hashes the serialised CasADi Functions, so finding a library
meant building every symbolic function first: two thirds of a second, most of
a worker's start once its imports were trimmed.  The index maps what decides
those Functions — the model structure, the source of the code that builds
them (every module of ``crosswind.symbolic``), CasADi's version and the
compiler — to the entry built from them.  A missing, stale or damaged index
line only costs the slow path: the entry itself is still validated.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from functools import lru_cache
from pathlib import Path

import casadi as ca

from .cache import LIBRARY, cache_dir, valid_entry
from .compiler import Compiler

INDEX = "index"


@lru_cache(maxsize=1)
def source_fingerprint() -> str:
    """SHA-256 of every Python module under crosswind/symbolic (the code that builds the Functions)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _index_file(what: str, compiler: Compiler) -> Path:
    key = hashlib.sha256("|".join((what, source_fingerprint(), ca.__version__, compiler.identity())).encode())
    return cache_dir() / INDEX / f"{key.hexdigest()[:24]}.json"


def lookup(what: str, compiler: Compiler) -> tuple[Path, list[str]] | None:
    """(library, function names) recorded for ``what`` when the entry is still valid, else None."""
    try:
        record = json.loads(_index_file(what, compiler).read_text())
        entry = cache_dir() / record["entry"]
        if valid_entry(entry):
            return entry / LIBRARY, list(record["functions"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    return None


def record(what: str, compiler: Compiler, library: Path, names: list[str]) -> None:
    """Remember ``library`` for ``what`` (atomically; a failure only loses the shortcut)."""
    target = _index_file(what, compiler)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f".{target.name}.{os.getpid()}-{uuid.uuid4().hex[:6]}")
        tmp.write_text(json.dumps({"entry": library.parent.name, "functions": names}))
        os.replace(tmp, target)
    except OSError:
        pass
