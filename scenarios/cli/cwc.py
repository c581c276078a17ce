"""``crosswind cwc``: the CWC table of a run file's vehicle against its target set, figures and a PDF report."""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.results import column_tag, headline_probability

from .. import api, requests
from ..errors import UsageError
from ..execution.executors import executor_name
from ..inputs import DEFAULT_RUN, ProbabilisticSettings, RunSpec, is_fmu, load_run, load_wind
from ..outputs.outdir import claimed, command_line
from ..runs.cwc import CwcRun
from ..runs.probabilistic_cwc import ProbabilisticCwcRun
from . import flags
from .common import executor_for, print_json, progress_wanted
from .root import EXIT_FAILED, EXIT_OK, PROVENANCE_NOTE

POINT_SETS = requests.POINT_SETS


def register(p: argparse.ArgumentParser) -> None:
    p.description = ("Compute the CWC (critical gust peak at which the windward bogie reaches the unloading limit) "
                     "at every point of the run's grid, compare with the target set, and write cwc.csv, figures "
                     "and a LaTeX/PDF report. Points are written as they finish; --resume continues a killed run. "
                     "The default run uses the embedded baseline against the illustrative target set "
                     "tsi-hs-illustrative (NOT the TSI values). With a turbulent wind (--wind, or the run file's) every point "
                     "gets a fragility curve instead: the probabilistic CWC U_p (mean wind with P(U_p) = p) with "
                     "its bootstrap interval, its gust equivalent and the deterministic CWC beside it, in cwc.csv, "
                     "fragility.csv, figures and the report. " + PROVENANCE_NOTE)
    p.add_argument("run", nargs="?", type=Path, help="run YAML (default: embedded cwc-baseline)")
    flags.vehicle(p, "vehicle YAML replacing the run file's (it keeps its own coefficient table: the run file's "
                     "coefficients override does not apply to it)")
    flags.binding(p)
    flags.wind(p, "wind-model YAML replacing the run file's; a turbulent one (model: turbulent, e.g. the embedded "
                  "turbulent-reconstructed.yaml) gives probabilistic CWCs: fragility curves per point, U_p with "
                  "bootstrap intervals, its gust equivalent beside the deterministic CWC of the same A, I_u, C")
    p.add_argument("--points", **flags.one_of(POINT_SETS), default="all",
                   help="all 77 points, the 16 calibration points (C) or the required ones (*)")
    flags.probabilistic(p)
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
    wind: Path | None
    settings: ProbabilisticSettings | None  # None: a deterministic wind
    binding: Path | None = None


PROBABILISTIC_FLAGS = {"probability": "--probability", "realisations_per_point": "--realisations-per-point",
                       "seed": "--seed", "bootstrap_replicates": "--bootstrap-replicates"}


def probabilistic_settings(args, spec: RunSpec) -> ProbabilisticSettings | None:
    """The run file's probabilistic block with the flags given (None for a deterministic wind, where a flag is
    an error)."""
    given = {name: getattr(args, name) for name in PROBABILISTIC_FLAGS if getattr(args, name) is not None}
    wind_file = args.wind or spec.wind
    if not load_wind(wind_file)[0].stochastic:
        if given:
            raise UsageError(f"{', '.join(PROBABILISTIC_FLAGS[n] for n in given)} only apply to a turbulent wind; "
                             f"{wind_file} is deterministic (give a turbulent one with --wind)")
        return None
    if "probability" in given:
        given["probabilities"] = tuple(dict.fromkeys(given.pop("probability")))  # repeated values once
        if len({column_tag(p) for p in given["probabilities"]}) < len(given["probabilities"]):
            raise UsageError("--probability values must differ in their first 6 significant digits (each has its "
                             "own CSV columns)")
    return dataclasses.replace(spec.probabilistic, **given)


def request(args) -> CwcRequest:
    run_file = args.run or DEFAULT_RUN
    spec = load_run(run_file)
    if args.binding is not None and not is_fmu(args.vehicle):  # before any worker starts
        raise UsageError(f"--binding {args.binding} applies to a vehicle FMU only (--vehicle FILE.fmu)")
    if is_fmu(args.vehicle) and load_wind(args.wind or spec.wind)[0].stochastic:
        raise UsageError(f"a vehicle FMU is assessed in a deterministic gust; {args.wind or spec.wind} is turbulent")
    return CwcRequest(run_file, spec.name, args.vehicle, args.points, args.out or spec.output_dir, args.resume,
                      False if args.no_report else None, args.wind, probabilistic_settings(args, spec), args.binding)


def run(args) -> int:
    req = request(args)
    with claimed(req.out, command_line()), executor_for(args) as executor:
        result = api.cwc_file(req.run_file, req.out, req.points, executor, req.resume, req.report,
                              progress_wanted(args), req.vehicle, req.wind, req.settings, req.binding)
        where = executor_name(executor)
    if isinstance(result, ProbabilisticCwcRun):
        show_probabilistic(result, req.name, where)
    else:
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
            why = f" ({p.reason})" if p.reason else ""
            print(f"  no CWC at a_nc {p.anc_ms2:g}, β_w {p.wind_angle_deg:g}°, {p.speed_kmh:g} km/h: {p.status}{why}")
    print(f"  results: {r.csv}")
    _files(r)


def _files(r) -> None:
    for fig, path in r.figures.items():
        print(f"  figure ({fig}): {path}")
    if r.report and r.report.pdf:
        print(f"  report: {r.report.pdf}")
    elif r.report:
        print(f"  report: no PDF ({r.report.reason}); LaTeX source: {r.report.tex}")
    print(f"  targets: {r.targets}")


def show_probabilistic(r: ProbabilisticCwcRun, name: str, where: str) -> None:
    n, p = len(r.points), headline_probability(r.probabilities)
    print(f"crosswind cwc — run '{name}', turbulent wind '{r.wind}': {n} probabilistic CWCs ({r.computed} computed, "
          f"{n - r.computed} resumed), {r.failed} without one, {r.simulations} records simulated "
          f"(budget {r.settings.realisations_per_point} per point), {r.wall_s:.1f} s on {where}")
    band = " (expected about 0.85-1.15 at p = 0.5)" if p == 0.5 else ""
    print(f"  U_{p:g} [m/s] with its 95 % bootstrap interval, its gust equivalent and the ratio to the deterministic "
          f"CWC of the same A, I_u, C{band}:")
    for q in r.points:
        at = f"a_nc {q.anc_ms2:g}, β_w {q.wind_angle_deg:g}°, {q.speed_kmh:g} km/h"
        if q.status != "ok":
            print(f"  {at}: no probabilistic CWC ({q.status}: {q.reason})")
            continue
        c = q.curve.cwc(p)
        ratio = q.ratio(p)
        fit = "" if q.curve.goodness_of_fit.accepted else "; fit REJECTED"
        print(f"  {at} {q.mark}: U_{p:g} {c.mean_wind_ms:.2f} [{c.low_ms:.2f}, {c.high_ms:.2f}], gust "
              f"{c.gust_equivalent_ms:.2f}, deterministic {_fmt(q.cwc_deterministic_ms)}, ratio "
              f"{'--' if ratio is None else f'{ratio:.3f}'}{fit}")
    print(f"  results: {r.csv}")
    print(f"  fragility curves: {r.fragility_csv}")
    _files(r)


def _fmt(v) -> str:
    return "--" if v is None else f"{v:.2f}"
