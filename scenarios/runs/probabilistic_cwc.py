"""`crosswind cwc` with a turbulent wind: probabilistic CWCs, fragility curves, figures and a report.

First the deterministic CWC of every point with the turbulent wind's Chinese-hat twin (the same A, I_u, C):
it is the column the probabilistic CWC is set beside, and it starts each point's mean-wind levels.  Then
one fragility curve per point through the executor.  The verified log ``fragility-curves.jsonl`` holds every
finished curve (a resumed run reads it back, checked line by line); cwc.csv and fragility.csv are rewritten
from it after every point.
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.log import EvaluationLog
from crosswind.optimise.probabilistic import (
    OK,
    FragilityTask,
    ProbabilisticJob,
    ProbabilisticPoint,
    plan_for,
    probabilistic_points,
)
from crosswind.optimise.results import headline_probability
from crosswind.reports.cwc_report import input_provenance
from crosswind.reports.fragility_figures import fragility_figure
from crosswind.reports.latex import ReportFiles, build
from crosswind.reports.probabilistic_report import (
    ProbabilisticReportData,
    band_figure,
    curve_title,
    probabilistic_report,
)
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint
from crosswind.symbolic.grid import Grid, TargetSet

from ..execution.executors import SerialExecutor, executor_name
from ..inputs import DATA, ProbabilisticSettings, RunSpec, Scenario, load_grid, load_scenario, load_targets
from ..outputs.outdir import owns_output
from ..outputs.progress import progress_bar
from ..outputs.results import check_log, fingerprint
from . import probabilistic_outputs as outputs
from .cwc import DETERMINISTIC_ONLY, clear_other_kind, compute_table, run_files

LOG_NAME = "fragility-curves.jsonl"
#: the embedded turbulent wind (stochastic-wind.md §1): the Python API's default for a probabilistic table
DEFAULT_TURBULENT_WIND = DATA / "wind" / "turbulent-reconstructed.yaml"


@dataclass(frozen=True)
class ProbabilisticCwcRun:
    """The probabilistic CWC table of one vehicle in a turbulent wind: one point per requested grid point."""

    points: list[ProbabilisticPoint]
    deterministic: list[CwcPoint]  # the Chinese-hat twin's CWCs, same order
    settings: ProbabilisticSettings
    csv: Path | None  # None: computed in memory
    fragility_csv: Path | None
    deterministic_csv: Path | None
    figures: dict
    report: ReportFiles | None
    wall_s: float
    computed: int  # points whose curves were computed in this invocation (the others were resumed)
    targets: str = ""
    vehicle: str = ""
    wind: str = ""

    @property
    def probabilities(self) -> tuple[float, ...]:
        return self.settings.probabilities

    @property
    def failed(self) -> int:
        return sum(p.status != OK for p in self.points)

    @property
    def simulations(self) -> int:
        """Turbulent records integrated (the Monte Carlo's work)."""
        return sum(p.simulations for p in self.points)

    @property
    def deterministic_simulations(self) -> int:
        return sum(p.simulations for p in self.deterministic)

    def calibration(self) -> list[ProbabilisticPoint]:
        return [p for p in self.points if p.mark.startswith("C")]

    def rows(self) -> list[dict]:
        """One dict per point keyed by cwc.csv's header, holding the values it writes."""
        return [outputs.csv_values(p, self.probabilities) for p in self.points]

    def fragility_rows(self) -> list[dict]:
        return [r for p in self.points for r in ([] if p.curve is None else p.curve.fragility_rows())]

    def plot(self, path: Path) -> Path:
        """The six-panel figure (Figure 2 layout) with the probabilistic band, the deterministic CWC and the RCWC."""
        return band_figure(self.rows(), self.probabilities, self.vehicle, Path(path))

    def plot_curves(self, path: Path) -> Path:
        """The fragility curves of the calibration points (all points' when none is one), as in the report."""
        curves = curve_data(self)
        return fragility_figure([d for _, d in curves], [t for t, _ in curves], Path(path))

    def to_json(self) -> dict:
        ratios = [r for r in (p.ratio(headline_probability(self.probabilities)) for p in self.points)
                  if r is not None]
        return {"points": len(self.points), "failed": self.failed, "simulations": self.simulations,
                "deterministic_simulations": self.deterministic_simulations,
                "realisations": sum(p.realisations for p in self.points),
                "realisations_per_point": self.settings.realisations_per_point,
                "probabilities": list(self.probabilities), "seed": self.settings.seed,
                "computed": self.computed, "wall_s": round(self.wall_s, 3),
                "results": None if self.csv is None else str(self.csv),
                "csv": None if self.csv is None else str(self.csv),
                "fragility_csv": None if self.fragility_csv is None else str(self.fragility_csv),
                "deterministic_csv": None if self.deterministic_csv is None else str(self.deterministic_csv),
                "ratio_to_deterministic": {"min": min(ratios), "max": max(ratios)} if ratios else None,
                "targets": self.targets, "vehicle": self.vehicle, "wind": self.wind,
                "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": None if self.report is None else self.report.reason,
                "tex": str(self.report.tex) if self.report else None,
                "figures": {k: str(v) for k, v in self.figures.items()}}


def job_of(scenario: Scenario, settings: ProbabilisticSettings) -> ProbabilisticJob:
    return ProbabilisticJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings,
                            tuple(settings.probabilities), plan_for(settings.realisations_per_point), settings.seed,
                            settings.bootstrap_replicates)


