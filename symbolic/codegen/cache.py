"""The on-disk cache of compiled model libraries: keyed, validated, atomic and self-healing.

An entry is a folder ``crosswind_<key>/`` holding the generated sources, the
shared library and a manifest with the library's size and SHA-256.  Entries
are built in a private folder and renamed into place, never rewritten, so
a process that has a library mapped is never disturbed and an interrupted
build never leaves a half-written one.  A damaged entry (truncated,
overwritten) fails validation *before* it is loaded and is rebuilt.
Build folders of killed builds are removed by the next build.
"""

from __future__ import annotations

import atexit
import hashlib
import json
import os
import shutil
import tempfile
import time
import uuid
from pathlib import Path

import casadi as ca

from .compiler import Compiler, CompilerUnavailable
from .generate import generate_sources

LIBRARY = "lib.so"
MANIFEST = "manifest.json"
_BUILD_PREFIX = "crosswind-build-"


def cache_dir() -> Path:
    root = os.environ.get("CROSSWIND_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "crosswind")
    return Path(root)


def library_key(functions: list[ca.Function], compiler: Compiler | None, salt: str = "") -> str:
    h = hashlib.sha256()
    h.update(salt.encode())  # what else goes into the sources (e.g. the lane writer's text)
    h.update(ca.__version__.encode())
    h.update((compiler.identity() if compiler else "no compiler").encode())
    for f in functions:
        h.update(f.name().encode())
        h.update(f.serialize().encode())
    return h.hexdigest()[:20]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def valid_entry(entry: Path) -> bool:
    """The library exists and matches the size and checksum recorded when it was built."""
    try:
        manifest = json.loads((entry / MANIFEST).read_text())
        lib = entry / LIBRARY
        return lib.stat().st_size == manifest["size"] and _sha256(lib) == manifest["sha256"]
    except (OSError, ValueError, KeyError, TypeError):
        return False


def build_entry(functions: list[ca.Function], compiler: Compiler, folder: Path, key: str,
                generate=generate_sources) -> None:
    """Generate (``generate(functions, folder) -> sources``), compile and record one entry in a new ``folder``."""
    sources = generate(functions, folder)
    compiler.compile_shared(sources, folder / LIBRARY)
    lib = folder / LIBRARY
    (folder / MANIFEST).write_text(json.dumps({
        "key": key, "size": lib.stat().st_size, "sha256": _sha256(lib), "compiler": compiler.identity(),
        "casadi": ca.__version__, "functions": [f.name() for f in functions],
        "created": time.strftime("%Y-%m-%dT%H:%M:%S")}, indent=1))


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale_builds(root: Path) -> None:
    """Remove build folders whose process is gone (a killed build) and damaged entries set aside."""
    for d in root.glob(_BUILD_PREFIX + "*"):
        try:
            pid = int(d.name[len(_BUILD_PREFIX):].split("-", 1)[0])
        except ValueError:
            pid = -1
        if pid != os.getpid() and not _pid_alive(pid):
            shutil.rmtree(d, ignore_errors=True)
    for d in root.glob("crosswind-damaged-*"):
        shutil.rmtree(d, ignore_errors=True)


def cached_entry(functions: list[ca.Function], compiler: Compiler, root: Path, generate=generate_sources,
                 salt: str = "") -> Path:
    """A valid entry for ``functions`` under ``root``: found, or built and renamed into place.

    ``generate`` writes the sources (CasADi's code generator by default); ``salt`` keys whatever
    else decides them.
    """
    key = library_key(functions, compiler, salt)
    entry = root / f"crosswind_{key}"
    if valid_entry(entry):
        return entry
    root.mkdir(parents=True, exist_ok=True)
    clean_stale_builds(root)
    build = root / f"{_BUILD_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        try:
            build_entry(functions, compiler, build, key, generate)
        except CompilerUnavailable:
            if not build.is_dir():  # the folder went away under the compiler: a cache problem, not a compiler one
                raise OSError(f"cache folder {root} was removed during the build") from None
            raise
        if entry.exists() and not valid_entry(entry):  # damaged: set it aside (never rewrite in place)
            try:
                os.rename(entry, root / f"crosswind-damaged-{uuid.uuid4().hex[:8]}")
            except OSError:
                pass
        try:
            os.rename(build, entry)  # atomic: readers see no entry or a whole one
        except OSError:
            if not valid_entry(entry):  # not another process's finished build: a real failure
                raise
    finally:
        shutil.rmtree(build, ignore_errors=True)
    if not valid_entry(entry):
        raise OSError(f"cache entry {entry} is not valid after building it")
    return entry


def private_entry(functions: list[ca.Function], compiler: Compiler) -> Path:
    """A build in a private temporary folder, for when the cache cannot be used."""
    root = Path(tempfile.mkdtemp(prefix="crosswind-private-"))
    # the library stays mapped while this process runs; nothing of it is left once the process ends
    atexit.register(shutil.rmtree, root, True)
    folder = root / "entry"
    build_entry(functions, compiler, folder, library_key(functions, compiler))
    return folder
