"""What each command does and prints; ``cli`` only parses arguments and maps errors to exit codes."""

from __future__ import annotations

import csv
import io
import sys
from contextlib import nullcontext
from pathlib import Path

import numpy as np

from .cli import EXIT_FAILED, EXIT_OK, executor_for, print_json, progress_wanted
from .errors import UsageError
from .outputs.outdir import atomic_write_text, claimed, command_line

#: limits a value has whether it comes from a file or from the command line
SPEED_RANGE_KMH = (108.0, 600.0)
ANC_RANGE_MS2 = (0.0, 3.0)
CANT_RANGE_MM = (0.0, 250.0)
GUST_RANGE_MS = (0.0, 150.0)


def _within(name: str, value: float, bounds: tuple[float, float], unit: str) -> float:
    lo, hi = bounds
    if not lo <= value <= hi:
        word = "must not be negative" if value < 0 <= lo else f"must be within {lo:g}-{hi:g} {unit}"
        raise UsageError(f"{name} {word}, found {value:g}")
    return value


def operating_point(args, scenario):
    from crosswind.symbolic.parameters import MIN_SPEED_KMH, OperatingPoint

    if args.speed_kmh < 0:
        raise UsageError(f"--speed-kmh must not be negative, found {args.speed_kmh:g}")
    if args.speed_kmh < MIN_SPEED_KMH:
        raise UsageError(f"--speed-kmh {args.speed_kmh:g} is below the model's range (>= {MIN_SPEED_KMH:.0f} km/h)")
    _within("--speed-kmh", args.speed_kmh, SPEED_RANGE_KMH, "km/h")
    if not 0 <= args.wind_angle_deg <= 180:
        raise UsageError(f"--wind-angle-deg must be within 0-180, found {args.wind_angle_deg:g}")
    _within("--anc-ms2", args.anc_ms2, ANC_RANGE_MS2, "m/s²")
    cant_mm = scenario.env.default_cant_m * 1000.0 if getattr(args, "cant_mm", None) is None else args.cant_mm
    _within("--cant-mm", cant_mm, CANT_RANGE_MM, "mm")
    return OperatingPoint.from_kmh(args.speed_kmh, args.wind_angle_deg, args.anc_ms2, cant_mm / 1000.0)


# ---------------------------------------------------------------- simulate
def simulate(args) -> int:
    from crosswind.reports.figures import gust_response

    from .inputs import load_scenario

    scenario = load_scenario(args.vehicle, args.wind)
    op = operating_point(args, scenario)
    _within("--gust-peak-ms", args.gust_peak_ms, GUST_RANGE_MS, "m/s")
    with claimed(args.out, command_line()) if args.out else nullcontext():
        summary = _simulation(args, scenario, op, gust_response)
    _print_simulation(summary, args.json)
    return EXIT_OK if summary["status"] in ("ok", "no-equilibrium") else EXIT_FAILED


def _simulation(args, scenario, op, plot) -> dict:
    from .inputs import quasi_static_point

    limit = scenario.env.unloading_limit
    summary = {"speed_kmh": args.speed_kmh, "wind_angle_deg": args.wind_angle_deg, "anc_ms2": args.anc_ms2,
               "gust_peak_ms": args.gust_peak_ms, "mean_wind_ms": scenario.wind.mean_wind_ms(args.gust_peak_ms),
               "model": args.model, "limit": limit, "vehicle": scenario.vehicle.name,
               "provenance": scenario.provenance()}
    if args.model == "quasi-static":
        qs = quasi_static_point(scenario, op, args.gust_peak_ms)
        summary.update(max_dq_q0=qs.max_dq_q0, bogie=1 if qs.front >= qs.rear else 2, t_max_s=None,
                       status="ok", backend="python", vehicle_average_dq_q0=qs.vehicle)
    else:
        result = scenario.simulator(args.backend).simulate(op, args.gust_peak_ms)
        summary.update(result.summary())
        if args.out and result.status == "ok":
            summary["files"] = _write_time_series(result, args, limit, plot)
    return summary


