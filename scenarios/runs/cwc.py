"""`crosswind cwc`: the CWC table of a vehicle against a target set, with figures and a report."""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.reports import figures
from crosswind.reports.cwc_report import CwcReportData, cwc_report
from crosswind.reports.latex import ReportFiles, build
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint, cwc_points
from crosswind.symbolic.grid import Grid, TargetSet

from ..execution.executors import SerialExecutor, executor_name
from ..inputs import RunSpec, Scenario, load_grid, load_scenario, load_targets
from ..outputs.progress import progress_bar
from ..outputs.results import ResultsWriter, fingerprint, resumable


@dataclass(frozen=True)
class CwcRun:
    points: list[CwcPoint]  # the requested points, grid order
    csv: Path
    figures: dict
    report: ReportFiles | None
    wall_s: float
    simulations: int
    computed: int  # points computed in this invocation (the others were resumed)
    targets: str = ""  # "name (provenance status)" of the target set

    @property
    def failed(self) -> int:
        return sum(p.status != "ok" for p in self.points)

    def summary(self) -> dict:
        return {"points": len(self.points), "failed": self.failed, "simulations": self.simulations,
                "computed": self.computed, "wall_s": round(self.wall_s, 3), "results": str(self.csv),
                "targets": self.targets,
                "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": None if self.report is None else self.report.reason,
                "tex": str(self.report.tex) if self.report else None,
                "figures": {k: str(v) for k, v in self.figures.items()}}


def cwc_job(run: RunSpec, scenario: Scenario) -> CwcJob:
    return CwcJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings, run.tolerance_ms,
                  run.bracket_top_ms)


def compute_table(job: CwcJob, points: list, targets: TargetSet, csv_path: Path, executor: Executor,
                  resume: bool, progress: bool = False, key: str | None = None) -> tuple[list[CwcPoint], int]:
    """CWCs of ``points`` into ``csv_path`` as they finish; (requested rows in grid order, points computed now).

    ``key`` records the inputs in the file (default: the job and the targets, names included).
    """
    key = key or fingerprint(job, targets.rcwc_ms)
    known = resumable(csv_path, key) if resume else {}
    writer = ResultsWriter(csv_path, key, known)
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


def run_cwc(run: RunSpec, out_dir: Path, which: str = "all", executor: Executor | None = None, resume: bool = False,
            progress: bool = False, report: bool | None = None) -> CwcRun:
    t0 = time.perf_counter()
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients)
    grid = load_grid(run.grid)
    targets = load_targets(run.targets, grid)
    points = list(grid.select(which))
    out_dir = Path(out_dir)
    executor = executor or SerialExecutor()
    job = cwc_job(run, scenario)
    ordered, computed = compute_table(job, points, targets, out_dir / "cwc.csv", executor, resume, progress)
    wall = time.perf_counter() - t0
    figs = cwc_figures(scenario, ordered, out_dir)
    result = CwcRun(ordered, out_dir / "cwc.csv", figs, None, wall, sum(p.simulations for p in ordered), computed,
                    f"{targets.name} ({targets.provenance.status})")
    if run.report if report is None else report:
        data = report_data(run, scenario, grid, targets, result, which, executor_name(executor))
        result = dataclasses.replace(result, report=build(cwc_report(data), out_dir, "cwc-report"))
    return result


def rows_of(points: list[CwcPoint]) -> list[dict]:
    return [dataclasses.asdict(p) for p in points]


def cwc_figures(scenario: Scenario, points: list[CwcPoint], out_dir: Path) -> dict:
    beta = np.linspace(0.0, 90.0, 181)
    curves = scenario.simulator().coefficient_curves(beta)
    table = scenario.vehicle.final_coefficients()
    return {
        "cwc": figures.cwc_panels({scenario.vehicle.name: rows_of(points)}, out_dir / "cwc.png"),
        "coefficients": figures.coefficient_curves(
            beta, {f"{table.name} (model spline)": curves}, out_dir / "coefficients.png",
            {"beta_deg": table.beta_deg} | {c: np.asarray(v) for c, v in table.curves.items()},
            f"Aerodynamic coefficients ({table.provenance.status})"),
    }


def input_provenance(scenario: Scenario, grid: Grid, targets: TargetSet) -> list[tuple]:
    v = scenario.vehicle
    return [("vehicle", v.name, v.provenance), ("coefficients", v.aerodynamics.name, v.aerodynamics.provenance),
            ("wind model", scenario.wind.name, scenario.wind.provenance), ("grid", grid.name, grid.provenance),
            ("target set", targets.name, targets.provenance)]


def report_data(run: RunSpec, scenario: Scenario, grid: Grid, targets: TargetSet, result: CwcRun, which: str,
                executor: str) -> CwcReportData:
    files = [("run file", str(run.file)), ("vehicle file", str(run.vehicle)), ("wind-model file", str(run.wind)),
             ("grid file", str(run.grid)), ("target-set file", str(run.targets))]
    return CwcReportData(run.name, scenario.vehicle, scenario.wind, scenario.env, scenario.settings.integration,
                         result.points, which, result.figures, input_provenance(scenario, grid, targets), files,
                         (targets.name, targets.provenance.status), run.tolerance_ms, run.bracket_top_ms,
                         result.wall_s, result.computed, result.simulations, executor)
