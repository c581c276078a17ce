"""Validation of a calibration (calibration.md §5): the full CWC table of each vehicle, CWC − RCWC everywhere."""

from __future__ import annotations

import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from crosswind.reports.calibration import validation as report_validation
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint
from crosswind.symbolic.parameters import Vehicle

from ..inputs import CalibrationSpec
from ..outputs.outdir import owns_output
from ..outputs.results import COLUMNS, ResumeMismatch
from .cwc import compute_table


@dataclass(frozen=True)
class ValidationTable:
    label: str  # nominal, stage 1, stage 2
    vehicle: str
    points: list[CwcPoint]
    csv: Path
    computed: int
    wall_s: float

    @property
    def simulations(self) -> int:
        return sum(p.simulations for p in self.points)

    def margins(self, calibration: bool) -> list[float]:
        return [p.margin_ms for p in self.points if p.margin_ms is not None
                and p.mark.startswith("C") == calibration]

    def rows(self) -> list[dict]:
        """The rows of cwc.csv, keyed by its header (numbers unrounded, status as text)."""
        return [{c: (p.cwc_ms if c == "cwc_unrounded_ms" else
                     str(p.status) if c == "status" else getattr(p, c)) for c in COLUMNS} for p in self.points]

    def to_json(self) -> dict:
        return {"label": self.label, "vehicle": self.vehicle, "csv": str(self.csv), "computed": self.computed,
                "simulations": self.simulations, "wall_s": round(self.wall_s, 3),
                "per_condition": condition_extremes(self)}

    summary = to_json


@owns_output()
def validation_table(spec: CalibrationSpec, label: str, vehicle: Vehicle, out_dir: Path, executor: Executor,
                     progress: bool = False) -> ValidationTable:
    """All grid points of one vehicle into ``out_dir/cwc.csv``; rows already there for the same inputs are kept."""
    t0 = time.perf_counter()
    sc = spec.scenario
    job = CwcJob(vehicle, sc.env, sc.wind, sc.settings, spec.run.tolerance_ms, spec.run.bracket_top_ms)
    points = list(spec.grid.select("all"))
    csv = Path(out_dir) / "cwc.csv"
    try:
        rows, computed = compute_table(job, points, spec.targets, csv, executor, True, progress)
    except ResumeMismatch:  # an earlier table of another vehicle (e.g. before stage 2 ran again): start afresh
        rows, computed = compute_table(job, points, spec.targets, csv, executor, False, progress)
    return ValidationTable(label, vehicle.name, rows, csv, computed, time.perf_counter() - t0)


def condition_extremes(table: ValidationTable) -> list[dict]:
    """Per condition, the largest and smallest margin CWC − RCWC at the validation points."""
    return report_validation.condition_extremes(table.points)
