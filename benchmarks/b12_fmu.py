"""B12 — vehicle FMUs against the native model at the 16 calibration points, CWC by CWC (issue 26): crosswind's
own Model Exchange FMU (FMI 3.0, wind inputs) of the baseline (the S1002 / 60E1 profile pair, a hunting limit
cycle beside its rest at high speed: the importer's Newton start places the FMU at its rest) and of its
linearised-contact twin, and its Co-Simulation FMUs (FMI 3.0, the baseline) with wind inputs and with load inputs
(bound by data/bindings/crosswind-loads.yaml), each against the native model of its own vehicle, with the time
per simulation and the driver's overhead apart from the model's own time: for Model Exchange FMPy's and CVode's
per-step overhead beside the derivative calls, for Co-Simulation one gust by phase (instance, start, settling,
gust) beside the doStep calls.

Both run serially in this process (the FMU without its sandbox, so the IPC is not timed; the sandbox adds
one pipe round trip per simulation).  The model's own time is the derivative calls the simulation made (the
Newton start's and CVode's), timed directly on the FMU's C function, or the doStep calls, each timed around the
C function (with ctypes' passing of its arguments); the rest of an FMU simulation is FMPy, CVode, the driver and
Python.
Prints a table, then one JSON line (the last line).
"""

from __future__ import annotations

import argparse
import ctypes
import json
import math
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # the tests' cached build of the FMU

from crosswind.scenarios.inputs import DATA, load_binding, load_grid, load_run, load_scenario, load_targets  # noqa: E402
from crosswind.symbolic import OperatingPoint  # noqa: E402
from crosswind.symbolic.cwc_table import CwcJob, PointTask, solve_point  # noqa: E402
from crosswind.symbolic.fmi import driver as fmu_driver  # noqa: E402
from crosswind.symbolic.fmi import gust as fmu_gust  # noqa: E402
from crosswind.symbolic.fmi import load_fmu_vehicle  # noqa: E402
from crosswind.symbolic.fmi import loaded as fmu_loaded  # noqa: E402
from crosswind.symbolic.fmi import step_calls as fmu_step_calls  # noqa: E402
from crosswind.symbolic.fmi.description import fmpy_module  # noqa: E402
from crosswind.symbolic.fmi.gust import simulate_gust  # noqa: E402
from fmpy.fmi3 import FMU3Model  # noqa: E402

from tests.fmi.toys import BASELINE, LINEAR_TWIN, crosswind_fmu  # noqa: E402

TARGET = 0.05  # m/s: the round trip's CWC agreement (issue 26)


def _table(native_job, fmu_job, points, targets):
    rows = []
    for p in points:
        out = {}
        for kind, job in (("native", native_job), ("fmu", fmu_job)):
            t0 = time.perf_counter()
            r = solve_point(PointTask(job, p, targets.target(p), math.nan, 1.0))
            out[kind] = (r, time.perf_counter() - t0)
        (n, tn), (f, tf) = out["native"], out["fmu"]
        diff = abs(f.cwc_ms - n.cwc_ms) if f.cwc_ms is not None and n.cwc_ms is not None else None
        rows.append({"point": [p.anc_ms2, p.wind_angle_deg, p.speed_kmh], "native_cwc_ms": n.cwc_ms,
                     "fmu_cwc_ms": f.cwc_ms, "abs_diff_ms": diff, "native_sims": n.simulations,
                     "fmu_sims": f.simulations, "native_s": tn, "fmu_s": tf})
    return rows


def _overhead(vehicle, scenario):
    """One gust at 300 km/h, 90°, 30 m/s: wall time, derivative calls (Newton's among them) and their time in the
    model's own C."""
    calls = {"n": 0}
    original = FMU3Model.getContinuousStateDerivatives

    def counted(self, *args):
        calls["n"] += 1
        return original(self, *args)

    FMU3Model.getContinuousStateDerivatives = counted
    try:
        t0 = time.perf_counter()
        r = simulate_gust(vehicle, scenario.env, scenario.wind, OperatingPoint.from_kmh(300, 90), 30.0)
        wall = time.perf_counter() - t0
    finally:
        FMU3Model.getContinuousStateDerivatives = original
    run = fmu_driver.FmuInstance(vehicle.info, vehicle.kind, ["wind_speed_ms", "wind_angle_rad"], [], 1e-8, 1)
    run.start({}, lambda t: [0.0, math.pi / 2])
    nx = run.md.numberOfContinuousStates
    x, dx = (ctypes.c_double * nx)(), (ctypes.c_double * nx)()
    run.fmu.fmi3GetContinuousStates(run.fmu.component, x, nx)
    set_x, get_dx = run.fmu.fmi3SetContinuousStates, run.fmu.fmi3GetContinuousStateDerivatives
    n = 2000
    t0 = time.perf_counter()
    for k in range(n):  # new states each call, as CVode's: the FMU may cache derivatives of unchanged states
        x[0] += 1e-12 * (1 if k % 2 else -1)
        set_x(run.fmu.component, x, nx)
        get_dx(run.fmu.component, dx, nx)
    per_call = (time.perf_counter() - t0) / n
    run.close()
    return {"wall_s": wall, "rhs_calls": calls["n"], "model_s": calls["n"] * per_call,
            "overhead_s": wall - calls["n"] * per_call, "model_us_per_call": per_call * 1e6, "start": r.backend}


