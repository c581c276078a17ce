"""Calibration files (the design space over a run's baseline vehicle, and the stage settings), and the screening
result a later stage reads back (``retained.yaml`` written by ``crosswind screen``)."""

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from crosswind.optimise.bayesopt import BOSettings
from crosswind.optimise.evaluation import ResponsePoint
from crosswind.optimise.space import DesignSpace, DesignVariable, nominal_value
from crosswind.optimise.stage1 import Stage1Settings
from crosswind.optimise.stage2 import Stage2Settings
from crosswind.reports.calibration_report import ScreeningSummary
from crosswind.symbolic.grid import Grid, GridPoint, TargetSet
from crosswind.symbolic.parameters import Provenance, Vehicle
from crosswind.symbolic.quantities import QUANTITIES, Quantity
from pydantic import ConfigDict, Field, StrictBool

from ..errors import ScenarioError
from .runfile import RunSpec, load_grid, load_run, load_targets
from .scenario import DATA, Scenario, load_scenario
from .schema import Provenance as ProvenanceBlock
from .schema import Strict, choice, file_path, listof, num, read, text, whole

DEFAULT_CALIBRATION = DATA / "calibration" / "interoperable.yaml"
_SEED = whole(0, 2**32 - 1)
_NON_NEGATIVE, _POSITIVE = Quantity("1", "non-negative"), Quantity("1", "positive")


@dataclass(frozen=True)
class ScreeningSpec:
    point: GridPoint
    trajectories: int = 10
    levels: int = 4
    seed: int = 1
    fix_smallest: int = 6
    force_fix: tuple[str, ...] = ()


@dataclass(frozen=True)
class CalibrationSpec:
    name: str
    file: Path
    provenance: Provenance
    run: RunSpec
    scenario: Scenario
    space: DesignSpace
    screening: ScreeningSpec
    stage1: Stage1Settings
    stage2: Stage2Settings
    grid: Grid
    targets: TargetSet
    calibration_points: list[ResponsePoint] = field(default_factory=list)

    @property
    def screening_rcwc_ms(self) -> float:
        return self.targets.target(self.screening.point)


class Variable(Strict):
    field: str
    relative: num(_POSITIVE) | None = None
    fleet: listof(num(_POSITIVE), "a list of the other trains' values") | None = None


class Screening(Strict):
    anc_ms2: num("anc_ms2") = 0.0
    wind_angle_deg: num("wind_angle_deg") = 90.0
    speed_kmh: num("speed_kmh") = 300.0
    trajectories: whole(2, 1000) = 10
    levels: whole(2, 20) = 4
    seed: _SEED = 1
    fix_smallest: whole(0) = 6
    force_fix: listof(str, "a list of design-variable names", 0) | None = None


class Stage1(Strict):
    budget: whole(2, 100_000) = 150
    initial_points: whole(2) | None = None
    batch: whole(1, 64) = 2
    seed: _SEED = 7
    lambda_: num(_NON_NEGATIVE) = Field(1.0, alias="lambda")
    theta: num(_NON_NEGATIVE) = 10.0
    acquisition: choice("ei", "lcb", what="ei or lcb") = "ei"


_S2 = Stage2Settings()


class Stage2(Strict):
    coefficients: listof(str, "a list of distinct coefficient names") = list(_S2.coefficients)
    knots_deg: listof(num(Quantity("deg")), "a non-empty list of numbers") = list(_S2.knots_deg)
    half_width: num(Quantity("1", "positive", 1e-3, 0.4)) = _S2.half_width
    knot_step: num(Quantity("1", "positive", 0.0001, 1.0)) | None = _S2.knot_step
    initial_points: whole(2, 100000) | None = None
    iterations: whole(1, 1000) = _S2.iterations
    kappa: num(_NON_NEGATIVE) = _S2.kappa
    margin: num(Quantity("1", "non-negative", 0.0, 0.05)) = _S2.margin
    tighten: StrictBool = _S2.tighten
    improvement_tol: num(_NON_NEGATIVE) = _S2.improvement_tol
    patience: whole(1, 1000) = _S2.patience
    seed: _SEED = _S2.seed


class CalibrationFile(Strict):
    name: text("a non-empty name") | None = None
    provenance: ProvenanceBlock
    run: file_path("the path of a run file (relative to this file)", "an existing run file")
    variables: dict[str, Variable]
    frequency_band_hz: listof(num(Quantity("Hz", "positive")), "[lower, upper] in Hz", 2) = [0.75, 1.40]
    screening: Screening = Screening()
    stage1: Stage1 = Stage1()
    stage2: Stage2 = Stage2()


