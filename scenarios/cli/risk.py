"""``crosswind risk``: a line's crosswind risk for a vehicle (and a second one to compare), files and report."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.optimise.risk import Threshold
from crosswind.optimise.risk.assess import DIRECTIONS
from crosswind.symbolic.arguments import InputError

from .. import api, requests
from ..errors import UsageError
from ..outputs.outdir import claimed, command_line
from ..runs.risk import RiskRun
from ..runs.risk_fragility import FragilitySettings
from . import flags
from .common import executor_for, print_json, progress_wanted
from .root import EXIT_OK, PROVENANCE_NOTE

DEFAULT_OUT = Path("out/risk")


def threshold_arg(text: str) -> Threshold:
    """'1e-7' (per passage) or '0.01/year' (expected exceedances per year, each direction): the API's rule."""
    try:
        return requests.threshold("", text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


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
        "arguments: the embedded illustrative example line with the embedded baseline vehicle. --fragility adds "
        "the risk from fragility curves of a turbulent wind (default: the embedded turbulent-reconstructed file) "
        "beside the gust-factor result; its node curves are reused the same way. " + PROVENANCE_NOTE)
    p.add_argument("line", nargs="?", type=Path, help="line YAML (default: embedded example-hs-line, illustrative)")
    flags.vehicle(p)
    p.add_argument("--compare", type=Path, metavar="VEHICLE", help="a second vehicle (YAML, or FMU with its binding beside it) to compare with")
    flags.wind(p, flags.WIND_HELP + "; with --fragility a turbulent wind YAML (default: embedded "
               "turbulent-reconstructed), the gust-factor result then computed with its Chinese-hat twin")
    fragility_flags(p)
    p.add_argument("--threshold", type=threshold_arg, metavar="P", help="risk threshold: P per passage (e.g. 1e-7) or "
                   "N/year (expected exceedances per year, each direction); default: the line file's, if any")
    flags.execution(p)
    flags.output(p, DEFAULT_OUT, "output folder")
    p.add_argument("--resume", dest="ignored_resume", nargs=0, action=_IgnoredResume, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def fragility_flags(p: argparse.ArgumentParser) -> None:
    defaults = FragilitySettings()
    p.add_argument("--fragility", action="store_true", help="also the risk from fragility curves of a turbulent "
                   "wind integrated over each sector's Weibull climate, beside the gust-factor result for every "
                   "section and direction (full curves at a reduced node set of the CWC surface, carried to the "
                   "other nodes through the ratio of probabilistic to deterministic CWC and the fitted spread)")
    # defaults None: given without --fragility they are an error, not silently ignored
    p.add_argument("--fragility-nodes", type=flags.at_least(MIN_NODES, 400), default=None, metavar="N",
                   help=f"with --fragility: most nodes with full curves, at least {MIN_NODES} (two speeds by two "
                        f"a_nc by the wind angles) (default {defaults.max_nodes})")
    p.add_argument("--realisations-per-node", type=flags.at_least(32, 100_000), default=None, metavar="N",
                   help=f"with --fragility: turbulent records per node curve (default "
                        f"{defaults.realisations_per_node})")
    p.add_argument("--seed", type=flags.seed_arg, default=None,
                   help="with --fragility: base seed of the realisations (default 0)")


#: fewest reduced nodes: two speeds by two a_nc (the node set spans both; fewer is not honoured)
MIN_NODES = 4
FRAGILITY_FLAGS = {"fragility_nodes": "--fragility-nodes", "realisations_per_node": "--realisations-per-node",
                   "seed": "--seed"}


def fragility_settings(args) -> FragilitySettings | None:
    given = {k: getattr(args, k) for k in FRAGILITY_FLAGS if getattr(args, k) is not None}
    if not args.fragility:
        if given:
            raise UsageError(f"{', '.join(FRAGILITY_FLAGS[k] for k in given)} only apply with --fragility")
        return None
    defaults = FragilitySettings()
    return FragilitySettings(max_nodes=given.get("fragility_nodes", defaults.max_nodes),
                             realisations_per_node=given.get("realisations_per_node",
                                                             defaults.realisations_per_node),
                             seed=given.get("seed", defaults.seed))


@dataclass(frozen=True)
class RiskRequest:
    line: Path | None
    vehicle: Path | None
    compare: Path | None
    wind: Path | None
    threshold: Threshold | None
    out: Path
    report: bool
    fragility: FragilitySettings | None = None


def request(args) -> RiskRequest:
    for path, what in ((args.line, "line file"), (args.vehicle, "vehicle file"), (args.compare, "--compare file")):
        if path is not None and not Path(path).is_file():
            raise UsageError(f"{what} {path}: no such file")
    return RiskRequest(args.line, args.vehicle, args.compare, args.wind, args.threshold, args.out, not args.no_report,
                       fragility_settings(args))


def run(args) -> int:
    req = request(args)
    with claimed(req.out, command_line()), executor_for(args) as executor:
        result = api.risk(req.line, req.vehicle, req.compare, req.wind, req.threshold, req.out, executor,
                          req.report, progress_wanted(args), req.fragility)
    show(result)
    if result.fragility is not None:
        show_fragility(result)
    if args.json:
        print_json(result.to_json())
    return EXIT_OK


def show(r: RiskRun) -> None:
    risk, s, v = r.vehicle.risk, r.sections, r.vehicle
    print(f"crosswind risk — line '{r.line.name}' ({r.line.provenance.status}), vehicle '{v.name}': "
          f"{len(s)} sections, {v.nodes} surface nodes ({v.computed} computed now), {r.wall_s:.1f} s on {r.executor}")
    print(f"  line total: {risk.line_annual_exceedances:.3g} expected exceedances per year (both directions)")
    d, i = risk.worst()
    print(f"  worst: km {s.from_km[i]:g}-{s.to_km[i]:g} {DIRECTIONS[d]}, p = {risk.p_per_passage[d, i]:.3g} per passage")
    if r.compare is not None:
        print(f"  compared vehicle '{r.compare.name}': {r.compare.risk.line_annual_exceedances:.3g} exceedances per "
              "year")
    if r.threshold is not None:
        over = np.argwhere(risk.over(r.threshold))
        print(f"  threshold {r.threshold.describe()}: {len(over)} section-directions over it")
        for j, k in over:
            speed, gap = v.restricted_kmh[j, k], int(v.restricted_unassessed[j, k])
            print(f"    km {s.from_km[k]:g}-{s.to_km[k]:g} {DIRECTIONS[j]}: "
                  + (f"restrict to {speed:g} km/h" if np.isfinite(speed) else "not met even at the floor")
                  + (f" ({gap} wind sectors not assessed at that speed)" if gap else ""))
    missing = len(v.not_assessed())
    if missing:
        print(f"  {missing} surface nodes beyond the coefficient table (not assessed: a gap, not a zero risk); "
              f"{int((risk.unassessed_sectors > 0).sum())} section-directions touch one")
    print(f"  results: {r.csv}")
    for fig, path in r.figures.items():
        print(f"  figure ({fig}): {path}")
    if r.report and r.report.pdf:
        print(f"  report: {r.report.pdf}")
    elif r.report and r.report.reason:
        print(f"  report: no PDF ({r.report.reason})")


def show_fragility(r: RiskRun) -> None:
    """Both risk figures per section-direction: the gust-factor one and the one from fragility curves."""
    f, s = r.fragility, r.sections
    print(f"crosswind risk --fragility — wind '{f.wind.name}' ({f.wind.provenance.status}); gust-factor result "
          f"with its Chinese-hat twin (same A, I_u, C): {f.with_curves} of {len(f.details)} reduced nodes with full "
          f"curves ({f.computed} computed now), {f.simulations} turbulent records, {f.wall_s:.1f} s")
    print(f"  line total: {r.vehicle.risk.line_annual_exceedances:.3g} (gust factor) vs "
          f"{f.risk.line_annual_exceedances:.3g} (fragility) expected exceedances per year")
    print(f"  {'km':>13} {'dir.':<5} {'p gust factor':>14} {'p fragility':>12} {'ratio':>8}   "
          f"{'per year (g.f.)':>15} {'per year (fr.)':>15}")
    for i in range(len(s)):
        for d, direction in enumerate(DIRECTIONS):
            pg, pf = float(r.vehicle.risk.p_per_passage[d, i]), float(f.risk.p_per_passage[d, i])
            ratio = f"{pf / pg:8.3g}" if pg > 0 else f"{'--':>8}"
            print(f"  {s.from_km[i]:>6g}-{s.to_km[i]:<6g} {direction:<5} {pg:14.3g} {pf:12.3g} {ratio}   "
                  f"{float(r.vehicle.risk.exceedances_per_year[d, i]):15.3g} "
                  f"{float(f.risk.exceedances_per_year[d, i]):15.3g}")
    print("  fragility: curves at the reduced nodes carried to the others through the ratio of probabilistic to "
          "deterministic CWC and the fitted spread (interpolated): an approximation; see the report")
