"""What the calibration report shows of stage 2 and of the validation: result objects -> report data."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from crosswind.optimise.space import nominal_value
from crosswind.reports import figures
from crosswind.reports.calibration_report import Stage2Summary, ValidationSummary, VariableRow
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.parameters import Vehicle

from ..inputs import CalibrationSpec
from .cwc import rows_of
from .stage2 import Stage2Run
from .validation import ValidationTable, condition_extremes


def stage2_summary(spec: CalibrationSpec, run: Stage2Run) -> Stage2Summary:
    res, s = run.result, run.result.settings
    start = res.entries[0]  # the stage-1 point (all factors 1) opens the design
    best = res.best
    y_rows = [[f"{rp.point.anc_ms2:g}", f"{rp.point.wind_angle_deg:g}", f"{rp.point.speed_kmh:g}", rp.point.mark,
               f"{rp.gust_peak_ms:.1f}", _y(y0), _y(y1), st]
              for rp, y0, y1, st in zip(spec.calibration_points, start["y"], best["y"], best["statuses"])]
    knots = run.vehicle.aero_knots
    settings = (f"knots at {', '.join(f'{b:g}' for b in s.knots_deg)}° on {', '.join(s.coefficients)}; box ±"
                f"{s.half_width * 100:g} %; {s.n_initial(res.space.dim)} initial points; up to {s.iterations} "
                f"verify iterations; κ = {s.kappa:g}; margin {s.margin:g}; tighten {'on' if s.tighten else 'off'}; "
                f"cumulative change within ±{s.max_change * 100:g} %")
    return Stage2Summary(best["J"], best["violation"], best["index"], len(res.entries), s.n_initial(res.space.dim),
                         res.converged, res.history, list(knots.beta_deg), {c: list(f) for c, f in knots.factors.items()},
                         y_rows, run.cwc, run.files["convergence"], settings)


def _y(value) -> str:
    return "--" if value is None else f"{value:.4f}"


def coefficient_figure(vehicles: dict[str, Vehicle], path: Path, max_change: float) -> Path:
    """Figure 3 layout: the six coefficients of each vehicle as the model sees them, with the ±range."""
    beta = np.linspace(0.0, 90.0, 361)
    curves = {label: {c: v.final_coefficients().values_at(c, beta) for c in COEFFICIENTS}
              for label, v in vehicles.items()}
    return figures.coefficient_curves(beta, curves, path, title="Aerodynamic coefficients (illustrative data)",
                                      envelope=max_change)


def validation_summary(spec: CalibrationSpec, tables: list[ValidationTable], vehicles: dict[str, Vehicle],
                       out_dir: Path) -> ValidationSummary:
    out_dir = Path(out_dir)
    fig = figures.cwc_panels({t.label: rows_of(t.points) for t in tables}, out_dir / "cwc-validation.png",
                             f"CWCs against the RCWC of '{spec.targets.name}' (illustrative targets)")
    coef = coefficient_figure(vehicles, out_dir / "coefficients-validation.png", spec.stage2.max_change)
    by_key = [{p.key: p for p in t.points} for t in tables]
    rows = []
    for p in tables[0].points:
        cwcs = [b.get(p.key) for b in by_key]
        last = cwcs[-1]
        rows.append([f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, f"{p.rcwc_ms:.2f}"]
                    + ["--" if c is None or c.cwc_ms is None else f"{c.cwc_ms:.2f}" for c in cwcs]
                    + ["--" if last is None or last.margin_ms is None else f"{last.margin_ms:+.2f}"])
    extremes = [[t.label, f"{e['anc_ms2']:g}", f"{e['wind_angle_deg']:g}", _m(e["min_margin_ms"]),
                 _m(e["max_margin_ms"])] for t in tables for e in condition_extremes(t)]
    final = [p for p in tables[-1].points if p.mark.startswith("C")]
    compliant = sum(p.margin_ms is not None and p.margin_ms <= 0 for p in final)
    return ValidationSummary(fig, coef, [t.label for t in tables], rows, extremes, compliant, len(final))


def _m(value) -> str:
    return "--" if value is None else f"{value:+.2f}"


def final_rows(spec: CalibrationSpec, vehicle: Vehicle, moved: set[str]) -> list[VariableRow]:
    return [VariableRow(d.name, d.lower, d.nominal, d.upper, nominal_value(vehicle, d.field), d.rule, d.name in moved)
            for d in spec.space.variables]


def named(vehicle: Vehicle, name: str) -> Vehicle:
    return dataclasses.replace(vehicle, name=name)
