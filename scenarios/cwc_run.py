"""`crosswind cwc`: the CWC table of a vehicle against a target set, with figures and a report."""

from __future__ import annotations

import dataclasses
import datetime
import platform
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.reports import figures
from crosswind.reports.latex import Report, ReportFiles, Table, build
from crosswind.symbolic.cwc_table import CwcJob, CwcPoint, cwc_points
from crosswind.symbolic.parameters import flatten
from crosswind.symbolic.simulate import SimulationSettings
from crosswind.symbolic.variables import unit_of

from .api import Scenario, load_scenario
from .loader import load_grid, load_targets
from .results import ResultsWriter, check_resume, fingerprint, read_results
from .runfile import RunSpec


@dataclass(frozen=True)
class CwcRun:
    points: list  # CwcPoint, grid order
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


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, disable=not enabled, unit="point", file=sys.stderr, desc="CWC points",
                dynamic_ncols=True)


def run_cwc(run: RunSpec, out_dir: Path, which: str = "all", executor=None, resume: bool = False,
            progress: bool = False, report: bool | None = None) -> CwcRun:
    from .executors import SerialExecutor

    t0 = time.perf_counter()
    scenario = load_scenario(run.vehicle, run.wind, run.coefficients)
    grid = load_grid(run.grid)
    targets = load_targets(run.targets, grid)
    points = list(grid.select(which))
    out_dir = Path(out_dir)
    csv_path = out_dir / "cwc.csv"
    job = CwcJob(scenario.vehicle, scenario.env, scenario.wind, SimulationSettings(wind_points=scenario.wind_points),
                 run.tolerance_ms, run.bracket_top_ms)
    check_resume(csv_path, fingerprint(job, targets.gust_ms), resume)
    known = read_results(csv_path) if resume else {}
    known = {k: v for k, v in known.items() if k in {p.key for p in points}}
    writer = ResultsWriter(csv_path, known)
    executor = executor or SerialExecutor()
    computed = 0
    with _progress(len(points) - len(known), progress) as bar:
        for result in cwc_points(job, points, targets, executor, known):
            writer.add(result)
            computed += 1
            bar.update(1)
    ordered = writer.finish([p.key for p in points])
    wall = time.perf_counter() - t0
    figs = _figures(scenario, ordered, out_dir)
    result = CwcRun(ordered, csv_path, figs, None, wall, sum(p.simulations for p in ordered), computed,
                    f"{targets.name} ({targets.provenance.status})")
    if run.report if report is None else report:
        result = dataclasses.replace(result, report=build(
            _report(run, scenario, grid, targets, result, which, executor), out_dir, "cwc-report"))
    return result


def rows_of(points: list[CwcPoint]) -> list[dict]:
    return [dataclasses.asdict(p) for p in points]


def _figures(scenario: Scenario, points: list[CwcPoint], out_dir: Path) -> dict:
    beta = np.linspace(0.0, 90.0, 181)
    sim = scenario.simulator()
    curves = sim.coefficient_curves(beta)
    aero = scenario.vehicle.aerodynamics
    table = {"beta_deg": aero.beta_deg} | {c: np.asarray(aero.curves[c]) * scenario.vehicle.aero_scale.get(c, 1.0)
                                           for c in aero.curves}
    return {
        "cwc": figures.cwc_panels({scenario.vehicle.name: rows_of(points)}, out_dir / "cwc.png"),
        "coefficients": figures.coefficient_curves(
            beta, {f"{aero.name} (model spline)": curves}, out_dir / "coefficients.png", table,
            f"Aerodynamic coefficients ({aero.provenance.status})"),
    }


