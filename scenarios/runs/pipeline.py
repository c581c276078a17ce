"""`crosswind calibrate --stage all`: screening → stage 1 → stage 2 → validation → one report.

Every stage writes into its own folder under OUT and continues from results
already there for the same inputs (exact resume; a stage whose complete
results exist is not recomputed).  Results of other inputs are replaced.
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from crosswind.reports.calibration import CalibrationReportData, PipelineFacts, calibration_report, pipeline_report
from crosswind.reports.latex import ReportFiles, build

from ..inputs import CalibrationSpec, read_screening
from ..outputs.outdir import owns_output
from ..outputs.results import ResumeMismatch
from ..outputs.verified import write_json
from .screening import run_screening
from .stage1 import Stage1Run, report_context, run_stage1, stage1_facts
from .stage2 import Stage2Run, run_stage2, stage1_vehicle, variable_values
from .validation import ValidationTable, condition_extremes, validation_table


@dataclass(frozen=True)
class PipelineRun:
    stages: dict[str, dict]  # per stage: wall_s, simulations, main_process_share, skipped
    stage1: Stage1Run
    stage2: Stage2Run
    validation: list[ValidationTable]
    report: ReportFiles | None
    wall_s: float

    @property
    def compliant(self) -> bool:
        return self.stage2.result.compliant and self.stage2.max_violation_ms <= 0.0

    def to_json(self) -> dict:
        s2 = self.stage2.to_json()
        return {"vehicle": s2["vehicle"], "run": s2["run"], "stages": self.stages, "wall_s": round(self.wall_s, 3),
                "simulations": sum(s["simulations"] for s in self.stages.values()),
                "calibration_cwc": s2["calibration_cwc"], "max_violation_ms": s2["max_violation_ms"],
                "compliant": self.compliant, "best_J": s2["best_J"], "stage1_best_J": self.stage1.result.best.J,
                "validation": {t.label: {"csv": str(t.csv), "per_condition": condition_extremes(t)}
                               for t in self.validation},
                "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": self.report.reason if self.report else None,
                "tex": str(self.report.tex) if self.report else None}

    summary = to_json


def _resuming(run, *args, **kwargs):
    """Continue from results of the same inputs; results of other inputs are replaced."""
    try:
        return run(*args, resume=True, **kwargs)
    except ResumeMismatch:
        return run(*args, resume=False, **kwargs)


def _stage_record(wall_s: float, simulations: int, main_s: float, skipped: bool) -> dict:
    return {"wall_s": round(wall_s, 3), "simulations": simulations,
            "main_process_share": round(main_s / max(wall_s, 1e-9), 3), "skipped": skipped}


@owns_output("out")
def run_all(spec: CalibrationSpec, out: Path, executor: Executor, progress: bool = False, report: bool = True,
            budget: int | None = None, batch: int | None = None, seed: int | None = None,
            iterations: int | None = None) -> PipelineRun:
    """The whole calibration; ``budget``, ``batch`` and ``seed`` override stage 1's, ``iterations`` stage 2's."""
    t0 = time.perf_counter()
    out = Path(out)
    scr = _resuming(run_screening, spec, out / "screening", executor, progress=progress)
    stages = {"screening": _stage_record(scr.wall_s, scr.computed, scr.main_s, scr.computed == 0)}
    s1 = _resuming(run_stage1, spec, out / "stage1", executor, scr.files["retained"], budget, batch, seed,
                   progress=progress, report=False)
    stages["stage1"] = _stage_record(s1.wall_s, 0 if s1.skipped else s1.simulations, s1.main_s, s1.skipped)
    s2 = _resuming(run_stage2, spec, out / "stage2", executor, out / "stage1", progress=progress,
                   iterations=iterations)
    stages["stage2"] = _stage_record(s2.wall_s, 0 if s2.skipped else s2.simulations, s2.main_s, s2.skipped)
    t1, cpu1 = time.perf_counter(), time.process_time()
    stage1, _ = stage1_vehicle(spec, out / "stage1")
    vehicles = {"nominal": spec.scenario.vehicle, "stage 1": stage1, "stage 2": s2.vehicle}
    tables = [validation_table(spec, label, v, out / "validation" / label.replace(" ", ""), executor, progress)
              for label, v in vehicles.items()]
    stages["validation"] = _stage_record(time.perf_counter() - t1, sum(t.simulations for t in tables if t.computed),
                                         time.process_time() - cpu1, all(t.computed == 0 for t in tables))
    run = PipelineRun(stages, s1, s2, tables, None, time.perf_counter() - t0)
    if report:
        data = _report_data(spec, run, vehicles, out, scr.files["retained"])
        run = dataclasses.replace(run, report=build(calibration_report(data), out, "calibration-report"))
    write_json(out / "summary.json", run.to_json())
    return run


def _report_data(spec: CalibrationSpec, run: PipelineRun, vehicles: dict, out: Path,
                 screening_file: Path) -> CalibrationReportData:
    facts = PipelineFacts(read_screening(screening_file, spec), stage1_facts(run.stage1), run.stage2.facts(),
                          {t.label: t.points for t in run.validation}, vehicles,
                          variable_values(run.stage2.vehicle, spec), run.stages, run.wall_s,
                          run.stage2.files["vehicle"], run.stage2.files["run"])
    return pipeline_report(report_context(spec), facts, out)
