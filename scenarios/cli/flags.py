"""Flag groups shared by the subcommands, defined once and meaning the same everywhere.

Documented names carry their units (``--anc-ms2``, ``--gust-peak-ms``, ``--cant-mm``); earlier spellings
keep working, hidden from ``--help``, each with one deprecation line on stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from crosswind.symbolic.arguments import InputError, choice, number, seed, whole

#: fewest bootstrap replicates of a 95 % interval: optimise.probabilistic.MIN_REPLICATES (this module imports
#: only the standard library, so that --help stays fast)
MIN_REPLICATES = 20
VEHICLE_HELP = ("vehicle YAML, or a vehicle FMU (FILE.fmu, FMI 2.0/3.0, Model Exchange or Co-Simulation; its "
                "code runs in a separate process; its binding: FILE.binding.yaml beside it, else crosswind's names) "
                "(default: embedded hs-baseline)")
WIND_HELP = "wind-model YAML (default: embedded en14067-6-reconstructed)"


def gate(rule, *params):
    """argparse type: the text as a number, then checked by the API's ``rule`` (so both say the same words)."""
    def parse(text: str):
        value = text if rule is choice else _as_number(text, whole_number=rule in (whole, seed))
        try:
            return rule("", value, *params)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    return parse


def _as_number(text: str, whole_number: bool):
    """The number a flag's text writes (an int where a whole number is meant), else the text itself (the rule
    then says what was expected of it)."""
    for kind in ((int, float) if whole_number else (float,)):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def at_least(minimum: int, maximum: int | None = None):
    """argparse type: a whole number >= minimum (and <= maximum)."""
    return gate(whole, minimum, maximum)


def quantity_text(text: str):
    """argparse type of an operating value: the number the text writes (or the text), checked against the
    quantity table by the subcommand, in the API's words (``--anc-ms2: expected ..., found ...``)."""
    return _as_number(text, whole_number=False)


def one_of(options) -> dict:
    """The ``type`` and ``metavar`` of a flag taking one of the texts ``options`` (the API's rule and words)."""
    return {"type": gate(choice, tuple(options)), "metavar": "{" + ",".join(options) + "}"}


#: argparse type of every seed: the one seed range
seed_arg = gate(seed)


finite_float = gate(number)


def out_path(text: str) -> Path:
    """argparse type of --out: a path, never an empty text (which would mean the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a folder or file name, found an empty text")
    return Path(text)


def deprecated(new: str):
    """An argparse action for an earlier spelling: stores like ``new`` and says so once on stderr."""
    class Deprecated(argparse.Action):
        def __call__(self, parser, namespace, values, option_string=None):
            print(f"crosswind: {option_string} is deprecated; use {new}", file=sys.stderr)
            setattr(namespace, self.dest, values)

    return Deprecated


def alias(p: argparse.ArgumentParser, old: str, new: str, dest: str, **kwargs) -> None:
    """``old`` as a hidden, deprecated spelling of ``new``."""
    p.add_argument(old, dest=dest, action=deprecated(new), help=argparse.SUPPRESS, **kwargs)


def vehicle(p: argparse.ArgumentParser, what: str = VEHICLE_HELP, positional: bool = False) -> None:
    """``--vehicle FILE``; ``positional``: the earlier positional vehicle too (deprecated, hidden)."""
    p.add_argument("--vehicle", type=Path, default=None, help=what)
    if positional:
        p.add_argument("vehicle_positional", nargs="?", type=Path, metavar="VEHICLE", help=argparse.SUPPRESS)


def binding(p: argparse.ArgumentParser) -> None:
    """``--binding FILE``: which variable of a vehicle FMU fills which role (crosswind schema binding)."""
    p.add_argument("--binding", type=Path, default=None,
                   help="binding YAML of a vehicle FMU: its wind or load inputs, wheel-load outputs and parameters "
                        "(default: FILE.binding.yaml beside FILE.fmu if there is one, else crosswind's own names, as "
                        "crosswind export fmu writes them)")


def wind(p: argparse.ArgumentParser, what: str = WIND_HELP) -> None:
    p.add_argument("--wind", type=Path, default=None, help=what)


def probability(text: str) -> float:
    """argparse type: a probability strictly between 0 and 1 (0 and 1 have no crossing on a fragility curve)."""
    return gate(number, "probabilistic.probability")(text)


def replicates(text: str) -> int:
    """argparse type of --bootstrap-replicates: 0 (no intervals) or at least 20 (a percentile interval needs them)."""
    value = at_least(0, 100_000)(text)
    if 0 < value < MIN_REPLICATES:
        raise argparse.ArgumentTypeError(f"expected 0 (no intervals) or at least {MIN_REPLICATES}, found {value}")
    return value


def probabilistic(p: argparse.ArgumentParser) -> None:
    """The settings of a probabilistic CWC (turbulent wind only); each replaces the run file's value."""
    g = p.add_argument_group("probabilistic CWC (a turbulent wind only; default: the run file's probabilistic: block)")
    g.add_argument("--probability", type=probability, action="append", metavar="P",
                   help="exceedance probability of the CWC, repeatable (default 0.5): U_p with P(U_p) = p")
    g.add_argument("--realisations-per-point", type=at_least(32, 100_000), metavar="N",
                   help="turbulent records per operating point, spent in whole levels of 16 (more per level above "
                        "160) (default 160: ±0.5 m/s intervals at p = 0.5)")
    g.add_argument("--seed", type=seed_arg, metavar="N",
                   help="base seed; realisation (seed, point, level, index) is the same on any executor (default 0)")
    g.add_argument("--bootstrap-replicates", type=replicates, metavar="N",
                   help=f"bootstrap replicates of the 95 %% intervals (default 200; 0: no intervals; else at least "
                        f"{MIN_REPLICATES})")