def _write_time_series(result, args, limit, plot) -> dict:
    out = Path(args.out)
    buffer = io.StringIO(newline="")
    w = csv.writer(buffer)
    names = [f"Q_{i}{s}_n" for i in range(1, 5) for s in "ab"]
    w.writerow(["t_s", "wind_ms", "dq_q0_front", "dq_q0_rear", "dq_q0_front_raw", "dq_q0_rear_raw", *names])
    rows = np.vstack([result.t_s, result.wind_ms, result.dq_q0, result.dq_q0_raw, result.wheel_loads_n]).T
    w.writerows([[f"{v:.6g}" for v in row] for row in rows])
    csv_path = atomic_write_text(out / "time_series.csv", buffer.getvalue())
    title = (f"{args.speed_kmh:g} km/h, wind {args.wind_angle_deg:g}°, a_nc {args.anc_ms2:g} m/s², "
             f"gust {args.gust_peak_ms:g} m/s")
    png = plot(result.t_s, result.wind_ms, result.dq_q0, limit, out / "time_series.png", title, result.dq_q0_raw)
    return {"csv": str(csv_path), "png": str(png)}


def _print_simulation(s: dict, as_json: bool) -> None:
    if s["status"] == "no-equilibrium":
        line = "no equilibrium under the mean wind: the vehicle overturns (assessed as ΔQ/Q0 = 1.0)"
    elif s["status"] != "ok":
        line = f"simulation {s['status']}" + (f": {s['reason']}" if s.get("reason") else "")
        print(f"crosswind simulate: {line}", file=sys.stderr)
    else:
        bogie = {1: "front", 2: "rear"}.get(s["bogie"], "?")
        at = f" at t = {s['t_max_s']:.2f} s" if s.get("t_max_s") is not None else ""
        verdict = "above" if s["max_dq_q0"] > s["limit"] else "below"
        line = f"max ΔQ/Q0 = {s['max_dq_q0']:.4f} ({verdict} the limit {s['limit']:g}), {bogie} bogie{at}"
    print(f"crosswind simulate — {s['vehicle']}, {s['model']} model, backend {s['backend']}")
    print(f"  point: {s['speed_kmh']:g} km/h, wind angle {s['wind_angle_deg']:g}°, a_nc {s['anc_ms2']:g} m/s², "
          f"gust peak {s['gust_peak_ms']:g} m/s (mean wind {s['mean_wind_ms']:.2f} m/s)")
    print(f"  {line}")
    if s.get("vehicle_average_dq_q0") is not None:
        print(f"  vehicle average ΔQ/Q0 = {s['vehicle_average_dq_q0']:.4f}")
    for name, status in s["provenance"].items():
        print(f"  data: {name}: {status}")
    for kind, path in s.get("files", {}).items():
        print(f"  wrote {kind}: {path}")
    if as_json:
        print_json(s)


# ---------------------------------------------------------------- cwc
def cwc(args) -> int:
    from .execution.executors import executor_name
    from .inputs import DEFAULT_RUN, load_run
    from .runs.cwc import run_cwc

    run = load_run(args.run or DEFAULT_RUN)
    out = args.out or run.output_dir
    with claimed(out, command_line()), executor_for(args) as executor:
        result = run_cwc(run, out, args.points, executor, args.resume, progress=progress_wanted(args),
                         report=False if args.no_report else None)
        name = executor_name(executor)
    s = result.summary()
    print(f"crosswind cwc — run '{run.name}': {s['points']} points ({s['computed']} computed, "
          f"{s['points'] - s['computed']} resumed), {s['failed']} without a CWC, {s['simulations']} simulations, "
          f"{s['wall_s']:.1f} s on {name}")
    required = [p for p in result.points if p.mark.endswith("*")]
    passing = sum(p.margin_ms is not None and p.margin_ms >= 0 for p in required)
    below = sum(p.margin_ms is not None and p.margin_ms < 0 for p in required)
    print(f"  required points with CWC >= RCWC: {passing} of {len(required)} (a real vehicle complies where it is "
          f"at or above); below the RCWC: {below} (the interoperable reference vehicle's side)")
    for p in result.points:
        if p.status != "ok":
            print(f"  no CWC at a_nc {p.anc_ms2:g}, β_w {p.wind_angle_deg:g}°, {p.speed_kmh:g} km/h: {p.status}")
    print(f"  results: {s['results']}")
    for fig, path in s["figures"].items():
        print(f"  figure ({fig}): {path}")
    if s["report"]:
        print(f"  report: {s['report']}")
    elif s["tex"]:
        print(f"  report: no PDF ({s['report_reason']}); LaTeX source: {s['tex']}")
    print(f"  targets: {s['targets']}")
    if args.json:
        print_json(s)
    return EXIT_OK if s["failed"] == 0 else EXIT_FAILED


