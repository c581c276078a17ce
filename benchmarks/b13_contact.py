"""B13 — what the S1002 / 60E1 profile pair changes: the 77-point table against the linearised contact, and why.

1. The whole CWC table of the baseline (its profile pair, the default) and of its twin hs-baseline-linear
   (the linearised contact), as ``crosswind cwc`` makes them: every point's CWC side by side, the change per
   track case and speed, and the time per simulation of each.
2. Why, at three points (300 km/h at 90° and 40° on straight track, and 300 km/h at 90° with a_nc 1 m/s²):
   the CWC with each part of the profile geometry switched off in turn (its tables set to the linearised
   contact's values at y = 0: no contact-point shift, no imposed roll and rise, the centre angle and radius
   everywhere), each a model of its own.

Prints tables, then one JSON line (the last line).  ``--quick``: two points, one switch.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from crosswind.scenarios.execution.executors import close, make_executor
from crosswind.scenarios.inputs import DEFAULT_RUN, load_run
from crosswind.scenarios.inputs.scenario import DATA, load_scenario, load_vehicle
from crosswind.scenarios.runs.cwc import run_cwc
from crosswind.symbolic import OperatingPoint, Simulator
from crosswind.symbolic.contact_tables import TABLES
from crosswind.symbolic.cwc import critical_gust
from crosswind.symbolic.model import get_model

LINEAR = DATA / "vehicles" / "hs-baseline-linear.yaml"
#: each switch sets these tables to zero change (the angles to the centre angle)
SWITCHES = {"contact-point shift": ("arm_a", "arm_b"), "imposed roll and rise": ("roll", "rise"),
            "radius change": ("radius_a", "radius_b"), "angle change": ("angle_a", "angle_b")}
WHY_POINTS = ((300, 90.0, 0.0), (300, 40.0, 0.0), (300, 90.0, 1.0))


def table(run, vehicle_file: Path | None, points: str, workers: int):
    if vehicle_file is not None:
        run = dataclasses.replace(run, vehicle=vehicle_file)
    with tempfile.TemporaryDirectory() as tmp:
        executor = make_executor(workers)
        try:
            return run_cwc(run, Path(tmp), points, executor=executor, report=False)
        finally:
            close(executor)


def switched_off(sim: Simulator, names: tuple[str, ...]) -> Simulator:
    """The same vehicle with the tables ``names`` held at their centre values."""
    tables = sim.model.structure.contact
    rows = [tuple(np.full(len(tables.y_m), tables.angle_at_centre_rad if n.startswith("angle") else 0.0))
            if n in names else tables.values[i] for i, n in enumerate(TABLES)]
    tag = "x".join(n.replace("_", "") for n in names)  # a valid CasADi function name
    changed = dataclasses.replace(tables, values=tuple(rows), digest=f"{tables.digest[:8]}x{tag}")
    structure = dataclasses.replace(sim.model.structure, contact=changed)
    return Simulator(sim.vehicle, sim.env, sim.wind, sim.settings, model=get_model(structure))


def cwc_ms(sim: Simulator, op: OperatingPoint, guess_ms: float) -> float:
    def response(u):
        r = sim.simulate(op, u)
        return r.max_dq_q0, r.bogie

    with sim.warm_starts():
        return critical_gust(response, sim.env.unloading_limit, guess_ms, 0.01).cwc_ms


def why(run, points, switches) -> dict:
    """CWC [m/s] per point: linearised, profiles, and profiles with each switch off."""
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients)
    profiles = scenario.simulator()
    linear = dataclasses.replace(scenario, vehicle=load_vehicle(LINEAR)).simulator()
    variants = {"linearised contact": linear, "profile pair": profiles}
    variants |= {f"without {k}": switched_off(profiles, SWITCHES[k]) for k in switches}
    out = {}
    for kmh, angle, anc in points:
        op = OperatingPoint.from_kmh(kmh, angle, anc, scenario.env.default_cant_m)
        out[f"{kmh} km/h, {angle:g} deg, a_nc {anc:g}"] = {k: round(cwc_ms(s, op, 30.0), 3) for k, s in variants.items()}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="two points of the table and one switch at one point")
    args = ap.parse_args()
    run = load_run(DEFAULT_RUN)
    points = "calibration" if args.quick else "all"
    t0 = time.perf_counter()
    prof, lin = (table(run, f, points, args.workers) for f in (None, LINEAR))
    pairs = [(a, b) for a, b in zip(lin.points, prof.points) if a.cwc_ms is not None and b.cwc_ms is not None]
    if args.quick:
        pairs = pairs[:2]
    delta = np.array([b.cwc_ms - a.cwc_ms for a, b in pairs])
    print(f"B13 — the baseline's CWCs with the S1002 / 60E1 profile pair against the linearised contact "
          f"({len(pairs)} points)")
    print("   a_nc  angle  km/h   linear  profiles   change [m/s]")
    for a, b in pairs:
        print(f"  {a.anc_ms2:5.1f}  {a.wind_angle_deg:5.0f}  {a.speed_kmh:4.0f}  {a.cwc_ms:7.3f}  {b.cwc_ms:8.3f}"
              f"   {b.cwc_ms - a.cwc_ms:+7.3f}")
    print(f"  change: min {delta.min():+.3f}, max {delta.max():+.3f}, mean {delta.mean():+.3f} m/s")
    per_sim = {k: r.wall_s / max(1, r.simulations) * 1e3 for k, r in (("profiles", prof), ("linear", lin))}
    print(f"  time per simulation (wall / simulations, {args.workers} workers): profiles {per_sim['profiles']:.2f} ms, "
          f"linear {per_sim['linear']:.2f} ms")
    switches = list(SWITCHES)[:1] if args.quick else list(SWITCHES)
    reasons = why(run, WHY_POINTS[:1] if args.quick else WHY_POINTS, switches)
    print("  why (CWC [m/s] with one part of the profile geometry switched off):")
    for point, values in reasons.items():
        print(f"    {point}: " + ", ".join(f"{k} {v:.3f}" for k, v in values.items()))
    print(json.dumps({"benchmark": "B13", "points": len(pairs), "wall_s": round(time.perf_counter() - t0, 1),
                      "change_ms": {"min": round(float(delta.min()), 3), "max": round(float(delta.max()), 3),
                                    "mean": round(float(delta.mean()), 3)},
                      "ms_per_simulation": {k: round(v, 3) for k, v in per_sim.items()}, "why": reasons}))


if __name__ == "__main__":
    main()