# ---------------------------------------------------------------- report
def git_revision() -> str:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=here, capture_output=True, text=True, timeout=10)
        if out.returncode == 0:
            return out.stdout.strip() + ("+local changes" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown (not a git checkout)"


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in ("crosswind", "casadi", "numpy", "scipy", "matplotlib"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance_rows(items: list[tuple[str, str, object]]) -> tuple[list[list], list[str]]:
    """Rows (kind, name, status, source) and the warning lines for non-published data."""
    rows, warnings = [], []
    for kind, name, prov in items:
        rows.append([kind, name, prov.summary(), prov.source])
        for status in prov.statuses():
            if status != "published":
                fields = sorted(k for k, v in prov.field_status.items() if v == status)
                what = f"fields {', '.join(fields)}" if fields and status != prov.status else "all values"
                warnings.append(f"{kind} '{name}': {what} {status}.")
    return rows, warnings


def vehicle_table(vehicle) -> Table:
    prov = vehicle.provenance
    rows = []
    for group in ("car_body", "bogie", "wheelset", "primary", "secondary", "bump_stop", "contact"):
        for path, value in flatten(getattr(vehicle, group), f"{group}.").items():
            status = prov.field_status.get(path) or prov.field_status.get(path.split(".")[0]) or prov.status
            shown = ", ".join(f"{v:g}" for v in value) if isinstance(value, tuple) else f"{value:g}"
            rows.append([path, shown, unit_of(path), status])
    for c, f in vehicle.aero_scale.items():
        rows.append([f"aero_scale.{c}", f"{f:g}", "1", prov.status])
    return Table(f"Parameters of vehicle '{vehicle.name}'", ["parameter", "value", "unit", "status"], rows, "llll")


def _fmt(v, digits=2):
    return "--" if v is None else f"{v:.{digits}f}"


def _report(run: RunSpec, scenario: Scenario, grid, targets, result: CwcRun, which: str, executor) -> Report:
    v = scenario.vehicle
    prov_rows, warnings = provenance_rows([
        ("vehicle", v.name, v.provenance), ("coefficients", v.aerodynamics.name, v.aerodynamics.provenance),
        ("wind model", scenario.wind.name, scenario.wind.provenance), ("grid", grid.name, grid.provenance),
        ("target set", targets.name, targets.provenance)])
    required = [p for p in result.points if p.mark.endswith("*")]
    compliance = Table(
        "Compliance at the points the standard requires (pass: CWC >= RCWC)",
        ["a_nc [m/s²]", "β_w [deg]", "speed [km/h]", "mark", "CWC [m/s]", "RCWC [m/s]", "margin [m/s]", "result"],
        [[f"{p.anc:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, _fmt(p.cwc_ms), _fmt(p.rcwc_ms),
          _fmt(p.margin_ms), "pass" if p.margin_ms is not None and p.margin_ms >= 0 else
          ("fail" if p.status == "ok" else p.status)] for p in required],
        "rrrlrrrl", [not (p.margin_ms is not None and p.margin_ms >= 0) for p in required])
    all_points = Table(
        "All computed points", ["a_nc", "β_w", "speed", "mark", "CWC", "RCWC", "margin", "sims", "bogie", "status"],
        [[f"{p.anc:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, _fmt(p.cwc_ms), _fmt(p.rcwc_ms),
          _fmt(p.margin_ms), p.simulations, {1: "front", 2: "rear"}.get(p.bogie, "--"), p.status]
         for p in result.points], "rrrlrrrrll")
    env = scenario.env
    scenario_rows = [
        ["run file", str(run.file)], ["vehicle file", str(run.vehicle)], ["wind-model file", str(run.wind)],
        ["grid file", str(run.grid)], ["target-set file", str(run.targets)], ["points", which],
        ["unloading limit", f"{env.unloading_limit:g}"],
        ["filter", "none" if env.filter_hz is None else f"{env.filter_hz:g} Hz Butterworth, order {env.filter_order}, zero phase"],
        ["gust", f"peak factor {scenario.wind.peak_factor:g}, I_u {scenario.wind.turbulence_intensity:g}, "
                 f"C {scenario.wind.decay_constant:g}, n {scenario.wind.frequency_hz:g} Hz"],
        ["root search", f"tolerance {run.tolerance_ms:g} m/s on the gust peak, bracket top {run.bracket_top_ms:g} m/s"],
        ["cant in curves", f"{env.default_cant_m * 1000:g} mm"]]
    n = max(len(result.points), 1)
    info = versions()
    run_rows = [[k, val] for k, val in info.items()] + [
        ["git revision", git_revision()], ["date", datetime.datetime.now().isoformat(timespec="seconds")],
        ["executor", getattr(executor, "name", type(executor).__name__)],
        ["wall time", f"{result.wall_s:.1f} s ({result.computed} points computed now, "
                      f"{len(result.points) - result.computed} resumed)"],
        ["simulations", f"{result.simulations} ({result.simulations / n:.2f} per point, max "
                        f"{max((p.simulations for p in result.points), default=0)})"],
        ["random seeds", "none: the CWC search is deterministic"],
        ["model", f"23-DOF multibody, RK4 at {SimulationSettings().dt_s * 1e3:g} ms, generated C"]]
    ok = [p for p in required if p.margin_ms is not None]
    verdict = (f"{sum(p.margin_ms >= 0 for p in ok)} of {len(required)} required points pass "
               f"(CWC at or above the RCWC); {result.failed} of {len(result.points)} points without a CWC.")
    return Report(
        title=f"Characteristic wind curves: {v.name}",
        subtitle=f"run '{run.name}' against target set '{targets.name}' ({targets.provenance.status})",
        warnings=warnings,
        sections=[
            ("Summary", [verdict, compliance]),
            ("Characteristic wind curves", [(result.figures["cwc"], "CWC of the vehicle against the target RCWC "
                                             "per condition; squares: calibration points, circles: validation "
                                             "points, grey: speeds required by the standard.")]),
            ("Scenario and data provenance", [Table("Scenario", ["item", "value"], scenario_rows, "lp{13cm}"),
                                              Table("Data provenance", ["kind", "name", "status", "source"],
                                                    prov_rows, "p{1.8cm}p{3.6cm}p{2.8cm}p{7.4cm}")]),
            ("Vehicle", [vehicle_table(v), (result.figures["coefficients"], "Aerodynamic coefficients as the "
                                            "model uses them (C1 spline through the table points).")]),
            ("All points", [all_points]),
            ("Run information", [Table("Run", ["item", "value"], run_rows, "lp{12cm}")]),
        ])
