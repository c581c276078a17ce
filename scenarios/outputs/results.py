"""The results file of a CWC run: one CSV row per point, appended as points finish.

The file's first line records the key of the inputs it was computed from
(``# crosswind-inputs <key>``), so the key and the rows can never come from
two different runs.  Rows are flushed one by one: a killed run loses only
the points in flight; ``--resume`` reads back the complete rows (a
half-written last line is dropped) of a file whose key matches, keeps every
row, and computes only what is missing.
"""

from __future__ import annotations

import csv
import hashlib
import math
import os
import pickle
from pathlib import Path

from crosswind.symbolic.cwc_table import CwcPoint
from crosswind.symbolic.status import CwcStatus

#: the columns of cwc.csv; ``cwc_unrounded_ms`` keeps full precision so that a resumed run is exact
COLUMNS = ("anc_ms2", "wind_angle_deg", "speed_kmh", "mark", "cwc_ms", "rcwc_ms", "margin_ms", "simulations",
           "bogie", "status", "wall_s", "cwc_unrounded_ms")
KEY_PREFIX = "# crosswind-inputs "


class ResumeMismatch(ValueError):
    """Results on disk that cannot be resumed for this run (other inputs, or no record of them)."""


def fingerprint(*inputs) -> str:
    return hashlib.sha256(pickle.dumps(inputs)).hexdigest()


def _fmt(point: CwcPoint, column: str) -> str:
    if column == "cwc_unrounded_ms":
        return "" if point.cwc_ms is None else repr(float(point.cwc_ms))
    value = getattr(point, column)
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.4f}" if math.isfinite(value) else ""
    return str(value)


#: columns read back as numbers (the rest are text)
_NUMERIC = {"anc_ms2": float, "wind_angle_deg": float, "speed_kmh": float, "cwc_ms": float, "rcwc_ms": float,
            "margin_ms": float, "simulations": int, "bogie": int, "wall_s": float, "cwc_unrounded_ms": float}


def csv_values(point: CwcPoint) -> dict:
    """The row cwc.csv writes for ``point``, as values (numbers as written, None where the cell is empty)."""
    out = {}
    for column in COLUMNS:
        text = _fmt(point, column)
        kind = _NUMERIC.get(column)
        out[column] = text if kind is None else (kind(text) if text != "" else None)
    return out


def _parse(row: dict) -> CwcPoint | None:
    try:
        def num(k):
            return float(row[k]) if row.get(k) not in ("", None) else None

        cwc = num("cwc_unrounded_ms") if row.get("cwc_unrounded_ms") else num("cwc_ms")
        return CwcPoint(anc_ms2=float(row["anc_ms2"]), wind_angle_deg=float(row["wind_angle_deg"]),
                        speed_kmh=float(row["speed_kmh"]), mark=row["mark"], cwc_ms=cwc,
                        rcwc_ms=num("rcwc_ms"), margin_ms=num("margin_ms"),  # no target: a surface node
                        simulations=int(row["simulations"]), bogie=int(row["bogie"]),
                        status=CwcStatus(row["status"]), wall_s=float(row.get("wall_s") or 0.0))
    except (KeyError, TypeError, ValueError):
        return None


def _lines(path: Path) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return []
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines = lines[:-1]  # killed in mid-write
    return lines


def stored_key(path: Path) -> str | None:
    lines = _lines(Path(path))
    if lines and lines[0].startswith(KEY_PREFIX):
        return lines[0][len(KEY_PREFIX):].strip()
    return None


def read_results(path: Path) -> dict[tuple, CwcPoint]:
    """Complete rows of an existing results file, by point key."""
    path = Path(path)
    if not path.exists():
        return {}
    rows = [line for line in _lines(path) if not line.startswith("#")]
    out = {}
    for row in csv.DictReader(rows):
        point = _parse(row)
        if point is not None:
            out[point.key] = point
    return out


def resumable(path: Path, key: str) -> dict[tuple, CwcPoint]:
    """The rows of ``path`` if they were computed for ``key``; ResumeMismatch otherwise."""
    path = Path(path)
    if not path.exists():
        return {}
    found = stored_key(path)
    if found is None:
        raise ResumeMismatch(f"cannot resume {path}: no record of the inputs it was computed from; "
                             "run without --resume or choose another --out")
    if found != key:
        raise ResumeMismatch(f"cannot resume {path}: it was computed for another vehicle, wind model, target set "
                             "or setting; run without --resume or choose another --out")
    return read_results(path)


def check_log(log, resume: bool) -> None:
    """Refuse to resume an evaluation log (``optimise.log.EvaluationLog``) of other inputs."""
    if not resume or not log.path.exists():
        return
    found = log.stored_key()
    if found is None:
        raise ResumeMismatch(f"cannot resume {log.path}: no record of the inputs it was computed from; "
                             "run without --resume or choose another --out")
    if found != log.key:
        raise ResumeMismatch(f"cannot resume {log.path}: it was computed for other inputs or settings; "
                             "run without --resume or choose another --out")


class MemoryWriter:
    """Collects rows like ResultsWriter without a file (the Python API without an output folder)."""

    def __init__(self, keep: dict[tuple, CwcPoint] | None = None):
        self.rows: dict[tuple, CwcPoint] = dict(keep or {})

    def add(self, point: CwcPoint) -> None:
        self.rows[point.key] = point

    def close(self) -> None:
        pass

    def finish(self, order: list[tuple]) -> None:
        pass


class ResultsWriter:
    """Writes the key and the kept rows at once, appends rows as they come; ``finish`` sorts them."""

    def __init__(self, path: Path, key: str, keep: dict[tuple, CwcPoint] | None = None):
        self.path = Path(path)
        self.key = key
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rows: dict[tuple, CwcPoint] = dict(keep or {})
        self._rewrite(list(self.rows.values()))
        self._fh = self.path.open("a", newline="")
        self._csv = csv.writer(self._fh)

    def _rewrite(self, rows) -> None:
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        with tmp.open("w", newline="") as fh:
            fh.write(f"{KEY_PREFIX}{self.key}\n")
            w = csv.writer(fh)
            w.writerow(COLUMNS)
            for r in rows:
                w.writerow([_fmt(r, c) for c in COLUMNS])
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.path)

    def add(self, point: CwcPoint) -> None:
        self.rows[point.key] = point
        self._csv.writerow([_fmt(point, c) for c in COLUMNS])
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def finish(self, order: list[tuple]) -> None:
        """Rewrite every row (requested or kept), in ``order`` first, the rest after."""
        self._fh.close()
        rank = {k: i for i, k in enumerate(order)}
        self._rewrite(sorted(self.rows.values(), key=lambda r: (rank.get(r.key, len(rank)), r.key)))

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()
