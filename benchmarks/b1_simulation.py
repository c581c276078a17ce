"""B1 — one gust simulation, full assessment, three variants side by side (performance.md).

compiled: the generated C library (the product's path)
before:   the path as it was before issue 18 (SimulationSettings(legacy=True): the former generated code,
          RK4 at 5 ms in chunks of 100, DM calls, cold equilibria), timed alternately with ``compiled``
vm:       the same CasADi Functions on CasADi's virtual machine
linear:   the baseline's twin with the linearised wheel-rail contact (hs-baseline-linear), timed alternately
          with ``compiled`` (the S1002 / 60E1 profile pair's tables): ratios["profiles/linear"]
scipy:    solve_ivp BDF (rtol 1e-6, scaled atol) on the CasADi right-hand side and Jacobian,
          evaluated as a user without this project would (CasADi Functions, no codegen)

Prints a table, a profile summary of the compiled path (cProfile, top entries), then one JSON line
(the last line) with medians and ratios.
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import io
import json
import math
import os
import pstats
import statistics
import time

from crosswind.scenarios.inputs import load_scenario
from crosswind.scenarios.inputs.scenario import DATA
from crosswind.symbolic import Integration, OperatingPoint, Simulator
from crosswind.symbolic.reference import reference_max_unloading
from timing import median_ms

TARGET_GUST_MS = 31.7  # tsi-hs-illustrative at 300 km/h, 90°, a_nc 0


def _cpu_mhz() -> float | None:
    try:
        with open("/proc/cpuinfo") as fh:
            mhz = [float(line.split(":")[1]) for line in fh if line.startswith("cpu MHz")]
        return max(mhz) if mhz else None
    except OSError:
        return None


def before_simulator(current: Simulator) -> Simulator:
    """Today's path before issue 18, on the same vehicle (kept callable for this comparison)."""
    settings = dataclasses.replace(current.settings, integration=Integration(dt_s=0.005, substeps=2, chunk_steps=100),
                                   legacy=True)
    return Simulator(current.vehicle, current.env, current.wind, settings)


