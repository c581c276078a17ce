"""The CWC report: compliance at the required points, the six-panel figure, scenario, provenance, all points."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from crosswind.symbolic.cwc_table import CwcPoint
from crosswind.symbolic.elements.contact import WHEEL_LOAD_NOTE
from crosswind.symbolic.fmi import FmuVehicle
from crosswind.symbolic.model import describe_contact
from crosswind.symbolic.parameters import Environment, Provenance, Vehicle
from crosswind.symbolic.structure import Integration
from crosswind.symbolic.wind import WindModel

from . import figures
from .latex import Report, Table
from .provenance import fmu_rows, provenance_rows, provenance_table, run_rows, vehicle_data, vehicle_table

BOGIE_NAMES = {1: "front", 2: "rear"}


def fmt(v, digits: int = 2) -> str:
    return "--" if v is None else f"{v:.{digits}f}"


@dataclass(frozen=True)
class CwcReportData:
    """Everything the CWC report shows, as plain objects (no files read back)."""

    run_name: str
    vehicle: Vehicle
    wind: WindModel
    env: Environment
    integration: Integration
    points: list[CwcPoint]
    which: str
    figures: dict[str, Path]
    data: list[tuple[str, str, Provenance]]  # (kind, name, provenance) of every input
    files: list[tuple[str, str]]  # (what, path) of every input file
    targets: tuple[str, str]  # (name, provenance status)
    tolerance_ms: float
    bracket_top_ms: float
    wall_s: float
    computed: int
    simulations: int
    executor: str
    extra_run_rows: dict[str, str] = field(default_factory=dict)


def _passes(p: CwcPoint) -> bool:
    return p.margin_ms is not None and p.margin_ms >= 0


def compliance_table(points: list[CwcPoint]) -> Table:
    required = [p for p in points if p.mark.endswith("*")]
    return Table(
        "Compliance at the points the standard requires (pass: CWC >= RCWC)",
        ["a_nc [m/s²]", "β_w [deg]", "speed [km/h]", "mark", "CWC [m/s]", "RCWC [m/s]", "margin [m/s]", "result"],
        [[f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, fmt(p.cwc_ms), fmt(p.rcwc_ms),
          fmt(p.margin_ms), "pass" if _passes(p) else ("fail" if p.status == "ok" else str(p.status))]
         for p in required],
        "rrrlrrrl", [not _passes(p) for p in required])


def points_table(points: list[CwcPoint], caption: str = "All computed points") -> Table:
    return Table(
        caption, ["a_nc", "β_w", "speed", "mark", "CWC", "RCWC", "margin", "sims", "bogie", "status"],
        [[f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, fmt(p.cwc_ms), fmt(p.rcwc_ms),
          fmt(p.margin_ms), p.simulations, BOGIE_NAMES.get(p.bogie, "--"), str(p.status)] for p in points],
        "rrrlrrrrll")


def reasons_table(points: list[CwcPoint]) -> list[Table]:
    """Why points have no CWC, where the run said (a failed simulation, a refused point); none: no table."""
    rows = [[f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", str(p.status), p.reason]
            for p in points if getattr(p, "reason", "")]
    if not rows:
        return []
    return [Table("Points without a CWC, and why", ["a_nc", "β_w", "speed", "status", "reason"], rows,
                  "rrrlp{9cm}")]


def assessment_rows(env: Environment, wind: WindModel, integration: Integration, tolerance_ms: float,
                    bracket_top_ms: float) -> list[list[str]]:
    """The settings of the assessment: limit, filter, gust, root search, cant, integration."""
    filt = "none" if env.filter_hz is None else f"{env.filter_hz:g} Hz Butterworth, order {env.filter_order}, zero phase"
    return [["unloading limit", f"{env.unloading_limit:g}"], ["filter", filt],
            ["wind model", f"{wind.name}: {wind.describe()}"],
            ["root search", f"tolerance {tolerance_ms:g} m/s on the gust peak, bracket top {bracket_top_ms:g} m/s"],
            ["cant in curves", f"{env.default_cant_m * 1000:g} mm"],
            ["model", f"23-DOF multibody, {integration.describe()}, generated C; {WHEEL_LOAD_NOTE}"]]


def fmu_table(v: FmuVehicle) -> Table:
    info = v.info
    rows = [["file", str(info.path)], ["GUID", info.guid], ["generating tool", info.generation_tool],
            ["FMI version", info.fmi_version], ["kind", v.kind], ["sha256", info.sha256],
            ["description", (info.description or "--")[:300]]]
    return Table(f"Vehicle FMU '{v.name}'", ["item", "value"], rows, "lp{12cm}")


def _coefficients_caption(v) -> str:
    caption = "Aerodynamic coefficients as the model uses them (C1 spline through the table points)."
    if v.final_coefficients().beta_deg[-1] > 90.0:
        caption += (" Right of the dashed line (yaw beyond 90°) the relative wind comes from behind the train; "
                    "how that part of the table was obtained is in the coefficients' provenance.")
    return caption


def cwc_report(d: CwcReportData) -> Report:
    v = d.vehicle
    prov_rows, warnings = provenance_rows(d.data)
    required = [p for p in d.points if p.mark.endswith("*")]
    failed = sum(p.status != "ok" for p in d.points)
    scenario_rows = [[what, path] for what, path in d.files] + [["points", d.which]] + assessment_rows(
        d.env, d.wind, d.integration, d.tolerance_ms, d.bracket_top_ms)
    if isinstance(v, FmuVehicle):
        scenario_rows = scenario_rows[:-1] + fmu_rows(v, d.integration)
    else:
        scenario_rows += [["wheel-rail contact", describe_contact(v)]]
    n = max(len(d.points), 1)
    run = run_rows({
        "executor": d.executor,
        "wall time": f"{d.wall_s:.1f} s ({d.computed} points computed now, {len(d.points) - d.computed} resumed)",
        "simulations": f"{d.simulations} ({d.simulations / n:.2f} per point, max "
                       f"{max((p.simulations for p in d.points), default=0)})",
        "random seeds": "none: the CWC search is deterministic", **d.extra_run_rows})
    verdict = (f"{sum(_passes(p) for p in required)} of {len(required)} required points pass "
               f"(CWC at or above the RCWC); {failed} of {len(d.points)} points without a CWC.")
    return Report(
        title=f"Characteristic wind curves: {v.name}",
        subtitle=f"run '{d.run_name}' against target set '{d.targets[0]}' ({d.targets[1]})",
        warnings=warnings,
        sections=[
            ("Summary", [verdict, compliance_table(d.points)]),
            ("Characteristic wind curves", [(d.figures["cwc"], "CWC of the vehicle against the target RCWC "
                                             "per condition; squares: calibration points, circles: validation "
                                             "points, grey: speeds required by the standard.")]),
            ("Scenario and data provenance", [Table("Scenario", ["item", "value"], scenario_rows, "lp{13cm}"),
                                              provenance_table(prov_rows)]),
            ("Vehicle", [fmu_table(v)] if isinstance(v, FmuVehicle) else
                        [vehicle_table(v), (d.figures["coefficients"], _coefficients_caption(v))]),
            ("All points", [points_table(d.points), *reasons_table(d.points)]),
            ("Run information", [Table("Run", ["item", "value"], run, "lp{12cm}")]),
        ])


def input_provenance(vehicle, wind, grid, targets) -> list[tuple]:
    """(kind, name, provenance) of every data set a CWC table used."""
    return vehicle_data(vehicle) + [
            ("wind model", wind.name, wind.provenance), ("grid", grid.name, grid.provenance),
            ("target set", targets.name, targets.provenance)]


def cwc_report_data(run_name: str, scenario, grid, targets, result, which: str, executor: str,
                    files: list[tuple[str, str]], tolerance_ms: float, bracket_top_ms: float) -> CwcReportData:
    """The report's content from a CWC run's result (``scenario``: vehicle, wind, env and settings)."""
    return CwcReportData(run_name, scenario.vehicle, scenario.wind, scenario.env, scenario.settings.integration,
                         result.points, which, result.figures,
                         input_provenance(scenario.vehicle, scenario.wind, grid, targets), files,
                         (targets.name, targets.provenance.status), tolerance_ms, bracket_top_ms,
                         result.wall_s, result.computed, result.simulations, executor)


def cwc_table_figure(vehicle_name: str, rows: list[dict], out_dir: Path) -> Path:
    """The six-panel CWC figure (Figure 2 layout) of one vehicle's table."""
    return figures.cwc_panels({vehicle_name: rows}, out_dir / "cwc.png")


def coefficients_figure(beta_deg: np.ndarray, model_curves: dict, table, out_dir: Path) -> Path:
    """The coefficient curves as the model uses them (C1 spline) over the table points."""
    return figures.coefficient_curves(
        beta_deg, {f"{table.name} (model spline)": model_curves}, out_dir / "coefficients.png",
        {"beta_deg": table.beta_deg} | {c: np.asarray(v) for c, v in table.curves.items()},
        f"Aerodynamic coefficients ({table.provenance.status})")
