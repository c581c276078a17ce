"""The validation section (calibration.md §5): every vehicle's full CWC table, CWC − RCWC everywhere."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.cwc_table import CwcPoint
from crosswind.symbolic.parameters import Vehicle

from .. import figures
from ..latex import Table


def condition_extremes(points: Sequence[CwcPoint]) -> list[dict]:
    """Per condition, the largest and smallest margin CWC − RCWC at the validation points."""
    out = []
    conditions = dict.fromkeys((p.anc_ms2, p.wind_angle_deg) for p in points)
    for anc, angle in conditions:
        m = [p.margin_ms for p in points if (p.anc_ms2, p.wind_angle_deg) == (anc, angle)
             and not p.mark.startswith("C") and p.margin_ms is not None]
        out.append({"anc_ms2": anc, "wind_angle_deg": angle, "points": len(m),
                    "min_margin_ms": min(m) if m else None, "max_margin_ms": max(m) if m else None})
    return out


def coefficient_figure(vehicles: dict[str, Vehicle], path: Path, max_change: float) -> Path:
    """Figure 3 layout: the six coefficients of each vehicle as the model sees them, with the ±range."""
    beta = np.linspace(0.0, 90.0, 361)
    curves = {label: {c: v.final_coefficients().values_at(c, beta) for c in COEFFICIENTS}
              for label, v in vehicles.items()}
    return figures.coefficient_curves(beta, curves, path, title="Aerodynamic coefficients (illustrative data)",
                                      envelope=max_change)


def _c(p: CwcPoint | None) -> str:
    return "--" if p is None or p.cwc_ms is None else f"{p.cwc_ms:.2f}"


def _m(value) -> str:
    return "--" if value is None else f"{value:+.2f}"


def _rows(tables: dict[str, Sequence[CwcPoint]]) -> list[list]:
    by_key = [{p.key: p for p in points} for points in tables.values()]
    rows = []
    for p in next(iter(tables.values())):
        cwcs = [b.get(p.key) for b in by_key]
        last = cwcs[-1]
        rows.append([f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, f"{p.rcwc_ms:.2f}"]
                    + [_c(c) for c in cwcs] + ["--" if last is None else _m(last.margin_ms)])
    return rows


def validation_section(tables: dict[str, Sequence[CwcPoint]], vehicles: dict[str, Vehicle], out_dir: Path,
                       targets: str, max_change: float) -> tuple[str, list]:
    """``tables``: label (nominal, stage 1, stage 2) -> that vehicle's CWC at every grid point; writes the two
    figures into ``out_dir``."""
    out_dir = Path(out_dir)
    fig = figures.cwc_panels({label: [dataclasses.asdict(p) for p in points] for label, points in tables.items()},
                             out_dir / "cwc-validation.png",
                             f"CWCs against the RCWC of '{targets}' (illustrative targets)")
    coef = coefficient_figure(vehicles, out_dir / "coefficients-validation.png", max_change)
    labels = list(tables)
    rows = _rows(tables)
    extremes = [[label, f"{e['anc_ms2']:g}", f"{e['wind_angle_deg']:g}", _m(e["min_margin_ms"]),
                 _m(e["max_margin_ms"])] for label, points in tables.items() for e in condition_extremes(points)]
    final = [p for p in tables[labels[-1]] if p.mark.startswith("C")]
    compliant = sum(p.margin_ms is not None and p.margin_ms <= 0 for p in final)
    head = ["a_nc", "β_w", "speed", "mark", "RCWC"] + labels + [f"{labels[-1]} − RCWC"]
    return ("Validation at every grid point", [
        f"The full CWC table of each vehicle ({len(rows)} points). Calibration points (C) were fitted; the "
        f"others validate. Final vehicle: {compliant} of {len(final)} calibration CWCs at or below "
        "the RCWC. Grey bands in the figure: speed ranges the standard requires.",
        (fig, "CWCs of the nominal, stage-1 and stage-2 vehicles against the RCWC (Figure 2 layout); squares: "
              "calibration points, circles: validation points."),
        (coef, "Aerodynamic coefficients of the baseline, stage-1 and stage-2 vehicles with the ±40 % "
               "envelope (Figure 3 layout)."),
        Table("Smallest and largest CWC − RCWC at the validation points, per condition [m/s]",
              ["vehicle", "a_nc", "β_w", "min", "max"], extremes, "lrrrr"),
        Table("Compliance at all points: CWC [m/s] per vehicle (C: calibration, *: required by the standard)",
              head, rows, "rrrlr" + "r" * len(labels) + "r")])
