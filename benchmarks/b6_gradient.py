"""B6 — the two-stage pipeline against the gradient method, side by side in one run (issue 12).

From the nominal vehicle of the default scenario, on the same machine, one
after the other, each with a fresh pool of ``--workers`` processes (start-up
included in its wall time):

* ``pipeline``    — `calibrate --stage all`: screening, stage 1, stage 2 (its validation stage is timed apart);
* ``gradient``    — `calibrate --method gradient`: SLSQP with exact adjoint Jacobians;
* ``gradient-fd`` — the same with forward-difference Jacobians (one batch of d × 16 simulations per Jacobian),
  so the value of exact derivatives is measured, not assumed.

Per line: wall time, response simulations (the method's own, plus the CWC
check at the 16 points), sensitivity simulations (a simulation with an
adjoint sweep, counted apart), the final J = Σ (y_k − 0.9)² of the simulated
responses of the final vehicle (one formula for all lines), the 16
calibration margins CWC − RCWC and the validation margins at the other 61
points (the CWC tables cost is not part of any method's time).

Timings are noisy on a shared machine: compare the ratios of one run.
Prints a table, then one JSON line (the last line).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from crosswind.optimise.evaluation import Evaluator
from crosswind.optimise.gradient import objective
from crosswind.scenarios.execution.executors import LocalExecutor
from crosswind.scenarios.inputs import load_calibration, load_vehicle
from crosswind.scenarios.runs.gradient import run_gradient
from crosswind.scenarios.runs.pipeline import run_all
from crosswind.scenarios.runs.validation import validation_table


def _pipeline(spec, out: Path, workers: int) -> dict:
    executor = LocalExecutor(workers)
    t0 = time.perf_counter()
    try:
        run = run_all(spec, out, executor, report=False)
    finally:
        executor.close()
    s = run.summary()
    method = {k: v for k, v in s["stages"].items() if k != "validation"}
    return {"line": "pipeline", "vehicle": s["vehicle"],
            "wall_s": sum(v["wall_s"] for v in method.values()), "total_wall_s": time.perf_counter() - t0,
            "simulations": sum(v["simulations"] for v in method.values()), "sensitivity_simulations": 0,
            "stages": s["stages"], "margins": [r["margin_ms"] for r in s["calibration_cwc"]]}


def _gradient(spec, out: Path, workers: int, jacobian: str, variables: str) -> dict:
    executor = LocalExecutor(workers)
    t0 = time.perf_counter()
    try:
        run = run_gradient(spec, out, executor, variables, out.parent / "all" / "screening" / "retained.yaml",
                           jacobian, report=False)
    finally:
        executor.close()
    s = run.summary()
    return {"line": "gradient" if jacobian == "exact" else "gradient-fd", "vehicle": s["vehicle"],
            "wall_s": time.perf_counter() - t0, "simulations": s["simulations"],
            "sensitivity_simulations": s["sensitivity_simulations"], "iterations": s["iterations"],
            "margins": [r["margin_ms"] for r in s["calibration_cwc"]]}


def _judge(spec, lines: list[dict], out: Path, workers: int) -> None:
    """Simulated J of each final vehicle and its validation margins (the same code for every line)."""
    executor = LocalExecutor(workers)
    try:
        sc = spec.scenario
        evaluator = Evaluator(spec.space, sc.env, sc.wind, spec.calibration_points, executor, sc.settings)
        vehicles = [load_vehicle(line["vehicle"]) for line in lines]
        for i, ev in evaluator.evaluate_vehicles(vehicles):
            lines[i]["J"] = objective(ev.y, sc.env.unloading_limit)
            lines[i]["y"] = [float(v) for v in ev.y]
        for line, vehicle in zip(lines, vehicles):
            table = validation_table(spec, line["line"], vehicle, out / f"validation-{line['line']}", executor)
            line["validation_margins"] = table.margins(calibration=False)
    finally:
        executor.close()


def _print(lines: list[dict]) -> None:
    print(f"{'line':12s} {'wall s':>7s} {'sims':>6s} {'sens.':>6s} {'J':>10s} {'calibration CWC-RCWC':>22s} "
          f"{'validation CWC-RCWC (61)':>26s}")
    for r in lines:
        m, v = r["margins"], r["validation_margins"]
        print(f"{r['line']:12s} {r['wall_s']:7.1f} {r['simulations']:6d} {r['sensitivity_simulations']:6d} "
              f"{r['J']:10.3e} {min(m):+9.3f} .. {max(m):+7.3f}  {min(v):+9.3f} .. {max(v):+7.3f} ({len(v)})")
    for r in lines:
        print(f"  {r['line']} margins: " + " ".join(f"{x:+.2f}" for x in r["margins"]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--variables", choices=("retained", "all"), default="all",
                    help="the gradient lines' variables (retained: the pipeline's screening; default all 24)")
    args = ap.parse_args()
    spec = load_calibration()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        lines = [_pipeline(spec, out / "all", args.workers)]
        for jacobian in ("exact", "fd"):
            lines.append(_gradient(spec, out / f"gradient-{jacobian}", args.workers, jacobian, args.variables))
        _judge(spec, lines, out, args.workers)
    print(f"B6 — pipeline vs gradient calibration, {args.workers} workers, gradient variables {args.variables} "
          "(shared machine: timings noisy, compare ratios)")
    _print(lines)
    base = lines[0]["wall_s"]
    print(f"  wall-time ratios: pipeline/gradient {base / lines[1]['wall_s']:.1f}, "
          f"gradient-fd/gradient {lines[2]['wall_s'] / lines[1]['wall_s']:.2f}")
    keep = ("line", "wall_s", "simulations", "sensitivity_simulations", "J", "margins", "validation_margins",
            "iterations")
    print(json.dumps({"benchmark": "B6", "workers": args.workers, "variables": args.variables,
                      "lines": [{k: (float(f"{v:.4g}") if k == "J" else round(v, 4) if isinstance(v, float) else
                                     [round(x, 4) for x in v] if isinstance(v, list) else v)
                                 for k, v in r.items() if k in keep} for r in lines],
                      "ratios": {"pipeline_over_gradient_wall": base / lines[1]["wall_s"],
                                 "fd_over_exact_wall": lines[2]["wall_s"] / lines[1]["wall_s"]},
                      "within_band": {r["line"]: bool(np.all([-0.25 <= m <= 0.0 for m in r["margins"]]))
                                      for r in lines}}))


if __name__ == "__main__":
    main()