def alternate_ms(fns: dict, repeats: int) -> dict[str, float]:
    """Median ms of each function, called in turn (a busy machine slows both alike)."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) * 1e3 for k, v in times.items()}


def profile_summary(fn, calls: int = 40, top: int = 8) -> list[str]:
    """The ``top`` entries by own time of ``calls`` calls of ``fn`` (cProfile)."""
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(calls):
        fn()
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    lines = [ln.rstrip() for ln in out.getvalue().splitlines() if ln.strip()]
    start = next((i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls")), 0)
    return lines[start:start + top + 1]


def measure(repeats: int, profile_calls: int = 40) -> dict:
    """Every variant's median time and result (compiled and before alternately, warm then cold)."""
    scenario = load_scenario()
    op = OperatingPoint.from_kmh(300, 90)
    compiled = scenario.simulator("compiled")
    vm = scenario.simulator("vm")
    before = before_simulator(compiled)
    for sim in (compiled, vm, before):
        sim.simulate(op, TARGET_GUST_MS)  # warm-up (library load)
    res_c = compiled.simulate(op, TARGET_GUST_MS)
    res_b = before.simulate(op, TARGET_GUST_MS)
    with compiled.warm_starts():  # as inside a CWC search: the equilibrium starts from the last gust's
        compiled.simulate(op, TARGET_GUST_MS)
        side = alternate_ms({"compiled": lambda: compiled.simulate(op, TARGET_GUST_MS),
                             "before": lambda: before.simulate(op, TARGET_GUST_MS)}, repeats)
    linear = load_scenario(DATA / "vehicles" / "hs-baseline-linear.yaml").simulator("compiled")
    res_l = linear.simulate(op, TARGET_GUST_MS)
    with compiled.warm_starts(), linear.warm_starts():
        contact = alternate_ms({"profiles": lambda: compiled.simulate(op, TARGET_GUST_MS),
                                "linear": lambda: linear.simulate(op, TARGET_GUST_MS)}, repeats)
    side_cold = alternate_ms({"cold": lambda: compiled.simulate(op, TARGET_GUST_MS),
                              "before": lambda: before.simulate(op, TARGET_GUST_MS)}, repeats)
    ms_c, ms_b, ms_cold, ms_b2 = side["compiled"], side["before"], side_cold["cold"], side_cold["before"]
    with compiled.warm_starts():
        profile = profile_summary(lambda: compiled.simulate(op, TARGET_GUST_MS), profile_calls)
    ms_v, res_v = median_ms(lambda: vm.simulate(op, TARGET_GUST_MS), max(3, repeats // 3))
    # what a user would write without this project: solve_ivp on CasADi Functions (VM)
    ms_s, (val_s, rhs_calls_s) = median_ms(lambda: reference_max_unloading(vm, op, TARGET_GUST_MS),
                                       max(3, repeats // 5))
    # context only: the same BDF driving the compiled functions
    ms_sc, _ = median_ms(lambda: reference_max_unloading(compiled, op, TARGET_GUST_MS), 3)

    return {"compiled": compiled, "res_c": res_c, "res_b": res_b, "res_v": res_v, "ms_c": ms_c, "ms_b": ms_b,
            "ms_cold": ms_cold, "ms_b2": ms_b2, "ms_v": ms_v, "ms_s": ms_s, "ms_sc": ms_sc, "val_s": val_s,
            "rhs_calls_s": rhs_calls_s, "profile": profile, "res_l": res_l, "ms_prof": contact["profiles"],
            "ms_lin": contact["linear"], "ops_linear": linear.model.n_instructions()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15, help="repetitions of the compiled variant (vm: /3, scipy: /5)")
    ap.add_argument("--quick", action="store_true", help="the same path with 3 repetitions and a 3-call profile (the suite's smoke run; times not meaningful)")
    args = ap.parse_args()
    if args.quick:
        args.repeats = 3
    m = measure(args.repeats, 3 if args.quick else 40)
    compiled, res_c, res_b, res_v = m["compiled"], m["res_c"], m["res_b"], m["res_v"]
    ms_c, ms_b, ms_cold, ms_b2, ms_v, ms_s, ms_sc = (m[k] for k in ("ms_c", "ms_b", "ms_cold", "ms_b2", "ms_v",
                                                                   "ms_s", "ms_sc"))
    val_s, rhs_calls_s, profile = m["val_s"], m["rhs_calls_s"], m["profile"]

    structure = compiled.model.structure
    n_samples = len(res_c.t_s) - 1
    rk4_steps = n_samples * structure.substeps
    rhs_evals = 4 * rk4_steps + n_samples  # + wheel-load output per macro step
    rhs_ops = compiled.model.n_instructions()
    aero_ops = int(compiled.model.symbolic["aero"].n_instructions())
    ops = rhs_evals * rhs_ops + (n_samples + 1) * aero_ops  # loads once per wind sample
    rate = ops / (ms_c * 1e-3)
    mhz = _cpu_mhz()

    print(f"B1 — one gust simulation at 300 km/h, 90°, a_nc 0, gust {TARGET_GUST_MS} m/s "
          f"({res_c.t_s[-1]:.2f} s simulated, dt {structure.dt_s * 1e3:g} ms RK4)")
    print(f"  compiled  {ms_c:8.2f} ms   max ΔQ/Q0 {res_c.max_dq_q0:.9f}   (inside warm_starts(), as in a CWC "
          "search: the equilibrium from the last gust's)")
    print(f"  cold eq.  {ms_cold:8.2f} ms   (one simulation on its own: the equilibrium from the zero state)"
          f"   before/cold {ms_b2 / ms_cold:6.2f} (before {ms_b2:.2f} ms in that pairing)")
    print(f"  before    {ms_b:8.2f} ms   max ΔQ/Q0 {res_b.max_dq_q0:.9f}   before/compiled {ms_b / ms_c:6.2f}"
          f"   (RK4 5 ms, chunks of 100, DM calls)")
    print(f"  linear    {m['ms_lin']:8.2f} ms   max ΔQ/Q0 {m['res_l'].max_dq_q0:.9f}   profiles/linear "
          f"{m['ms_prof'] / m['ms_lin']:6.2f}   (profiles {m['ms_prof']:.2f} ms in that pairing; RHS operations "
          f"{m['ops_linear']} linearised contact)")
    print(f"  vm        {ms_v:8.2f} ms   max ΔQ/Q0 {res_v.max_dq_q0:.6f}   vm/compiled    {ms_v / ms_c:6.1f}")
    print(f"  scipy BDF {ms_s:8.2f} ms   max ΔQ/Q0 {val_s:.6f}   scipy/compiled {ms_s / ms_c:6.1f}"
          f"   ({rhs_calls_s} RHS calls)")
    print(f"  (context: the same BDF on the compiled RHS: {ms_sc:.2f} ms, {ms_sc / ms_c:.1f}x compiled RK4)")
    print(f"  states {2 * 23}, RHS operations {rhs_ops}, RHS evaluations {rhs_evals}, "
          f"achieved {rate / 1e9:.2f} Gop/s" + (f" (CPU clock {mhz / 1e3:.2f} GHz: "
                                                f"{rate / (mhz * 1e6):.2f} op/cycle)" if mhz else ""))
    print(f"  profile of the compiled path ({3 if args.quick else 40} calls, cProfile, by own time):")
    for line in profile:
        print("    " + line)
    print(json.dumps({
        "benchmark": "B1", "repetitions": {"compiled": args.repeats, "vm": max(3, args.repeats // 3),
                                           "scipy": max(3, args.repeats // 5)},
        "median_ms": {"compiled": round(ms_c, 3), "before": round(ms_b, 3), "compiled_cold_equilibrium":
                      round(ms_cold, 3), "vm": round(ms_v, 3), "scipy": round(ms_s, 3),
                      "scipy_on_compiled_rhs": round(ms_sc, 3), "linear_contact": round(m["ms_lin"], 3),
                      "profiles_paired_with_linear": round(m["ms_prof"], 3)},
        "ratios": {"before/compiled": round(ms_b / ms_c, 2), "before/compiled_cold_equilibrium":
                   round(ms_b2 / ms_cold, 2), "vm/compiled": round(ms_v / ms_c, 2),
                   "scipy/compiled": round(ms_s / ms_c, 2), "profiles/linear": round(m["ms_prof"] / m["ms_lin"], 2)},
        "max_dq_q0": {"compiled": res_c.max_dq_q0, "linear_contact": m["res_l"].max_dq_q0, "before": res_b.max_dq_q0, "vm": res_v.max_dq_q0,
                      "scipy": val_s},
        "agreement": {"before": abs(res_b.max_dq_q0 - res_c.max_dq_q0), "vm": abs(res_v.max_dq_q0 - res_c.max_dq_q0),
                      "scipy": abs(val_s - res_c.max_dq_q0)},
        "load_average_1min": round(os.getloadavg()[0], 2), "profile": profile,
        "states": 46, "rhs_n_instructions": rhs_ops, "rhs_evaluations": rhs_evals,
        "ops_per_simulation": ops, "achieved_gops": round(rate / 1e9, 3),
        "cpu_mhz": mhz, "simulated_s": float(res_c.t_s[-1]),
        "targets": {"compiled_ms": 3, "before/compiled": 2.8, "scipy/compiled": 20, "vm/compiled": 4,
                    "profiles/linear": 1.5},
        "meets": {"compiled_ms": ms_c <= 3, "before/compiled": ms_b / ms_c >= 2.8, "scipy/compiled": ms_s / ms_c >= 20,
                  "vm/compiled": ms_v / ms_c >= 4, "profiles/linear": m["ms_prof"] / m["ms_lin"] <= 1.5}
        if math.isfinite(ms_c) else {},
    }))


if __name__ == "__main__":
    main()
