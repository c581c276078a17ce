"""``reference-check --fleet FILE...`` (issue 26 item 5): user vehicles checked for compliance before they join.

Each vehicle's CWCs at the grid's required points against the calibration's target set, as ``crosswind cwc
--points required`` computes them; compliant (CWC ≥ RCWC at every required point) ones join the variants and
count towards the bound, the others are reported as not compliant and count for nothing.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from ..inputs import CalibrationSpec, load_scenario
from ..outputs.outdir import atomic_write_text
from .cwc import cwc_table

FLEET_COLUMNS = ("vehicle", "file", "compliant", "required_points", "passing", "worst_margin_ms", "failing_points")


@dataclass(frozen=True)
class FleetCheck:
    name: str
    file: Path
    compliant: bool
    required: int
    passing: int
    worst_margin_ms: float | None
    failing: tuple[str, ...]  # "a_nc/β_w/speed" of each required point without CWC ≥ RCWC

    def row(self) -> dict:
        return {"vehicle": self.name, "file": str(self.file), "compliant": "yes" if self.compliant else "no",
                "required_points": self.required, "passing": self.passing,
                "worst_margin_ms": "" if self.worst_margin_ms is None else f"{self.worst_margin_ms:.4f}",
                "failing_points": " ".join(self.failing)}


def check_fleet(files: Iterable[Path], spec: CalibrationSpec, executor: Executor) -> tuple[FleetCheck, ...]:
    """Each file's vehicle at the required points of ``spec``'s grid against its targets."""
    out = []
    for path in files:
        scenario = load_scenario(path, spec.run.wind)
        table = cwc_table(scenario, spec.grid, spec.targets, "required", None, executor, report=False,
                          tolerance_ms=spec.run.tolerance_ms, bracket_top_ms=spec.run.bracket_top_ms)
        failing = tuple(f"{p.anc_ms2:g}/{p.wind_angle_deg:g}/{p.speed_kmh:g}" for p in table.points
                        if p.margin_ms is None or p.margin_ms < 0)
        margins = [p.margin_ms for p in table.points if p.margin_ms is not None]
        out.append(FleetCheck(scenario.vehicle.name, Path(path), not failing, len(table.points),
                              len(table.points) - len(failing), min(margins) if margins else None, failing))
    return tuple(out)


def write_fleet_checks(path: Path, checks: tuple[FleetCheck, ...]) -> Path:
    buf = io.StringIO()
    w = csv.DictWriter(buf, FLEET_COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(c.row() for c in checks)
    return atomic_write_text(Path(path), buf.getvalue())
