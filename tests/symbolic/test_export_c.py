"""The exported C package (spec exports.md §1): it builds warning-free on its own and agrees with the Python path."""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.cwc import critical_gust
from crosswind.symbolic.cwc_table import CwcJob, PointTask, quasi_static_guess_ms, solve_point
from crosswind.symbolic.export import ExportInfo, ExportUnsupported, write_c_package
from crosswind.symbolic.export.c_package import GENERATED_PRAGMA, default_parameter_vector
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.layout import parameter_layout
from crosswind.symbolic.model import structure_for
from crosswind.symbolic.wind.base import WindModel

HARNESS = Path(__file__).with_name("export_harness.c")
#: max ΔQ/Q0 and CWC agreement the spec asks for (same algorithms, same arithmetic)
DQ_TOL = 1e-9
CWC_TOL_MS = 1e-6
#: (speed km/h, wind angle deg, a_nc m/s², gust peak m/s): straight track, a curve, an oblique wind
POINTS = [(300, 90, 0.0, 30.0), (300, 90, 0.5, 30.0), (250, 60, 0.0, 38.0), (320, 90, 1.0, 26.0)]
#: one point of each condition of the CWC grid (anc, wind angle), at its anchor speed
CONDITIONS = [(0.0, 90), (0.0, 80), (0.0, 60), (0.0, 40), (0.5, 90), (1.0, 90)]


def _run(cmd, cwd, **kw):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=600, **kw)


@pytest.fixture(scope="module")
def package(tmp_path_factory, scenario):
    out = tmp_path_factory.mktemp("cpkg")
    info = ExportInfo.of(scenario.vehicle, scenario.wind, "pytest export c")
    return write_c_package(scenario.vehicle, scenario.env, scenario.wind, scenario.wind_points, out, info)


@pytest.fixture(scope="module")
def built(package, tmp_path_factory):
    """A copy of the package built with its Makefile from a fresh folder, and the test harness linked to it."""
    folder = tmp_path_factory.mktemp("make") / "pkg"
    shutil.copytree(package.directory, folder)
    make = _run(["make", "-j2"], folder)
    assert make.returncode == 0, make.stderr
    harness = _run(["cc", "-O2", "-Wall", "-Wextra", "-I.", str(HARNESS), "libcrosswind_vehicle.a", "-lm",
                    "-pthread", "-o", "harness"], folder)
    assert harness.returncode == 0, harness.stderr
    return folder, make.stdout + make.stderr


def _harness(folder: Path, lines: list[str]) -> list[str]:
    run = _run([str(folder / "harness")], folder, input="\n".join(lines) + "\n")
    assert run.returncode == 0, run.stderr
    return run.stdout.splitlines()


def _point(scenario, kmh, deg, anc) -> tuple[OperatingPoint, str]:
    cant = scenario.env.default_cant_m if anc != 0 else 0.0
    op = OperatingPoint.from_kmh(kmh, deg, anc, scenario.env.default_cant_m)
    return op, f"{op.speed_ms!r} {math.radians(deg)!r} {anc!r} {cant!r}"


def test_the_package_holds_what_the_spec_lists(package):
    for name in ("crosswind_model.c", "crosswind_model.h", "crosswind_vehicle.h", "parameters.c", "example.c",
                 "Makefile", "CMakeLists.txt", "README.md"):
        assert name in package.files and (package.directory / name).is_file(), name


def test_model_sources_are_the_compile_caches(package, sim):
    """One generation step: the package's model source is the cache's, plus the warning pragma."""
    cached = (sim.model.library.parent / "crosswind_model.c").read_text()
    exported = (package.directory / "crosswind_model.c").read_text()
    assert exported == GENERATED_PRAGMA + cached


def test_provenance_in_readme_and_parameters(package, scenario):
    readme = (package.directory / "README.md").read_text().splitlines()
    assert "ILLUSTRATIVE" in readme[0]
    text = "\n".join(readme)
    params = (package.directory / "parameters.c").read_text()
    for where in (text, params):
        assert scenario.vehicle.name in where and "pytest export c" in where
        assert scenario.vehicle.aerodynamics.name in where and scenario.wind.name in where
        assert "reconstructed" in where and "crosswind version" in where


