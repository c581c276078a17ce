"""Code generation and the compile cache: two steps, sources kept, keyed by compiler and CPU,
self-healing, concurrency-safe, and never a traceback when the cache or the compiler fails."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from crosswind.symbolic import codegen
from crosswind.symbolic.codegen import compiler as cc_module


def _functions(k: float = 2.0):
    x = ca.SX.sym("x", 3)
    return [ca.Function("cw_test_f", [x], [k * ca.sin(x) + ca.dot(x, x)])]


def _check(loaded, fns):
    x = np.array([0.1, -0.4, 2.0])
    assert np.allclose(np.asarray(loaded["cw_test_f"](x)), np.asarray(fns[0](x)), rtol=0, atol=1e-14)


def test_generates_then_compiles_keeps_the_sources_and_hits_the_cache(tmp_path):
    fns = _functions()
    loaded, lib = codegen.compiled_functions(fns, tmp_path)
    _check(loaded, fns)
    entry = lib.parent
    assert lib.name == "lib.so" and entry.name.startswith("crosswind_")
    source = entry / "crosswind_model.c"
    assert source.exists() and "cw_test_f" in source.read_text()  # the sources stay beside the library
    manifest = json.loads((entry / "manifest.json").read_text())
    assert manifest["size"] == lib.stat().st_size and len(manifest["sha256"]) == 64
    mtime = lib.stat().st_mtime_ns
    _, again = codegen.compiled_functions(fns, tmp_path)  # a cache hit: same file, no rebuild
    assert again == lib and lib.stat().st_mtime_ns == mtime


def test_generation_alone_writes_c_without_changing_directory(tmp_path):
    cwd = os.getcwd()
    files = codegen.generate_sources(_functions(), tmp_path / "src")
    assert os.getcwd() == cwd
    assert [f.name for f in files] == ["crosswind_model.c", "crosswind_model.h"] and all(f.exists() for f in files)


def test_key_follows_the_function_and_the_compiler():
    gcc = codegen.find_compiler()
    assert codegen.library_key(_functions(2.0), gcc) != codegen.library_key(_functions(3.0), gcc)
    assert codegen.library_key(_functions(2.0), gcc) == codegen.library_key(_functions(2.0), gcc)
    other_cpu = cc_module.Compiler(gcc.path, gcc.version, gcc.target + " other")
    other_version = cc_module.Compiler(gcc.path, gcc.version + " (patched)", gcc.target)
    keys = {codegen.library_key(_functions(), c) for c in (gcc, other_cpu, other_version)}
    assert len(keys) == 3  # a shared cache never hands a library to another machine or compiler
    assert "-march=native" in gcc.identity()


@pytest.mark.parametrize("damage", ["junk", "truncated"])
def test_a_damaged_library_is_rebuilt_before_it_is_loaded(tmp_path, damage):
    """A broken entry left by an earlier crash or a full disk: validated (size, checksum), then rebuilt.

    Loading a truncated library would die of SIGBUS: run in a child process so that a
    regression shows as a failed test, not a dead test session.
    """
    fns = _functions(5.0)
    _, lib = codegen.compiled_functions(fns, tmp_path)
    data = lib.read_bytes()
    damaged = b"this is not an ELF shared object" if damage == "junk" else data[: len(data) // 3]
    replacement = lib.with_name("lib.so.new")
    replacement.write_bytes(damaged)
    os.replace(replacement, lib)  # never rewrite a mapped library in place
    script = textwrap.dedent("""
        import sys, casadi as ca, numpy as np
        from pathlib import Path
        from crosswind.symbolic import codegen
        x = ca.SX.sym("x", 3)
        f = ca.Function("cw_test_f", [x], [5.0 * ca.sin(x) + ca.dot(x, x)])
        loaded, lib = codegen.compiled_functions([f], Path(sys.argv[1]))
        v = np.array([0.3, 0.2, -1.0])
        assert np.allclose(np.asarray(loaded["cw_test_f"](v)), np.asarray(f(v)), atol=1e-14)
        print(lib)
    """)
    run = subprocess.run([sys.executable, "-c", script, str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-500:]
    assert Path(run.stdout.strip()).read_bytes()[:4] == b"\x7fELF"
    assert codegen.valid_entry(Path(run.stdout.strip()).parent)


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
        print("ok", path)
    """)
    procs = [subprocess.Popen([sys.executable, "-c", script, str(tmp_path)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
        assert out.startswith("ok")
    assert len(list(tmp_path.glob("crosswind_*"))) == 1
    assert not list(tmp_path.glob("crosswind-build-*"))  # no temporary left behind


def test_build_folders_of_a_killed_build_are_cleaned_up(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f"crosswind-build-{dead.pid}-deadbeef"
    stale.mkdir(parents=True)
    (stale / "crosswind_model.c").write_text("/* half written */")
    codegen.compiled_functions(_functions(7.0), tmp_path)
    assert not stale.exists()


def test_no_compiler_falls_back_to_the_vm_with_a_warning(monkeypatch):
    monkeypatch.setattr(cc_module, "compiler_path", lambda: None)
    with pytest.warns(RuntimeWarning, match="virtual machine"):
        loaded, backend, path = codegen.load_or_vm(_functions())
    assert backend == "vm" and path is None
    assert float(loaded["cw_test_f"](np.zeros(3))[0]) == 0.0


def test_a_broken_compiler_falls_back_to_the_vm_naming_it(monkeypatch, tmp_path):
    broken = tmp_path / "broken-cc"
    broken.write_text("#!/bin/sh\necho 'broken-cc 1.0'\n[ \"$1\" = --version ] && exit 0\nexit 3\n")
    broken.chmod(0o755)
    monkeypatch.setenv("CC", str(broken))
    monkeypatch.setenv("CROSSWIND_CACHE", str(tmp_path / "cache"))
    with pytest.warns(RuntimeWarning, match="broken-cc"):
        loaded, backend, _ = codegen.load_or_vm(_functions(11.0))
    assert backend == "vm"
    _check(loaded, _functions(11.0))


def test_an_unwritable_cache_builds_privately_with_a_warning(monkeypatch, tmp_path):
    blocked = tmp_path / "cache-is-a-file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("CROSSWIND_CACHE", str(blocked))
    with pytest.warns(RuntimeWarning, match="private temporary folder"):
        loaded, backend, path = codegen.load_or_vm(_functions(13.0))
    assert backend == "compiled" and "crosswind-private-" in str(path)
    _check(loaded, _functions(13.0))


def test_a_private_build_leaves_nothing_behind_once_the_process_ends(tmp_path):
    import subprocess
    import sys

    blocked = tmp_path / "not-a-folder"
    blocked.write_text("a file where the cache should be\n")
    temp = tmp_path / "tmp"
    temp.mkdir()
    code = ("from crosswind.scenarios.inputs import load_scenario\n"
            "from crosswind.symbolic import OperatingPoint\n"
            "r = load_scenario().simulator().simulate(OperatingPoint.from_kmh(300, 90), 30.0)\n"
            "print(r.backend, round(r.max_dq_q0, 6))\n")
    env = {**__import__("os").environ, "CROSSWIND_CACHE": str(blocked / "cache"), "TMPDIR": str(temp)}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[0] == "compiled"  # built privately, used, then removed at exit
    warning = [line for line in done.stderr.splitlines() if "private temporary folder" in line]
    assert len(warning) == 1
    assert not list(temp.glob("crosswind-private-*"))
