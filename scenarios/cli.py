"""The ``crosswind`` command line: a thin layer over the scenarios' run functions.

Exit codes: 0 done; 1 the computation ran but failed (or a target was not
met); 2 bad arguments, bad input file or unusable output folder (one line on
stderr saying what and where); 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import UsageError
from .risk_commands import risk_parser

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

PROVENANCE_NOTE = ("Data marked illustrative, assumed or reconstructed (the default coefficients and target set, "
                   "the reconstructed gust) are not values checked against EN 14067-6 or the TSI.")


def at_least(minimum: int, maximum: int | None = None):
    """argparse type: a whole number >= minimum (and <= maximum)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, found {text!r}") from None
        if value < minimum or (maximum is not None and value > maximum):
            top = f" and at most {maximum}" if maximum is not None else ""
            raise argparse.ArgumentTypeError(f"expected at least {minimum}{top}, found {value}")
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
    p.add_argument("--workers", type=at_least(1, 256), default=None, help="local worker processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler at ADDRESS instead "
                   "(e.g. tcp://host:8786); an unreachable address fails within a few seconds")
    p.add_argument("--dask-wait-s", type=finite_float, default=60.0, metavar="SECONDS",
                   help="with --dask: how long to wait for a worker when every worker is gone before stopping "
                        "with the results so far (default 60)")


def operating_point_args(p: argparse.ArgumentParser, required: bool = True) -> None:
    p.add_argument("--speed-kmh", type=finite_float, required=required, default=None if required else 300.0,
                   help="train speed [km/h], 108-600" + ("" if required else " (default 300)"))
    p.add_argument("--wind-angle-deg", type=finite_float, required=required, default=None if required else 90.0,
                   help="angle between wind and track [deg], 0-180 (90 = perpendicular)")
    p.add_argument("--anc-ms2", "--anc", dest="anc_ms2", type=finite_float, default=0.0,
                   help="uncompensated lateral acceleration a_nc [m/s²], 0-3 (0 = straight track; default 0)")


def _simulate_parser(sub) -> None:
    sim = sub.add_parser("simulate", help="one operating point, one gust: max windward unloading",
                         description=("Simulate the vehicle through the gust at one operating point and assess "
                                      "the windward wheel unloading ΔQ/Q0 per bogie (2 Hz filtered maximum). "
                                      "Without a vehicle file the embedded baseline 'hs-baseline' is used. "
                                      + PROVENANCE_NOTE))
    sim.add_argument("vehicle", nargs="?", help="vehicle YAML (default: embedded hs-baseline)")
    sim.add_argument("--wind", help="wind-model YAML (default: embedded en14067-6-reconstructed)")
    operating_point_args(sim)
    sim.add_argument("--cant-mm", type=finite_float, default=None,
                     help="cant in curves [mm], 0-250 (default: the wind file's; straight track has none)")
    sim.add_argument("--gust-peak-ms", "--gust-ms", dest="gust_peak_ms", type=finite_float, required=True,
                     help="gust peak wind speed û [m/s], 0-150")
    sim.add_argument("--model", choices=("mbd", "quasi-static"), default="mbd",
                     help="mbd: compiled 23-DOF multibody model (default); quasi-static: three-mass roll balance")
    sim.add_argument("--backend", choices=("compiled", "vm"), default="compiled",
                     help="compiled C (default) or CasADi's virtual machine")
    sim.add_argument("--out", type=Path, help="directory for the time series (CSV) and plot (PNG)")
    sim.add_argument("--json", action="store_true", help="last stdout line: one JSON object with the result")
    sim.set_defaults(func=cmd_simulate)


def _cwc_parser(sub) -> None:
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
    cwc.add_argument("--resume", action="store_true", help="keep the points already in the results file "
                     "(computed for the same inputs) and compute only the missing ones")
    cwc.add_argument("--no-report", action="store_true", help="skip the LaTeX/PDF report")
    cwc.add_argument("--json", action="store_true", help="last stdout line: one JSON summary; no progress bar")
    cwc.set_defaults(func=cmd_cwc)


