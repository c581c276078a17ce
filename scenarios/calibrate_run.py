"""`crosswind screen` and `crosswind calibrate --stage 1`: files in, files and a report out."""

from __future__ import annotations

import csv
import dataclasses
import datetime
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from crosswind.optimise import screening as morris_mod
from crosswind.optimise.evaluation import Evaluator, ResponsePoint
from crosswind.optimise.stage1 import Stage1Result, calibrate
from crosswind.reports import figures
from crosswind.reports.latex import Report, ReportFiles, Table, build, tex
from crosswind.symbolic.cwc_table import CwcJob, cwc_points
from crosswind.symbolic.grid import TargetSet
from crosswind.symbolic.parameters import Provenance
from crosswind.symbolic.simulate import SimulationSettings

from .calibration import CalibrationSpec
from .cwc_run import git_revision, provenance_rows, versions
from .errors import ScenarioError
from .results import check_resume, fingerprint
from .writer import write_run, write_vehicle


def _settings(spec: CalibrationSpec) -> SimulationSettings:
    return SimulationSettings(wind_points=spec.scenario.wind_points)


# ---------------------------------------------------------------- screening
@dataclass(frozen=True)
class ScreeningRun:
    result: morris_mod.ScreeningResult
    retained: list
    files: dict
    wall_s: float
    simulations: int
    no_equilibrium: int

    def summary(self) -> dict:
        return {"ranking": self.result.ranking(), "retained": self.retained,
                "fixed": [n for n in self.result.names if n not in self.retained],
                "trajectories": self.result.trajectories, "seed": self.result.seed,
                "simulations": self.simulations, "no_equilibrium": self.no_equilibrium,
                "wall_s": round(self.wall_s, 3), "files": {k: str(v) for k, v in self.files.items()}}


def run_screening(spec: CalibrationSpec, out_dir: Path, executor, trajectories: int | None = None,
                  seed: int | None = None, model: str = "mbd", progress: bool = False) -> ScreeningRun:
    t0 = time.perf_counter()
    sc = spec.screening
    trajectories = trajectories or sc.trajectories
    seed = sc.seed if seed is None else seed
    space = spec.space  # all candidates active
    evaluator = Evaluator(space, spec.scenario.env, spec.scenario.wind,
                          [ResponsePoint(sc.point, spec.screening_target_ms)], executor, _settings(spec), model)

    def evaluate(points):
        evs = evaluator.evaluate(list(points))
        return np.array([e.y[0] for e in evs]), [e.statuses[0] for e in evs]

    result = morris_mod.morris(space, evaluate, trajectories, sc.levels, seed)
    retained = result.retained(sc.fix_smallest, sc.force_fix)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = result.rows()
    csv_path = out_dir / "morris.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["rank", "name", "mu_star", "mu", "sigma", "mu_star_conf", "retained"])
        w.writeheader()
        for r in rows:
            w.writerow({**{k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()},
                        "retained": r["name"] in retained})
    retained_path = out_dir / "retained.yaml"
    retained_path.write_text(yaml.safe_dump({
        "calibration": str(spec.file), "retained": retained,
        "fixed": [n for n in result.names if n not in retained],
        "ranking": result.ranking(), "trajectories": trajectories, "levels": sc.levels, "seed": seed,
        "model": model, "simulations": evaluator.simulations,
        "no_equilibrium": sum(s == "no-equilibrium" for s in result.statuses),
        "date": datetime.datetime.now().isoformat(timespec="seconds")}, sort_keys=False))
    table_path = out_dir / "morris-table.tex"
    table_path.write_text(screening_table_tex(rows, retained))
    bars = figures.mu_star_bars(rows, retained, out_dir / "mu_star.png",
                                f"Morris screening, r = {trajectories}, {sc.point.speed_kmh:g} km/h, "
                                f"β_w {sc.point.wind_angle_deg:g}°")
    n_noeq = sum(s == "no-equilibrium" for s in result.statuses)
    return ScreeningRun(result, retained, {"csv": csv_path, "retained": retained_path, "table": table_path,
                                           "figure": bars}, time.perf_counter() - t0, evaluator.simulations, n_noeq)


