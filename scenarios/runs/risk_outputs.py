"""The files of a risk run: risk.csv, the figures and the report (from the run's result objects)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
from crosswind.optimise.risk import Line, Threshold
from crosswind.optimise.risk.assess import DIRECTIONS
from crosswind.optimise.risk.inputs import SectionArrays
from crosswind.reports import risk_figures
from crosswind.reports.latex import ReportFiles, build
from crosswind.reports.risk_report import RiskReportData, risk_report

from ..outputs.outdir import atomic_write_text

COLUMNS = ("from_km", "to_km", "direction", "speed_kmh", "anc_ms2", "curve", "cant_mm", "bearing_deg", "exposure",
           "barrier", "climate", "trains_per_year", "worst_sector_from_deg", "worst_wind_angle_deg",
           "worst_anc_ms2", "worst_cwc_ms", "p_per_passage", "exceedances_per_year",
           "p_per_passage_without_barrier", "unassessed_sectors", "restricted_speed_kmh", "restriction",
           "restricted_unassessed_sectors")
COMPARE_COLUMNS = ("compare_vehicle", "p_per_passage_compare", "exceedances_per_year_compare", "p_ratio_compare")
FLIP = {"left": "right", "right": "left", "straight": "straight"}


def _g(x, fmt: str = ".6g") -> str:
    return "" if x is None or (isinstance(x, float) and np.isnan(x)) else ("inf" if x == np.inf else format(x, fmt))


def restriction_text(v: float) -> str:
    if np.isnan(v):
        return "none needed"
    return "not met at the floor" if v == -np.inf else "restricted"


def rows_of(line: Line, s: SectionArrays, main, second=None) -> list[dict]:
    """One row per section and direction (up first, then down), as risk.csv holds them."""
    rows = []
    r = main.risk
    for i, sec in enumerate(line.sections):
        for d, direction in enumerate(DIRECTIONS):
            restricted = np.nan if main.restricted_kmh is None else main.restricted_kmh[d, i]
            row = {"from_km": sec.from_km, "to_km": sec.to_km, "direction": direction, "speed_kmh": sec.speed_kmh,
                   "anc_ms2": sec.anc_ms2, "curve": sec.curve if d == 0 else FLIP[sec.curve],
                   "cant_mm": round(sec.cant_m * 1000, 3) if sec.curve != "straight" else 0.0,
                   "bearing_deg": (sec.bearing_deg + 180.0 * d) % 360.0, "exposure": sec.exposure,
                   "barrier": sec.barrier, "climate": sec.climate, "trains_per_year": sec.trains_per_year,
                   "worst_sector_from_deg": float(r.worst_sector_deg[d, i]),
                   "worst_wind_angle_deg": float(r.worst_wind_angle_deg[d, i]),
                   "worst_anc_ms2": float(r.worst_anc_ms2[d, i]), "worst_cwc_ms": float(r.worst_cwc_ms[d, i]),
                   "p_per_passage": float(r.p_per_passage[d, i]),
                   "exceedances_per_year": float(r.exceedances_per_year[d, i]),
                   "p_per_passage_without_barrier": float((main.without_barrier or r).p_per_passage[d, i]),
                   "unassessed_sectors": int(r.unassessed_sectors[d, i]),
                   "restricted_speed_kmh": restricted if np.isfinite(restricted) else np.nan,
                   "restriction": "" if main.restricted_kmh is None else restriction_text(restricted),
                   "restricted_unassessed_sectors": 0 if main.restricted_unassessed is None else int(
                       main.restricted_unassessed[d, i])}
            if second is not None:
                p2 = float(second.risk.p_per_passage[d, i])
                row |= {"compare_vehicle": second.name, "p_per_passage_compare": p2,
                        "exceedances_per_year_compare": float(second.risk.exceedances_per_year[d, i]),
                        "p_ratio_compare": p2 / row["p_per_passage"] if row["p_per_passage"] > 0 else np.nan}
            rows.append(row)
    return rows


def write_csv(path: Path, line: Line, s: SectionArrays, main, second=None) -> Path:
    columns = COLUMNS + (COMPARE_COLUMNS if second is not None else ())
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows_of(line, s, main, second):
        w.writerow([_g(v) if isinstance(v, float) else str(v) for v in (row[c] for c in columns)])
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, buf.getvalue())


def figures_of(line: Line, s: SectionArrays, main, second, threshold: Threshold | None, out: Path) -> dict:
    series = {main.name: main.risk.p_per_passage.max(axis=0)}
    if second is not None:
        series[second.name] = second.risk.p_per_passage.max(axis=0)
    without = None if main.without_barrier is None else np.where(
        s.barrier < 1, main.without_barrier.p_per_passage.max(axis=0), np.nan)  # drawn where a barrier stands
    restricted = None
    if main.restricted_kmh is not None:
        r = np.where(np.isnan(main.restricted_kmh), np.inf, main.restricted_kmh).min(axis=0)
        restricted = np.where(np.isinf(r) & (r > 0), np.nan, r)
    figs = {"along_line": risk_figures.along_line(
        s.from_km, s.to_km, s.speed_kmh, series, s.exposure, s.barrier, out / "risk-along-line.png",
        threshold=None if threshold is None else (threshold.value, threshold.per), without_barrier=without,
        restricted_kmh=restricted, floor_kmh=line.restriction_floor_kmh, title=f"{line.name} ({line.provenance.status})")}
    for name, c in line.climates.items():
        figs[f"wind_rose_{name}"] = risk_figures.wind_rose(c.frequency, c.weibull_a_ms, out / f"wind-rose-{name}.png",
                                                           f"wind climate '{c.name}' ({c.provenance.status})")
    for tag, v in (("", main), ("_compare", second)):
        if v is None:
            continue
        for k, (cant, surf) in enumerate(v.surfaces.items()):
            suffix = tag + (f"_{k + 1}" if len(v.surfaces) > 1 else "")
            figs[f"surface{suffix}"] = risk_figures.surface_map(
                surf.speeds_kmh, surf.angles_deg, surf.ancs_ms2, surf.cwc_ms, surf.status,
                out / f"cwc-surface{suffix.replace('_', '-')}.png",
                f"CWC surface of '{v.name}' (cant {cant * 1000:g} mm in curves)", surf.bracket_top_ms)
    return figs


def report_of(run, out: Path) -> ReportFiles:
    line, main, second = run.line, run.vehicle, run.compare
    data = RiskReportData(
        line_name=line.name, vehicle=main.name, compare=None if second is None else second.name,
        provenance=provenance_items(run), files=input_files(run),
        rows=rows_of(line, run.sections, main, second), threshold=None if run.threshold is None else
        run.threshold.describe(), threshold_per=None if run.threshold is None else run.threshold.per,
        line_annual_exceedances=main.risk.line_annual_exceedances,
        compare_annual_exceedances=None if second is None else second.risk.line_annual_exceedances,
        figures=run.figures, not_assessed=main.not_assessed(),
        compare_not_assessed=[] if second is None else second.not_assessed(),
        gust_factors=[(c.name, c.gust_factor, c.gust_factor_source, c.gust_factor_status)
                      for c in line.climates.values()],
        floor_kmh=line.restriction_floor_kmh, bracket_top_ms=next(iter(main.surfaces.values())).bracket_top_ms,
        surface_nodes=main.nodes + (second.nodes if second else 0),
        computed=main.computed + (second.computed if second else 0), wall_s=run.wall_s, executor=run.executor)
    return build(risk_report(data), out, "risk-report")


def provenance_items(run) -> list[tuple]:
    line = run.line
    items = [("line", line.name, line.provenance)]
    items += [("wind climate", c.name, c.provenance) for c in line.climates.values()]
    for v in (run.vehicle, run.compare):
        if v is None:
            continue
        veh = v.scenario.vehicle
        items += [("vehicle", veh.name, veh.provenance), ("coefficients", veh.aerodynamics.name,
                                                          veh.aerodynamics.provenance)]
    w = run.vehicle.scenario.wind
    return items + [("wind model", w.name, w.provenance)]


def input_files(run) -> list[tuple[str, str]]:
    files = [("line file", run.line.file)] + [(f"climate '{k}'", v) for k, v in run.line.climate_files.items()]
    files += [("vehicle file", run.vehicle.scenario.vehicle_file)]
    if run.compare is not None:
        files.append(("compared vehicle file", run.compare.scenario.vehicle_file))
    files.append(("wind-model file", run.vehicle.scenario.wind_file))
    files += [("surface file", str(p)) for v in (run.vehicle, run.compare) if v for p in v.surface_files]
    return files
