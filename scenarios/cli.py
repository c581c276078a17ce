"""The ``crosswind`` command line: a thin layer over crosswind.scenarios.api.

Exit codes: 0 done; 1 the computation failed; 2 bad arguments or bad input
file (one line on stderr saying what and where).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

PROVENANCE_NOTE = ("Data marked illustrative, assumed or reconstructed (the default coefficients, the "
                   "reconstructed gust) are not values checked against EN 14067-6 or the TSI.")


class UsageError(Exception):
    pass


def at_least(minimum: int):
    """argparse type: a whole number >= minimum."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, found {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected at least {minimum}, found {value}")
        return value

    return parse


def finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, found {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, found {text!r}")
    return value


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one clear line and exit status 2
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def executor_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=at_least(1), default=None, help="local worker processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler at ADDRESS instead")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="crosswind", description=(
        "Railway crosswind safety workbench: wheel unloading of a vehicle running through the "
        "standard gust, characteristic wind curves (CWCs) and the interoperable reference vehicle. "
        + PROVENANCE_NOTE))
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sim = sub.add_parser("simulate", help="one operating point, one gust: max windward unloading",
                         description=("Simulate the vehicle through the gust at one operating point and assess "
                                      "the windward wheel unloading ΔQ/Q0 per bogie (2 Hz filtered maximum). "
                                      "Without a vehicle file the embedded baseline 'hs-baseline' is used. "
                                      + PROVENANCE_NOTE))
    sim.add_argument("vehicle", nargs="?", help="vehicle YAML (default: embedded hs-baseline)")
    sim.add_argument("--wind", help="wind-model YAML (default: embedded en14067-6-reconstructed)")
    sim.add_argument("--speed-kmh", type=finite_float, required=True, help="train speed [km/h], >= 108")
    sim.add_argument("--wind-angle-deg", type=finite_float, required=True,
                     help="angle between wind and track [deg], 0-180 (90 = perpendicular)")
    sim.add_argument("--anc", type=finite_float, default=0.0,
                     help="uncompensated lateral acceleration [m/s²] (0 = straight track; default 0)")
    sim.add_argument("--cant-mm", type=finite_float, default=None, help="cant in curves [mm] (default: wind file's)")
    sim.add_argument("--gust-ms", type=finite_float, required=True, help="gust peak wind speed û [m/s]")
    sim.add_argument("--model", choices=("mbd", "quasi-static"), default="mbd",
                     help="mbd: compiled 23-DOF multibody model (default); quasi-static: three-mass roll balance")
    sim.add_argument("--backend", choices=("compiled", "vm"), default="compiled",
                     help="compiled C (default) or CasADi's virtual machine")
    sim.add_argument("--out", type=Path, help="directory for the time series (CSV) and plot (PNG)")
    sim.add_argument("--json", action="store_true", help="last stdout line: one JSON object with the result")
    sim.set_defaults(func=cmd_simulate)

    cwc = sub.add_parser("cwc", help="characteristic wind curves over the operating-point table, with a PDF report",
                         description=("Compute the CWC (critical gust peak at which the windward bogie reaches the "
                                      "unloading limit) at every point of the run's grid, compare with the target "
                                      "set, and write cwc.csv, figures and a LaTeX/PDF report. Points are written "
                                      "as they finish; --resume continues a killed run. The default run uses the "
                                      "embedded baseline against the illustrative target set tsi-hs-illustrative "
                                      "(NOT the TSI values). " + PROVENANCE_NOTE))
    cwc.add_argument("run", nargs="?", help="run YAML (default: embedded cwc-baseline)")
    cwc.add_argument("--out", type=Path, help="output directory (default: the run file's outputs.directory)")
    cwc.add_argument("--points", choices=("all", "calibration", "required"), default="all",
                     help="all 77 points, the 16 calibration points (C) or the required ones (*)")
    executor_args(cwc)
    cwc.add_argument("--resume", action="store_true", help="keep the points already in the results file")
    cwc.add_argument("--no-report", action="store_true", help="skip the LaTeX/PDF report")
    cwc.add_argument("--json", action="store_true", help="last stdout line: one JSON summary; no progress bar")
    cwc.set_defaults(func=cmd_cwc)

    def calibration_args(p):
        p.add_argument("calibration", nargs="?", help="calibration YAML (default: embedded interoperable.yaml)")
        p.add_argument("--out", type=Path, default=Path("out/calibration"),
                       help="output directory (default: out/calibration)")
        executor_args(p)
        p.add_argument("--seed", type=int, default=None, help="random seed (default: the calibration file's)")
        p.add_argument("--json", action="store_true", help="last stdout line: one JSON summary; no progress bar")

    scr = sub.add_parser("screen", help="Morris screening of the candidate calibration variables",
                         description=("Morris one-at-a-time screening (SALib) of the calibration file's candidate "
                                      "variables on its representative condition, driven by the target gust. Ranks "
                                      "mu*, mu, sigma and writes the retained set for stage 1. " + PROVENANCE_NOTE))
    calibration_args(scr)
    scr.add_argument("--trajectories", type=at_least(2), default=None, help="Morris trajectories r (default: the file's)")
    scr.add_argument("--model", choices=("mbd", "quasi-static"), default="mbd",
                     help="model screened (default: mbd; quasi-static for an instant check)")
    scr.set_defaults(func=cmd_screen)

    cal = sub.add_parser("calibrate", help="calibrate the interoperable vehicle (stage 1: Bayesian optimisation)",
                         description=("Stage 1: Bayesian optimisation (GPy) of the retained variables so that max "
                                      "ΔQ/Q0 at the 16 calibration points, driven by their target gusts, sits at the "
                                      "limit or just above it. Every evaluation is appended to evaluations.jsonl; "
                                      "--resume continues a killed run. Writes the best vehicle as a complete YAML "
                                      "file and a run file for 'crosswind cwc'. " + PROVENANCE_NOTE))
    calibration_args(cal)
    cal.add_argument("--stage", type=int, choices=(1,), required=True, help="calibration stage (1)")
    cal.add_argument("--budget", type=at_least(2), default=None, help="objective evaluations (default: the file's, 150)")
    cal.add_argument("--batch", type=int, choices=(1, 2), default=None, help="points per BO step (default: the file's)")
    cal.add_argument("--resume", action="store_true", help="continue from the evaluation log")
    cal.add_argument("--screening", type=Path, default=None,
                     help="retained.yaml of the screening (default: OUT/screening/retained.yaml)")
    cal.add_argument("--no-report", action="store_true", help="skip the LaTeX/PDF report")
    cal.set_defaults(func=cmd_calibrate)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"crosswind {version('crosswind')}"
    except PackageNotFoundError:
        return "crosswind (not installed)"


