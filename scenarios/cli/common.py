"""What every subcommand shares once its module is loaded: the error types the root maps to exit codes,
the executor a command asks for, the vehicle it names, the operating point it checks, how it prints."""

from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from crosswind.optimise.log import LogMismatch
from crosswind.symbolic.arguments import InputError, number
from crosswind.symbolic.fmi import FmuRefused
from crosswind.symbolic.parameters import OperatingPoint
from crosswind.symbolic.simulate import OutOfRange

from ..errors import ScenarioError, UsageError
from ..execution.dask_executor import ClusterLost
from ..execution.executors import close, make_executor
from ..outputs.results import ResumeMismatch

#: exit 2, "error: ..."
USAGE_ERRORS = (UsageError, OutOfRange, ResumeMismatch, LogMismatch)
#: exit 2, "error in input file: ..."
INPUT_ERRORS = (ScenarioError, FmuRefused)
#: exit 1, the results so far kept
RUN_FAILURES = (ClusterLost,)


#: the flag of an API argument where the names differ (the rest: ``--`` and the name with dashes)
FLAG_NAMES = {"adversaries": "--adversary", "max_nodes": "--fragility-nodes", "screening_file": "--screening",
              "run_file": "RUN", "line": "LINE", "calibration": "CALIBRATION", "text": "TEXT"}


def flag_of(argument: str) -> str:
    """The command line's spelling of an API argument (a settings field by its own flag: ``settings.seed``)."""
    if argument.startswith("-"):
        return argument
    name = argument.split(".")[-1].split(" ")[0]
    return FLAG_NAMES.get(name) or "--" + name.replace("_", "-")


def refusal(exc: InputError) -> str:
    """The gate's words for a refused argument, with the argument spelled as its flag."""
    return f"{flag_of(exc.field)}{str(exc)[len(exc.field):]}" if exc.field else str(exc)


def within(name: str, value: float, quantity: str) -> float:
    """``value`` of the flag ``name`` by the quantity table's row ``quantity`` (the API's rule and words)."""
    return number(name, value, quantity)


def operating_point(args, default_cant_m: float) -> OperatingPoint:
    """The operating point of ``--speed-kmh --wind-angle-deg --anc-ms2 --cant-mm``, checked like file values."""
    within("--speed-kmh", args.speed_kmh, "speed_kmh")
    within("--wind-angle-deg", args.wind_angle_deg, "wind_angle_deg")
    within("--anc-ms2", args.anc_ms2, "anc_ms2")
    cant_mm = default_cant_m * 1000.0 if args.cant_mm is None else args.cant_mm
    within("--cant-mm", cant_mm, "cant_mm")
    if args.cant_mm is not None and args.cant_mm != 0 and args.anc_ms2 == 0:
        # straight track is level (symbolic/track.py): a cant given there would be echoed and change nothing
        raise UsageError(f"--cant-mm applies to curves: expected --anc-ms2 above 0 with it (straight track has no "
                         f"cant), found --cant-mm {args.cant_mm:g} with --anc-ms2 0")
    return OperatingPoint.from_kmh(args.speed_kmh, args.wind_angle_deg, args.anc_ms2, cant_mm / 1000.0)


def vehicle_file(args) -> Path | None:
    """``--vehicle``, or the earlier positional vehicle (deprecated); both at once is a contradiction."""
    positional = getattr(args, "vehicle_positional", None)
    if positional is not None:
        if args.vehicle is not None:
            raise UsageError(f"give the vehicle once: --vehicle {args.vehicle} and the positional {positional}")
        print(f"crosswind: the positional vehicle is deprecated; use --vehicle {positional}", file=sys.stderr)
        return positional
    return args.vehicle


@contextmanager
def executor_for(args):
    """The executor the arguments ask for, closed when the command is done."""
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


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return str(obj)


def print_json(summary: dict) -> None:
    print(json.dumps(summary, default=_json_default))


def print_provenance(provenance: dict[str, str]) -> None:
    for name, status in provenance.items():
        print(f"  data: {name}: {status}")


def print_report(report) -> None:
    """The report's line: its PDF, or why there is none (``report`` None: not asked for)."""
    if report is not None:
        print(f"  report: {report.pdf}" if report.pdf else f"  report: no PDF ({report.reason})")
