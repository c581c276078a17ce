"""``crosswind cwc``: the CWC table of a run file's vehicle against its target set, figures and a PDF report."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from .. import api
from ..execution.executors import executor_name
from ..inputs import DEFAULT_RUN, load_run
from ..outputs.outdir import claimed, command_line
from ..runs.cwc import CwcRun
from . import flags
from .common import executor_for, print_json, progress_wanted
from .root import EXIT_FAILED, EXIT_OK, PROVENANCE_NOTE

POINT_SETS = ("all", "calibration", "required")


def register(p: argparse.ArgumentParser) -> None:
    p.description = ("Compute the CWC (critical gust peak at which the windward bogie reaches the unloading limit) "
                     "at every point of the run's grid, compare with the target set, and write cwc.csv, figures "
                     "and a LaTeX/PDF report. Points are written as they finish; --resume continues a killed run. "
                     "The default run uses the embedded baseline against the illustrative target set "
                     "tsi-hs-illustrative (NOT the TSI values). " + PROVENANCE_NOTE)
    p.add_argument("run", nargs="?", type=Path, help="run YAML (default: embedded cwc-baseline)")
    flags.vehicle(p, "vehicle YAML replacing the run file's (it keeps its own coefficient table: the run file's "
                     "coefficients override does not apply to it)")
    p.add_argument("--points", choices=POINT_SETS, default="all",
                   help="all 77 points, the 16 calibration points (C) or the required ones (*)")
    flags.execution(p)
    flags.output(p, None, "output folder (default: the run file's outputs.directory)",
                 resume="keep the points already in the results file (computed for the same inputs) and compute "
                        "only the missing ones")
    p.set_defaults(func=run)


@dataclass(frozen=True)
class CwcRequest:
    run_file: Path
    name: str
    vehicle: Path | None
    points: str
    out: Path
    resume: bool
    report: bool | None  # None: the run file's choice


def request(args) -> CwcRequest:
    run_file = args.run or DEFAULT_RUN
    spec = load_run(run_file)
    return CwcRequest(run_file, spec.name, args.vehicle, args.points, args.out or spec.output_dir, args.resume, False if args.no_report else None)


def run(args) -> int:
    req = request(args)
    with claimed(req.out, command_line()), executor_for(args) as executor:
        result = api.cwc_file(req.run_file, req.out, req.points, executor, req.resume, req.report,
                              progress_wanted(args), req.vehicle)
        where = executor_name(executor)
    show(result, req.name, where)
    if args.json:
        print_json(result.to_json())
    return EXIT_OK if result.failed == 0 else EXIT_FAILED


def show(r: CwcRun, name: str, where: str) -> None:
    n = len(r.points)
    print(f"crosswind cwc — run '{name}': {n} points ({r.computed} computed, {n - r.computed} resumed), "
          f"{r.failed} without a CWC, {r.simulations} simulations, {r.wall_s:.1f} s on {where}")
    required = r.required()
    passing = sum(p.margin_ms is not None and p.margin_ms >= 0 for p in required)
    below = sum(p.margin_ms is not None and p.margin_ms < 0 for p in required)
    print(f"  required points with CWC >= RCWC: {passing} of {len(required)} (a real vehicle complies where it is "
          f"at or above); below the RCWC: {below} (the interoperable reference vehicle's side)")
    for p in r.points:
        if p.status != "ok":
            print(f"  no CWC at a_nc {p.anc_ms2:g}, β_w {p.wind_angle_deg:g}°, {p.speed_kmh:g} km/h: {p.status}")
    print(f"  results: {r.csv}")
    for fig, path in r.figures.items():
        print(f"  figure ({fig}): {path}")
    if r.report and r.report.pdf:
        print(f"  report: {r.report.pdf}")
    elif r.report:
        print(f"  report: no PDF ({r.report.reason}); LaTeX source: {r.report.tex}")
    print(f"  targets: {r.targets}")