# ---------------------------------------------------------------- simulate
def _operating_point(args, scenario):
    from crosswind.symbolic.parameters import OperatingPoint
    from crosswind.symbolic.simulate import MIN_SPEED_MS

    if args.speed_kmh < 0:
        raise UsageError(f"--speed-kmh must not be negative, found {args.speed_kmh:g}")
    if args.speed_kmh < MIN_SPEED_MS * 3.6:
        raise UsageError(f"--speed-kmh {args.speed_kmh:g} is below the model's range (>= {MIN_SPEED_MS * 3.6:.0f} km/h)")
    if not 0 <= args.wind_angle_deg <= 180:
        raise UsageError(f"--wind-angle-deg must be within 0-180, found {args.wind_angle_deg:g}")
    if args.gust_ms < 0:
        raise UsageError(f"--gust-ms must not be negative, found {args.gust_ms:g}")
    cant = scenario.env.default_cant_m if args.cant_mm is None else args.cant_mm / 1000.0
    if cant < 0:
        raise UsageError(f"--cant-mm must not be negative, found {args.cant_mm:g}")
    return OperatingPoint.from_kmh(args.speed_kmh, args.wind_angle_deg, args.anc, cant)


def cmd_simulate(args) -> int:
    from crosswind.reports.figures import gust_response

    from .api import load_scenario, quasi_static_point

    scenario = load_scenario(args.vehicle, args.wind)
    op = _operating_point(args, scenario)
    limit = scenario.env.unloading_limit
    summary = {"speed_kmh": args.speed_kmh, "wind_angle_deg": args.wind_angle_deg, "anc": args.anc,
               "gust_peak_ms": args.gust_ms, "mean_wind_ms": scenario.wind.mean_wind_ms(args.gust_ms),
               "model": args.model, "limit": limit, "vehicle": scenario.vehicle.name,
               "provenance": scenario.provenance()}
    if args.model == "quasi-static":
        qs = quasi_static_point(scenario, op, args.gust_ms)
        summary.update(max_dq_q0=qs.max_dq_q0, bogie=1 if qs.front >= qs.rear else 2, t_max_s=None,
                       status="ok", backend="python", vehicle_average_dq_q0=qs.vehicle)
    else:
        sim = scenario.simulator(args.backend)
        result = sim.simulate(op, args.gust_ms)
        summary.update(result.summary())
        summary["gust_peak_ms"] = args.gust_ms
        if args.out and result.status == "ok":
            summary["files"] = _write_time_series(result, args, limit, gust_response)
    _print_summary(summary, args.json)
    return EXIT_OK if summary["status"] in ("ok", "no-equilibrium") else EXIT_FAILED