def _known(log: EvaluationLog | None, resume: bool) -> dict[tuple, ProbabilisticPoint]:
    """The curves a resumed run keeps (verified lines only); a fresh run starts the log again."""
    if log is None:
        return {}
    check_log(log, resume)
    if not resume:
        log.reset([])
        return {}
    entries = log.read()
    # always rewritten with what was verified: a kill may have left half a line, or a record without its line,
    # and the next append must not land after it
    log.reset(entries)
    points = [ProbabilisticPoint.from_json(e["point"]) for e in entries]
    return {p.key: p for p in points}


def compute_curves(job: ProbabilisticJob, tasks: list[FragilityTask], out_dir: Path | None, key: str,
                   executor: Executor, resume: bool, progress: bool) -> tuple[list[ProbabilisticPoint], int]:
    """The tasks' curves (resumed ones kept), files rewritten after every point; (points in task order, computed)."""
    log = None if out_dir is None else EvaluationLog(Path(out_dir) / LOG_NAME, key)
    known = _known(log, resume)
    order = [t.point.key for t in tasks]
    computed = 0
    with progress_bar(sum(k not in known for k in order), progress, "probabilistic CWC points") as bar:
        for point in probabilistic_points(tasks, executor, known):
            if log is not None:
                log.append({"index": len(known), "point": point.to_json()})
            known[point.key] = point
            computed += 1
            bar.update(1)
            if out_dir is not None:
                outputs.write_tables(out_dir, [known[k] for k in order if k in known], job.probabilities)
    ordered = [known[k] for k in order if k in known]
    if out_dir is not None:  # also when every point was resumed: the tables are the log's
        outputs.write_tables(out_dir, ordered, job.probabilities)
    return ordered, computed


def run_probabilistic(run: RunSpec, out_dir: Path | None, which: str = "all", executor: Executor | None = None,
                      resume: bool = False, progress: bool = False, report: bool | None = None,
                      settings: ProbabilisticSettings | None = None) -> ProbabilisticCwcRun:
    """The probabilistic CWC table of a run file whose wind is turbulent (``settings``: the run file's block)."""
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients)
    grid = load_grid(run.grid)
    return probabilistic_table(scenario, grid, load_targets(run.targets, grid), which, out_dir, executor, resume,
                               progress, run.report if report is None else report, run.tolerance_ms,
                               run.bracket_top_ms, run.name, run_files(run), settings or run.probabilistic)


