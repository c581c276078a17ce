"""`crosswind risk`: its arguments and what it prints (``cli`` registers the parser with one line)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .errors import UsageError

DEFAULT_OUT = Path("out/risk")


def threshold_arg(text: str):
    """'1e-7' (per passage) or '0.01/year' (expected exceedances per year, each direction)."""
    from crosswind.optimise.risk import Threshold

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


def risk_parser(sub) -> None:
    from .cli import PROVENANCE_NOTE, executor_args

    p = sub.add_parser("risk", help="line-level crosswind risk: where on a line the vehicle is at risk",
                       description=(
                           "Combine a line's sections (speed, curves, bearing, exposure, barriers, traffic) and wind "
                           "climates with the vehicle's CWC surface over speed x wind angle x a_nc: probability per "
                           "passage and expected exceedances per year per section and direction, speed restrictions "
                           "for a threshold, the effect of wind barriers and a second vehicle to compare. Writes "
                           "risk.csv, figures and a PDF report. The surface is computed once per vehicle content "
                           "(its values, not its name) and reused by later runs. Without arguments: the embedded "
                           "illustrative example line with the embedded baseline vehicle. " + PROVENANCE_NOTE))
    p.add_argument("line", nargs="?", type=Path, help="line YAML (default: embedded example-hs-line, illustrative)")
    p.add_argument("--vehicle", type=Path, help="vehicle YAML (default: embedded hs-baseline)")
    p.add_argument("--compare", type=Path, metavar="VEHICLE", help="a second vehicle YAML to compare with")
    p.add_argument("--wind", type=Path, help="wind-model YAML (default: embedded en14067-6-reconstructed)")
    p.add_argument("--threshold", type=threshold_arg, metavar="P", help="risk threshold: P per passage (e.g. 1e-7) or "
                   "N/year (expected exceedances per year, each direction); default: the line file's, if any")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output directory (default: {DEFAULT_OUT})")
    executor_args(p)
    p.add_argument("--resume", action="store_true", help="accepted for symmetry with cwc: surface nodes already on "
                   "disk for the same vehicle content are always reused (a killed run continues where it stopped)")
    p.add_argument("--no-report", action="store_true", help="skip the LaTeX/PDF report")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON summary; no progress bar")
    p.set_defaults(func=risk)


def _check_file(path: Path | None, what: str) -> None:
    if path is not None and not Path(path).is_file():
        raise UsageError(f"{what} {path}: no such file")


def risk(args) -> int:
    from .cli import EXIT_OK, executor_for, print_json, progress_wanted
    from .outputs.outdir import claimed, command_line
    from .runs.risk import run_risk

    _check_file(args.line, "line file")
    with claimed(args.out, command_line()), executor_for(args) as executor:
        run = run_risk(args.line, args.out, args.vehicle, args.compare, args.wind, args.threshold, executor,
                       progress_wanted(args), report=not args.no_report)
    s = run.summary()
    w = s["worst"]
    print(f"crosswind risk — line '{s['line']}' ({run.line.provenance.status}), vehicle '{s['vehicle']}': "
          f"{s['sections']} sections, {s['surface_nodes']} surface nodes ({s['surface_nodes_computed']} computed now), "
          f"{s['wall_s']:.1f} s on {run.executor}")
    print(f"  line total: {s['line_annual_exceedances']:.3g} expected exceedances per year (both directions)")
    print(f"  worst: km {w['from_km']:g}-{w['to_km']:g} {w['direction']}, p = {w['p']:.3g} per passage")
    if "compare" in s:
        c = s["compare"]
        print(f"  compared vehicle '{c['vehicle']}': {c['line_annual_exceedances']:.3g} exceedances per year")
    if s["threshold"]:
        print(f"  threshold {s['threshold']}: {len(s['over_threshold'])} section-directions over it")
        for o in s["over_threshold"]:
            v = o["restricted_speed_kmh"]
            gap = o["sectors_not_assessed_there"]
            print(f"    km {o['from_km']:g}-{o['to_km']:g} {o['direction']}: "
                  + (f"restrict to {v:g} km/h" if v is not None else "not met even at the floor")
                  + (f" ({gap} wind sectors not assessed at that speed)" if gap else ""))
    if s["nodes_not_assessed"]:
        print(f"  {s['nodes_not_assessed']} surface nodes beyond the coefficient table (not assessed: a gap, "
              f"not a zero risk); {s['unassessed_sector_rows']} section-directions touch one")
    print(f"  results: {s['csv']}")
    for fig, path in s["figures"].items():
        print(f"  figure ({fig}): {path}")
    if s["report"]:
        print(f"  report: {s['report']}")
    elif s["report_reason"]:
        print(f"  report: no PDF ({s['report_reason']})")
    if args.json:
        print_json(s)
    return EXIT_OK
