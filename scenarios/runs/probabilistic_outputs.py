"""The files of a probabilistic CWC table: cwc.csv (one row per point) and fragility.csv (one per level).

Both are written whole, atomically, after every point: they are derived from
the verified curve log (``fragility-curves.jsonl``), which is what a resumed
run reads back, so a killed and resumed run writes the same bytes as an
uninterrupted one (the wall time of a point is therefore kept in the log and the JSON summary, not here).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

from crosswind.optimise.probabilistic import ProbabilisticPoint
from crosswind.optimise.results import column_tag, headline_probability

from ..outputs.outdir import atomic_write_text
from ..outputs.results import records_path

POINT_COLUMNS = ("anc_ms2", "wind_angle_deg", "speed_kmh", "mark")
#: after the per-probability columns: the gust equivalent at p = 0.5 (or the first p when 0.5 is not requested)
#: against the RCWC and the deterministic CWC, then the Monte Carlo's own numbers
TAIL_COLUMNS = ("cwc_deterministic_ms", "rcwc_ms", "margin_ms", "ratio_to_deterministic", "realisations",
                "simulations", "levels", "fit_accepted", "fit_p_value", "failures", "status", "reason")
FRAGILITY_COLUMNS = ("anc_ms2", "wind_angle_deg", "speed_kmh", "mean_wind_ms", "realisations", "exceedances",
                     "p_exceed", "p_exceed_low", "p_exceed_high", "p_exceed_fit")


def probability_columns(probabilities: Sequence[float]) -> tuple[str, ...]:
    """e.g. (0.5,) -> cwc_p50_mean_ms, cwc_p50_low_ms, cwc_p50_high_ms, cwc_p50_gust_equivalent_ms."""
    return tuple(f"{column_tag(p)}_{part}" for p in probabilities
                 for part in ("mean_ms", "low_ms", "high_ms", "gust_equivalent_ms"))


def columns(probabilities: Sequence[float]) -> tuple[str, ...]:
    return POINT_COLUMNS + probability_columns(probabilities) + TAIL_COLUMNS


def _num(x, digits: int = 4) -> str:
    """A number as written; empty for none (NaN), ``inf``/``-inf`` for an interval unbounded on that side."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{digits}f}"


def point_row(p: ProbabilisticPoint, probabilities: Sequence[float]) -> dict:
    """cwc.csv's row of one point, as text cells keyed by column."""
    row = {"anc_ms2": _num(p.anc_ms2), "wind_angle_deg": _num(p.wind_angle_deg), "speed_kmh": _num(p.speed_kmh),
           "mark": p.mark}
    values = {} if p.curve is None else p.curve.cwc_columns()
    row.update({c: _num(values.get(c)) for c in probability_columns(probabilities)})
    head = headline_probability(probabilities)
    first = p.gust_equivalent_ms(head)
    margin = None if first is None or p.rcwc_ms is None else first - p.rcwc_ms
    ratio = p.ratio(head)
    gof = None if p.curve is None else p.curve.goodness_of_fit
    row.update({"cwc_deterministic_ms": _num(p.cwc_deterministic_ms), "rcwc_ms": _num(p.rcwc_ms),
                "margin_ms": _num(margin), "ratio_to_deterministic": _num(ratio), "realisations": str(p.realisations),
                "simulations": str(p.simulations), "levels": str(0 if p.curve is None else len(p.curve.levels)),
                "fit_accepted": "" if gof is None else str(bool(gof.accepted)).lower(),
                "fit_p_value": "" if gof is None else _num(gof.p_value),
                "failures": str(0 if p.curve is None else p.curve.failures), "status": p.status, "reason": p.reason})
    return row


def fragility_rows(p: ProbabilisticPoint) -> list[dict]:
    """fragility.csv's rows of one point (none without a curve)."""
    if p.curve is None:
        return []
    out = []
    for r in p.curve.fragility_rows():
        out.append({k: (_num(r[k]) if k in ("anc_ms2", "wind_angle_deg", "speed_kmh", "mean_wind_ms")
                        else str(r[k]) if k in ("realisations", "exceedances") else f"{r[k]:.6g}")
                    for k in FRAGILITY_COLUMNS})
    return out


def _csv(header: Sequence[str], rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(header), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def write_tables(out_dir: Path, points: Sequence[ProbabilisticPoint], probabilities: Sequence[float]
                 ) -> tuple[Path, Path]:
    """(cwc.csv, fragility.csv) of ``points`` in the order given."""
    out_dir = Path(out_dir)
    # a deterministic table's row records would describe rows this file no longer has
    records_path(out_dir / "cwc.csv").unlink(missing_ok=True)
    cwc = atomic_write_text(out_dir / "cwc.csv", _csv(columns(probabilities),
                                                      [point_row(p, probabilities) for p in points]))
    fragility = atomic_write_text(out_dir / "fragility.csv",
                                  _csv(FRAGILITY_COLUMNS, [r for p in points for r in fragility_rows(p)]))
    return cwc, fragility


def csv_values(p: ProbabilisticPoint, probabilities: Sequence[float]) -> dict:
    """The row as values (numbers as written, None where the cell is empty): the API's ``rows()``."""
    text = point_row(p, probabilities)
    out = {}
    for k, v in text.items():
        if k in ("mark", "status", "reason"):
            out[k] = v
        elif k == "fit_accepted":
            out[k] = None if v == "" else v == "true"
        elif k in ("realisations", "simulations", "levels", "failures"):
            out[k] = int(v)
        else:
            out[k] = None if v == "" else float(v)
    return out