@contextmanager
def _timed(spent: dict, *methods):
    """Each (class, method, phase) timed into ``spent[phase]`` (seconds) while inside; put back after.  A timed
    method called inside another (the settling's own march) counts in the outer phase only, so the phases add up."""
    originals = [(cls, name, getattr(cls, name)) for cls, name, _ in methods]
    inside = []

    def timing(f, phase):
        def timed(*args, **kwargs):
            if inside:
                return f(*args, **kwargs)
            inside.append(phase)
            t0 = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                spent[phase] = spent.get(phase, 0.0) + time.perf_counter() - t0
                inside.pop()
        return timed

    for (cls, name, f), (_, _, phase) in zip(originals, methods):
        setattr(cls, name, timing(f, phase))
    try:
        yield spent
    finally:
        for cls, name, f in originals:
            setattr(cls, name, f)


def _cs_phases(vehicle, scenario, repeats: int = 5):
    """One Co-Simulation gust at 300 km/h, 90°, 30 m/s by phase (the run of median wall time of ``repeats``), and
    its doStep calls' own time; what the process pays once (FMPy's model description and library load, which
    each simulation paid before they were kept)."""
    op, args = OperatingPoint.from_kmh(300, 90), (scenario.env, scenario.wind)
    simulate_gust(vehicle, *args, op, 30.0)  # the once-per-process costs paid (as in a CWC run's every point)
    init = fmu_step_calls.StepCalls.__init__
    step_s: list[float] = []

    def timing_steps(self, *a, **kw):  # each doStep timed around the C function itself
        init(self, *a, **kw)
        step = self._do_step
        if step is None:
            return

        def timed(*args):
            t0 = time.perf_counter()
            status = step(*args)
            step_s.append(time.perf_counter() - t0)
            return status

        self._do_step = timed

    runs = []
    for _ in range(repeats):
        phases, step_s[:] = {}, []
        with _timed(phases, (fmu_driver.FmuInstance, "__init__", "instance"),
                    (fmu_driver.FmuInstance, "start", "start"), (fmu_gust.Run, "settle", "settle"),
                    (fmu_driver.FmuInstance, "march", "gust"), (fmu_driver.FmuInstance, "close", "close")):
            fmu_step_calls.StepCalls.__init__ = timing_steps
            try:
                t0 = time.perf_counter()
                r = simulate_gust(vehicle, *args, op, 30.0)
                wall = time.perf_counter() - t0
            finally:
                fmu_step_calls.StepCalls.__init__ = init
        gust_steps = (len(r.t_s) - 1) * vehicle.settle.cs_substeps
        settle_steps = len(step_s) - gust_steps
        settle_do, gust_do = sum(step_s[:settle_steps]), sum(step_s[settle_steps:])
        runs.append({"wall_s": wall, **phases, "rest_s": wall - sum(phases.values()), "settle_steps": settle_steps,
                     "gust_steps": gust_steps, "do_step_s": settle_do + gust_do,
                     "us_per_do_step": (settle_do + gust_do) / len(step_s) * 1e6,
                     "us_around_settle_step": (phases["settle"] - settle_do) / settle_steps * 1e6,
                     "us_around_gust_step": (phases["gust"] - gust_do) / gust_steps * 1e6})
    out = sorted(runs, key=lambda run: run["wall_s"])[len(runs) // 2]
    folder = str(fmu_loaded.unpacked(vehicle.info))
    fmpy = fmpy_module()
    t0 = time.perf_counter()
    md = fmpy.read_model_description(folder + "/modelDescription.xml", validate=False)
    t1 = time.perf_counter()
    fmu = fmpy.instantiate_fmu(folder, md, "CoSimulation")
    t2 = time.perf_counter()
    fmu.freeInstance()
    return {**out, "once_model_description_s": t1 - t0, "once_library_s": t2 - t1}


#: (label, kind, inputs, vehicle, binding file or None); --quick runs the first only
FMUS = (("ME wind", "model-exchange", "wind", BASELINE, None),
        ("ME wind, linearised twin", "model-exchange", "wind", LINEAR_TWIN, None),
        ("CS wind", "co-simulation", "wind", BASELINE, None),
        ("CS loads", "co-simulation", "loads", BASELINE, DATA / "bindings" / "crosswind-loads.yaml"))


def _one(label, kind, inputs, vehicle_file, binding_file, points, targets, cache):
    scenario = load_scenario(vehicle_file)
    binding = None if binding_file is None else load_binding(binding_file)
    vehicle = load_fmu_vehicle(crosswind_fmu(cache, kind, inputs, vehicle_file), binding, scenario.vehicle)
    native_job = CwcJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings)
    fmu_job = CwcJob(vehicle, scenario.env, scenario.wind, scenario.settings)
    rows = _table(native_job, fmu_job, points, targets)
    per_sim = {k: sum(r[f"{k}_s"] for r in rows) / max(sum(r[f"{k}_sims"] for r in rows), 1)
               for k in ("native", "fmu")}
    diffs = [r["abs_diff_ms"] for r in rows if r["abs_diff_ms"] is not None]
    out = {"fmu": label, "vehicle": scenario.vehicle.name, "points": len(rows), "complete": len(diffs) == len(rows),
           "max_abs_diff_ms": max(diffs) if diffs else None, "native_s_per_sim": per_sim["native"],
           "fmu_s_per_sim": per_sim["fmu"], "ratio": per_sim["fmu"] / per_sim["native"], "rows": rows}
    if kind == "model-exchange":
        out["gust"] = _overhead(vehicle, scenario)
    else:
        out["phases"] = _cs_phases(vehicle, scenario)
    return out