# ---------------------------------------------------------------- calibration
def screen(args) -> int:
    from .inputs import DEFAULT_CALIBRATION, load_calibration
    from .runs.screening import run_screening

    spec = load_calibration(args.calibration or DEFAULT_CALIBRATION)
    out = args.out / "screening"
    with claimed(out, command_line()), executor_for(args) as executor:
        run = run_screening(spec, out, executor, args.trajectories, args.seed, args.model, progress_wanted(args),
                            args.resume)
    s = run.summary()
    print(f"crosswind screen — {spec.name}: Morris, r = {s['trajectories']}, seed {s['seed']}, {args.model} model, "
          f"{s['simulations']} simulations ({s['no_equilibrium']} without equilibrium, valued 1.0), {s['wall_s']:.1f} s")
    for r in run.result.rows():
        mark = "retained" if r["name"] in run.retained else "fixed"
        print(f"  {r['rank']:2d} {r['name']:8s} mu* {r['mu_star']:.4g}  mu {r['mu']:+.4g}  sigma {r['sigma']:.4g}  {mark}")
    for kind, path in s["files"].items():
        print(f"  {kind}: {path}")
    if args.json:
        print_json(s)
    return EXIT_OK


def calibrate(args) -> int:
    from .inputs import DEFAULT_CALIBRATION, load_calibration
    from .runs.gradient import calibrate_gradient_command, method_of

    if method_of(args) == "gradient":  # issue 12: the gradient method lives in gradient_run
        return calibrate_gradient_command(args, load_calibration(args.calibration or DEFAULT_CALIBRATION))
    spec = load_calibration(args.calibration or DEFAULT_CALIBRATION)
    if args.stage == "1":
        return _calibrate_stage1(args, spec)
    if args.stage == "2":
        return _calibrate_stage2(args, spec)
    return _calibrate_all(args, spec)


def _calibrate_stage1(args, spec) -> int:
    from .runs.stage1 import run_stage1

    out = args.out / "stage1"
    screening = args.screening or args.out / "screening" / "retained.yaml"
    with claimed(out, command_line()), executor_for(args) as executor:
        run = run_stage1(spec, out, executor, screening, args.budget, args.batch, args.seed, args.resume,
                         progress=progress_wanted(args), report=not args.no_report)
    s = run.summary()
    print(f"crosswind calibrate --stage 1 — {spec.name}: {s['evaluations']} evaluations ({s['failed']} failed), "
          f"best J = {s['best_J']:.4g} (evaluation {s['best_index'] + 1}), {s['simulations']} simulations, "
          f"{s['wall_s']:.1f} s, main-process share {s['main_process_share']:.2f}")
    print("  y_k at the best point: " + " ".join("--" if y is None else f"{y:.3f}" for y in s["y"]))
    print_calibration_cwc(s["calibration_cwc"])
    for kind in ("log", "vehicle", "run"):
        print(f"  {kind}: {s[kind]}")
    print(f"  report: {s['report'] or 'no PDF (' + str(s['report_reason']) + ')'}")
    if args.json:
        print_json(s)
    return EXIT_OK


