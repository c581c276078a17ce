"""B7 — many histories: the batched compiled march against one call per history, on one core.

64 histories of 30 s each at 300 km/h, 90°, a_nc 0 (a turbulent-looking wind: the mean of the B1 gust's
start plus a random walk, one seed per history), all from the equilibrium under the mean wind:

  batched: ``Simulator.assess_batch`` — one call of the structure-of-arrays march for all 64, then
           the assessment (ΔQ/Q0, filter, maximum) of all 64 at once
  single:  per history ``Simulator.integrate`` (the product's one-history march) and the same assessment

Reports simulated seconds per wall second of each, their ratio, and the agreement of max ΔQ/Q0.
Prints a table, then one JSON line (the last line).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np
from crosswind.scenarios.inputs import load_scenario
from crosswind.scenarios.inputs.scenario import DATA
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.assessment import governing, lowpass, unloading
from crosswind.symbolic.ensemble import LANES, lane_march

MEAN_WIND_MS = 25.0


def histories(k: int, n_samples: int, seed: int = 18) -> np.ndarray:
    """(k, n_samples) winds: the mean plus a bounded random walk (0.05 m/s per sample, within ±6 m/s)."""
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.normal(0.0, 0.05, (k, n_samples)), axis=1)
    walk -= walk[:, :1]
    return MEAN_WIND_MS + 6.0 * np.tanh(walk / 6.0)


def single(sim, p, x0, wheel0, wind) -> np.ndarray:
    h = sim.model.structure.macro_dt_s
    out = []
    for w in wind:
        wheel, _ = sim.integrate(p, x0, w, wheel0)
        filtered = lowpass(unloading(wheel, sim.q0_n), 1.0 / h, sim.env.filter_hz, sim.env.filter_order)
        out.append(governing(filtered, np.arange(filtered.shape[1]) * h)[0])
    return np.array(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--histories", type=int, default=64)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="4 histories of 5 s, once (the suite's smoke run; times not meaningful)")
    args = ap.parse_args()
    if args.quick:
        args.histories, args.seconds, args.repeats = 4, 5.0, 1
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as the issue asks
    except (AttributeError, OSError):
        pass
    # the lanes march the linearised contact (a profile pair's interpolant calls have no lane form: its
    # histories march one by one, which is what this benchmark's single path times)
    scenario = load_scenario(DATA / "vehicles" / "hs-baseline-linear.yaml")
    sim = scenario.simulator("compiled")
    op = OperatingPoint.from_kmh(300, 90)
    p = sim.parameters(op)
    eq = sim.equilibrium(op, MEAN_WIND_MS)
    h = sim.model.structure.macro_dt_s
    n = int(round(args.seconds / h))
    wind = histories(args.histories, n + 1)
    lane_march(sim.model)  # build or load the library outside the timing
    sim.assess_batch(op, wind[:1], eq.state)

    t_batch, t_single, batched, singles = [], [], None, None
    for _ in range(args.repeats):  # alternately, so a busy machine slows both alike
        t0 = time.perf_counter()
        batched = sim.assess_batch(op, wind, eq.state)
        t_batch.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        singles = single(sim, p, eq.state, eq.wheel_loads_n, wind)
        t_single.append(time.perf_counter() - t0)
    wall_b, wall_s = statistics.median(t_batch), statistics.median(t_single)
    simulated = args.histories * n * h
    rate_b, rate_s = simulated / wall_b, simulated / wall_s
    agreement = float(np.max(np.abs(batched.max_dq_q0 - singles)))
    print(f"B7 — {args.histories} histories of {args.seconds:g} s at 300 km/h, 90°, a_nc 0, one core "
          f"(lanes of {LANES}, {sim.model.structure.integration.describe()})")
    print(f"  batched  {wall_b:7.3f} s   {rate_b:8.0f} simulated s per wall s")
    print(f"  single   {wall_s:7.3f} s   {rate_s:8.0f} simulated s per wall s   batched/single {rate_b / rate_s:5.2f}")
    print(f"  max |Δ max ΔQ/Q0| batched vs single {agreement:.2e}; all finite: {bool(batched.march.finite.all())}")
    print(json.dumps({"benchmark": "B7", "histories": args.histories, "seconds_per_history": args.seconds,
                      "repetitions": args.repeats, "lanes": LANES,
                      "wall_s_median": {"batched": round(wall_b, 4), "single": round(wall_s, 4)},
                      "simulated_s_per_wall_s": {"batched": round(rate_b, 1), "single": round(rate_s, 1)},
                      "ratios": {"batched/single": round(rate_b / rate_s, 2)},
                      "agreement_max_dq_q0": agreement, "load_average_1min": round(os.getloadavg()[0], 2),
                      "targets": {"batched/single": 3}, "meets": {"batched/single": rate_b / rate_s >= 3}}))


if __name__ == "__main__":
    main()
