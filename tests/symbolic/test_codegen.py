"""Code generation cache: compiled, loaded back, self-repairing and concurrency-safe."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import casadi as ca
import numpy as np
import pytest
from crosswind.symbolic import codegen


def _functions(k: float = 2.0):
    x = ca.SX.sym("x", 3)
    return [ca.Function("cw_test_f", [x], [k * ca.sin(x) + ca.dot(x, x)])]


def test_compiles_loads_and_matches_vm(tmp_path):
    fns = _functions()
    loaded, path = codegen.compiled_functions(fns, tmp_path)
    assert path.exists() and path.suffix == ".so"
    x = np.array([0.1, -0.4, 2.0])
    assert np.allclose(np.asarray(loaded["cw_test_f"](x)), np.asarray(fns[0](x)), rtol=0, atol=1e-14)
    # the second call is a cache hit: same file, no rebuild
    mtime = path.stat().st_mtime_ns
    _, again = codegen.compiled_functions(fns, tmp_path)
    assert again == path and path.stat().st_mtime_ns == mtime


def test_key_follows_the_function():
    assert codegen.library_key(_functions(2.0)) != codegen.library_key(_functions(3.0))
    assert codegen.library_key(_functions(2.0)) == codegen.library_key(_functions(2.0))


def test_corrupted_library_is_rebuilt(tmp_path):
    """A broken entry left by an earlier crash (never one this process has
    loaded: a mapped library is only ever replaced by rename, not rewritten)."""
    fns = _functions(5.0)
    path = tmp_path / f"crosswind_{codegen.library_key(fns)}.so"
    path.write_bytes(b"this is not an ELF shared object")
    loaded, path2 = codegen.compiled_functions(fns, tmp_path)
    assert path2 == path
    assert path.read_bytes()[:4] == b"\x7fELF"
    x = np.array([0.3, 0.2, -1.0])
    assert np.allclose(np.asarray(loaded["cw_test_f"](x)), np.asarray(fns[0](x)), atol=1e-14)


def test_two_processes_building_the_same_library_both_succeed(tmp_path):
    script = textwrap.dedent(f"""
        import sys, time, casadi as ca, numpy as np
        from pathlib import Path
        from crosswind.symbolic import codegen
        x = ca.SX.sym("x", 40)
        expr = x
        for i in range(60):  # big enough that the two builds overlap
            expr = ca.sin(expr) * 1.001 + ca.cos(x * (i + 1)) / (i + 1)
        f = ca.Function("cw_race", [x], [ca.sum1(expr)])
        while time.time() < {__import__("time").time() + 2.0}:
            time.sleep(0.01)
        loaded, path = codegen.compiled_functions([f], Path(sys.argv[1]))
        v = np.linspace(0, 1, 40)
        assert abs(float(loaded["cw_race"](v)) - float(f(v))) < 1e-9
        print("ok", path.name)
    """)
    procs = [subprocess.Popen([sys.executable, "-c", script, str(tmp_path)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
        assert out.startswith("ok")
    assert len(list(tmp_path.glob("*.so"))) == 1
    assert not list(tmp_path.glob("crosswind-build-*"))  # no temporary left behind


def test_vm_fallback_without_compiler(monkeypatch):
    monkeypatch.setattr(codegen, "compiler", lambda: None)
    with pytest.warns(RuntimeWarning, match="virtual machine"):
        loaded, backend, path = codegen.load_or_vm(_functions())
    assert backend == "vm" and path is None
    assert float(loaded["cw_test_f"](np.zeros(3))[0]) == 0.0