def _calibrate_stage2(args, spec) -> int:
    from .runs.stage2 import run_stage2

    out = args.out / "stage2"
    with claimed(out, command_line()), executor_for(args) as executor:
        run = run_stage2(spec, out, executor, args.out / "stage1", args.resume, progress_wanted(args),
                         args.iterations)
    s = run.summary()
    print(f"crosswind calibrate --stage 2 — {spec.name}: {s['evaluations']} evaluations, {s['iterations']} verify "
          f"iterations ({'converged' if s['converged'] else 'iteration budget used'}), best objective "
          f"{s['best_J']:.4g}, {s['simulations']} simulations, {s['wall_s']:.1f} s, main-process share "
          f"{s['main_process_share']:.2f}")
    _print_compliance(s)
    for kind in ("log", "vehicle", "run"):
        print(f"  {kind}: {s[kind]}")
    if args.json:
        print_json(s)
    return EXIT_OK if s["compliant"] and s["max_violation_ms"] <= 0 else EXIT_FAILED


def _print_compliance(s: dict) -> None:
    print_calibration_cwc(s["calibration_cwc"])
    if s["compliant"] and s["max_violation_ms"] <= 0:
        print("  compliant: every calibration CWC at or below its RCWC (simulated)")
    else:
        print(f"  NOT compliant within the budget: smallest simulated shortfall of y_k below 0.9 reached "
              f"{s['best_violation']:.4f}; worst calibration CWC above its RCWC by {s['max_violation_ms']:.3f} m/s; "
              "the compliant-most vehicle was written")


def _calibrate_all(args, spec) -> int:
    if args.screening is not None:
        raise UsageError("--screening names stage 1's input; --stage all runs its own screening into OUT/screening")
    from contextlib import ExitStack

    from .runs.pipeline import run_all

    with ExitStack() as held:
        # the pipeline's folder and each stage's: a single-stage run into one of them must wait too
        for folder in (args.out, *(args.out / name for name in ("screening", "stage1", "stage2", "validation"))):
            held.enter_context(claimed(folder, command_line()))
        executor = held.enter_context(executor_for(args))
        run = run_all(spec, args.out, executor, progress_wanted(args), not args.no_report, args.budget, args.batch,
                      args.seed, args.iterations)
    s = run.summary()
    print(f"crosswind calibrate --stage all — {spec.name}: {s['simulations']} simulations, {s['wall_s']:.1f} s")
    for name, st in s["stages"].items():
        print(f"  {name}: {st['wall_s']:.1f} s, {st['simulations']} simulations, main-process share "
              f"{st['main_process_share']:.2f}{' (complete results reused)' if st['skipped'] else ''}")
    _print_compliance(run.stage2.summary())
    for label, v in s["validation"].items():
        for c in v["per_condition"]:
            lo, hi = c["min_margin_ms"], c["max_margin_ms"]
            text = "--" if lo is None else f"{lo:+.2f} .. {hi:+.2f}"
            print(f"  validation {label}: a_nc {c['anc_ms2']:g} β_w {c['wind_angle_deg']:g}°: CWC − RCWC {text} m/s "
                  f"over {c['points']} points")
    print(f"  vehicle: {s['vehicle']}")
    print(f"  run: {s['run']}")
    print(f"  report: {s['report'] or 'no PDF (' + str(s['report_reason']) + '); LaTeX source: ' + str(s['tex'])}")
    if args.json:
        print_json(s)
    return EXIT_OK if s["compliant"] else EXIT_FAILED


def print_calibration_cwc(rows: list[dict]) -> None:
    for p in rows:
        margin = "--" if p["margin_ms"] is None else f"{p['margin_ms']:+.2f}"
        cwc = "--" if p["cwc_ms"] is None else format(p["cwc_ms"], ".2f")
        print(f"  CWC a_nc {p['anc_ms2']:g} β_w {p['wind_angle_deg']:g}° {p['speed_kmh']:g} km/h: {cwc} m/s vs "
              f"RCWC {p['rcwc_ms']:.2f} ({margin})", file=sys.stdout)