def _bounds(name: str, spec: Variable, nominal: float, path: Path) -> tuple[float, float, str]:
    where = f"variables.{name}"
    if (spec.relative is None) == (spec.fleet is None):
        raise ScenarioError(path, where, "exactly one of 'relative' or 'fleet'", sorted(spec.model_fields_set))
    if spec.relative is not None:
        if spec.relative >= 1:
            raise ScenarioError(path, f"{where}.relative", "a fraction below 1", spec.relative)
        return nominal * (1 - spec.relative), nominal * (1 + spec.relative), f"±{spec.relative * 100:g} %"
    return min(nominal, *spec.fleet), max(nominal, *spec.fleet), "fleet min-max"


def _variable(name: str, spec: Variable, vehicle: Vehicle, path: Path) -> DesignVariable:
    where = f"variables.{name}"
    try:
        nominal = nominal_value(vehicle, spec.field)
    except (KeyError, AttributeError, TypeError, ValueError):
        raise ScenarioError(path, f"{where}.field", "a numeric field of the vehicle (e.g. car_body.mass_kg)",
                            spec.field) from None
    lo, hi, rule = _bounds(name, spec, nominal, path)
    if hi <= lo:
        raise ScenarioError(path, where, "bounds with some width (the fleet values all equal the nominal)",
                            [lo, hi])
    q = QUANTITIES["aero_scale.factor" if spec.field.startswith("aero_scale.") else spec.field]
    if q.problem(lo) or q.problem(hi):  # a fleet value in grams is a typo
        raise ScenarioError(path, where, f"bounds within {q.low:g}-{q.high:g} {q.unit} ({q.why or 'plausible'})",
                            f"{lo:g} to {hi:g}")
    return DesignVariable(name, spec.field, nominal, lo, hi, rule)


def _space(c: CalibrationFile, vehicle: Vehicle, path: Path) -> DesignSpace:
    if not c.variables:
        raise ScenarioError(path, "variables", "a mapping name -> {field, relative | fleet}", {})
    variables = tuple(_variable(name, spec, vehicle, path) for name, spec in c.variables.items())
    band = tuple(c.frequency_band_hz)
    if len(band) != 2 or band[0] >= band[1]:
        raise ScenarioError(path, "frequency_band_hz", "[lower, upper] in Hz, lower < upper", list(band))
    space = DesignSpace(vehicle, variables, tuple(v.name for v in variables), band)
    if not space.feasible(space.nominal_unit()):
        raise ScenarioError(path, "frequency_band_hz", "a band containing the baseline's frequency",
                            f"{space.frequency_hz(space.nominal_unit()):.3f} Hz outside {list(band)}")
    return space


def _screening(sc: Screening, names: list[str], targets: TargetSet, path: Path) -> ScreeningSpec:
    for f in sc.force_fix or []:
        if f not in names:
            raise ScenarioError(path, "screening.force_fix", f"names of design variables ({', '.join(names)})", f)
    point = GridPoint(sc.anc_ms2, sc.wind_angle_deg, sc.speed_kmh, "C*")
    if point.key not in targets.rcwc_ms:
        raise ScenarioError(path, "screening", "a condition and speed of the grid (it needs a target gust)",
                            f"a_nc {point.anc_ms2:g}, {point.wind_angle_deg:g} deg, {point.speed_kmh:g} km/h")
    if sc.fix_smallest > len(names) - 1:
        raise ScenarioError(path, "screening.fix_smallest", f"a whole number >= 0 and <= {len(names) - 1}",
                            sc.fix_smallest)
    return ScreeningSpec(point, sc.trajectories, sc.levels, sc.seed, sc.fix_smallest, tuple(sc.force_fix or ()))


def _stage1(s1: Stage1, limit: float) -> Stage1Settings:
    bo = BOSettings(budget=s1.budget, initial_points=s1.initial_points, batch=s1.batch, seed=s1.seed,
                    acquisition=s1.acquisition)
    return Stage1Settings(bo, s1.lambda_, s1.theta, limit)


