"""The results file of a CWC run: one CSV row per point, appended as points finish.

Rows are flushed one by one, so a killed run loses only the points in flight;
``--resume`` reads back the complete rows (a half-written last line is
dropped) and the run goes on from there.
"""

from __future__ import annotations

import csv
import hashlib
import math
import os
import pickle
from pathlib import Path

from crosswind.symbolic.cwc_table import COLUMNS, CwcPoint


def _fmt(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4f}" if math.isfinite(value) else ""
    return str(value)


def _parse(row: dict) -> CwcPoint | None:
    try:
        def num(k):
            return float(row[k]) if row[k] not in ("", None) else None

        return CwcPoint(anc=float(row["anc"]), wind_angle_deg=float(row["wind_angle_deg"]),
                        speed_kmh=float(row["speed_kmh"]), mark=row["mark"], cwc_ms=num("cwc_ms"),
                        rcwc_ms=float(row["rcwc_ms"]), margin_ms=num("margin_ms"),
                        simulations=int(row["simulations"]), bogie=int(row["bogie"]), status=row["status"],
                        wall_s=float(row.get("wall_s") or 0.0))
    except (KeyError, TypeError, ValueError):
        return None


class ResumeMismatch(ValueError):
    """Results on disk that were computed from other inputs than the run being resumed."""


def fingerprint(*inputs) -> str:
    return hashlib.sha256(pickle.dumps(inputs)).hexdigest()


def check_resume(results: Path, key: str, resume: bool) -> None:
    """Refuse to resume results computed for other inputs; record the key of this run."""
    key_file = Path(results).with_suffix(".key")
    if resume and Path(results).exists():
        found = key_file.read_text().strip() if key_file.exists() else None
        if found != key:
            raise ResumeMismatch(f"cannot resume {results}: it was computed for another vehicle, wind model, "
                                 "target set or setting; run without --resume or choose another --out")
    key_file.parent.mkdir(parents=True, exist_ok=True)
    key_file.write_text(key + "\n")


def read_results(path: Path) -> dict[tuple, CwcPoint]:
    """Complete rows of an existing results file, by point key."""
    path = Path(path)
    if not path.exists():
        return {}
    out = {}
    with path.open(newline="") as fh:
        text = fh.read()
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines = lines[:-1]  # killed in mid-write
    for row in csv.DictReader(lines):
        point = _parse(row)
        if point is not None:
            out[point.key] = point
    return out


class ResultsWriter:
    """Appends rows as they come; ``finish`` rewrites the file in grid order."""

    def __init__(self, path: Path, keep: dict[tuple, CwcPoint] | None = None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rows: dict[tuple, CwcPoint] = dict(keep or {})
        self._rewrite(list(self.rows.values()))
        self._fh = self.path.open("a", newline="")
        self._csv = csv.writer(self._fh)

    def _rewrite(self, rows) -> None:
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(COLUMNS)
            for r in rows:
                w.writerow([_fmt(getattr(r, c)) for c in COLUMNS])
        os.replace(tmp, self.path)

    def add(self, point: CwcPoint) -> None:
        self.rows[point.key] = point
        self._csv.writerow([_fmt(getattr(point, c)) for c in COLUMNS])
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def finish(self, order: list[tuple]) -> list[CwcPoint]:
        self._fh.close()
        ordered = [self.rows[k] for k in order if k in self.rows]
        self._rewrite(ordered)
        return ordered
