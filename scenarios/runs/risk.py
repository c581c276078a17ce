"""`crosswind risk`: a line's crosswind risk for one vehicle (and a second one to compare), files and report.

The application layer's part: load the line, climates and vehicles, build
each vehicle's CWC surface through the executor (one resumable CSV per
vehicle content and cant, reused by later runs), hand the arrays to
``optimise.risk`` and write risk.csv, the figures and the PDF report.
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
from crosswind.optimise.risk import CwcSurface, Line, LineRisk, Threshold, assess_line, restricted_speeds
from crosswind.optimise.risk.inputs import SectionArrays
from crosswind.optimise.risk.surface import NoTargets, content_key, surface_axes, surface_nodes
from crosswind.reports.latex import ReportFiles
from crosswind.reports.risk_figures import risk_run_figures
from crosswind.reports.risk_report import risk_report_files
from crosswind.symbolic.cwc_table import CwcJob
from crosswind.symbolic.fmi import FmuVehicle
from crosswind.symbolic.wind.turbulent import TurbulentWind

from ..errors import UsageError
from ..execution.executors import SerialExecutor, executor_name
from ..inputs import DEFAULT_LINE, Scenario, load_line, load_scenario
from ..outputs.outdir import owns_output
from ..outputs.results import resumable
from .cwc import compute_table
from .risk_fragility import DEFAULT_TURBULENT, FragilityResult, FragilitySettings, build_fragility
from .risk_outputs import fragility_json, rows_of, write_csv


@dataclass(frozen=True)
class VehicleRisk:
    """One vehicle's surfaces and the line's risk with it."""

    scenario: Scenario
    surfaces: dict[float, CwcSurface]  # cant [m] -> surface
    surface_files: list[Path]
    nodes: int
    computed: int  # nodes computed in this run (the others came from the surface files)
    risk: LineRisk
    without_barrier: LineRisk | None
    restricted_kmh: np.ndarray | None  # (direction, section); NaN: not needed, -inf: not met at the floor
    restricted_unassessed: np.ndarray | None  # wind sectors not assessed at the restricted speed

    @property
    def name(self) -> str:
        return self.scenario.vehicle.name

    def not_assessed(self) -> list[tuple]:
        return [(cant, *node) for cant, s in self.surfaces.items() for node in s.not_assessed()]


@dataclass(frozen=True)
class RiskRun:
    line: Line
    sections: SectionArrays
    vehicle: VehicleRisk
    compare: VehicleRisk | None
    threshold: Threshold | None
    csv: Path
    figures: dict
    report: ReportFiles | None
    wall_s: float
    executor: str
    fragility: FragilityResult | None = None  # `risk --fragility`: the line's risk from fragility curves

    def rows(self) -> list[dict]:
        """risk.csv's rows: one per section and direction (up first, then down)."""
        return rows_of(self.line, self.sections, self.vehicle, self.compare, self.fragility)

    def plot(self, out_dir: Path) -> dict:
        """The run's figures (along the line, wind roses, CWC surfaces) drawn into ``out_dir``: kind -> path."""
        return risk_run_figures(self.line, self.sections, self.vehicle, self.compare, self.threshold, Path(out_dir),
                                self.fragility)

    def to_json(self) -> dict:
        risk, s = self.vehicle.risk, self.sections
        d, i = risk.worst()
        over = [] if self.threshold is None else np.argwhere(risk.over(self.threshold))
        out = {"line": self.line.name, "vehicle": self.vehicle.name, "sections": len(s),
               "line_annual_exceedances": risk.line_annual_exceedances,
               "worst": {"from_km": float(s.from_km[i]), "to_km": float(s.to_km[i]), "direction": ("up", "down")[d],
                         "p": float(risk.p_per_passage[d, i])},
               "threshold": None if self.threshold is None else self.threshold.describe(),
               "over_threshold": [{"from_km": float(s.from_km[k]), "to_km": float(s.to_km[k]),
                                   "direction": ("up", "down")[j], "restricted_speed_kmh": _speed(
                                       self.vehicle.restricted_kmh[j, k]),
                                   "sectors_not_assessed_there": int(self.vehicle.restricted_unassessed[j, k])}
                                  for j, k in over],
               "surface_nodes": self.vehicle.nodes, "surface_nodes_computed": self.vehicle.computed,
               "nodes_not_assessed": len(self.vehicle.not_assessed()),
               "unassessed_sector_rows": int((risk.unassessed_sectors > 0).sum()),
               "csv": str(self.csv), "report": str(self.report.pdf) if self.report and self.report.pdf else None,
               "report_reason": None if self.report is None else self.report.reason,
               "figures": {k: str(v) for k, v in self.figures.items()}, "wall_s": round(self.wall_s, 3)}
        if self.compare is not None:
            out["compare"] = {"vehicle": self.compare.name,
                              "line_annual_exceedances": self.compare.risk.line_annual_exceedances,
                              "surface_nodes_computed": self.compare.computed}
        if self.fragility is not None:
            out["fragility"] = fragility_json(self.fragility, s)
        return out

    summary = to_json  # the earlier name


def _speed(v: float):
    return None if not np.isfinite(v) else float(v)


def surface_job(scenario: Scenario) -> CwcJob:
    return CwcJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings)


def _version() -> str:
    try:
        return version("crosswind")
    except PackageNotFoundError:
        return "unknown"


def surface_ancs(line: Line, default_cant_m: float) -> dict[float, list[float]]:
    """cant [m] -> the a_nc values curve sections use with it (a line without curves: the default cant, none)."""
    groups: dict[float, set] = {}
    for s in line.sections:
        if s.curve != "straight" and s.anc_ms2 > 0:
            groups.setdefault(s.cant_m, set()).add(s.anc_ms2)
    return {c: sorted(a) for c, a in groups.items()} or {round(default_cant_m, 6): []}