def _calibration_parsers(sub) -> None:
    def common(p):
        p.add_argument("calibration", nargs="?", help="calibration YAML (default: embedded interoperable.yaml)")
        p.add_argument("--out", type=Path, default=Path("out/calibration"),
                       help="output directory (default: out/calibration)")
        executor_args(p)
        p.add_argument("--seed", type=at_least(0, 2**32 - 1), default=None,
                       help="random seed (default: the calibration file's)")
        p.add_argument("--resume", action="store_true", help="continue from the evaluation log of the same inputs")
        p.add_argument("--json", action="store_true", help="last stdout line: one JSON summary; no progress bar")

    scr = sub.add_parser("screen", help="Morris screening of the candidate calibration variables",
                         description=("Morris one-at-a-time screening (SALib) of the calibration file's candidate "
                                      "variables on its representative condition, driven by the target gust. Ranks "
                                      "mu*, mu, sigma and writes the retained set for stage 1. Each trajectory is "
                                      "logged as it finishes; --resume continues a killed run. " + PROVENANCE_NOTE))
    common(scr)
    scr.add_argument("--trajectories", type=at_least(2, 1000), default=None,
                     help="Morris trajectories r (default: the file's)")
    scr.add_argument("--model", choices=("mbd", "quasi-static"), default="mbd",
                     help="model screened (default: mbd; quasi-static for an instant check)")
    scr.set_defaults(func=cmd_screen)

    cal = sub.add_parser("calibrate", help="calibrate the interoperable vehicle (stage 1, stage 2, or all)",
                         description=(
                             "Stage 1: Bayesian optimisation (GPy) of the retained multibody and aerodynamic "
                             "variables so that max ΔQ/Q0 at the 16 calibration points, driven by their target "
                             "gusts, sits at the limit. Stage 2: from stage 1's best vehicle, an Ipopt NLP over "
                             "factor knots of C_Fy, C_Fz, C_Mx, C_Mz (cumulative change and topology kept) with hard "
                             "constraints y_k >= 0.9 (CWC <= RCWC), on GP models checked by simulation until the "
                             "simulated responses comply. 'all': screening, stage 1, stage 2 and the 77-point "
                             "validation of the nominal, stage-1 and stage-2 vehicles, with one report; each stage "
                             "continues from results of the same inputs. Every evaluation is logged as it "
                             "finishes; --resume continues a killed stage. Writes the vehicle as a complete YAML "
                             "file and a run file for 'crosswind cwc'. Exit 1 when stage 2 cannot meet the "
                             "constraints. " + PROVENANCE_NOTE))
    common(cal)
    cal.add_argument("--stage", choices=("1", "2", "all"), default=None,
                     help="1: Bayesian optimisation; 2: constrained refinement (reads OUT/stage1); all: the pipeline "
                          "(required unless --method gradient)")
    cal.add_argument("--method", choices=("stages", "gradient"), default=None,
                     help="stages: the two-stage pipeline (--stage); gradient: SLSQP with exact sensitivities "
                          "through the compiled model, hard y_k >= 0.9 (writes OUT/gradient)")
    cal.add_argument("--variables", choices=("retained", "stage2", "all"), default=None,
                     help="gradient method's variables: the screening's retained set, all 24 candidates "
                          "(default), or all with the stage-2 knot factors and their curve constraints")
    cal.add_argument("--jacobian", choices=("exact", "fd"), default=None,
                     help="gradient method's Jacobians: exact adjoint (default) or finite differences")
    cal.add_argument("--iterations", type=at_least(1, 1000), default=None,
                     help="stage-2 verify iterations (default: the file's)")
    cal.add_argument("--budget", type=at_least(2, 100_000), default=None,
                     help="objective evaluations (default: the file's, 150)")
    cal.add_argument("--batch", type=int, choices=(1, 2), default=None, help="points per BO step (default: the file's)")
    cal.add_argument("--screening", type=Path, default=None,
                     help="retained.yaml of the screening (default: OUT/screening/retained.yaml)")
    cal.add_argument("--no-report", action="store_true", help="skip the LaTeX/PDF report")
    cal.set_defaults(func=cmd_calibrate)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="crosswind", description=(
        "Railway crosswind safety workbench: wheel unloading of a vehicle running through the "
        "standard gust, characteristic wind curves (CWCs) and the interoperable reference vehicle. "
        + PROVENANCE_NOTE), epilog="Exit codes: 0 done, 1 computation failed, 2 bad input or arguments, "
                                   "130 interrupted.")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _simulate_parser(sub)
    _cwc_parser(sub)
    _calibration_parsers(sub)
    __import__("crosswind.scenarios.export_commands", fromlist=["_"]).add_export_parsers(sub)  # it imports cli
    risk_parser(sub)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"crosswind {version('crosswind')}"
    except PackageNotFoundError:
        return "crosswind (not installed)"


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return str(obj)


