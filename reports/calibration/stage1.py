"""The stage-1 section (Bayesian optimisation) and the stage-1 report, from the BO log's records."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.results import BOEntry
from crosswind.symbolic.cwc_table import CwcPoint

from .context import CalibrationContext, CalibrationReportData, report_data
from .screening import ScreeningSummary, screening_section
from .tables import calibration_cwc_table, response_rows, responses_table, variable_rows, variables_table


@dataclass(frozen=True)
class Stage1Facts:
    """A finished stage 1: its best evaluation, counts, settings, and the stage-1 vehicle's CWCs."""

    best: BOEntry
    evaluations: int
    failed: int
    duplicates_dropped: int
    frequency_hz: float  # car-body vertical frequency at the best point
    active: tuple[str, ...]  # the variables stage 1 moved
    cwc: list[CwcPoint]  # root-searched at the calibration points
    convergence: Path
    budget: int
    batch: int
    initial: int
    acquisition: str
    lam: float
    theta: float
    seed: int
    wall_s: float = 0.0
    simulations: int = 0


def _settings(s: Stage1Facts) -> str:
    return (f"budget {s.budget}, batch {s.batch}, initial {s.initial}, acquisition {s.acquisition}, GP on log J, "
            f"λ {s.lam:g}, θ {s.theta:g}")


def stage1_section(ctx: CalibrationContext, s: Stage1Facts) -> tuple[str, list]:
    settings = _settings(s)
    return ("Stage 1: Bayesian optimisation", [
        f"Best objective J = {s.best.J:.4g} at evaluation {s.best.index + 1} of {s.evaluations}; car-body "
        f"frequency {s.frequency_hz:.3f} Hz. Settings: {settings}.",
        (s.convergence, "Objective of each evaluation and the best so far."),
        responses_table(response_rows(ctx.points, [s.best.y], s.best.statuses)),
        calibration_cwc_table(s.cwc, "stage-1"),
        variables_table(variable_rows(ctx.variables, s.best.x, set(s.active)), "Nominal and stage-1 parameters "
                        "(moved: retained by the screening; the others stay at nominal)", "stage 1")])


def stage1_report(ctx: CalibrationContext, screening: ScreeningSummary, s: Stage1Facts) -> CalibrationReportData:
    """`calibrate --stage 1`: the screening it started from and stage 1."""
    settings = _settings(s)
    return report_data(
        ctx, [screening_section(screening), stage1_section(ctx, s)],
        {"wall time": f"{s.wall_s:.1f} s", "simulations": str(s.simulations), "seed": str(s.seed),
         "evaluations": f"{s.evaluations} ({s.failed} failed, {s.duplicates_dropped} duplicates dropped before GP "
                        "fits)", "settings": settings},
        f"stage 1 on '{ctx.baseline}' against '{ctx.targets}'")