def build_surfaces(scenario: Scenario, line: Line, out_dir: Path, executor: Executor, progress: bool = False):
    """(surfaces by cant, their files, nodes, nodes computed now); every node is written as it finishes."""
    job = surface_job(scenario)
    speeds_all = [s.speed_kmh for s in line.sections]
    surfaces, files, nodes, computed = {}, [], 0, 0
    for cant, ancs in surface_ancs(line, scenario.env.default_cant_m).items():
        speeds, angles, anc_axis = surface_axes(min(line.restriction_floor_kmh, min(speeds_all)), max(speeds_all), ancs)
        points = surface_nodes(speeds, angles, anc_axis)
        key = content_key(job, cant, _version())
        path = Path(out_dir) / f"cwc-surface-{key[:16]}.csv"
        known = resumable(path, key, strict=False)  # reused without asking: a damaged file is set aside
        if all(p.key in known for p in points):  # the whole surface is on disk: no guesses, no workers
            rows, n = [known[p.key] for p in points], 0
        else:
            rows, n = compute_table(_at_cant(job, cant), points, NoTargets(), path, executor, True, progress, key=key)
        surfaces[cant] = CwcSurface.from_points(rows, speeds, angles, anc_axis, cant, job.bracket_top_ms)
        files.append(path)
        nodes += len(points)
        computed += n
    return surfaces, files, nodes, computed


def _at_cant(job: CwcJob, cant_m: float) -> CwcJob:
    return dataclasses.replace(job, env=dataclasses.replace(job.env, default_cant_m=cant_m))


def vehicle_risk(scenario: Scenario, line: Line, sections: SectionArrays, out_dir: Path, executor: Executor,
                 threshold: Threshold | None, progress: bool) -> VehicleRisk:
    surfaces, files, nodes, computed = build_surfaces(scenario, line, out_dir, executor, progress)
    climates = [line.climates[c] for c in line.climate_names]
    risk = assess_line(sections, surfaces, climates)
    without = assess_line(sections, surfaces, climates, barrier=False) if (sections.barrier < 1).any() else None
    restricted = (None, None) if threshold is None else restricted_speeds(
        sections, surfaces, climates, threshold, line.restriction_floor_kmh, risk)
    return VehicleRisk(scenario, surfaces, files, nodes, computed, risk, without, *restricted)


def contact_half_distance_m(vehicle) -> float:
    """The vehicle's half distance between contact points (a line's cant as an angle): a native vehicle's own, a
    vehicle FMU's assumed (``FmuVehicle.contact_half_distance_m``)."""
    return vehicle.contact_half_distance_m if isinstance(vehicle, FmuVehicle) else \
        vehicle.wheelset.contact_half_distance_m


def deterministic(scenario: Scenario) -> Scenario:
    """A scenario whose wind is turbulent gets its Chinese-hat twin (the same A, I_u, C) for the CWC surface."""
    if getattr(scenario.wind, "stochastic", False):
        return dataclasses.replace(scenario, wind=scenario.wind.deterministic_twin())
    return scenario


def turbulent_scenario(vehicle_file: Path | None, wind_file: Path | None) -> Scenario:
    scenario = load_scenario(vehicle_file, wind_file or DEFAULT_TURBULENT)
    if not isinstance(scenario.wind, TurbulentWind):
        raise UsageError(f"risk --fragility needs a turbulent wind file (model: turbulent); {wind_file} is a "
                         f"'{scenario.wind.key}' wind")
    return scenario


@owns_output()
def run_risk(line_file: Path | None = None, out_dir: Path = Path("out/risk"), vehicle_file: Path | None = None,
             compare_file: Path | None = None, wind_file: Path | None = None, threshold: Threshold | None = None,
             executor: Executor | None = None, progress: bool = False, report: bool = True,
             fragility: FragilitySettings | None = None) -> RiskRun:
    """The line's risk; with ``fragility`` also from fragility curves in the turbulent ``wind_file``
    (default: the embedded one), the gust-factor result then computed with its Chinese-hat twin."""
    t0 = time.perf_counter()
    turbulent = None if fragility is None else turbulent_scenario(vehicle_file, wind_file)
    scenario = deterministic(turbulent or load_scenario(vehicle_file, wind_file))
    other = deterministic(load_scenario(compare_file, wind_file or (None if turbulent is None else
                                                                    DEFAULT_TURBULENT))) if compare_file else None
    line = load_line(line_file or DEFAULT_LINE, scenario.wind, scenario.env.default_cant_m)
    threshold = threshold or line.threshold
    sections = line.arrays(contact_half_distance_m(scenario.vehicle))
    executor = executor or SerialExecutor()
    out_dir = Path(out_dir)
    main = vehicle_risk(scenario, line, sections, out_dir, executor, threshold, progress)
    second = None if other is None else vehicle_risk(other, line, sections, out_dir, executor, threshold, progress)
    frag = None if turbulent is None else build_fragility(turbulent, line, sections, main.surfaces, out_dir, executor,
                                                          fragility, _version(), progress)
    csv_path = write_csv(out_dir / "risk.csv", line, sections, main, second, frag)
    figs = risk_run_figures(line, sections, main, second, threshold, out_dir, frag)
    run = RiskRun(line, sections, main, second, threshold, csv_path, figs, None, time.perf_counter() - t0,
                  executor_name(executor), frag)
    if report:
        run = dataclasses.replace(run, report=risk_report_files(run, run.rows(), out_dir))
    return run
