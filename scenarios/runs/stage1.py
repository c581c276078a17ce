"""`crosswind calibrate --stage 1`: files in, the stage-1 vehicle, its run file and a report out."""

from __future__ import annotations

import dataclasses
import datetime
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.evaluation import Evaluator
from crosswind.optimise.log import EvaluationLog
from crosswind.optimise.stage1 import Stage1Result, calibrate
from crosswind.reports import figures
from crosswind.reports.calibration import CalibrationContext, Stage1Facts, calibration_report, stage1_report
from crosswind.reports.latex import ReportFiles, build
from crosswind.reports.provenance import vehicle_data
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint, cwc_points
from crosswind.symbolic.parameters import Provenance, Vehicle
from crosswind.symbolic.status import CwcStatus

from ..inputs import CalibrationSpec, read_screening
from ..outputs.outdir import atomic_write_text, owns_output
from ..outputs.progress import progress_bar
from ..outputs.results import check_log, fingerprint
from ..outputs.verified import read_json, write_json
from ..outputs.writer import calibration_record, derived_coefficients, write_run, write_vehicle


@dataclass(frozen=True)
class Stage1Run:
    result: Stage1Result
    files: dict
    cwc: list[CwcPoint]  # the stage-1 vehicle at the calibration points
    report: ReportFiles | None
    wall_s: float
    simulations: int
    key: str = ""
    skipped: bool = False  # complete results for the same inputs were found: nothing was recomputed
    main_s: float = 0.0  # CPU time of the main process over the stage

    def to_json(self) -> dict:
        best = self.result.best
        bo = self.result.bo
        return {"stage": 1, "inputs_key": self.key, "budget": self.result.settings.bo.budget,
                "skipped": self.skipped, "main_process_share": round(self.main_s / max(self.wall_s, 1e-9), 3),
                "evaluations": len(bo.entries), "failed": bo.failed, "best_J": best.J,
                "best_index": best.index, "y": list(best.y), "x": dict(best.x),
                "vehicle": str(self.files["vehicle"]), "run": str(self.files["run"]),
                "log": str(self.files["log"]), "wall_s": round(self.wall_s, 3), "simulations": self.simulations,
                "duplicates_dropped": bo.dropped_duplicates,
                "calibration_cwc": calibration_cwc_rows(self.cwc),
                "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": self.report.reason if self.report else None}

    summary = to_json


def calibration_cwc_rows(points: list[CwcPoint]) -> list[dict]:
    return [{"anc_ms2": p.anc_ms2, "wind_angle_deg": p.wind_angle_deg, "speed_kmh": p.speed_kmh, "mark": p.mark,
             "cwc_ms": p.cwc_ms, "rcwc_ms": p.rcwc_ms, "margin_ms": p.margin_ms, "status": str(p.status)}
            for p in points]


def cwc_at_calibration_points(spec: CalibrationSpec, vehicle: Vehicle, executor: Executor) -> list[CwcPoint]:
    job = CwcJob(vehicle, spec.scenario.env, spec.scenario.wind, spec.scenario.settings, spec.run.tolerance_ms,
                 spec.run.bracket_top_ms)
    points = [rp.point for rp in spec.calibration_points]
    found = {p.key: p for p in cwc_points(job, points, spec.targets, executor)}
    return [found[p.key] for p in points]


def calibrated_provenance(spec: CalibrationSpec, stage: str, detail: str) -> tuple[Provenance, Provenance]:
    """The calibrated vehicle inherits the baseline's data and the targets' status: illustrative."""
    base = spec.scenario.vehicle
    prov = Provenance(
        f"crosswind {stage} calibration ({spec.file.name}, {detail}, {datetime.date.today().isoformat()}) of "
        f"'{base.name}' against target set '{spec.targets.name}' ({spec.targets.provenance.status}): inherits the "
        f"baseline's data and the targets' provenance.", "illustrative")
    coef = derived_coefficients(base, f"the {stage} factors")
    return prov, coef


def write_calibrated(spec: CalibrationSpec, vehicle: Vehicle, out_dir: Path, stage: str, detail: str,
                     record: dict, run_header: str = "") -> dict[str, Path]:
    """The calibrated vehicle (complete YAML, factors recorded) and a run file for `crosswind cwc`
    (``run_header``: comment lines put on top of it)."""
    prov, coef = calibrated_provenance(spec, stage, detail)
    vehicle_path = write_vehicle(out_dir / f"{vehicle.name}.yaml", vehicle, prov, coef,
                                 f"Interoperable reference vehicle, {stage}.\nWritten by crosswind calibrate; "
                                 "accepted by simulate and cwc as it is.", record)
    run_path = write_run(out_dir / f"cwc-{vehicle.name}.yaml", f"cwc-{vehicle.name}", vehicle_path, spec.run.wind,
                         spec.run.grid, spec.run.targets, str(out_dir / "cwc"), spec.run.tolerance_ms,
                         spec.run.bracket_top_ms)
    if run_header:
        text = run_path.read_text(encoding="utf-8")
        atomic_write_text(run_path, "".join(f"# {line}\n" for line in run_header.splitlines()) + text)
    return {"vehicle": vehicle_path, "run": run_path}


