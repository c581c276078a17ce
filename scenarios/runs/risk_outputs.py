"""risk.csv of a risk run: one row per section and direction, from the run's result objects."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
from crosswind.optimise.risk import Line
from crosswind.optimise.risk.assess import DIRECTIONS
from crosswind.optimise.risk.fragility import difference_reason
from crosswind.optimise.risk.inputs import SectionArrays

from ..outputs.outdir import atomic_write_text

COLUMNS = ("from_km", "to_km", "direction", "speed_kmh", "anc_ms2", "curve", "cant_mm", "bearing_deg", "exposure",
           "barrier", "climate", "trains_per_year", "worst_sector_from_deg", "worst_wind_angle_deg",
           "worst_anc_ms2", "worst_cwc_ms", "p_per_passage", "exceedances_per_year",
           "p_per_passage_without_barrier", "unassessed_sectors", "restricted_speed_kmh", "restriction",
           "restricted_unassessed_sectors")
COMPARE_COLUMNS = ("compare_vehicle", "p_per_passage_compare", "exceedances_per_year_compare", "p_ratio_compare")
#: `risk --fragility`: the risk from fragility curves beside the gust-factor result, and why they differ
FRAGILITY_COLUMNS = ("p_per_passage_fragility", "exceedances_per_year_fragility", "p_ratio_fragility",
                     "fragility_worst_sector_from_deg", "fragility_worst_wind_angle_deg", "fragility_median_ratio",
                     "p_fragility_one_record", "p_fragility_median_step", "records_per_section",
                     "fragility_extrapolated_share", "fragility_half_p_record", "fragility_uncovered_sectors",
                     "fragility_reason")
FLIP = {"left": "right", "right": "left", "straight": "straight"}


def _g(x, fmt: str = ".6g") -> str:
    return "" if x is None or (isinstance(x, float) and np.isnan(x)) else ("inf" if x == np.inf else format(x, fmt))


def restriction_text(v: float) -> str:
    if np.isnan(v):
        return "none needed"
    return "not met at the floor" if v == -np.inf else "restricted"


def fragility_values(fragility, d: int, i: int, p_gust: float) -> dict:
    """The fragility columns of one section-direction."""
    f = fragility.risk
    p = float(f.p_per_passage[d, i])
    values = {"p_per_passage_fragility": p, "exceedances_per_year_fragility": float(f.exceedances_per_year[d, i]),
              "p_ratio_fragility": p / p_gust if p_gust > 0 else (np.nan if p == 0 else np.inf),
              "fragility_worst_sector_from_deg": float(f.worst_sector_deg[d, i]),
              "fragility_worst_wind_angle_deg": float(f.worst_wind_angle_deg[d, i]),
              "fragility_median_ratio": float(f.median_ratio[d, i]),
              "p_fragility_one_record": float(f.p_one_record[d, i]),
              "p_fragility_median_step": float(f.p_median_step[d, i]), "records_per_section": float(f.records[i]),
              "fragility_extrapolated_share": float(f.extrapolated_share[d, i]),
              "fragility_half_p_record": float(f.half_p[d, i]),
              "fragility_uncovered_sectors": int(f.uncovered_sectors[d, i])}
    values["fragility_reason"] = difference_reason(
        p_gust, p, values["p_fragility_one_record"], values["p_fragility_median_step"],
        values["fragility_extrapolated_share"], values["fragility_half_p_record"], values["fragility_median_ratio"],
        values["records_per_section"])
    return values


def fragility_json(fragility, s: SectionArrays) -> dict:
    """The `--json` keys of the fragility result."""
    f = fragility.risk
    d, i = f.worst()
    return {"wind": fragility.wind.name, "wind_file": fragility.wind_file,
            "line_annual_exceedances": f.line_annual_exceedances,
            "worst": {"from_km": float(s.from_km[i]), "to_km": float(s.to_km[i]), "direction": ("up", "down")[d],
                      "p": float(f.p_per_passage[d, i])},
            "nodes": len(fragility.details), "nodes_with_curves": fragility.with_curves,
            "nodes_computed": fragility.computed, "simulations": fragility.simulations,
            "realisations": fragility.realisations, "realisations_per_node": fragility.settings.realisations_per_node,
            "low_tail_p": fragility.settings.low_tail_p, "seed": fragility.settings.seed,
            "logs": [str(p) for p in fragility.logs], "wall_s": round(fragility.wall_s, 3)}


def rows_of(line: Line, s: SectionArrays, main, second=None, fragility=None) -> list[dict]:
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
            if fragility is not None:
                row |= fragility_values(fragility, d, i, row["p_per_passage"])
            rows.append(row)
    return rows


def write_csv(path: Path, line: Line, s: SectionArrays, main, second=None, fragility=None) -> Path:
    columns = COLUMNS + (COMPARE_COLUMNS if second is not None else ()) + (
        FRAGILITY_COLUMNS if fragility is not None else ())
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows_of(line, s, main, second, fragility):
        w.writerow([_g(v) if isinstance(v, float) else str(v) for v in (row[c] for c in columns)])
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, buf.getvalue())