@owns_output()
def probabilistic_table(scenario: Scenario, grid: Grid, targets: TargetSet, which: str = "all",
                        out_dir: Path | None = None, executor: Executor | None = None, resume: bool = False,
                        progress: bool = False, report: bool = True, tolerance_ms: float = 0.05,
                        bracket_top_ms: float = 80.0, name: str = "cwc", files: list[tuple[str, str]] | None = None,
                        settings: ProbabilisticSettings | None = None) -> ProbabilisticCwcRun:
    """Probabilistic CWCs of ``scenario``'s vehicle (its wind turbulent) at the ``which`` points of ``grid``.

    With an ``out_dir``: cwc.csv, fragility.csv, cwc-deterministic.csv, the curve log, figures and (with
    ``report``) the PDF; without one everything stays in memory.
    """
    t0 = time.perf_counter()
    settings = settings or ProbabilisticSettings()
    points = list(grid.select(which))
    executor = executor or SerialExecutor()
    det_job = CwcJob(scenario.vehicle, scenario.env, scenario.wind.deterministic_twin(), scenario.settings,
                     tolerance_ms, bracket_top_ms)
    det_csv = None if out_dir is None else Path(out_dir) / "cwc-deterministic.csv"
    if out_dir is not None:
        clear_other_kind(Path(out_dir), DETERMINISTIC_ONLY, "probabilistic CWC")
    deterministic, _ = compute_table(det_job, points, targets, det_csv, executor, resume, progress)
    job = job_of(scenario, settings)
    tasks = [FragilityTask(job, p, targets.target(p), d.cwc_ms, str(d.status)) for p, d in zip(points, deterministic)]
    key = fingerprint(job, det_job, targets.rcwc_ms)
    curves, computed = compute_curves(job, tasks, out_dir, key, executor, resume, progress)
    run = ProbabilisticCwcRun(curves, deterministic, settings, None if out_dir is None else Path(out_dir) / "cwc.csv",
                              None if out_dir is None else Path(out_dir) / "fragility.csv", det_csv, {}, None,
                              time.perf_counter() - t0, computed, f"{targets.name} ({targets.provenance.status})",
                              scenario.vehicle.name, scenario.wind.name)
    if out_dir is None:
        return run
    run = dataclasses.replace(run, figures=draw_figures(run, Path(out_dir)))
    if report:
        data = ProbabilisticReportData(name, scenario.vehicle, scenario.wind, det_job.wind, scenario.env,
                                       run.rows(), run.figures, settings, which,
                                       files or [("vehicle file", scenario.vehicle_file),
                                                 ("wind-model file", scenario.wind_file)],
                                       input_provenance(scenario.vehicle, scenario.wind, grid, targets)
                                       + [("wind model", det_job.wind.name, det_job.wind.provenance)],
                                       run.to_json(), executor_name(executor), (targets.name,
                                                                                targets.provenance.status))
        run = dataclasses.replace(run, report=build(probabilistic_report(data), Path(out_dir), "cwc-report"))
    return run


def curve_data(run: ProbabilisticCwcRun) -> list[tuple[str, dict]]:
    """(title, plot data) of the calibration points' curves (all points' when none is a calibration point)."""
    return [(curve_title(p.anc_ms2, p.wind_angle_deg, p.speed_kmh), p.curve.plot_data()) for p in shown_points(run)]


def shown_points(run: ProbabilisticCwcRun) -> list[ProbabilisticPoint]:
    """The points whose curves the figure shows: the calibration points' (all points' when none is one)."""
    return [p for p in (run.calibration() or run.points) if p.curve is not None]


def draw_figures(run: ProbabilisticCwcRun, out_dir: Path) -> dict[str, Path]:
    figs = {"cwc": run.plot(out_dir / "cwc.png")}
    if shown_points(run):
        figs["fragility"] = run.plot_curves(out_dir / "fragility.png")
    return figs
