"""B1 — one gust simulation, full assessment, three variants side by side (performance.md).

compiled: the generated C library (the product's path)
vm:       the same CasADi Functions on CasADi's virtual machine
scipy:    solve_ivp BDF (rtol 1e-6, scaled atol) on the CasADi right-hand side and Jacobian,
          evaluated as a user without this project would (CasADi Functions, no codegen)

Prints a table, then one JSON line (the last line) with medians and ratios.
"""

from __future__ import annotations

import argparse
import json
import math

from crosswind.scenarios.inputs import load_scenario
from crosswind.symbolic import OperatingPoint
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=15, help="repetitions of the compiled variant (vm: /3, scipy: /5)")
    args = ap.parse_args()
    scenario = load_scenario()
    op = OperatingPoint.from_kmh(300, 90)
    compiled = scenario.simulator("compiled")
    vm = scenario.simulator("vm")
    compiled.simulate(op, TARGET_GUST_MS)  # warm-up (library load)
    vm.simulate(op, TARGET_GUST_MS)

    ms_c, res_c = median_ms(lambda: compiled.simulate(op, TARGET_GUST_MS), args.repeats)
    ms_v, res_v = median_ms(lambda: vm.simulate(op, TARGET_GUST_MS), max(3, args.repeats // 3))
    # what a user would write without this project: solve_ivp on CasADi Functions (VM)
    ms_s, (val_s, rhs_calls_s) = median_ms(lambda: reference_max_unloading(vm, op, TARGET_GUST_MS),
                                       max(3, args.repeats // 5))
    # context only: the same BDF driving the compiled functions
    ms_sc, _ = median_ms(lambda: reference_max_unloading(compiled, op, TARGET_GUST_MS), 3)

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
    print(f"  compiled  {ms_c:8.2f} ms   max ΔQ/Q0 {res_c.max_dq_q0:.6f}")
    print(f"  vm        {ms_v:8.2f} ms   max ΔQ/Q0 {res_v.max_dq_q0:.6f}   vm/compiled    {ms_v / ms_c:6.1f}")
    print(f"  scipy BDF {ms_s:8.2f} ms   max ΔQ/Q0 {val_s:.6f}   scipy/compiled {ms_s / ms_c:6.1f}"
          f"   ({rhs_calls_s} RHS calls)")
    print(f"  (context: the same BDF on the compiled RHS: {ms_sc:.2f} ms, {ms_sc / ms_c:.1f}x compiled RK4)")
    print(f"  states {2 * 23}, RHS operations {rhs_ops}, RHS evaluations {rhs_evals}, "
          f"achieved {rate / 1e9:.2f} Gop/s" + (f" (CPU clock {mhz / 1e3:.2f} GHz: "
                                                f"{rate / (mhz * 1e6):.2f} op/cycle)" if mhz else ""))
    print(json.dumps({
        "benchmark": "B1", "repetitions": {"compiled": args.repeats, "vm": max(3, args.repeats // 3),
                                           "scipy": max(3, args.repeats // 5)},
        "median_ms": {"compiled": round(ms_c, 3), "vm": round(ms_v, 3), "scipy": round(ms_s, 3),
                      "scipy_on_compiled_rhs": round(ms_sc, 3)},
        "ratios": {"vm/compiled": round(ms_v / ms_c, 2), "scipy/compiled": round(ms_s / ms_c, 2)},
        "max_dq_q0": {"compiled": res_c.max_dq_q0, "vm": res_v.max_dq_q0, "scipy": val_s},
        "agreement": {"vm": abs(res_v.max_dq_q0 - res_c.max_dq_q0), "scipy": abs(val_s - res_c.max_dq_q0)},
        "states": 46, "rhs_n_instructions": rhs_ops, "rhs_evaluations": rhs_evals,
        "ops_per_simulation": ops, "achieved_gops": round(rate / 1e9, 3),
        "cpu_mhz": mhz, "simulated_s": float(res_c.t_s[-1]),
        "targets": {"compiled_ms": 30, "scipy/compiled": 20, "vm/compiled": 4},
        "meets": {"compiled_ms": ms_c <= 30, "scipy/compiled": ms_s / ms_c >= 20,
                  "vm/compiled": ms_v / ms_c >= 4} if math.isfinite(ms_c) else {},
    }))


if __name__ == "__main__":
    main()
