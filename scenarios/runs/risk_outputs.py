"""risk.csv of a risk run: one row per section and direction, from the run's result objects."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
from crosswind.optimise.risk import Line
from crosswind.optimise.risk.assess import DIRECTIONS
from crosswind.optimise.risk.inputs import SectionArrays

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