def cmd_cwc(args) -> int:
    from .cwc_run import run_cwc
    from .runfile import DEFAULT_RUN, load_run

    run = load_run(args.run or DEFAULT_RUN)
    out = args.out or run.output_dir
    with _executor(args) as executor:
        result = run_cwc(run, out, args.points, executor, args.resume, progress=sys.stderr.isatty() and not args.json,
                         report=False if args.no_report else None)
        executor_name = getattr(executor, "name", "serial")
    s = result.summary()
    print(f"crosswind cwc — run '{run.name}': {s['points']} points ({s['computed']} computed, "
          f"{s['points'] - s['computed']} resumed), {s['failed']} without a CWC, {s['simulations']} simulations, "
          f"{s['wall_s']:.1f} s on {executor_name}")
    required = [p for p in result.points if p.mark.endswith("*")]
    passing = sum(p.margin_ms is not None and p.margin_ms >= 0 for p in required)
    below = sum(p.margin_ms is not None and p.margin_ms < 0 for p in required)
    print(f"  required points with CWC >= RCWC: {passing} of {len(required)} (a real vehicle complies where it is "
          f"at or above); below the RCWC: {below} (the interoperable reference vehicle's side)")
    for p in result.points:
        if p.status != "ok":
            print(f"  no CWC at a_nc {p.anc:g}, β_w {p.wind_angle_deg:g}°, {p.speed_kmh:g} km/h: {p.status}")
    print(f"  results: {s['results']}")
    for name, path in s["figures"].items():
        print(f"  figure ({name}): {path}")
    if s["report"]:
        print(f"  report: {s['report']}")
    elif s["tex"]:
        print(f"  report: no PDF ({s['report_reason']}); LaTeX source: {s['tex']}")
    print(f"  targets: {s['targets']}")
    if args.json:
        print(json.dumps(s, default=_json_default))
    return EXIT_OK if s["failed"] == 0 else EXIT_FAILED


@contextmanager
def _executor(args):
    """The executor the arguments ask for, closed when the command is done."""
    from .executors import make_executor

    executor = make_executor(args.workers, args.dask)
    try:
        yield executor
    finally:
        executor.close()


def cmd_screen(args) -> int:
    from .calibrate_run import run_screening
    from .calibration import DEFAULT_CALIBRATION, load_calibration

    spec = load_calibration(args.calibration or DEFAULT_CALIBRATION)
    with _executor(args) as executor:
        run = run_screening(spec, args.out / "screening", executor, args.trajectories, args.seed, args.model)
    s = run.summary()
    print(f"crosswind screen — {spec.name}: Morris, r = {s['trajectories']}, seed {s['seed']}, {args.model} model, "
          f"{s['simulations']} simulations ({s['no_equilibrium']} without equilibrium, valued 1.0), {s['wall_s']:.1f} s")
    for r in run.result.rows():
        mark = "retained" if r["name"] in run.retained else "fixed"
        print(f"  {r['rank']:2d} {r['name']:8s} mu* {r['mu_star']:.4g}  mu {r['mu']:+.4g}  sigma {r['sigma']:.4g}  {mark}")
    for kind, path in s["files"].items():
        print(f"  {kind}: {path}")
    if args.json:
        print(json.dumps(s, default=_json_default))
    return EXIT_OK


