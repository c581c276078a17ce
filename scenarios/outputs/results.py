"""The results file of a CWC run (or a risk surface): one CSV row per point, appended as points finish.

The CSV is plain CSV (a spreadsheet or ``pandas.read_csv`` reads it as it is).  Beside it, the hidden
record file ``.NAME.records`` holds the key of the inputs the rows were computed from and a SHA-256 of
every row, appended row by row.  Nothing is read back unverified: a resumed or reused file
whose rows fail their checksums is set aside (renamed, said in one line) and computed again — never used,
never a dead end.  Each record is written just before its row, so a killed run loses at most the row in
flight; a half-written last line is dropped.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import pickle
from pathlib import Path

from crosswind.optimise.log import LogMismatch, mismatch_reason, parts_of, register_parts
from crosswind.symbolic.cwc_table import CwcPoint
from crosswind.symbolic.status import CwcStatus

from . import verified

#: the columns of cwc.csv; ``cwc_unrounded_ms`` keeps full precision so that a resumed run is exact
COLUMNS = ("anc_ms2", "wind_angle_deg", "speed_kmh", "mark", "cwc_ms", "rcwc_ms", "margin_ms", "simulations",
           "bogie", "status", "wall_s", "reason", "cwc_unrounded_ms")
KEY_PREFIX = "# crosswind-inputs "  # the first line of results files of earlier versions


class ResumeMismatch(LogMismatch):
    """Results on disk that cannot be resumed for this run (other inputs, or no record of them)."""


def fingerprint(*inputs, names: tuple[str, ...] = ()) -> str:
    """The key of a run's inputs; ``names`` (of the first inputs) are recorded beside it, so that a refused
    resume can say which of them changed."""
    key = hashlib.sha256(pickle.dumps(inputs)).hexdigest()
    if names:
        register_parts(key, dict(zip(names, inputs)))
    return key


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
                        status=CwcStatus(row["status"]), wall_s=float(row.get("wall_s") or 0.0),
                        reason=row.get("reason") or "")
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


def records_path(path: Path) -> Path:
    """The record file (key and row checksums) beside a results file."""
    path = Path(path)
    return path.with_name(f".{path.name}.records")


def _digest(line: str) -> str:
    return hashlib.sha256(line.rstrip("\r\n").encode("utf-8")).hexdigest()


def read_results(path: Path) -> dict[tuple, CwcPoint]:
    """The complete rows of a results file, by point key, as written (unverified: for looking, not reusing)."""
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


class Damaged(ValueError):
    """A results file whose rows or records do not match."""


def _verified(path: Path, key: str) -> dict[tuple, CwcPoint]:
    """The rows of ``path`` whose checksums hold; Damaged when a complete row fails; ResumeMismatch for a
    file without records or of another key."""
    lines, records = _lines(path), _lines(records_path(path))
    try:
        head = json.loads(records[0]) if records else None
    except ValueError:
        raise Damaged("its record file is unreadable") from None
    if not isinstance(head, dict) or "key" not in head:
        raise ResumeMismatch(f"cannot resume {path}: no record of the inputs it was computed from; "
                             "run without --resume or choose another --out")
    if head["key"] != key:
        why = mismatch_reason(head.get("parts"), key)
        if why.endswith("other inputs or settings"):
            why = "it was computed for another vehicle, wind model, target set or setting"
        raise ResumeMismatch(f"cannot resume {path}: {why}; run without --resume or choose another --out")
    if not lines or lines[0].rstrip("\r\n") != ",".join(COLUMNS):
        raise Damaged("its header is not crosswind's")
    out = {}
    for i, line in enumerate(lines[1:], start=1):
        if i >= len(records):
            raise Damaged(f"row {i} has no record")
        if records[i].strip() != _digest(line):
            raise Damaged(f"row {i} fails its checksum")
        point = _parse(next(csv.DictReader([lines[0], line])))
        if point is None or not _plausible(point):
            raise Damaged(f"row {i} is not a valid result")
        out[point.key] = point
    return out


def _plausible(p: CwcPoint) -> bool:
    """A row a CWC search could have written: an operating point of the model's range, a finite CWC within
    the search's reach, a margin that is the CWC minus the RCWC (a checksum can be recomputed; physics not)."""
    if not (108.0 <= p.speed_kmh <= 600.0 and 0.0 <= p.wind_angle_deg <= 180.0 and 0.0 <= p.anc_ms2 <= 3.0):
        return False
    if p.status != "ok":
        return True
    if p.cwc_ms is None or not (math.isfinite(p.cwc_ms) and 0.0 < p.cwc_ms <= 150.0):
        return False
    if p.rcwc_ms is not None and (p.margin_ms is None or abs(p.margin_ms - (p.cwc_ms - p.rcwc_ms)) > 1e-3):
        return False
    return 1 <= p.simulations <= 1000