def screening_table_tex(rows: list[dict], retained: list[str]) -> str:
    """Table 3 layout of the reference paper: rank, variable, μ*, μ, σ; retained rows shaded."""
    lines = [r"\begin{tabular}{rlrrr}", r"\toprule", r"rank & variable & $\mu^*$ & $\mu$ & $\sigma$ \\", r"\midrule"]
    for r in rows:
        shade = r"\rowcolor{blue!10}" if r["name"] in retained else ""
        lines.append(f"{shade}{r['rank']} & {tex(r['name'])} & {r['mu_star']:.3g} & {r['mu']:.3g} & "
                     f"{r['sigma']:.3g} \\\\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def read_retained(path: Path, spec: CalibrationSpec) -> list[str]:
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(path, "", "the screening result (run 'crosswind screen' first)", "no such file")
    data = yaml.safe_load(path.read_text()) or {}
    names = data.get("retained")
    known = [v.name for v in spec.space.variables]
    if not isinstance(names, list) or not names or any(n not in known for n in names):
        raise ScenarioError(path, "retained", f"a list of design variables ({', '.join(known)})", names)
    return names


# ---------------------------------------------------------------- stage 1
@dataclass(frozen=True)
class Stage1Run:
    result: Stage1Result
    files: dict
    cwc: list  # CwcPoint of the stage-1 vehicle at the calibration points
    report: ReportFiles | None
    wall_s: float
    simulations: int

    def summary(self) -> dict:
        best = self.result.best
        bo = self.result.bo
        return {"evaluations": len(bo.entries), "failed": bo.failed, "best_J": best["J"],
                "best_index": best["index"], "y": best["y"], "x": best["x"],
                "vehicle": str(self.files["vehicle"]), "run": str(self.files["run"]),
                "log": str(self.files["log"]), "wall_s": round(self.wall_s, 3), "simulations": self.simulations,
                "duplicates_dropped": bo.dropped_duplicates,
                "cwc_calibration_points": [{"anc": p.anc, "wind_angle_deg": p.wind_angle_deg,
                                            "speed_kmh": p.speed_kmh, "cwc_ms": p.cwc_ms, "rcwc_ms": p.rcwc_ms,
                                            "margin_ms": p.margin_ms, "status": p.status} for p in self.cwc],
                "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": self.report.reason if self.report else None}


def run_stage1(spec: CalibrationSpec, out_dir: Path, executor, retained_file: Path, budget: int | None = None,
               batch: int | None = None, seed: int | None = None, resume: bool = False, progress: bool = False,
               report: bool = True) -> Stage1Run:
    t0 = time.perf_counter()
    retained = read_retained(retained_file, spec)
    space = spec.space.with_active(retained)
    bo = spec.stage1.bo
    bo = dataclasses.replace(bo, budget=budget or bo.budget, batch=batch or bo.batch,
                             seed=bo.seed if seed is None else seed)
    settings = dataclasses.replace(spec.stage1, bo=bo)
    evaluator = Evaluator(space, spec.scenario.env, spec.scenario.wind, spec.calibration_points, executor,
                          _settings(spec))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    log_path = out_dir / "evaluations.jsonl"
    # the schedule does not depend on the budget: resuming with a larger one continues the run
    key_settings = dataclasses.replace(settings, bo=dataclasses.replace(bo, budget=0))
    check_resume(log_path, fingerprint(space, evaluator.points, evaluator.settings, key_settings), resume)
    bar = _bar(bo.budget, progress)
    try:
        result = calibrate(space, evaluator, settings, log_path, resume,
                           (lambda n, total: bar.update(n - bar.n)) if bar else None)
    finally:
        if bar:
            bar.close()
    files = {"log": log_path}
    files["convergence"] = figures.convergence([e["J"] for e in result.bo.entries], out_dir / "convergence.png",
                                               bo.n_initial(space.dim), "Stage 1: Bayesian optimisation")
    vehicle = dataclasses.replace(result.best_vehicle(), name=f"{spec.name}-stage1")
    base = spec.scenario.vehicle
    prov = Provenance(
        f"crosswind stage-1 calibration ({spec.file.name}, seed {bo.seed}, {len(result.bo.entries)} evaluations, "
        f"{datetime.date.today().isoformat()}) of '{base.name}' against target set '{spec.targets_name}' "
        f"({spec.targets_provenance.status if spec.targets_provenance else 'unknown'}): inherits the baseline's "
        f"data and the targets' provenance.", "illustrative")
    coef_prov = Provenance(f"'{base.aerodynamics.name}' scaled by the stage-1 factors; "
                           f"{base.aerodynamics.provenance.source}", base.aerodynamics.provenance.status)
    files["vehicle"] = write_vehicle(out_dir / f"{vehicle.name}.yaml", vehicle, prov, coef_prov,
                                     "Interoperable reference vehicle, stage 1 (Bayesian optimisation).\n"
                                     "Written by crosswind calibrate --stage 1; accepted by simulate and cwc.")
    files["run"] = write_run(out_dir / f"cwc-{vehicle.name}.yaml", f"cwc-{vehicle.name}", files["vehicle"],
                             spec.run.wind, spec.run.grid, spec.run.targets, str(out_dir / "cwc"),
                             spec.run.tolerance_ms, spec.run.bracket_top_ms)
    cwc = _cwc_at_calibration_points(spec, vehicle, executor)
    sims = evaluator.simulations + sum(p.simulations for p in cwc)
    wall = time.perf_counter() - t0
    run = Stage1Run(result, files, cwc, None, wall, sims)
    (out_dir / "summary.json").write_text(json.dumps(run.summary(), indent=2))
    if report:
        run = dataclasses.replace(run, report=build(_report(spec, run), out_dir, "calibration-report"))
        (out_dir / "summary.json").write_text(json.dumps(run.summary(), indent=2))
    return run


def _bar(total: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="eval", desc="stage 1", file=sys.stderr, dynamic_ncols=True)


def _cwc_at_calibration_points(spec: CalibrationSpec, vehicle, executor) -> list:
    job = CwcJob(vehicle, spec.scenario.env, spec.scenario.wind, _settings(spec), spec.run.tolerance_ms,
                 spec.run.bracket_top_ms)
    targets = TargetSet(spec.targets_name, {rp.point.key: rp.gust_ms for rp in spec.calibration_points},
                        spec.targets_provenance)
    points = [rp.point for rp in spec.calibration_points]
    found = {p.key: p for p in cwc_points(job, points, targets, executor)}
    return [found[p.key] for p in points]


def _report(spec: CalibrationSpec, run: Stage1Run) -> Report:
    res = run.result
    space = spec.space
    best = res.best_values
    retained_dir = Path(run.files["log"]).parent.parent / "screening"
    v = spec.scenario.vehicle
    prov_rows, warnings = provenance_rows([
        ("vehicle", v.name, v.provenance), ("coefficients", v.aerodynamics.name, v.aerodynamics.provenance),
        ("wind model", spec.scenario.wind.name, spec.scenario.wind.provenance),
        ("target set", spec.targets_name, spec.targets_provenance), ("calibration", spec.name, spec.provenance)])
    warnings.append("the calibrated vehicle itself is marked illustrative: it is fitted to illustrative targets.")
    params = Table("Nominal and stage-1 parameters (moved: retained by the screening; the others stay at nominal)",
                   ["variable", "lower", "nominal", "upper", "stage 1", "change", "bound rule", "moved"],
                   [[d.name, f"{d.lower:.6g}", f"{d.nominal:.6g}", f"{d.upper:.6g}", f"{best[d.name]:.6g}",
                     f"{(best[d.name] / d.nominal - 1) * 100:+.1f} %", d.rule,
                     "yes" if d.name in res.space.active else "no"] for d in space.variables], "lrrrrrll")
    y_rows = [[f"{rp.point.anc_ms2:g}", f"{rp.point.wind_angle_deg:g}", f"{rp.point.speed_kmh:g}", rp.point.mark,
               f"{rp.gust_ms:.1f}", "--" if y is None else f"{y:.4f}", st]
              for rp, y, st in zip(spec.calibration_points, res.best["y"], res.best["statuses"])]
    cwc_rows = [[f"{p.anc:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark,
                 "--" if p.cwc_ms is None else f"{p.cwc_ms:.2f}", f"{p.rcwc_ms:.2f}",
                 "--" if p.margin_ms is None else f"{p.margin_ms:+.2f}", p.status] for p in run.cwc]
    sections = []
    screening_csv = retained_dir / "morris.csv"
    if screening_csv.exists():
        with screening_csv.open(newline="") as fh:
            rows = list(csv.DictReader(fh))
        info = yaml.safe_load((retained_dir / "retained.yaml").read_text()) or {}
        blocks = [f"Morris one-at-a-time screening with r = {info.get('trajectories')} trajectories "
                  f"({info.get('simulations')} simulations, {info.get('no_equilibrium', 0)} of them without "
                  f"equilibrium under the mean wind, valued 1.0), seed {info.get('seed')}, on "
                  f"{spec.screening.point.speed_kmh:g} km/h, β_w {spec.screening.point.wind_angle_deg:g}°, "
                  f"a_nc {spec.screening.point.anc_ms2:g} at its target gust {spec.screening_target_ms:g} m/s.",
                  Table("Morris screening, ranked by μ* (Table 3 layout)", ["rank", "variable", "μ*", "μ", "σ",
                                                                           "retained"],
                        [[r["rank"], r["name"], r["mu_star"], r["mu"], r["sigma"],
                          "yes" if r["retained"] == "True" else "no"] for r in rows],
                        "rlrrrl")]
        if (retained_dir / "mu_star.png").exists():
            blocks.append((retained_dir / "mu_star.png", "Morris μ* per candidate variable."))
        sections.append(("Screening", blocks))
    bo = res.settings.bo
    info = versions() | {"git revision": git_revision(), "wall time": f"{run.wall_s:.1f} s",
                         "simulations": str(run.simulations), "seed": str(bo.seed),
                         "evaluations": f"{len(res.bo.entries)} ({res.bo.failed} failed, "
                                        f"{res.bo.dropped_duplicates} duplicates dropped before GP fits)",
                         "settings": f"budget {bo.budget}, batch {bo.batch}, initial {bo.n_initial(res.space.dim)}, "
                                     f"acquisition {bo.acquisition}, GP on log J, λ {res.settings.lam:g}, "
                                     f"θ {res.settings.theta:g}"}
    sections += [
        ("Stage 1: Bayesian optimisation", [
            f"Best objective J = {res.best['J']:.4g} at evaluation {res.best['index'] + 1} of "
            f"{len(res.bo.entries)}; car-body frequency {res.space.frequency_hz(res.best_unit):.3f} Hz.",
            (run.files["convergence"], "Objective of each evaluation and the best so far."),
            Table("Responses y_k = max ΔQ/Q0 at the calibration points, driven by their target gusts",
                  ["a_nc", "β_w", "speed", "mark", "target gust [m/s]", "y_k", "status"], y_rows, "rrrlrrl"),
            Table("CWC of the stage-1 vehicle at the calibration points (goal: within [RCWC - 1, RCWC])",
                  ["a_nc", "β_w", "speed", "mark", "CWC", "RCWC", "CWC - RCWC", "status"], cwc_rows, "rrrlrrrl"),
            params]),
        ("Data provenance", [Table("Data", ["kind", "name", "status", "source"], prov_rows,
                                   "p{1.8cm}p{3.6cm}p{2.8cm}p{7.4cm}")]),
        ("Run information", [Table("Run", ["item", "value"], [[k, val] for k, val in info.items()], "lp{13cm}")]),
    ]
    return Report(f"Interoperable vehicle calibration: {spec.name}",
                  f"stage 1 on '{v.name}' against '{spec.targets_name}'", warnings, sections)
