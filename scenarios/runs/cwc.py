"""`crosswind cwc`: the CWC table of a vehicle against a target set, with figures and a report."""

from __future__ import annotations

import dataclasses
import sys
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.optimise.log import register_parts
from crosswind.reports import figures
from crosswind.reports.cwc_report import coefficients_figure, cwc_report, cwc_report_data, cwc_table_figure
from crosswind.reports.latex import ReportFiles, build
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint, cwc_points
from crosswind.symbolic.fmi import FmuScenario
from crosswind.symbolic.grid import Grid, TargetSet

from ..execution.executors import SerialExecutor, executor_name
from ..inputs import RunSpec, Scenario, load_grid, load_scenario, load_targets
from ..outputs.outdir import owns_output
from ..outputs.progress import progress_bar
from ..outputs.results import MemoryWriter, ResultsWriter, csv_values, fingerprint, records_path, resumable

#: what only one kind of CWC run writes into its folder: a run of the other kind removes it, so that a folder
#: never shows one run's cwc.csv beside another run's curves or figures
PROBABILISTIC_ONLY = ("fragility.csv", "fragility.png", "fragility-curves.jsonl", "cwc-deterministic.csv")
DETERMINISTIC_ONLY = ("coefficients.png",)


def clear_other_kind(out_dir: Path, names: tuple[str, ...], kind: str) -> None:
    """Remove ``names`` (and their record files) from ``out_dir``, saying so in one line."""
    gone = [n for n in names if (Path(out_dir) / n).exists()]
    for name in names:
        for path in (Path(out_dir) / name, records_path(Path(out_dir) / name)):
            path.unlink(missing_ok=True)
    if gone:
        print(f"crosswind: removed {', '.join(gone)} from {out_dir}: this {kind} run writes none of them",
              file=sys.stderr)


@dataclass(frozen=True)
class CwcRun:
    """The CWC table of one vehicle: one point per requested grid point, grid order."""

    points: list[CwcPoint]
    csv: Path | None  # None: computed in memory (the Python API without an output folder)
    figures: dict
    report: ReportFiles | None
    wall_s: float
    simulations: int
    computed: int  # points computed in this invocation (the others were resumed)
    targets: str = ""  # "name (provenance status)" of the target set
    vehicle: str = ""

    @property
    def failed(self) -> int:
        return sum(p.status != "ok" for p in self.points)

    def required(self) -> list[CwcPoint]:
        return [p for p in self.points if p.mark.endswith("*")]

    def to_json(self) -> dict:
        return {"points": len(self.points), "failed": self.failed, "simulations": self.simulations,
                "computed": self.computed, "wall_s": round(self.wall_s, 3),
                "results": None if self.csv is None else str(self.csv), "targets": self.targets,
                "vehicle": self.vehicle, "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": None if self.report is None else self.report.reason,
                "tex": str(self.report.tex) if self.report else None,
                "figures": {k: str(v) for k, v in self.figures.items()}}

    summary = to_json  # the earlier name

    def rows(self) -> list[dict]:
        """One dict per point keyed by the CSV header, holding the values cwc.csv writes."""
        return [csv_values(p) for p in self.points]

    def plot(self, path: Path) -> Path:
        """The six-panel CWC figure (Figure 2 layout) of this table."""
        return figures.cwc_panels({self.vehicle or "vehicle": rows_of(self.points)}, Path(path))


def compute_table(job: CwcJob, points: list, targets: TargetSet, csv_path: Path | None, executor: Executor,
                  resume: bool, progress: bool = False, key: str | None = None) -> tuple[list[CwcPoint], int]:
    """CWCs of ``points`` into ``csv_path`` as they finish; (requested rows in grid order, points computed now).

    ``key`` records the inputs in the file (default: the job and the targets, names included); without a
    ``csv_path`` the rows stay in memory.
    """
    key = key or register_parts(fingerprint(job, targets.rcwc_ms), {
        "vehicle": job.vehicle, "environment": job.env, "wind model": job.wind, "simulation settings": job.settings,
        "search tolerance_ms": job.tolerance_ms, "search bracket_top_ms": job.bracket_top_ms,
        "target set": targets.rcwc_ms})
    known = resumable(csv_path, key) if resume and csv_path is not None else {}
    writer = MemoryWriter(known) if csv_path is None else ResultsWriter(csv_path, key, known)
    computed = 0
    requested = {p.key for p in points}
    try:
        with progress_bar(len(requested - set(known)), progress) as bar:
            for result in cwc_points(job, points, targets, executor, known):
                writer.add(result)
                computed += 1
                bar.update(1)
    finally:
        writer.close()
    writer.finish([p.key for p in points])
    return [writer.rows[p.key] for p in points if p.key in writer.rows], computed


