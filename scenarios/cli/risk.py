"""``crosswind risk``: a line's crosswind risk for a vehicle (and a second one to compare), files and report."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.risk import Threshold

from .. import api
from ..errors import UsageError
from ..outputs.outdir import claimed, command_line
from ..runs.risk import RiskRun
from . import flags
from .common import executor_for, print_json, progress_wanted
from .root import EXIT_OK, PROVENANCE_NOTE

DEFAULT_OUT = Path("out/risk")


def threshold_arg(text: str) -> Threshold:
    """'1e-7' (per passage) or '0.01/year' (expected exceedances per year, each direction)."""
    value, _, per = text.partition("/")
    per = per.strip() or "passage"
    if per not in ("passage", "year"):
        raise argparse.ArgumentTypeError(f"expected P, P/passage or N/year, found {text!r}")
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, found {value!r}") from None
    if not number > 0 or number == float("inf") or (per == "passage" and number > 1):
        raise argparse.ArgumentTypeError(f"expected a positive threshold (a probability at most 1 per passage), "
                                         f"found {text!r}")
    return Threshold(number, per)


class _IgnoredResume(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        print("crosswind: risk --resume is deprecated and does nothing: surfaces on disk are always reused",
              file=sys.stderr)


def register(p: argparse.ArgumentParser) -> None:
    p.description = (
        "Combine a line's sections (speed, curves, bearing, exposure, barriers, traffic) and wind climates with "
        "the vehicle's CWC surface over speed x wind angle x a_nc: probability per passage and expected "
        "exceedances per year per section and direction, speed restrictions for a threshold, the effect of wind "
        "barriers and a second vehicle to compare. Writes risk.csv, figures and a PDF report. The surface is "
        "computed once per vehicle content (its values, not its name), written node by node, and reused by later "
        "runs into the same folder without any flag: there is no --resume, a killed run simply continues. Without "
        "arguments: the embedded illustrative example line with the embedded baseline vehicle. " + PROVENANCE_NOTE)
    p.add_argument("line", nargs="?", type=Path, help="line YAML (default: embedded example-hs-line, illustrative)")
    flags.vehicle(p)
    p.add_argument("--compare", type=Path, metavar="VEHICLE", help="a second vehicle YAML to compare with")
    flags.wind(p)
    p.add_argument("--threshold", type=threshold_arg, metavar="P", help="risk threshold: P per passage (e.g. 1e-7) or "
                   "N/year (expected exceedances per year, each direction); default: the line file's, if any")
    flags.execution(p)
    flags.output(p, DEFAULT_OUT, "output folder")
    p.add_argument("--resume", dest="ignored_resume", nargs=0, action=_IgnoredResume, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


@dataclass(frozen=True)
class RiskRequest:
    line: Path | None
    vehicle: Path | None
    compare: Path | None
    wind: Path | None
    threshold: Threshold | None
    out: Path
    report: bool


def request(args) -> RiskRequest:
    for path, what in ((args.line, "line file"), (args.vehicle, "vehicle file"), (args.compare, "--compare file")):
        if path is not None and not Path(path).is_file():
            raise UsageError(f"{what} {path}: no such file")
    return RiskRequest(args.line, args.vehicle, args.compare, args.wind, args.threshold, args.out, not args.no_report)


def run(args) -> int:
    req = request(args)
    with claimed(req.out, command_line()), executor_for(args) as executor:
        result = api.risk(req.line, req.vehicle, req.compare, req.wind, req.threshold, req.out, executor, req.report,
                          progress_wanted(args))
    show(result)
    if args.json:
        print_json(result.to_json())
    return EXIT_OK


def show(r: RiskRun) -> None:
    s = r.to_json()
    w = s["worst"]
    print(f"crosswind risk — line '{r.line.name}' ({r.line.provenance.status}), vehicle '{r.vehicle.name}': "
          f"{len(r.sections)} sections, {r.vehicle.nodes} surface nodes ({r.vehicle.computed} computed now), "
          f"{r.wall_s:.1f} s on {r.executor}")
    print(f"  line total: {r.vehicle.risk.line_annual_exceedances:.3g} expected exceedances per year (both "
          "directions)")
    print(f"  worst: km {w['from_km']:g}-{w['to_km']:g} {w['direction']}, p = {w['p']:.3g} per passage")
    if r.compare is not None:
        print(f"  compared vehicle '{r.compare.name}': {r.compare.risk.line_annual_exceedances:.3g} exceedances per "
              "year")
    if r.threshold is not None:
        print(f"  threshold {r.threshold.describe()}: {len(s['over_threshold'])} section-directions over it")
        for o in s["over_threshold"]:
            v, gap = o["restricted_speed_kmh"], o["sectors_not_assessed_there"]
            print(f"    km {o['from_km']:g}-{o['to_km']:g} {o['direction']}: "
                  + (f"restrict to {v:g} km/h" if v is not None else "not met even at the floor")
                  + (f" ({gap} wind sectors not assessed at that speed)" if gap else ""))
    if s["nodes_not_assessed"]:
        print(f"  {s['nodes_not_assessed']} surface nodes beyond the coefficient table (not assessed: a gap, "
              f"not a zero risk); {s['unassessed_sector_rows']} section-directions touch one")
    print(f"  results: {r.csv}")
    for fig, path in r.figures.items():
        print(f"  figure ({fig}): {path}")
    if r.report and r.report.pdf:
        print(f"  report: {r.report.pdf}")
    elif r.report and r.report.reason:
        print(f"  report: no PDF ({r.report.reason})")