def _print(r) -> None:
    print(f"B12 — {r['fmu']} FMU of {r['vehicle']} against the native model")
    for row in r["rows"]:
        a, b, v = row["point"]
        print(f"  a_nc {a:g} β_w {b:g}° {v:g} km/h: native {row['native_cwc_ms']:.4f} m/s ({row['native_sims']} sims)"
              f"  FMU {_f(row['fmu_cwc_ms'])} m/s ({row['fmu_sims']} sims, {row['fmu_s']:.2f} s)  |Δ| "
              f"{_f(row['abs_diff_ms'])} m/s")
    print(f"  per simulation: native {r['native_s_per_sim']:.3f} s, FMU {r['fmu_s_per_sim']:.3f} s "
          f"({r['ratio']:.1f}×); max |ΔCWC| {_f(r['max_abs_diff_ms'])} m/s (target {TARGET:g})")
    if "gust" in r:
        g = r["gust"]
        print(f"  one FMU gust: {g['wall_s']:.3f} s, {g['rhs_calls']} derivative calls, model's own time "
              f"{g['model_s']:.3f} s ({g['model_us_per_call']:.1f} µs a call), FMPy/CVode/Python {g['overhead_s']:.3f} s"
              f" ({g['start']})")
    if "phases" in r:
        p, ms = r["phases"], lambda key: f"{r['phases'].get(key, 0.0) * 1e3:.2f} ms"
        print(f"  one FMU gust by phase: {ms('wall_s')} = instance {ms('instance')}, start (the FMU's own "
              f"equilibrium) {ms('start')}, settling {ms('settle')} ({p['settle_steps']} steps), gust "
              f"{ms('gust')} ({p['gust_steps']} steps), close {ms('close')}, assessment and the rest {ms('rest_s')}")
        print(f"    the model's own doSteps {ms('do_step_s')} ({p['us_per_do_step']:.1f} µs a step); the driver, "
              f"FMPy and Python around each step {p['us_around_settle_step']:.1f} µs settling (its steadiness check "
              f"included), {p['us_around_gust_step']:.1f} µs in the gust; once per process (each simulation's "
              f"before): model description {ms('once_model_description_s')}, library load {ms('once_library_s')}")


def _f(v) -> str:
    return "--" if v is None else f"{v:.4f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="one calibration point, the ME FMU only (the suite's smoke run)")
    args = ap.parse_args()
    cache = Path(os.environ.get("CROSSWIND_CACHE", Path(tempfile.gettempdir()) / "crosswind-test-cache"))
    run = load_run()
    grid = load_grid(run.grid)
    targets = load_targets(run.targets, grid)
    points = grid.select("calibration")[:1 if args.quick else None]
    results = [_one(*f, points, targets, cache) for f in FMUS[:1 if args.quick else None]]
    for r in results:
        _print(r)
    worst = [r["max_abs_diff_ms"] for r in results]
    print(json.dumps({"benchmark": "B12", "points": len(points), "fmus": results,
                      "max_abs_diff_ms": None if None in worst else max(worst),
                      "within_target": all(r["complete"] for r in results) and None not in worst
                      and max(worst) <= TARGET, "fmu_s_per_sim": {r["fmu"]: r["fmu_s_per_sim"] for r in results},
                      "gust": results[0].get("gust"),
                      "cs_phases": {r["fmu"]: r["phases"] for r in results if "phases" in r}}))


if __name__ == "__main__":
    main()