def run_cwc(run: RunSpec, out_dir: Path | None, which: str = "all", executor: Executor | None = None,
            resume: bool = False, progress: bool = False, report: bool | None = None,
            binding: Path | None = None) -> CwcRun:
    """The CWC table of a run file's vehicle (or vehicle FMU, with ``binding``) at the ``which`` points of its
    grid, against its targets."""
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients, binding)
    grid = load_grid(run.grid)
    targets = load_targets(run.targets, grid)
    files = run_files(run) + ([("binding file", str(binding))] if binding is not None else [])
    return cwc_table(scenario, grid, targets, which, out_dir, executor, resume, progress,
                     run.report if report is None else report, run.tolerance_ms, run.bracket_top_ms, run.name, files)


@owns_output()
def cwc_table(scenario: Scenario, grid: Grid, targets: TargetSet, which: str = "all", out_dir: Path | None = None,
              executor: Executor | None = None, resume: bool = False, progress: bool = False, report: bool = True,
              tolerance_ms: float = 0.05, bracket_top_ms: float = 80.0, name: str = "cwc",
              files: list[tuple[str, str]] | None = None) -> CwcRun:
    """The CWC table of ``scenario``'s vehicle at the ``which`` points of ``grid``, against ``targets``.

    With an ``out_dir``: cwc.csv (rows as they finish), the figures and, with ``report``, the PDF report;
    without one the table is computed in memory only.
    """
    t0 = time.perf_counter()
    points = list(grid.select(which))
    executor = executor or SerialExecutor()
    job = CwcJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings, tolerance_ms, bracket_top_ms)
    csv_path = None if out_dir is None else Path(out_dir) / "cwc.csv"
    if out_dir is not None:
        clear_other_kind(Path(out_dir), PROBABILISTIC_ONLY, "deterministic CWC")
        if isinstance(scenario, FmuScenario):
            clear_other_kind(Path(out_dir), DETERMINISTIC_ONLY, "vehicle FMU's")
    ordered, computed = compute_table(job, points, targets, csv_path, executor, resume, progress)
    wall = time.perf_counter() - t0
    figs = {} if out_dir is None else {"cwc": cwc_table_figure(scenario.vehicle.name, rows_of(ordered), Path(out_dir))}
    if out_dir is not None and not isinstance(scenario, FmuScenario):  # an FMU's aerodynamics are its own
        figs["coefficients"] = coefficient_figure(scenario, Path(out_dir))
    result = CwcRun(ordered, csv_path, figs, None, wall, sum(p.simulations for p in ordered), computed,
                    f"{targets.name} ({targets.provenance.status})", scenario.vehicle.name)
    if out_dir is not None and report:
        data = cwc_report_data(name, scenario, grid, targets, result, which, executor_name(executor),
                               files or [("vehicle file", scenario.vehicle_file), ("wind-model file",
                                                                                   scenario.wind_file)],
                               tolerance_ms, bracket_top_ms)
        result = dataclasses.replace(result, report=build(cwc_report(data), Path(out_dir), "cwc-report"))
    return result


def run_files(run: RunSpec) -> list[tuple[str, str]]:
    return [("run file", str(run.file)), ("vehicle file", str(run.vehicle)), ("wind-model file", str(run.wind)),
            ("grid file", str(run.grid)), ("target-set file", str(run.targets))]


def rows_of(points: list[CwcPoint]) -> list[dict]:
    return [dataclasses.asdict(p) for p in points]


def coefficient_figure(scenario: Scenario, out_dir: Path) -> Path:
    # the whole table, 0-180° when it has the wind from behind: the report shows what the risk runs use
    top = float(scenario.vehicle.final_coefficients().beta_deg[-1])
    beta = np.linspace(0.0, top, int(round(2 * top)) + 1)
    return coefficients_figure(beta, scenario.simulator().coefficient_curves(beta),
                               scenario.vehicle.final_coefficients(), out_dir)