def _max_change(space: DesignSpace, coefficients, path: Path) -> float:
    """The Table-2 range of the knotted curves: the relative bound of their stage-1 scale factors."""
    spans = set()
    for coef in coefficients:
        var = next((v for v in space.variables if v.field == f"aero_scale.{coef}"), None)
        if var is None:
            raise ScenarioError(path, "stage2.coefficients", "coefficients whose scale is a design variable "
                                "(their bounds give the stage-2 range)", coef)
        spans.add(round((var.upper - var.lower) / (2 * var.nominal), 9))
    if len(spans) != 1:
        raise ScenarioError(path, "stage2.coefficients", "coefficients with one relative range", sorted(spans))
    return spans.pop()


def _stage2(s2: Stage2, space: DesignSpace, limit: float, path: Path) -> Stage2Settings:
    if len(set(s2.coefficients)) != len(s2.coefficients):
        raise ScenarioError(path, "stage2.coefficients", "a list of distinct coefficient names", s2.coefficients)
    knots = s2.knots_deg
    if len(knots) < 2 or any(b <= a for a, b in zip(knots, knots[1:])) or knots[0] < 0 or knots[-1] > 90:
        raise ScenarioError(path, "stage2.knots_deg", "at least two increasing yaw angles within 0-90 deg", knots)
    return Stage2Settings(**s2.model_dump() | {"knots_deg": tuple(knots), "coefficients": tuple(s2.coefficients)},
                          limit=limit, max_change=_max_change(space, s2.coefficients, path))


def load_calibration(path=DEFAULT_CALIBRATION, vehicle: Path | None = None) -> CalibrationSpec:
    """The calibration file; ``vehicle`` replaces its run's baseline (with its own coefficient table)."""
    path = Path(path).resolve()
    c = read(CalibrationFile, path)
    run = load_run(c.run)
    if vehicle is not None:
        run = replace(run, vehicle=Path(vehicle).resolve(), coefficients=None)
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients)
    space = _space(c, scenario.vehicle, path)
    grid = load_grid(run.grid)
    targets = load_targets(run.targets, grid)
    screening = _screening(c.screening, [v.name for v in space.variables], targets, path)
    limit = scenario.env.unloading_limit
    points = [ResponsePoint(p, targets.target(p)) for p in grid.select("calibration")]
    return CalibrationSpec(c.name or path.stem, path, c.provenance.record(), run, scenario, space, screening,
                           _stage1(c.stage1, limit), _stage2(c.stage2, space, limit, path), grid, targets, points)


_ROWS = "the ranked screening rows written by 'crosswind screen'"


class Row(Strict):
    model_config = ConfigDict(extra="allow")  # the Morris statistics beside the ranked ones are kept as written
    name: str
    rank: whole(1) | None = None
    mu_star: num(Quantity("1"))
    mu: num(Quantity("1"))
    sigma: num(Quantity("1"))


class Retained(Strict):
    calibration: Any = None
    retained: listof(str, "a list of distinct design variables")
    fixed: Any = None
    ranking: Any = None
    trajectories: whole(0) = 0
    levels: whole(0) = 4
    seed: whole(0) = 0
    model: Any = None
    simulations: whole(0) = 0
    no_equilibrium: whole(0) = 0
    point: Any = ""
    rows: listof(Row, _ROWS)
    figure: str | None = None
    date: Any = None


def read_screening(path: Path, spec: CalibrationSpec) -> ScreeningSummary:
    """The screening a later stage uses, from its retained-set file (validated: it is an input file too)."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(path, "", "the screening result (run 'crosswind screen' first)", "no such file")
    r = read(Retained, path)
    known = [v.name for v in spec.space.variables]
    if any(n not in known for n in r.retained) or len(set(r.retained)) != len(r.retained):
        raise ScenarioError(path, "retained", f"a list of distinct design variables ({', '.join(known)})",
                            r.retained)
    if any(row.name not in known for row in r.rows):
        raise ScenarioError(path, "rows", _ROWS, [row.name for row in r.rows])
    missing = [n for n in r.retained if n not in {row.name for row in r.rows}]
    if missing:
        raise ScenarioError(path, "rows", "a row for every retained variable", f"none for {', '.join(missing)}")
    if r.figure is not None and Path(r.figure).name != r.figure:
        raise ScenarioError(path, "figure", "the file name of the figure beside this file", r.figure)
    rows = [row.model_dump(exclude_none=True) for row in r.rows]
    return ScreeningSummary(rows, r.retained, r.trajectories, r.levels, r.seed, r.simulations, r.no_equilibrium,
                            str(r.point), str(path), path.parent / r.figure if r.figure else None)