def read_summary(out_dir: Path) -> dict | None:
    """A stage's verified summary.json, or None when it is missing or fails its checksum (then the stage runs;
    a damaged file is set aside first)."""
    return read_json(Path(out_dir) / "summary.json")


def points_of(rows: list[dict]) -> list[CwcPoint]:
    return [CwcPoint(r["anc_ms2"], r["wind_angle_deg"], r["speed_kmh"], r.get("mark", "C"), r["cwc_ms"], r["rcwc_ms"],
                     r["margin_ms"], 0, 0, CwcStatus(r["status"])) for r in rows]


@owns_output()
def run_stage1(spec: CalibrationSpec, out_dir: Path, executor: Executor, screening_file: Path,
               budget: int | None = None, batch: int | None = None, seed: int | None = None, resume: bool = False,
               progress: bool = False, report: bool = True) -> Stage1Run:
    t0, cpu0 = time.perf_counter(), time.process_time()
    screening = read_screening(screening_file, spec)
    space = spec.space.with_active(screening.retained)
    bo = spec.stage1.bo
    bo = dataclasses.replace(bo, budget=budget or bo.budget, batch=batch or bo.batch,
                             seed=bo.seed if seed is None else seed)
    settings = dataclasses.replace(spec.stage1, bo=bo)
    evaluator = Evaluator(space, spec.scenario.env, spec.scenario.wind, spec.calibration_points, executor,
                          spec.scenario.settings)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # the schedule does not depend on the budget: resuming with a larger one continues the run
    key_settings = dataclasses.replace(settings, bo=dataclasses.replace(bo, budget=0))
    key = fingerprint(space, evaluator.points, evaluator.settings, key_settings,
                      names=("design space", "calibration points", "simulation settings", "stage-1 settings"))
    log = EvaluationLog(out_dir / "evaluations.jsonl", key)
    check_log(log, resume)
    before = read_summary(out_dir) if resume else None
    complete = before is not None and before.get("inputs_key") == key and before.get("budget") == bo.budget
    with progress_bar(bo.budget, progress and not complete, "stage 1", "eval") as bar:
        result = calibrate(space, evaluator, settings, log, resume, lambda n, total: bar.update(n - bar.n))
    if complete and len(result.bo.entries) >= bo.budget:  # nothing new: the files written then stand
        files = {k: Path(before[k]) for k in ("log", "vehicle", "run")} | {"convergence": out_dir / "convergence.png"}
        return Stage1Run(result, files, points_of(before["calibration_cwc"]), None, before["wall_s"],
                         before["simulations"], key, skipped=True,
                         main_s=before.get("main_process_share", 0.0) * before["wall_s"])
    files = {"log": log.path}
    files["convergence"] = figures.convergence([e.J for e in result.bo.entries], out_dir / "convergence.png",
                                               bo.n_initial(space.dim), "Stage 1: Bayesian optimisation")
    vehicle = dataclasses.replace(result.best_vehicle(), name=f"{spec.name}-stage1")
    files |= write_calibrated(spec, vehicle, out_dir, "stage 1", f"seed {bo.seed}, {len(result.bo.entries)} "
                              "evaluations", calibration_record(vehicle, {"stage1": result.best_values}))
    cwc = cwc_at_calibration_points(spec, vehicle, executor)
    run = Stage1Run(result, files, cwc, None, time.perf_counter() - t0,
                    evaluator.simulations + sum(p.simulations for p in cwc), key,
                    main_s=time.process_time() - cpu0)
    write_json(out_dir / "summary.json", run.to_json())
    if report:
        data = stage1_report(report_context(spec), screening, stage1_facts(run))
        run = dataclasses.replace(run, report=build(calibration_report(data), out_dir, "calibration-report"))
        write_json(out_dir / "summary.json", run.to_json())
    return run


def stage1_facts(run: Stage1Run) -> Stage1Facts:
    """What the report shows of a finished stage 1."""
    res, bo = run.result, run.result.settings.bo
    return Stage1Facts(res.best, len(res.bo.entries), res.bo.failed, res.bo.dropped_duplicates,
                       res.space.frequency_hz(res.best_unit), tuple(res.space.active), run.cwc, run.files["convergence"],
                       bo.budget, bo.batch, bo.n_initial(res.space.dim), bo.acquisition, res.settings.lam,
                       res.settings.theta, bo.seed, run.wall_s, run.simulations)


def report_context(spec: CalibrationSpec, points=None) -> CalibrationContext:
    """The calibration's inputs as the reports name them; ``points``: the response points shown (default: the
    calibration points)."""
    v = spec.scenario.vehicle
    data = vehicle_data(v) + [
            ("wind model", spec.scenario.wind.name, spec.scenario.wind.provenance),
            ("target set", spec.targets.name, spec.targets.provenance), ("calibration", spec.name, spec.provenance)]
    return CalibrationContext(spec.name, v.name, spec.targets.name, data,
                              tuple(spec.calibration_points if points is None else points),
                              tuple(spec.space.variables))
