"""The compile cache under real hostile conditions: removed during a build, a build killed mid-compile.

(A truncated or overwritten library is covered by test_codegen.py, in a child process.)"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

BUILD = textwrap.dedent("""
    import sys, warnings, casadi as ca, numpy as np
    from crosswind.symbolic import codegen
    x = ca.SX.sym("x", 3)
    f = ca.Function("cw_rel_f", [x], [float(sys.argv[1]) * ca.sin(x) + ca.dot(x, x)])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        loaded, backend, path = codegen.load_or_vm([f])
    v = np.array([0.3, 0.2, -1.0])
    assert np.allclose(np.asarray(loaded["cw_rel_f"](v)), np.asarray(f(v)), atol=1e-14)
    print(backend, path)
    for w in caught:
        print("WARNING", w.message)
""")


def _gcc() -> str:
    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc is None:
        pytest.skip("no C compiler")
    return gcc


def _wrapper(tmp_path: Path, action: str) -> Path:
    """A C compiler that does ``action`` before compiling (``--version`` and queries behave normally)."""
    cc = tmp_path / "cc-wrapper"
    cc.write_text(f'#!/bin/sh\ncase " $* " in *" -o "*) {action} ;; esac\nexec {_gcc()} "$@"\n')
    cc.chmod(0o755)
    return cc


def _env(tmp_path: Path, cc: Path | None = None) -> dict:
    env = dict(os.environ, CROSSWIND_CACHE=str(tmp_path / "cache"))
    if cc is not None:
        env["CC"] = str(cc)
    return env


def test_a_cache_removed_during_the_build_falls_back_to_a_private_build_with_a_warning(tmp_path):
    cc = _wrapper(tmp_path, f'rm -rf "{tmp_path / "cache"}"')
    run = subprocess.run([sys.executable, "-c", BUILD, "17"], capture_output=True, text=True, timeout=120,
                         env=_env(tmp_path, cc))
    assert run.returncode == 0, run.stderr[-800:]
    assert "Traceback" not in run.stderr
    backend, path = run.stdout.splitlines()[0].split(" ", 1)
    assert backend == "compiled" and "crosswind-private-" in path
    assert any("removed during the build" in line and "private" in line for line in run.stdout.splitlines())


def test_the_build_folder_of_a_build_killed_mid_compile_is_removed_by_the_next_build(tmp_path):
    cc = _wrapper(tmp_path, "sleep 60")
    killed = subprocess.Popen([sys.executable, "-c", BUILD, "19"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env=_env(tmp_path, cc), start_new_session=True)
    cache = tmp_path / "cache"
    deadline = time.time() + 120
    while time.time() < deadline and not list(cache.glob("crosswind-build-*/crosswind_model.c")):
        assert killed.poll() is None, "the build ended before it could be killed"
        time.sleep(0.05)
    leftovers = list(cache.glob("crosswind-build-*"))
    assert leftovers, "no build folder appeared"
    os.killpg(killed.pid, signal.SIGKILL)  # the build and its compiler die mid-compile
    killed.wait()
    run = subprocess.run([sys.executable, "-c", BUILD, "19"], capture_output=True, text=True, timeout=120,
                         env=_env(tmp_path))
    assert run.returncode == 0, run.stderr[-800:]
    assert run.stdout.startswith("compiled ") and "WARNING" not in run.stdout
    assert not any(d.exists() for d in leftovers)
    assert len(list(cache.glob("crosswind_*"))) == 1
