"""Calibration files: the design space over a run's baseline vehicle, and the stage settings."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from crosswind.optimise.bayesopt import BOSettings
from crosswind.optimise.evaluation import ResponsePoint
from crosswind.optimise.space import DesignSpace, DesignVariable, nominal_value
from crosswind.optimise.stage1 import Stage1Settings
from crosswind.optimise.stage2 import Stage2Settings
from crosswind.symbolic.grid import Grid, GridPoint, TargetSet
from crosswind.symbolic.parameters import Provenance, Vehicle

from ..errors import ScenarioError
from .fields import check_keys, in_range, mapping, number, number_list, provenance, whole_number
from .loader import DATA
from .plausibility import check_bounds
from .runfile import RunSpec, load_run
from .scenario import Scenario, load_scenario
from .tables import load_grid, load_targets
from .yamlio import read_yaml

DEFAULT_CALIBRATION = DATA / "calibration" / "interoperable.yaml"
_TOP_KEYS = ("name", "provenance", "run", "variables", "frequency_band_hz", "screening", "stage1", "stage2")
_STAGE2_KEYS = ("coefficients", "knots_deg", "half_width", "initial_points", "iterations", "kappa", "margin",
                "tighten", "improvement_tol", "patience", "seed", "knot_step")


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


def _variable(name: str, spec, vehicle: Vehicle, path: Path) -> DesignVariable:
    where = f"variables.{name}"
    if not isinstance(spec, dict):
        raise ScenarioError(path, where, "a mapping with field and relative or fleet", spec)
    check_keys(spec, ("field", "relative", "fleet"), path, where + ".")
    fld = spec.get("field")
    try:
        nominal = nominal_value(vehicle, fld)
    except (KeyError, AttributeError, TypeError, ValueError):
        raise ScenarioError(path, f"{where}.field", "a numeric field of the vehicle (e.g. car_body.mass_kg)",
                            fld) from None
    if ("relative" in spec) == ("fleet" in spec):
        raise ScenarioError(path, where, "exactly one of 'relative' or 'fleet'", sorted(spec))
    if "relative" in spec:
        frac = number(spec["relative"], path, f"{where}.relative", "", "positive")
        if frac >= 1:
            raise ScenarioError(path, f"{where}.relative", "a fraction below 1", frac)
        lo, hi, rule = nominal * (1 - frac), nominal * (1 + frac), f"±{frac * 100:g} %"
    else:
        fleet = spec["fleet"]
        if not isinstance(fleet, list) or not fleet:
            raise ScenarioError(path, f"{where}.fleet", "a list of the other trains' values", fleet)
        values = [nominal] + [number(v, path, f"{where}.fleet[{i}]", "", "positive") for i, v in enumerate(fleet)]
        lo, hi, rule = min(values), max(values), "fleet min-max"
    if hi <= lo:
        raise ScenarioError(path, where, "bounds with some width (the fleet values all equal the nominal)", [lo, hi])
    check_bounds(fld, lo, hi, path, where)
    return DesignVariable(name, fld, nominal, lo, hi, rule)


def _space(data: dict, vehicle: Vehicle, path: Path) -> DesignSpace:
    raw = data.get("variables")
    if not isinstance(raw, dict) or not raw:
        raise ScenarioError(path, "variables", "a mapping name -> {field, relative | fleet}", raw)
    variables = tuple(_variable(name, spec, vehicle, path) for name, spec in raw.items())
    band = data.get("frequency_band_hz", [0.75, 1.40])
    if not isinstance(band, list) or len(band) != 2:
        raise ScenarioError(path, "frequency_band_hz", "[lower, upper] in Hz", band)
    band = tuple(number(b, path, f"frequency_band_hz[{i}]", "Hz", "positive") for i, b in enumerate(band))
    if band[0] >= band[1]:
        raise ScenarioError(path, "frequency_band_hz", "lower < upper", list(band))
    space = DesignSpace(vehicle, variables, tuple(v.name for v in variables), band)
    if not space.feasible(space.nominal_unit()):
        raise ScenarioError(path, "frequency_band_hz", "a band containing the baseline's frequency",
                            f"{space.frequency_hz(space.nominal_unit()):.3f} Hz outside {list(band)}")
    return space


def _screening(data: dict, names: list[str], targets: TargetSet, path: Path) -> ScreeningSpec:
    sc = mapping(data.get("screening"), path, "screening")
    check_keys(sc, ("anc_ms2", "wind_angle_deg", "speed_kmh", "trajectories", "levels", "seed", "fix_smallest",
                    "force_fix"), path, "screening.")
    force = sc.get("force_fix", []) or []
    if not isinstance(force, list):
        raise ScenarioError(path, "screening.force_fix", "a list of design-variable names", force)
    for f in force:
        if f not in names:
            raise ScenarioError(path, "screening.force_fix", f"names of design variables ({', '.join(names)})", f)
    point = GridPoint(number(sc.get("anc_ms2", 0.0), path, "screening.anc_ms2", "m/s2", "non-negative"),
                      number(sc.get("wind_angle_deg", 90.0), path, "screening.wind_angle_deg", "deg"),
                      number(sc.get("speed_kmh", 300.0), path, "screening.speed_kmh", "km/h", "positive"), "C*")
    if point.key not in targets.rcwc_ms:
        raise ScenarioError(path, "screening", "a condition and speed of the grid (it needs a target gust)",
                            f"a_nc {point.anc_ms2:g}, {point.wind_angle_deg:g} deg, {point.speed_kmh:g} km/h")
    fix = whole_number(sc.get("fix_smallest", 6), path, "screening.fix_smallest", 0, len(names) - 1)
    return ScreeningSpec(point, whole_number(sc.get("trajectories", 10), path, "screening.trajectories", 2, 1000),
                         whole_number(sc.get("levels", 4), path, "screening.levels", 2, 20),
                         whole_number(sc.get("seed", 1), path, "screening.seed", 0, 2**32 - 1), fix, tuple(force))


def _stage1(data: dict, limit: float, path: Path) -> Stage1Settings:
    s1 = mapping(data.get("stage1"), path, "stage1")
    check_keys(s1, ("budget", "initial_points", "batch", "seed", "lambda", "theta", "acquisition"), path, "stage1.")
    acq = s1.get("acquisition", "ei")
    if acq not in ("ei", "lcb"):
        raise ScenarioError(path, "stage1.acquisition", "ei or lcb", acq)
    init = s1.get("initial_points")
    bo = BOSettings(budget=whole_number(s1.get("budget", 150), path, "stage1.budget", 2, 100_000),
                    initial_points=None if init is None else whole_number(init, path, "stage1.initial_points", 2),
                    batch=whole_number(s1.get("batch", 2), path, "stage1.batch", 1, 64),
                    seed=whole_number(s1.get("seed", 7), path, "stage1.seed", 0, 2**32 - 1), acquisition=acq)
    return Stage1Settings(bo, number(s1.get("lambda", 1.0), path, "stage1.lambda", "", "non-negative"),
                          number(s1.get("theta", 10.0), path, "stage1.theta", "", "non-negative"), limit)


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


def _stage2(data: dict, space: DesignSpace, limit: float, path: Path) -> Stage2Settings:
    s2 = mapping(data.get("stage2"), path, "stage2")
    check_keys(s2, _STAGE2_KEYS, path, "stage2.")
    base = Stage2Settings()
    coefficients = s2.get("coefficients", list(base.coefficients))
    if not isinstance(coefficients, list) or not coefficients or len(set(coefficients)) != len(coefficients):
        raise ScenarioError(path, "stage2.coefficients", "a list of distinct coefficient names", coefficients)
    knots = number_list(s2.get("knots_deg", list(base.knots_deg)), path, "stage2.knots_deg")
    if len(knots) < 2 or any(b <= a for a, b in zip(knots, knots[1:])) or knots[0] < 0 or knots[-1] > 90:
        raise ScenarioError(path, "stage2.knots_deg", "at least two increasing yaw angles within 0-90 deg",
                            list(knots))
    tighten = s2.get("tighten", base.tighten)
    if not isinstance(tighten, bool):
        raise ScenarioError(path, "stage2.tighten", "true or false", tighten)
    init = s2.get("initial_points")
    half = in_range(number(s2.get("half_width", base.half_width), path, "stage2.half_width", "", "positive"),
                    1e-3, 0.4, path, "stage2.half_width")
    return Stage2Settings(
        knots_deg=tuple(float(k) for k in knots), coefficients=tuple(coefficients), half_width=half,
        knot_step=None if s2.get("knot_step", base.knot_step) is None else in_range(
            number(s2.get("knot_step", base.knot_step), path, "stage2.knot_step", "", "positive"), 1e-4, 1.0, path,
            "stage2.knot_step"),
        initial_points=None if init is None else whole_number(init, path, "stage2.initial_points", 2, 100_000),
        iterations=whole_number(s2.get("iterations", base.iterations), path, "stage2.iterations", 1, 1000),
        kappa=number(s2.get("kappa", base.kappa), path, "stage2.kappa", "", "non-negative"),
        margin=in_range(number(s2.get("margin", base.margin), path, "stage2.margin", "", "non-negative"), 0.0, 0.05,
                        path, "stage2.margin"),
        tighten=tighten,
        improvement_tol=number(s2.get("improvement_tol", base.improvement_tol), path, "stage2.improvement_tol", "",
                               "non-negative"),
        patience=whole_number(s2.get("patience", base.patience), path, "stage2.patience", 1, 1000),
        seed=whole_number(s2.get("seed", base.seed), path, "stage2.seed", 0, 2**32 - 1), limit=limit,
        max_change=_max_change(space, coefficients, path))


def load_calibration(path=DEFAULT_CALIBRATION) -> CalibrationSpec:
    path = Path(path).resolve()
    data = read_yaml(path)
    check_keys(data, _TOP_KEYS, path, "")
    run_ref = data.get("run")
    if not isinstance(run_ref, str):
        raise ScenarioError(path, "run", "the path of a run file (relative to this file)", run_ref)
    run_path = (path.parent / run_ref).resolve()
    if not run_path.is_file():
        raise ScenarioError(path, "run", "an existing run file", f"{run_ref} (looked for {run_path})")
    run = load_run(run_path)
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients)
    space = _space(data, scenario.vehicle, path)
    grid = load_grid(run.grid)
    targets = load_targets(run.targets, grid)
    screening = _screening(data, [v.name for v in space.variables], targets, path)
    stage1 = _stage1(data, scenario.env.unloading_limit, path)
    stage2 = _stage2(data, space, scenario.env.unloading_limit, path)
    points = [ResponsePoint(p, targets.target(p)) for p in grid.select("calibration")]
    return CalibrationSpec(str(data.get("name", path.stem)), path, provenance(data, path), run, scenario, space,
                           screening, stage1, stage2, grid, targets, points)
