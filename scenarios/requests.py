"""The one gate of every door: a request model per public function, checked before any work starts.

Each API function is wrapped by ``gated(Model)``: its arguments build the model (a frozen dataclass whose
fields carry their rule, from ``crosswind.symbolic.arguments``), which refuses a bad value with ``InputError``
(``<argument>: expected <what>, found <what>``); the function then runs with the normalised values.  The
command line calls the same functions, and its flag types use the same rules, so both doors refuse the same
values in the same words (the CLI spells the argument as its flag and exits 2).
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path

from crosswind.optimise.probabilistic import ProbabilisticSettings
from crosswind.optimise.risk import Threshold
from crosswind.symbolic.arguments import InputError, choice, flag, found, number, seed, whole
from crosswind.symbolic.contact_geometry import WheelsetOnTrack
from crosswind.symbolic.fmi import FmuScenario

from .inputs import Scenario
from .runs.export import FMU_KINDS, INPUT_KINDS
from .runs.reference_check import DEFAULT_ADVERSARIES, DEFAULT_SEED
from .runs.risk_fragility import FragilitySettings
from .runs.robust import DEFAULT_ROUNDS
from .runs.simulate import BACKENDS, MODELS

RULE = "rule"
POINT_SETS = ("all", "calibration", "required")
METHODS = ("stages", "gradient")
STAGES = ("1", "2", "all")
SCREEN_MODELS = ("mbd", "quasi-static")
VARIABLE_SETS = ("retained", "stage2", "all")
JACOBIANS = ("exact", "fd")
CONSTRAINT_SETS = ("calibration", "required", "all")
#: the keyword options of ``calibrate`` per method (the run functions' own), each with its rule
STAGE_OPTIONS = ("budget", "batch", "seed", "iterations", "resume", "report", "progress", "screening_file")
GRADIENT_OPTIONS = ("variables", "screening_file", "jacobian", "constrain", "bound_fleet", "resume", "report",
                    "settings")


def arg(rule: Callable, *params, default=MISSING, default_factory=MISSING, optional: bool = False, **kw):
    """A request field checked by ``rule(name, value, *params, **kw)``; ``optional``: None passes."""
    return field(default=default, default_factory=default_factory, metadata={RULE: (rule, params, kw, optional)})


def path(name: str, value) -> Path:
    """A file or folder name: a text or a path, never an empty text (which would mean the current folder)."""
    if not isinstance(value, (str, Path)) or not str(value).strip():
        raise InputError(name, "a file or folder name (a str or Path)", found(value))
    return Path(value)


def instance(name: str, value, kind: type, what: str):
    if not isinstance(value, kind):
        raise InputError(name, what, found(value))
    return value


def executor(name: str, value):
    """Anything with ``submit`` (``concurrent.futures``, a Dask client's executor, ``cw.local_workers(n)``)."""
    if not callable(getattr(value, "submit", None)):
        raise InputError(name, "an executor (anything with submit: concurrent.futures, a Dask client's "
                               "executor, cw.local_workers(n)) or None", found(value))
    return value


def callback(name: str, value):
    if not callable(value):
        raise InputError(name, "a function taking one line of text, or None", found(value))
    return value


def threshold(name: str, value) -> Threshold:
    """A Threshold, a probability per passage (1e-7) or a text as the command line takes it ('0.01/year')."""
    if isinstance(value, str):
        text, _, per = value.partition("/")
        try:
            value = Threshold(float(text), per.strip() or "passage")
        except ValueError:
            raise InputError(name, "P, P/passage or N/year", found(value)) from None
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        if not isinstance(value, Threshold):
            raise InputError(name, "a Threshold, a probability per passage or a text 'N/year'", found(value))
    else:
        value = Threshold(float(value), "passage")
    if value.per not in ("passage", "year"):
        raise InputError(name, "P, P/passage or N/year", found(value.per))
    top = 1.0 if value.per == "passage" else math.inf
    if isinstance(value.value, bool) or not isinstance(value.value, (int, float)) or not 0 < value.value <= top \
            or value.value == math.inf:
        raise InputError(name, "a positive threshold (a probability at most 1 per passage)", found(value.value))
    return value


def probabilistic(name: str, value) -> ProbabilisticSettings:
    instance(name, value, ProbabilisticSettings, "ProbabilisticSettings or None")
    whole(f"{name}.realisations_per_point", value.realisations_per_point, 32, 100_000)
    seed(f"{name}.seed", value.seed)
    replicates = whole(f"{name}.bootstrap_replicates", value.bootstrap_replicates, 0, 100_000)
    if 0 < replicates < 20:
        raise InputError(f"{name}.bootstrap_replicates", "0 (no intervals) or at least 20", found(replicates))
    return value


def fragility(name: str, value) -> FragilitySettings:
    instance(name, value, FragilitySettings, "FragilitySettings or None")
    whole(f"{name}.max_nodes", value.max_nodes, 4, 400)
    whole(f"{name}.realisations_per_node", value.realisations_per_node, 32, 100_000)
    number(f"{name}.low_tail_p", value.low_tail_p, "probabilistic.probability")
    seed(f"{name}.seed", value.seed)
    return value


class Request:
    """Checks every field by its rule when built (and stores the normalised value)."""

    def __post_init__(self):
        for f in fields(self):
            rule, params, kw, optional = f.metadata[RULE]
            value = getattr(self, f.name)
            if not (optional and value is None):
                object.__setattr__(self, f.name, rule(f.name, value, *params, **kw))
        self.check()

    def check(self) -> None:
        """Rules that tie fields together (none by default)."""


def _scenario(fmu: bool = True):
    """A scenario argument; ``fmu``: a vehicle FMU's scenario too (the exports take crosswind's own vehicles)."""
    if not fmu:
        return arg(instance, Scenario, "a Scenario of crosswind's own vehicle (cw.load_scenario(...)) or None",
                   default=None, optional=True)
    return arg(instance, (Scenario, FmuScenario), "a Scenario (cw.load_scenario(...)) or None", default=None,
               optional=True)


def _optional_path():
    return arg(path, default=None, optional=True)


def _executor():
    return arg(executor, default=None, optional=True)


def _flag(default: bool):
    return arg(flag, default=default)


@dataclass(frozen=True)
class WorkersRequest(Request):
    workers: int | None = arg(whole, 1, 256, default=None, optional=True)


@dataclass(frozen=True)
class SimulateRequest(Request):
    scenario: Scenario | None = _scenario()
    speed_kmh: float = arg(number, "speed_kmh", default=300.0)
    wind_angle_deg: float = arg(number, "wind_angle_deg", default=90.0)
    anc_ms2: float = arg(number, "anc_ms2", default=0.0)
    gust_peak_ms: float = arg(number, "gust_peak_ms", default=30.0)
    cant_mm: float | None = arg(number, "cant_mm", default=None, optional=True)
    model: str = arg(choice, MODELS, default="mbd")
    backend: str = arg(choice, BACKENDS, default="compiled")
    out: Path | None = _optional_path()

    def check(self) -> None:
        if isinstance(self.scenario, FmuScenario) and self.model != "mbd":
            raise InputError("model", "mbd with a vehicle FMU (it has no quasi-static model)", self.model)
        if self.out is not None and self.model == "quasi-static":
            raise InputError("out", "no output folder with model 'quasi-static' (only the multibody model has "
                                    "time series)", str(self.out))


@dataclass(frozen=True)
class _TableRequest(Request):
    """What both CWC tables of a scenario take (fields by keyword: ``gated`` passes them so)."""

    scenario: Scenario | None = _scenario()
    grid: Path | None = _optional_path()
    targets: Path | None = _optional_path()
    out: Path | None = _optional_path()
    executor: object = _executor()
    resume: bool = _flag(False)
    report: bool = _flag(True)
    progress: bool = _flag(False)


@dataclass(frozen=True)
class CwcTableRequest(_TableRequest):
    points: str = arg(choice, POINT_SETS, default="all")
    tolerance_ms: float = arg(number, "search.tolerance_ms", default=0.05)
    bracket_top_ms: float = arg(number, "search.bracket_top_ms", default=80.0)


@dataclass(frozen=True)
class ProbabilisticCwcRequest(_TableRequest):
    points: str = arg(choice, POINT_SETS, default="calibration")
    settings: ProbabilisticSettings | None = arg(probabilistic, default=None, optional=True)


@dataclass(frozen=True)
class CwcFileRequest(Request):
    run_file: Path | None = _optional_path()
    out: Path | None = _optional_path()
    points: str = arg(choice, POINT_SETS, default="all")
    executor: object = _executor()
    resume: bool = _flag(False)
    report: bool | None = arg(flag, default=None, optional=True)
    progress: bool = _flag(False)
    vehicle: Path | None = _optional_path()
    wind: Path | None = _optional_path()
    settings: ProbabilisticSettings | None = arg(probabilistic, default=None, optional=True)
    binding: Path | None = _optional_path()


@dataclass(frozen=True)
class ScreenRequest(Request):
    calibration: Path | None = _optional_path()
    out: Path = arg(path, default=Path("out/calibration/screening"))
    executor: object = _executor()
    trajectories: int | None = arg(whole, 2, 1000, default=None, optional=True)
    seed: int | None = arg(seed, default=None, optional=True)
    model: str = arg(choice, SCREEN_MODELS, default="mbd")
    resume: bool = _flag(False)
    progress: bool = _flag(False)
    vehicle: Path | None = _optional_path()


#: each option of ``calibrate``: its rule
_OPTION_RULES = {
    "budget": (whole, 2, 100_000), "batch": (whole, 1, 2), "seed": (seed,), "iterations": (whole, 1, 1000),
    "resume": (flag,), "report": (flag,), "progress": (flag,), "screening_file": (path,),
    "variables": (choice, VARIABLE_SETS), "jacobian": (choice, JACOBIANS), "constrain": (choice, CONSTRAINT_SETS)}


@dataclass(frozen=True)
class CalibrateRequest(Request):
    calibration: Path | None = _optional_path()
    method: str = arg(choice, METHODS, default="stages")
    stage: str = arg(choice, STAGES, default="all")
    out: Path = arg(path, default=Path("out/calibration"))
    executor: object = _executor()
    vehicle: Path | None = _optional_path()
    options: dict = arg(instance, dict, "keyword options", default_factory=dict)

    def check(self) -> None:
        allowed = GRADIENT_OPTIONS if self.method == "gradient" else STAGE_OPTIONS
        for name, value in self.options.items():
            if name not in allowed:
                raise InputError(name, f"an option of method {self.method!r} ({', '.join(allowed)})",
                                 "an unknown option")
            if value is not None and name in _OPTION_RULES:
                rule, *params = _OPTION_RULES[name]
                self.options[name] = rule(name, value, *params)


def no_fmu(name: str, value: Path | None, command: str) -> None:
    """A vehicle FMU where a command takes crosswind's own vehicles only."""
    if value is not None and Path(value).suffix.lower() == ".fmu":
        raise InputError(name, f"a vehicle YAML ({command} runs crosswind's own model: its turbulent realisations "
                         "are native simulations; without --fragility risk takes a vehicle FMU)", str(value))


@dataclass(frozen=True)
class RiskRequest(Request):
    line: Path | None = _optional_path()
    vehicle: Path | None = _optional_path()
    compare: Path | None = _optional_path()
    wind: Path | None = _optional_path()
    threshold: Threshold | None = arg(threshold, default=None, optional=True)
    out: Path = arg(path, default=Path("out/risk"))
    executor: object = _executor()
    report: bool = _flag(True)
    progress: bool = _flag(False)
    fragility: FragilitySettings | None = arg(fragility, default=None, optional=True)

    def check(self) -> None:
        if self.fragility is not None:  # the turbulent realisations run crosswind's own model only
            no_fmu("vehicle", self.vehicle, "risk --fragility")
            no_fmu("compare", self.compare, "risk --fragility")


def _variants():
    return arg(whole, 1, 500, default=20)


def _adversaries():
    return arg(whole, 0, 50, default=DEFAULT_ADVERSARIES)


@dataclass(frozen=True)
class ReferenceCheckRequest(Request):
    line: Path | None = _optional_path()
    reference: Path | None = _optional_path()
    variants: int = _variants()
    out: Path = arg(path, default=Path("out/reference-check"))
    executor: object = _executor()
    calibration: Path | None = _optional_path()
    seed: int = arg(seed, default=DEFAULT_SEED)
    resume: bool = _flag(False)
    report: bool = _flag(True)
    progress: bool = _flag(False)
    adversaries: int = _adversaries()
    say: Callable | None = arg(callback, default=None, optional=True)

    fleet: tuple = arg(instance, (tuple, list), "a list of vehicle files", default=())

    def check(self) -> None:
        object.__setattr__(self, "fleet", tuple(path(f"fleet[{k}]", f) for k, f in enumerate(self.fleet)))


@dataclass(frozen=True)
class RobustReferenceCheckRequest(Request):
    line: Path | None = _optional_path()
    variants: int = _variants()
    out: Path = arg(path, default=Path("out/reference-check"))
    executor: object = _executor()
    calibration: Path | None = _optional_path()
    seed: int = arg(seed, default=DEFAULT_SEED)
    rounds: int = arg(whole, 1, 20, default=DEFAULT_ROUNDS)
    adversaries: int = _adversaries()
    resume: bool = _flag(False)
    report: bool = _flag(True)
    progress: bool = _flag(False)
    say: Callable | None = arg(callback, default=None, optional=True)


def _command():
    return arg(instance, str, "a text", default="crosswind (Python API)")


@dataclass(frozen=True)
class ExportCRequest(Request):
    scenario: Scenario | None = _scenario(fmu=False)
    out: Path = arg(path, default=Path("out/c-package"))
    command: str = _command()


@dataclass(frozen=True)
class ExportFmuRequest(Request):
    scenario: Scenario | None = _scenario(fmu=False)
    out: Path = arg(path, default=Path("out/vehicle.fmu"))
    speed_kmh: float = arg(number, "speed_kmh", default=300.0)
    wind_angle_deg: float = arg(number, "wind_angle_deg", default=90.0)
    anc_ms2: float = arg(number, "anc_ms2", default=0.0)
    cant_mm: float | None = arg(number, "cant_mm", default=None, optional=True)
    mean_wind_ms: float = arg(number, "mean_wind_ms", default=0.0)
    kind: str = arg(choice, FMU_KINDS, default="model-exchange")
    inputs: str = arg(choice, INPUT_KINDS, default="wind")
    command: str = _command()

    def check(self) -> None:
        if self.kind == "model-exchange" and self.inputs != "wind":
            raise InputError("inputs", "wind for a model-exchange FMU (loads needs kind co-simulation)",
                             found(self.inputs))


@dataclass(frozen=True)
class ContactRequest(Request):
    wheel: Path | None = _optional_path()
    rail: Path | None = _optional_path()
    out: Path = arg(path, default=Path("out/contact"))
    setup: WheelsetOnTrack | None = arg(instance, WheelsetOnTrack, "a WheelsetOnTrack or None", default=None,
                                        optional=True)
    y_max_mm: float = arg(number, None, 0.0, 30.0, default=10.0)
    step_mm: float = arg(number, None, 0.0, 30.0, default=0.1)
    report: bool = _flag(True)

    def check(self) -> None:
        if not 0 < self.step_mm <= self.y_max_mm:
            raise InputError("step_mm", f"above 0 and at most y_max_mm ({self.y_max_mm:g})", found(self.step_mm))


def gated(model: type[Request]):
    """``fn`` with its arguments checked by ``model`` first (a ``**options`` parameter is its ``options``)."""
    def wrap(fn):
        signature = inspect.signature(fn)
        var_kw = next((p.name for p in signature.parameters.values() if p.kind is p.VAR_KEYWORD), None)

        @functools.wraps(fn)
        def checked(*args, **kwargs):
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            values = dict(bound.arguments)
            request = model(**{k: dict(v) if k == var_kw else v for k, v in values.items()})
            normalised = {k: getattr(request, k) for k in values}
            extra = normalised.pop(var_kw, {}) if var_kw else {}
            return fn(**normalised, **extra)

        checked.request_model = model
        return checked

    return wrap