def test_make_builds_without_warnings(built):
    folder, log = built
    assert "warning" not in log.lower(), log
    for name in ("libcrosswind_vehicle.a", "libcrosswind_vehicle.so", "example"):
        assert (folder / name).is_file()


def test_cmake_builds_without_warnings(package, tmp_path):
    if shutil.which("cmake") is None:
        pytest.skip("cmake is not installed (make setup installs it when run as root)")
    src = tmp_path / "pkg"
    shutil.copytree(package.directory, src)
    conf = _run(["cmake", "-S", ".", "-B", "build"], src)
    assert conf.returncode == 0, conf.stderr
    build = _run(["cmake", "--build", "build", "-j", "2"], src)
    assert build.returncode == 0, build.stderr
    assert "warning" not in (build.stdout + build.stderr).lower(), build.stdout
    ex = _run(["./build/example", "300", "90", "0", "30"], src)
    assert ex.returncode == 0 and ex.stdout.startswith("max_dq_q0="), ex.stdout


def test_parameter_table_matches_the_model(built, scenario):
    folder, _ = built
    rows = [line.split("\t") for line in _harness(folder, ["p"])]
    layout = parameter_layout(structure_for(scenario.vehicle))
    p = default_parameter_vector(scenario.vehicle, scenario.env)
    units = [v.unit for v in layout.variables for _ in range(v.size)]
    assert [r[0] for r in rows] == layout.scalar_names()
    assert [r[1] for r in rows] == units
    assert np.array_equal(np.array([float(r[3]) for r in rows]), p)
    status = dict((r[0], r[2]) for r in rows)
    assert status["car_body.mass_kg"] == "published" and status["bump_stop.force_n[2]"] == "assumed"
    assert status["aero.C_Fy[3]"] == "illustrative" and status["op.speed_ms"] == "set per call"


def test_example_agrees_with_python(built, scenario, sim):
    folder, _ = built
    worst = 0.0
    for kmh, deg, anc, gust in POINTS:
        op, _ = _point(scenario, kmh, deg, anc)
        ex = _run(["./example", str(kmh), str(deg), str(anc), str(gust)], folder)
        assert ex.returncode == 0, ex.stdout + ex.stderr
        (line,) = ex.stdout.splitlines()  # exactly one line per result
        value, bogie = (f.split("=")[1] for f in line.split())
        py = sim.simulate(op, gust)
        assert int(bogie) == py.bogie
        worst = max(worst, abs(float(value) - py.max_dq_q0))
    assert worst <= DQ_TOL, worst


def test_full_precision_agreement_and_no_equilibrium(built, scenario, sim):
    folder, _ = built
    cases = POINTS + [(300, 90, 0.0, 50.0)]  # the last overturns under its mean wind
    lines = [f"u {_point(scenario, k, d, a)[1]} {g!r}" for k, d, a, g in cases]
    out = [line.split() for line in _harness(folder, lines)]
    for (k, d, a, g), (status, value, bogie, t_max) in zip(cases, out, strict=True):
        py = sim.simulate(_point(scenario, k, d, a)[0], g)
        assert status == str(py.status)
        assert abs(float(value) - py.max_dq_q0) <= DQ_TOL
        assert int(bogie) == py.bogie
        if py.status == "ok":
            assert abs(float(t_max) - py.t_max_s) < 1e-12
    assert out[-1][0] == "no-equilibrium" and float(out[-1][1]) == 1.0
    ex = _run(["./example", "300", "90", "0", "50"], folder)
    assert ex.stdout == "max_dq_q0=1 bogie=0 status=no-equilibrium\n" and ex.returncode == 1


