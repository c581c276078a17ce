"""B2 — the whole CWC table (77 points) of the baseline, default tolerance, both cores.

Prints a short table, then one JSON line (the last line). The wall time
includes starting the worker processes (each loads the cached library).
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from crosswind.scenarios.execution.executors import LocalExecutor
from crosswind.scenarios.inputs import DEFAULT_RUN, load_run
from crosswind.scenarios.runs.cwc import run_cwc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    run = load_run(DEFAULT_RUN)
    walls, result = [], None
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            executor = LocalExecutor(args.workers)
            try:
                result = run_cwc(run, Path(tmp), executor=executor, report=False)
            finally:
                executor.close()
            walls.append(time.perf_counter() - t0)
    sims = [p.simulations for p in result.points]
    wall = statistics.median(walls)
    print(f"B2 — {len(sims)} points, {args.workers} workers, tolerance {run.tolerance_ms:g} m/s")
    print(f"  wall {wall:.2f} s (median of {args.repeats}: {', '.join(f'{w:.2f}' for w in walls)})")
    print(f"  simulations {sum(sims)}: {statistics.mean(sims):.2f} per point (max {max(sims)}), "
          f"{wall / len(sims) * 1e3:.0f} ms per point")
    print(json.dumps({"benchmark": "B2", "points": len(sims), "workers": args.workers, "repetitions": args.repeats,
                      "wall_s_median": round(wall, 3), "wall_s": [round(w, 3) for w in walls],
                      "simulations": sum(sims), "simulations_per_point_mean": round(statistics.mean(sims), 3),
                      "simulations_per_point_max": max(sims), "ms_per_point": round(wall / len(sims) * 1e3, 1),
                      "failed": sum(p.status != "ok" for p in result.points),
                      "targets": {"simulations_per_point_mean": 5, "wall_s": 20},
                      "meets": {"simulations_per_point_mean": statistics.mean(sims) <= 5, "wall_s": wall <= 20}}))


if __name__ == "__main__":
    main()
