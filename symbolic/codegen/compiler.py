"""Step two: the C compiler — who it is, what it targets, and one shared-library build.

The build uses ``-march=native``, so the compiler's identity, its version,
the flags and the CPU features it resolves ``native`` to all go into the
cache key: a shared cache folder never hands a library to a machine it was
not built for.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

CFLAGS = ("-O3", "-fPIC", "-shared", "-march=native", "-fno-math-errno",
          # hidden by default (CasADi marks its entry points for export when GCC_HASCLASSVISIBILITY is
          # set): the helpers (casadi_sq, casadi_fmax, ...) are inlined instead of called through the PLT
          "-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY")
#: the flags before issue 18 (benchmark B1's "before" path)
LEGACY_CFLAGS = ("-O3", "-fPIC", "-shared", "-march=native", "-fno-math-errno")


class CompilerUnavailable(RuntimeError):
    """No usable C compiler: the model runs on CasADi's virtual machine instead."""


def compiler_path() -> str | None:
    cc = os.environ.get("CC")
    if cc:
        return shutil.which(cc) or cc
    return shutil.which("gcc") or shutil.which("cc")


@dataclass(frozen=True)
class Compiler:
    path: str
    version: str  # first line of ``--version``
    target: str  # what -march=native resolves to (and the machine triple)
    flags: tuple[str, ...] = CFLAGS
    libraries: tuple[str, ...] = ("-lm",)

    def identity(self) -> str:
        return f"{self.path}|{self.version}|{self.target}|{' '.join(self.flags + self.libraries)}"

    def with_flags(self, flags: tuple[str, ...], libraries: tuple[str, ...] = ("-lm",)) -> Compiler:
        return replace(self, flags=tuple(flags), libraries=tuple(libraries))

    def compile_shared(self, sources: list[Path], output: Path) -> None:
        cmd = [self.path, *self.flags, *(str(s) for s in sources if str(s).endswith(".c")), "-o", str(output),
               *self.libraries]
        try:
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        except (OSError, subprocess.SubprocessError) as exc:
            raise CompilerUnavailable(f"C compiler '{self.path}' could not run ({exc})") from None
        if run.returncode != 0:
            tail = run.stderr.strip().splitlines()[-1:] or ["no message"]
            raise CompilerUnavailable(f"C compiler '{self.path}' failed ({tail[0][:200]})")


def _native_target(path: str) -> str:
    """The -march/-mtune and -m feature flags ``-march=native`` expands to (falls back to the CPU's flags)."""
    try:
        run = subprocess.run([path, "-march=native", "-###", "-E", "-x", "c", os.devnull],
                             capture_output=True, text=True, timeout=30)
        flags = sorted(set(re.findall(r'"?(-m(?:arch|tune|cpu)=[^"\s]+|-m[a-z0-9.-]+|-target-feature [+-][\w.-]+)"?',
                                      run.stderr)))
        machine = subprocess.run([path, "-dumpmachine"], capture_output=True, text=True, timeout=30).stdout.strip()
        if flags:
            return machine + " " + hashlib.sha256(" ".join(flags).encode()).hexdigest()[:16]
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        info = Path("/proc/cpuinfo").read_text()
        cpu = sorted(set(re.findall(r"^(?:flags|Features|model name)\s*:\s*(.*)$", info, re.M)))
        return "cpuinfo " + hashlib.sha256("\n".join(cpu).encode()).hexdigest()[:16]
    except OSError:
        return "unknown target"


@lru_cache(maxsize=4)
def _identify(path: str) -> Compiler:
    try:
        run = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError) as exc:
        raise CompilerUnavailable(f"C compiler '{path}' could not run ({exc})") from None
    if run.returncode != 0:
        raise CompilerUnavailable(f"C compiler '{path}' does not answer --version (exit {run.returncode})")
    version = (run.stdout.strip().splitlines() or ["unknown version"])[0]
    return Compiler(path, version, _native_target(path))


def find_compiler() -> Compiler:
    """The compiler builds use (``$CC``, else gcc, else cc); raises CompilerUnavailable."""
    path = compiler_path()
    if path is None:
        raise CompilerUnavailable("no C compiler (gcc/cc) found")
    return _identify(path)