def cmd_calibrate(args) -> int:
    from .calibrate_run import run_stage1
    from .calibration import DEFAULT_CALIBRATION, load_calibration

    spec = load_calibration(args.calibration or DEFAULT_CALIBRATION)
    with _executor(args) as executor:
        run = run_stage1(spec, args.out / "stage1", executor, args.screening or args.out / "screening" / "retained.yaml",
                         args.budget, args.batch, args.seed, args.resume, progress=sys.stderr.isatty() and not args.json,
                         report=not args.no_report)
    s = run.summary()
    print(f"crosswind calibrate --stage 1 — {spec.name}: {s['evaluations']} evaluations ({s['failed']} failed), "
          f"best J = {s['best_J']:.4g} (evaluation {s['best_index'] + 1}), {s['simulations']} simulations, "
          f"{s['wall_s']:.1f} s")
    print("  y_k at the best point: " + " ".join("--" if y is None else f"{y:.3f}" for y in s["y"]))
    for p in s["cwc_calibration_points"]:
        margin = "--" if p["margin_ms"] is None else f"{p['margin_ms']:+.2f}"
        print(f"  CWC a_nc {p['anc']:g} β_w {p['wind_angle_deg']:g}° {p['speed_kmh']:g} km/h: "
              f"{'--' if p['cwc_ms'] is None else format(p['cwc_ms'], '.2f')} m/s vs RCWC {p['rcwc_ms']:.2f} ({margin})")
    for kind in ("log", "vehicle", "run"):
        print(f"  {kind}: {s[kind]}")
    print(f"  report: {s['report'] or 'no PDF (' + str(s['report_reason']) + ')'}")
    if args.json:
        print(json.dumps(s, default=_json_default))
    return EXIT_OK


def _write_time_series(result, args, limit, plot) -> dict:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "time_series.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        names = [f"Q_{i}{s}_n" for i in range(1, 5) for s in "ab"]
        w.writerow(["t_s", "wind_ms", "dq_q0_front", "dq_q0_rear", "dq_q0_front_raw", "dq_q0_rear_raw", *names])
        rows = np.vstack([result.t_s, result.wind_ms, result.dq_q0, result.dq_q0_raw, result.wheel_loads_n]).T
        w.writerows([[f"{v:.6g}" for v in row] for row in rows])
    title = f"{args.speed_kmh:g} km/h, wind {args.wind_angle_deg:g}°, a_nc {args.anc:g} m/s², gust {args.gust_ms:g} m/s"
    png = plot(result.t_s, result.wind_ms, result.dq_q0, limit, out / "time_series.png", title, result.dq_q0_raw)
    return {"csv": str(csv_path), "png": str(png)}


def _print_summary(s: dict, as_json: bool) -> None:
    if s["status"] == "no-equilibrium":
        line = "no equilibrium under the mean wind: the vehicle overturns (assessed as ΔQ/Q0 = 1.0)"
    elif s["status"] != "ok":
        line = f"simulation {s['status']}"
    else:
        bogie = {1: "front", 2: "rear"}.get(s["bogie"], "?")
        at = f" at t = {s['t_max_s']:.2f} s" if s.get("t_max_s") is not None else ""
        verdict = "above" if s["max_dq_q0"] > s["limit"] else "below"
        line = f"max ΔQ/Q0 = {s['max_dq_q0']:.4f} ({verdict} the limit {s['limit']:g}), {bogie} bogie{at}"
    print(f"crosswind simulate — {s['vehicle']}, {s['model']} model, backend {s['backend']}")
    print(f"  point: {s['speed_kmh']:g} km/h, wind angle {s['wind_angle_deg']:g}°, a_nc {s['anc']:g} m/s², "
          f"gust peak {s['gust_peak_ms']:g} m/s (mean wind {s['mean_wind_ms']:.2f} m/s)")
    print(f"  {line}")
    if s.get("vehicle_average_dq_q0") is not None:
        print(f"  vehicle average ΔQ/Q0 = {s['vehicle_average_dq_q0']:.4f}")
    for name, status in s["provenance"].items():
        print(f"  data: {name}: {status}")
    for kind, path in s.get("files", {}).items():
        print(f"  wrote {kind}: {path}")
    if as_json:
        print(json.dumps(s, default=_json_default))


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return str(obj)


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    from crosswind.symbolic.simulate import OutOfRange

    from .errors import ScenarioError
    from .results import ResumeMismatch

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            return args.func(args)
    except (UsageError, OutOfRange, ResumeMismatch) as exc:
        print(f"crosswind {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ScenarioError as exc:
        print(f"crosswind {args.command}: error in input file: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"crosswind {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