def operating_point(p: argparse.ArgumentParser, required: bool = True) -> None:
    """Speed, wind angle, a_nc and cant of one operating point (limits are checked against the quantity table)."""
    p.add_argument("--speed-kmh", type=quantity_text, required=required, default=None if required else 300.0,
                   help="train speed [km/h], 108-600" + ("" if required else " (default 300)"))
    p.add_argument("--wind-angle-deg", type=quantity_text, required=required, default=None if required else 90.0,
                   help="angle between wind and track [deg], 0-180 (90 = perpendicular)"
                        + ("" if required else " (default 90)"))
    p.add_argument("--anc-ms2", dest="anc_ms2", type=quantity_text, default=0.0,
                   help="uncompensated lateral acceleration a_nc [m/s²], 0-3 (0 = straight track; default 0)")
    alias(p, "--anc", "--anc-ms2", "anc_ms2", type=quantity_text)
    p.add_argument("--cant-mm", type=quantity_text, default=None,
                   help="cant in curves [mm], 0-250 (default: the wind file's; straight track has none)")


def execution(p: argparse.ArgumentParser) -> None:
    """Where the batches run: local worker processes, or a Dask cluster."""
    p.add_argument("--workers", type=at_least(1, 256), default=None,
                   help="local worker processes (default: all cores; 1: in this process)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler at ADDRESS instead "
                   "(e.g. tcp://host:8786); an unreachable address fails within a few seconds")
    p.add_argument("--dask-wait-s", type=finite_float, default=60.0, metavar="SECONDS",
                   help="with --dask: how long to wait for a worker when every worker is gone before stopping "
                        "with the results so far (default 60)")


def output(p: argparse.ArgumentParser, default: Path | None, what: str, resume: str | None = None,
           report: bool = True, required: bool = False) -> None:
    """``--out`` (a folder unless ``what`` says a file), ``--resume`` where it exists, ``--no-report``, ``--json``."""
    text = what + ("" if default is None else f" (default: {default})")
    p.add_argument("--out", type=out_path, default=default, required=required, help=text)
    if resume:
        p.add_argument("--resume", action="store_true", help=resume)
    if report:
        p.add_argument("--no-report", action="store_true", help="skip the LaTeX/PDF report")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON summary; no progress bar")
