"""``crosswind reference-check``: the reference vehicle's line risk against that of compliant variants."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .. import api
from ..errors import UsageError
from ..outputs.outdir import claimed, command_line
from ..runs.reference_check import DEFAULT_ADVERSARIES, DEFAULT_SEED, ReferenceCheckRun
from ..runs.robust import DEFAULT_ROUNDS
from . import flags
from .common import executor_for, print_json, progress_wanted
from .root import EXIT_FAILED, EXIT_OK, PROVENANCE_NOTE

DEFAULT_OUT = Path("out/reference-check")


def register(p: argparse.ArgumentParser) -> None:
    p.description = (
        "Is the interoperable vehicle a safe reference? Draw vehicles inside the calibration file's bounds (seeded, "
        "space-filling), move each to the nearest TSI-compliant vehicle (CWC >= RCWC + 0.02 m/s at every required "
        "point), and compare the line risk of the reference with that of every variant, section by section and in "
        "both directions: reference-check.csv says where the reference bounds every variant; the report shows the "
        "fraction bounded, the worst ratio and where on the CWC surface a compliant variant is weaker. Without "
        "--reference the gradient method's whole-table vehicle (--constrain all) is computed in OUT/gradient first. "
        "Draws that overturn under the mean wind or cannot be made compliant are reported and replaced. "
        + PROVENANCE_NOTE)
    p.add_argument("line", nargs="?", type=Path, help="line YAML (default: embedded example-hs-line, illustrative)")
    p.add_argument("--reference", type=Path, metavar="VEHICLE",
                   help="the reference vehicle: YAML, or FMU (its binding FILE.binding.yaml beside it, else "
                        "crosswind's names) (default: the --constrain all gradient vehicle, computed)")
    p.add_argument("--variants", type=flags.at_least(1, 500), default=20, help="compliant variants (default 20)")
    p.add_argument("--calibration", type=Path, help="calibration YAML whose bounds the variants are drawn in "
                   "(default: embedded interoperable.yaml)")
    p.add_argument("--adversary", type=flags.at_least(0, 50), default=DEFAULT_ADVERSARIES, metavar="N",
                   help=f"from the N variants with the highest ratio to the reference, search for the compliant "
                        f"vehicle the reference bounds worst (SLSQP on the ratio with exact sensitivities, compliance "
                        f"kept); each is written beside the variants and joins the comparison (default "
                        f"{DEFAULT_ADVERSARIES}; 0: none)")
    p.add_argument("--robust", action="store_true",
                   help="move the reference until it bounds the weakest compliant train found: rounds of the "
                        "whole-table gradient calibration with every surface node where a fleet vehicle was weaker as "
                        "a constraint (calibrate --bound-fleet), each checked with --adversary searches, until no "
                        "ratio that matters is above 1 (one line and one row of OUT/rounds.csv per round)")
    p.add_argument("--rounds", type=flags.at_least(1, 20), default=None,
                   help=f"with --robust: the cap of rounds (default {DEFAULT_ROUNDS})")
    p.add_argument("--seed", type=flags.seed_arg, default=DEFAULT_SEED,
                   help=f"seed of the draws (default {DEFAULT_SEED})")
    p.add_argument("--fleet", type=Path, nargs="+", default=None, metavar="VEHICLE",
                   help="user vehicles (YAML, or FMU with its binding beside it) joining the variants: each is "
                        "checked for compliance at the required points first (CWC >= RCWC at every one) and only the "
                        "compliant ones count towards the bound; all are in OUT/reference-check-fleet.csv and the "
                        "report")
    flags.execution(p)
    flags.output(p, DEFAULT_OUT, "output folder", resume="continue from the variants log and the surfaces on disk")
    p.set_defaults(func=run)


def run(args) -> int:
    for path, what in ((args.line, "line file"), (args.reference, "--reference file"),
                       *((f, "--fleet file") for f in args.fleet or ())):
        if path is not None and not Path(path).is_file():
            raise UsageError(f"{what} {path}: no such file")
    if args.robust and args.fleet:
        raise UsageError("--fleet applies to the plain check (not --robust)")
    if args.robust:
        return _robust(args)
    if args.rounds is not None:
        raise UsageError("--rounds applies to --robust only")
    with claimed(args.out, command_line()), executor_for(args) as executor:
        result = api.reference_check(args.line, args.reference, args.variants, args.out, executor, args.calibration,
                                     args.seed, args.resume, not args.no_report, progress_wanted(args),
                                     args.adversary, say=_say, fleet=tuple(args.fleet or ()))
    show(result)
    if args.json:
        print_json(result.to_json())
    return EXIT_OK if len(result.variant_set.compliant) >= args.variants else EXIT_FAILED


def show(r: ReferenceCheckRun) -> None:
    c, vs = r.comparison, r.variant_set
    print(f"crosswind reference-check — line '{r.line.name}' ({r.line.provenance.status}), reference "
          f"'{r.reference.name}': {len(vs.compliant)} of {vs.requested} compliant variants from {len(vs.draws)} "
          f"draws, {r.wall_s:.1f} s")
    for d in vs.replaced:
        print(f"  draw {d.index} replaced: {d.status} ({d.reason})")
    assessed = int(c.assessed.sum())
    fraction = c.bounded_fraction
    text = "--" if fraction is None else ("1 (every one)" if fraction == 1 else f"{fraction:.6g}")
    print(f"  the reference bounds every variant in {int(c.bounded.sum())} of {assessed} assessed "
          f"section-directions (fraction {text}); {int((~c.assessed).sum())} not assessed")
    worst = r.worst_section()
    if worst is not None:
        ratio = float(c.ratio[c.worst()])
        shown = "inf (reference 0)" if ratio == math.inf else f"{ratio:.6g}"
        print(f"  worst ratio {shown}: km {worst['from_km']:g}-{worst['to_km']:g} {worst['direction']}, "
              f"{worst['variant']} (p {worst['variant_p']:.3g} against the reference's {worst['reference_p']:.3g})")
    for w in r.weaker_summary():
        if w["nodes"]:
            where = w["where"]
            print(f"  {w['variant']} weaker than the reference at {w['nodes']} surface nodes, by up to "
                  f"{w['worst_shortfall_ms']:.2f} m/s (a_nc {where['anc_ms2']:g}, β_w {where['wind_angle_deg']:g}°, "
                  f"{where['speed_kmh']:g} km/h)")
    show_adversaries(r)
    print(f"  results: {r.csv}")
    print(f"  variants: {r.variants_dir}")
    if r.report and r.report.pdf:
        print(f"  report: {r.report.pdf}")
    elif r.report:
        print(f"  report: no PDF ({r.report.reason})")


def show_adversaries(r: ReferenceCheckRun) -> None:
    if not r.adversaries:
        return
    worst = r.worst_adversary()
    print(f"  adversary: {len(r.adversaries)} searches; worst ratio among the risks that matter "
          f"{_ratio(worst.final_ratio) if worst else '--'} (random variants: {_ratio(r.random_worst_ratio)})"
          + (f", {worst.name} ({worst.vehicle_file})" if worst else ""))
    for a in r.adversaries:
        print(f"    {a.name} from {a.start}: {_ratio(a.start_ratio)} -> {_ratio(a.final_ratio)}, line total "
              f"{_ratio(a.line_total_ratio)}, required points CWC - RCWC >= {a.min_required_margin_ms:+.3f} m/s "
              f"({a.status})")
    if r.adversary_csv is not None:
        print(f"  adversaries: {r.adversary_csv}")


def _ratio(x: float) -> str:
    return "--" if x != x else "inf" if x == math.inf else f"{x:.4g}"


def _robust(args) -> int:
    if args.reference is not None:
        raise UsageError("--robust calibrates its own reference in every round: it contradicts --reference")
    with claimed(args.out, command_line()), executor_for(args) as executor:
        r = api.robust_reference_check(args.line, args.variants, args.out, executor, args.calibration, args.seed,
                                       args.rounds or DEFAULT_ROUNDS, args.adversary, args.resume, not args.no_report,
                                       progress_wanted(args), _say)
    last = r.rounds[-1]
    print(f"crosswind reference-check --robust — {len(r.rounds)} rounds, {r.outcome}: {r.reason}; {r.wall_s:.1f} s")
    print(f"  the reference that bounds the fleet found sits {-last.max_margin_ms:.3f} to {-last.min_margin_ms:.3f} "
          f"m/s below the RCWCs over the 77 table points (CWC − RCWC {last.min_margin_ms:+.3f} .. "
          f"{last.max_margin_ms:+.3f} m/s)" if r.outcome == "bounded" else
          f"  the last reference: CWC − RCWC {last.min_margin_ms:+.3f} .. {last.max_margin_ms:+.3f} m/s over the 77 "
          "table points")
    print(f"  reference: {r.reference_file}")
    print(f"  rounds: {r.csv}")
    if args.json:
        print_json(r.to_json())
    return EXIT_OK if r.outcome == "bounded" else EXIT_FAILED


def _say(line: str) -> None:
    """A long run's line as it happens (on stderr: stdout keeps the result and --json)."""
    print("  " + line, file=sys.stderr, flush=True)
