"""The Python API: every run as a function returning a typed result (``to_json()``, ``rows()``, ``plot()``).

``import crosswind as cw`` maps these names onto the package root (lazily, so that the command line stays
fast).  Every ``crosswind`` subcommand is a thin layer over one of them.  Batches run in this process unless
an ``executor`` is given (anything with ``submit``: ``concurrent.futures``, a Dask client's executor, or
``cw.local_workers(n)``).  Every function checks its arguments first (``crosswind.scenarios.requests``, the
same rules as the command line's) and refuses a bad one with ``cw.InputError`` before any work.

    import crosswind as cw
    table = cw.cwc_table(cw.load_scenario(), points="calibration")
    for row in table.rows():
        print(row["speed_kmh"], row["cwc_ms"], row["rcwc_ms"])
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import Executor
from pathlib import Path

from crosswind.optimise.risk import Threshold
from crosswind.symbolic.arguments import InputError
from crosswind.symbolic.contact_geometry import WheelsetOnTrack
from crosswind.symbolic.parameters import OperatingPoint

from . import requests
from .errors import UsageError
from .execution.executors import LocalExecutor, SerialExecutor
from .inputs import (
    DEFAULT_CALIBRATION,
    DEFAULT_LINE,
    DEFAULT_RAIL,
    DEFAULT_RUN,
    DEFAULT_WHEEL,
    ProbabilisticSettings,
    Scenario,
    is_fmu,
    load_calibration,
    load_grid,
    load_line,
    load_profile,
    load_run,
    load_scenario,
    load_targets,
)
from .outputs.fleet import read_fleet
from .runs import cwc as cwc_run
from .runs import export as export_run
from .runs import probabilistic_cwc as probabilistic_run
from .runs import reference_check as reference_check_run
from .runs import risk as risk_run
from .runs import robust as robust_run
from .runs import screening as screening_run
from .runs.contact import ContactRun, run_contact
from .runs.cwc import CwcRun
from .runs.export import ExportRun
from .runs.gradient import run_gradient
from .runs.pipeline import run_all
from .runs.probabilistic_cwc import DEFAULT_TURBULENT_WIND, ProbabilisticCwcRun
from .runs.risk import RiskRun
from .runs.risk_fragility import FragilitySettings
from .runs.screening import ScreeningRun
from .runs.simulate import SimulationRun
from .runs.simulate import simulate as simulate_run
from .runs.stage1 import run_stage1
from .runs.stage2 import run_stage2

gated = requests.gated

__all__ = ["FragilitySettings", "InputError", "ProbabilisticSettings", "calibrate", "contact", "cwc_table", "export_c", "export_fmu",
           "load_scenario",
           "local_workers", "probabilistic_cwc_table", "reference_check", "risk", "robust_reference_check", "screen",
           "simulate"]

CALIBRATION_OUT = Path("out/calibration")


@gated(requests.WorkersRequest)
def local_workers(workers: int | None = None) -> LocalExecutor:
    """Worker processes on this machine (all cores by default); close it with ``.close()`` or ``with``."""
    return LocalExecutor(workers)


def _scenario(scenario: Scenario | None) -> Scenario:
    return load_scenario() if scenario is None else scenario


@gated(requests.SimulateRequest)
def simulate(scenario: Scenario | None = None, speed_kmh: float = 300.0, wind_angle_deg: float = 90.0,
             anc_ms2: float = 0.0, gust_peak_ms: float = 30.0, cant_mm: float | None = None, model: str = "mbd",
             backend: str = "compiled", out: Path | None = None) -> SimulationRun:
    """One gust at one operating point (``cant_mm`` None: the wind file's default cant in curves)."""
    scenario = _scenario(scenario)
    cant_m = scenario.env.default_cant_m if cant_mm is None else cant_mm / 1000.0
    op = OperatingPoint.from_kmh(speed_kmh, wind_angle_deg, anc_ms2, cant_m)
    return simulate_run(scenario, op, gust_peak_ms, model, backend, out)


@gated(requests.CwcTableRequest)
def cwc_table(scenario: Scenario | None = None, points: str = "all", grid: Path | None = None,
              targets: Path | None = None, out: Path | None = None, executor: Executor | None = None,
              resume: bool = False, report: bool = True, tolerance_ms: float = 0.05,
              bracket_top_ms: float = 80.0, progress: bool = False) -> CwcRun:
    """The CWCs at ``points`` (all, calibration, required) of the grid file against the target file.

    Grid and targets default to the embedded run's; without ``out`` nothing is written.
    """
    run = load_run(DEFAULT_RUN)
    grid_data = load_grid(grid or run.grid)
    target_data = load_targets(targets or run.targets, grid_data)
    scenario = _scenario(scenario)
    if scenario.wind.stochastic:  # a turbulent wind: the probabilistic table with the default settings
        return probabilistic_run.probabilistic_table(scenario, grid_data, target_data, points, out, executor, resume,
                                                     progress, report, tolerance_ms, bracket_top_ms)
    return cwc_run.cwc_table(scenario, grid_data, target_data, points, out, executor, resume, progress,
                             report, tolerance_ms, bracket_top_ms)


@gated(requests.ProbabilisticCwcRequest)
def probabilistic_cwc_table(scenario: Scenario | None = None, points: str = "calibration",
                            settings: ProbabilisticSettings | None = None, grid: Path | None = None,
                            targets: Path | None = None, out: Path | None = None, executor: Executor | None = None,
                            resume: bool = False, report: bool = True, progress: bool = False
                            ) -> ProbabilisticCwcRun:
    """Probabilistic CWCs (fragility curves per point) in a turbulent wind; ``scenario`` defaults to the
    embedded vehicle in the embedded turbulent wind.  Each point's ``curve`` is a FragilityCurve: evaluate it
    at any mean wind, ``plot_data()``, ``to_json()``."""
    run = load_run(DEFAULT_RUN)
    grid_data = load_grid(grid or run.grid)
    scenario = load_scenario(wind_file=DEFAULT_TURBULENT_WIND) if scenario is None else scenario
    if not scenario.wind.stochastic:
        raise ValueError(f"a probabilistic CWC needs a turbulent wind; the scenario's is '{scenario.wind.name}'")
    return probabilistic_run.probabilistic_table(scenario, grid_data, load_targets(targets or run.targets, grid_data),
                                                 points, out, executor, resume, progress, report,
                                                 settings=settings)


@gated(requests.CwcFileRequest)
def cwc_file(run_file: Path | None = None, out: Path | None = None, points: str = "all",
             executor: Executor | None = None, resume: bool = False, report: bool | None = None,
             progress: bool = False, vehicle: Path | None = None, wind: Path | None = None,
             settings: ProbabilisticSettings | None = None, binding: Path | None = None
             ) -> CwcRun | ProbabilisticCwcRun:
    """The CWC table of a run file; ``vehicle`` replaces its vehicle (which then keeps its own coefficients;
    a FILE.fmu is a vehicle FMU, ``binding`` mapping its variables), ``wind`` its wind.  A turbulent wind gives
    the probabilistic table (``settings`` replaces the run file's ``probabilistic:`` block)."""
    run = load_run(run_file or DEFAULT_RUN)
    if vehicle is not None:  # its own coefficient table: the run file's override is for the run file's vehicle
        run = dataclasses.replace(run, vehicle=Path(vehicle).resolve(), coefficients=None)
    if wind is not None:
        run = dataclasses.replace(run, wind=Path(wind).resolve())
    out = run.output_dir if out is None else out
    if load_scenario(run.vehicle, run.wind, run.coefficients, binding).wind.stochastic:
        if is_fmu(run.vehicle):
            raise UsageError(f"a vehicle FMU is assessed in a deterministic gust; {run.wind} is turbulent")
        return probabilistic_run.run_probabilistic(run, out, points, executor, resume, progress, report, settings)
    if settings is not None:
        raise ValueError(f"probabilistic settings apply to a turbulent wind only; {run.wind} is deterministic")
    return cwc_run.run_cwc(run, out, points, executor, resume, progress, report, binding)


@gated(requests.ScreenRequest)
def screen(calibration: Path | None = None, out: Path = CALIBRATION_OUT / "screening",
           executor: Executor | None = None, trajectories: int | None = None, seed: int | None = None,
           model: str = "mbd", resume: bool = False, progress: bool = False, vehicle: Path | None = None
           ) -> ScreeningRun:
    """Morris screening of the calibration file's candidates; ``vehicle`` replaces its baseline."""
    spec = _calibration(calibration, vehicle)
    return screening_run.run_screening(spec, Path(out), executor or _serial(), trajectories, seed, model, progress,
                                       resume)


@gated(requests.CalibrateRequest)
def calibrate(calibration: Path | None = None, method: str = "stages", stage: str = "all",
              out: Path = CALIBRATION_OUT, executor: Executor | None = None, vehicle: Path | None = None,
              **options):
    """The interoperable vehicle: ``method`` 'stages' (``stage`` '1', '2' or 'all') or 'gradient'.

    ``options`` are the run functions' own (budget, batch, seed, iterations, resume, report, progress for the
    stages; variables, screening_file, jacobian, constrain, bound_fleet (a reference-check folder or its
    ``FleetBound`` objects), resume, report for the gradient method).
    """
    spec = _calibration(calibration, vehicle)
    out, executor = Path(out), executor or _serial()
    if method == "gradient":
        if isinstance(options.get("bound_fleet"), (str, Path)):  # a reference-check output folder
            options["bound_fleet"] = tuple(read_fleet(Path(options["bound_fleet"])))
        return run_gradient(spec, out / "gradient", executor, **options)
    if stage == "1":
        screening = options.pop("screening_file", None) or out / "screening" / "retained.yaml"
        return run_stage1(spec, out / "stage1", executor, screening, **options)
    if stage == "2":
        return run_stage2(spec, out / "stage2", executor, out / "stage1", **options)
    return run_all(spec, out, executor, **options)


@gated(requests.RiskRequest)
def risk(line: Path | None = None, vehicle: Path | None = None, compare: Path | None = None,
         wind: Path | None = None, threshold: Threshold | None = None, out: Path = Path("out/risk"),
         executor: Executor | None = None, report: bool = True, progress: bool = False,
         fragility: FragilitySettings | None = None) -> RiskRun:
    """Line-level risk of a vehicle (and a second one to compare) on a line file (default: the example line).

    ``fragility``: also the risk from fragility curves in a turbulent wind (``wind`` then a turbulent file,
    the embedded one by default), beside the gust-factor result."""
    return risk_run.run_risk(line, Path(out), vehicle, compare, wind, threshold, executor, progress, report,
                             fragility=fragility)


@gated(requests.ReferenceCheckRequest)
def reference_check(line: Path | None = None, reference: Path | None = None, variants: int = 20,
                    out: Path = Path("out/reference-check"), executor: Executor | None = None,
                    calibration: Path | None = None, seed: int = reference_check_run.DEFAULT_SEED,
                    resume: bool = False, report: bool = True, progress: bool = False,
                    adversaries: int = reference_check_run.DEFAULT_ADVERSARIES, say=None, fleet: tuple = ()):
    """Line risk of a reference vehicle against ``variants`` compliant variants on a line (issue 16), and
    ``adversaries`` searches for the compliant vehicle it bounds worst (issue 24; 0: none; ``say`` gets one line
    per search); ``fleet``: user vehicle files, each checked for compliance at the required points first (the
    compliant ones join the variants).

    Without ``reference``: the gradient method's whole-table vehicle (``constrain="all"``), computed (or
    resumed) in ``out/gradient`` first.
    """
    out, executor = Path(out), executor or _serial()
    if reference is None:
        spec = _calibration(calibration, None)  # every input read and checked before the calibration's minutes
        load_line(line or DEFAULT_LINE, spec.scenario.wind, spec.scenario.env.default_cant_m)
        whole_table = calibrate(calibration, "gradient", out=out, executor=executor, constrain="all",
                                resume=True, report=report)
        reference = whole_table.files["vehicle"]
    return reference_check_run.run_reference_check(line, out, Path(reference), variants, executor, calibration,
                                                   seed, progress, report, resume, adversaries=adversaries, say=say,
                                                   fleet_files=tuple(Path(f) for f in fleet))


@gated(requests.RobustReferenceCheckRequest)
def robust_reference_check(line: Path | None = None, variants: int = 20, out: Path = Path("out/reference-check"),
                           executor: Executor | None = None, calibration: Path | None = None,
                           seed: int = reference_check_run.DEFAULT_SEED, rounds: int = robust_run.DEFAULT_ROUNDS,
                           adversaries: int = reference_check_run.DEFAULT_ADVERSARIES, resume: bool = False,
                           report: bool = True, progress: bool = False, say=None) -> robust_run.RobustRun:
    """The reference that bounds the weakest compliant train found (issue 24): rounds of the whole-table
    calibration with the fleet's bounds, each checked with adversaries, until no ratio that matters is above 1
    (or ``rounds``, or no vehicle inside the bounds can); ``say`` gets one line per round."""
    return robust_run.run_robust(line, Path(out), variants, executor or _serial(), calibration, seed, rounds,
                                 adversaries, resume, report, progress, say)


@gated(requests.ExportCRequest)
def export_c(scenario: Scenario | None = None, out: Path = Path("out/c-package"),
             command: str = "crosswind (Python API)") -> ExportRun:
    """The vehicle as a standalone C package in the folder ``out``."""
    return export_run.export_c(_scenario(scenario), Path(out), command)


@gated(requests.ExportFmuRequest)
def export_fmu(scenario: Scenario | None = None, out: Path = Path("out/vehicle.fmu"), speed_kmh: float = 300.0,
               wind_angle_deg: float = 90.0, anc_ms2: float = 0.0, cant_mm: float | None = None,
               mean_wind_ms: float = 0.0, kind: str = "model-exchange", inputs: str = "wind",
               command: str = "crosswind (Python API)") -> ExportRun:
    """The vehicle as an FMI 3.0 FMU at ``out``, starting at rest at the given point.

    ``kind``: model-exchange (the importer integrates) or co-simulation (RK4 inside); ``inputs`` (co-simulation):
    wind (speed and angle at the train) or loads (F_y, F_z, M_x, M_y, M_z on the car body).
    """
    scenario = _scenario(scenario)
    cant_m = scenario.env.default_cant_m if cant_mm is None else cant_mm / 1000.0
    op = OperatingPoint.from_kmh(speed_kmh, wind_angle_deg, anc_ms2, cant_m)
    return export_run.export_fmu(scenario, op, mean_wind_ms, Path(out), command, kind, inputs)


@gated(requests.ContactRequest)
def contact(wheel: Path | None = None, rail: Path | None = None, out: Path = Path("out/contact"),
            setup: WheelsetOnTrack | None = None, y_max_mm: float = 10.0, step_mm: float = 0.1,
            report: bool = True) -> ContactRun:
    """Rigid contact geometry of a wheel and rail profile pair (files; default: the embedded S1002 / 60E1) and its
    EN 15302 equivalent conicity: geometry.csv, conicity.csv, figures and a short report in ``out``."""
    wheel_path, rail_path = Path(wheel or DEFAULT_WHEEL), Path(rail or DEFAULT_RAIL)
    profiles = load_profile(wheel_path, "wheel"), load_profile(rail_path, "rail")
    files = (("wheel profile", str(wheel_path)), ("rail profile", str(rail_path)))
    return run_contact(*profiles, setup or WheelsetOnTrack(), Path(out), y_max_mm, step_mm, report, files)


def _calibration(path: Path | None, vehicle: Path | None):
    """The calibration file, its baseline replaced by ``vehicle`` when one is given."""
    if vehicle is None:
        return load_calibration(path or DEFAULT_CALIBRATION)
    return load_calibration(path or DEFAULT_CALIBRATION, vehicle=vehicle)


def _serial() -> SerialExecutor:
    return SerialExecutor()