def set_aside(path: Path, why: str) -> Path:
    """Rename a damaged results file (and its records) out of the way, saying so in one line."""
    return verified.set_aside(path, why, records_path, "its points are computed again")


def resumable(path: Path, key: str, strict: bool = True) -> dict[tuple, CwcPoint]:
    """The verified rows of ``path`` if they were computed for ``key``; {} for no file or a damaged one (set
    aside).  ``strict`` (an explicit --resume): a file of other inputs, or without records, is ResumeMismatch;
    otherwise (a cache reused without asking) it is set aside too."""
    path = Path(path)
    if not path.exists():
        return {}
    try:
        return _verified(path, key)
    except Damaged as exc:
        set_aside(path, str(exc))
    except ResumeMismatch as exc:
        if strict:
            raise
        set_aside(path, "has no record of matching inputs" if "no record" in str(exc) else "is of other inputs")
    return {}


def check_log(log, resume: bool) -> None:
    """Refuse to resume an evaluation log (``optimise.log.EvaluationLog``) of other inputs."""
    if not resume or not log.path.exists():
        return
    found = log.stored_key()
    if found is None:
        raise ResumeMismatch(f"cannot resume {log.path}: no record of the inputs it was computed from; "
                             "run without --resume or choose another --out")
    if found != log.key:
        raise ResumeMismatch(f"cannot resume {log.path}: {mismatch_reason(log.stored_parts(), log.key)}; "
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
    """Writes the kept rows (and their records) at once, appends rows as they come; ``finish`` sorts them."""

    def __init__(self, path: Path, key: str, keep: dict[tuple, CwcPoint] | None = None):
        self.path = Path(path)
        self.key = key
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for target in (self.path, records_path(self.path)):
            if target.is_symlink() or (target.exists() and not target.is_file()):
                set_aside(target, "is not a results file")  # a folder or a link where the file goes
        self.rows: dict[tuple, CwcPoint] = dict(keep or {})
        self._rewrite(list(self.rows.values()))
        self._fh = self.path.open("a", newline="")
        self._records = records_path(self.path).open("a")

    def _rewrite(self, rows) -> None:
        lines = [",".join(COLUMNS)] + [_row_line(r) for r in rows]
        parts = parts_of(self.key)
        head = {"key": self.key, "columns": list(COLUMNS)} | ({"parts": parts} if parts else {})
        records = [json.dumps(head)] + [_digest(line) for line in lines[1:]]
        for target, text in ((self.path, lines), (records_path(self.path), records)):
            tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
            try:
                with tmp.open("w", newline="") as fh:
                    fh.write("".join(f"{line}\n" for line in text))
                    fh.flush()
                    os.fsync(fh.fileno())
                os.replace(tmp, target)
            finally:
                tmp.unlink(missing_ok=True)

    def add(self, point: CwcPoint) -> None:
        self.rows[point.key] = point
        line = _row_line(point)
        # the record first, then the row: every complete row on disk has its record (a kill in between
        # leaves a record without a row, which is ignored)
        for fh, text in ((self._records, _digest(line)), (self._fh, line)):
            fh.write(text + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def finish(self, order: list[tuple]) -> None:
        """Rewrite every row (requested or kept), in ``order`` first, the rest after."""
        self.close()
        rank = {k: i for i, k in enumerate(order)}
        self._rewrite(sorted(self.rows.values(), key=lambda r: (rank.get(r.key, len(rank)), r.key)))

    def close(self) -> None:
        for fh in (self._fh, self._records):
            if not fh.closed:
                fh.close()


def _row_line(point: CwcPoint) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="").writerow([_fmt(point, c) for c in COLUMNS])
    return buffer.getvalue()