def test_cwc_agrees_with_python_from_the_same_guess(built, scenario, sim):
    folder, _ = built
    job = CwcJob(scenario.vehicle, scenario.env, scenario.wind)
    lines, expected = [], []
    for anc, deg in CONDITIONS:
        op, args = _point(scenario, 300, deg, anc)
        guess = 0.9 * quasi_static_guess_ms(job, GridPoint(anc, deg, 300.0, "C"))
        py = critical_gust(lambda u, op=op: (lambda r: (r.max_dq_q0, r.bogie))(sim.simulate(op, u)),
                           scenario.env.unloading_limit, guess, job.tolerance_ms, job.bracket_top_ms)
        lines.append(f"c {args} {guess!r} {job.tolerance_ms!r}")
        expected.append(py)
    for py, line in zip(expected, _harness(folder, lines), strict=True):
        status, cwc, simulations, bogie = line.split()
        assert status == "ok" and py.cwc_ms is not None
        assert abs(float(cwc) - py.cwc_ms) <= CWC_TOL_MS
        assert int(simulations) == py.simulations and int(bogie) == py.bogie


def test_cwc_from_the_quasi_static_guess_is_within_the_table_tolerance(built, scenario):
    """The example's CWC (C quasi-static guess) against the cwc table's anchor points."""
    folder, _ = built
    job = CwcJob(scenario.vehicle, scenario.env, scenario.wind)
    for anc, deg in CONDITIONS[::2] + [CONDITIONS[-1]]:
        point = GridPoint(anc, deg, 300.0, "C")
        py_guess = quasi_static_guess_ms(job, point)
        table = solve_point(PointTask(job, point, 30.0, py_guess))
        ex = _run(["./example", "--cwc", "300", str(deg), str(anc)], folder)
        (line,) = ex.stdout.splitlines()
        assert line.startswith("cwc_ms=") and ex.returncode == 0
        assert abs(float(line.split("=")[1]) - table.cwc_ms) <= job.tolerance_ms
        c_guess = float(_harness(folder, [f"q {_point(scenario, 300, deg, anc)[1]}"])[0])
        assert abs(c_guess - py_guess) <= 1e-6  # the guess itself is ported (seen: bit for bit)


def test_two_threads_give_the_sequential_results(built):
    folder, _ = built
    (line,) = _harness(folder, ["t"])
    word, dq, cwc = line.split()
    assert word == "same" and 0 < float(dq) < 1 and float(cwc) > 0


def test_bad_arguments_are_statuses_not_crashes(built, scenario):
    folder, _ = built
    out = _harness(folder, ["u 10 1.5 0 0 30", "u 83.3 4.0 0 0 30", "u 83.3 1.5 0 0 -1", "c nan 1.5 0 0 0 0.05"])
    assert [line.split()[0] for line in out] == ["bad-argument"] * 4
    ex = _run(["./example", "300", "ninety", "0", "30"], folder)
    assert ex.returncode == 2 and "usage" in ex.stderr


class _OtherWind(WindModel):
    key = "other"
    name = "other"

    def gust_factor(self):
        return 1.3

    def history(self, gust_peak_ms, speed_ms, car_length_m, seed=None):
        raise NotImplementedError

    def describe(self):
        return "another wind model"

    def constants(self):
        return {}


def test_only_exportable_wind_models_are_exported(scenario, tmp_path):
    info = ExportInfo.of(scenario.vehicle, scenario.wind, "pytest")
    with pytest.raises(ExportUnsupported, match="wind model 'other' has no C export"):
        write_c_package(scenario.vehicle, scenario.env, _OtherWind(), 1, tmp_path, info)


def test_the_library_never_prints_exits_or_keeps_state(built):
    """No output or exit calls among the library's imports, and no writable globals (bss) of its own."""
    if shutil.which("nm") is None:
        pytest.skip("nm (binutils) is not installed")
    folder, _ = built
    symbols = _run(["nm", "libcrosswind_vehicle.a"], folder).stdout.split("\n")
    undefined = {line.split()[-1] for line in symbols if " U " in line}
    assert not undefined & {"printf", "puts", "fprintf", "putchar", "fwrite", "exit", "abort", "_exit"}, undefined
    assert not [line for line in symbols if line[17:19] in ("B ", "b ")]