def print_json(summary: dict) -> None:
    print(json.dumps(summary, default=_json_default))


@contextmanager
def executor_for(args):
    """The executor the arguments ask for, closed when the command is done."""
    from .execution.executors import close, make_executor

    if args.dask_wait_s < 0:
        raise UsageError(f"--dask-wait-s must not be negative, found {args.dask_wait_s:g}")
    options = {"wait_for_workers_s": args.dask_wait_s} if args.dask is not None else {}
    executor = make_executor(args.workers, args.dask, **options)
    try:
        yield executor
    finally:
        close(executor)


def progress_wanted(args) -> bool:
    return sys.stderr.isatty() and not args.json


# ---------------------------------------------------------------- commands
def cmd_simulate(args) -> int:
    from .commands import simulate

    return simulate(args)


def cmd_cwc(args) -> int:
    from .commands import cwc

    return cwc(args)


def cmd_screen(args) -> int:
    from .commands import screen

    return screen(args)


def cmd_calibrate(args) -> int:
    from .commands import calibrate

    return calibrate(args)


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    from crosswind.symbolic.simulate import OutOfRange

    from .errors import ScenarioError
    from .execution.dask_executor import ClusterLost
    from .outputs.results import ResumeMismatch

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (UsageError, OutOfRange, ResumeMismatch) as exc:
        print(f"crosswind {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ScenarioError as exc:
        print(f"crosswind {args.command}: error in input file: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ClusterLost as exc:
        print(f"crosswind {args.command}: error: {exc}; the results written so far are kept (--resume continues)",
              file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"crosswind {args.command}: interrupted; the results written so far are kept (--resume continues)",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - the last safety net: one line, never a traceback
        if os.environ.get("CROSSWIND_TRACEBACK"):
            raise
        print(f"crosswind {args.command}: {failure_line(exc)}", file=sys.stderr)
        return EXIT_FAILED


def failure_line(exc: BaseException) -> str:
    """One line for a failure no check foresaw (CROSSWIND_TRACEBACK=1 shows the traceback instead)."""
    text = " ".join(str(exc).split())[:300] or type(exc).__name__
    if isinstance(exc, MemoryError):
        return "failed: out of memory; the results written so far are kept (--resume continues)"
    if isinstance(exc, OSError):
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        return f"failed: {exc.strerror or text}{where}; the results written so far are kept (--resume continues)"
    if isinstance(exc, RuntimeError):
        return f"failed: {text}; the results written so far are kept (--resume continues)"
    return (f"internal error ({type(exc).__name__}: {text}); the results written so far are kept (--resume "
            "continues); CROSSWIND_TRACEBACK=1 shows where")


if __name__ == "__main__":
    sys.exit(main())
