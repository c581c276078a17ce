"""B3 — calibration on the default scenario, both cores: screening (r = 10) and stage 1
(fixed budget). Stage 2 is not implemented yet.

Reports wall time and simulations per stage and, for the stage-1 vehicle, the
CWC − RCWC at the calibration points (goal: within [RCWC − 1, RCWC]).
Prints a short table, then one JSON line (the last line).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from crosswind.scenarios.calibrate_run import run_stage1
from crosswind.scenarios.calibration import load_calibration
from crosswind.scenarios.executors import LocalExecutor
from crosswind.scenarios.screening_run import run_screening


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trajectories", type=int, default=10)
    ap.add_argument("--budget", type=int, default=150)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    spec = load_calibration()
    executor = LocalExecutor(args.workers)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp)
            t0 = time.perf_counter()
            screen = run_screening(spec, out / "screening", executor, args.trajectories)
            t_screen = time.perf_counter() - t0
            t0 = time.perf_counter()
            stage1 = run_stage1(spec, out / "stage1", executor, out / "screening" / "retained.yaml", args.budget,
                                report=False)
            t_stage1 = time.perf_counter() - t0
    finally:
        executor.close()
    margins = [p.margin_ms for p in stage1.cwc if p.margin_ms is not None]
    inside = all(-1.0 <= m <= 0.0 for m in margins) and len(margins) == len(stage1.cwc)
    s = stage1.summary()
    print(f"B3 — calibration, {args.workers} workers")
    print(f"  screening  r = {args.trajectories}: {t_screen:7.1f} s, {screen.simulations} simulations")
    print(f"  stage 1    budget {args.budget}: {t_stage1:7.1f} s, {stage1.simulations} simulations "
          f"(incl. the CWC check), best J {s['best_J']:.4g}")
    print(f"  stage-1 CWC - RCWC at the calibration points: {min(margins):+.2f} .. {max(margins):+.2f} m/s, "
          f"max |CWC - RCWC| {max(abs(m) for m in margins):.2f} m/s, all within [RCWC - 1, RCWC]: {inside}")
    print(json.dumps({"benchmark": "B3", "workers": args.workers,
                      "screening": {"trajectories": args.trajectories, "wall_s": round(t_screen, 2),
                                    "simulations": screen.simulations, "ranking": screen.result.ranking()},
                      "stage1": {"budget": args.budget, "wall_s": round(t_stage1, 2), "simulations": stage1.simulations,
                                 "evaluations": s["evaluations"], "failed": s["failed"], "best_J": s["best_J"]},
                      "stage2": None,
                      "total_wall_s": round(t_screen + t_stage1, 2),
                      "max_abs_cwc_minus_rcwc_ms": round(max(abs(m) for m in margins), 3),
                      "cwc_minus_rcwc_ms": [round(m, 3) for m in margins],
                      "within_band": inside,
                      "targets": {"total_wall_s": 600, "band_ms": [-1.0, 0.0]}}))


if __name__ == "__main__":
    main()
