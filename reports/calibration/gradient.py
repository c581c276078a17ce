"""The gradient calibration's section: convergence of objective and worst violation, responses, CWCs, and the
compliance of the result at every grid point whichever set of points constrained it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.optimise.results import Iteration
from crosswind.symbolic.cwc_table import CwcPoint
from matplotlib.figure import Figure

from ..cwc_report import fmt
from ..figures import _save
from ..latex import Table
from .context import CalibrationContext, CalibrationReportData, report_data
from .tables import calibration_cwc_table, response_rows, responses_table, variable_rows, variables_table

# the band the whole-table calibration aims for (issue 16): CWC within [RCWC − 0.35, RCWC]
TABLE_BAND_MS = 0.35
CONSTRAINED_SETS = {"calibration": "the 16 calibration points (C)", "required": "the points the standard requires (*)",
                    "all": "every grid point"}


@dataclass(frozen=True)
class GradientFacts:
    """A finished gradient calibration, with the CWCs of its vehicle at the calibration and at every grid point."""

    J: float
    iterations: list[Iteration]  # the SLSQP iterates, 0 = the nominal vehicle
    message: str
    evaluations: int  # response sets in the log
    simulations: int
    sensitivity_simulations: int
    jacobian: str  # exact | fd
    frequency_hz: float
    points: Sequence  # the constrained response points (``point``, ``gust_peak_ms``)
    y: Sequence[float]
    statuses: Sequence[str]
    values: Mapping[str, float]  # every candidate's final value, by name
    active: tuple[str, ...]
    cwc: list[CwcPoint]  # root-searched at the calibration points
    convergence: Path
    variables: str  # the variable set: retained | stage2 | all
    margin: float
    rel_tol: float
    patience: int
    max_iterations: int
    constrain: str = "calibration"  # calibration | required | all
    table: list[CwcPoint] | None = None  # every grid point, for the compliance table
    wall_s: float = 0.0


def gradient_convergence(j_values: list[float], worst_violation: list[float], path: Path, title: str = "") -> Path:
    """Objective Σ(y_k − 0.9)² and worst constraint violation max(0, 0.9 − min y_k) per SLSQP iterate."""
    fig = Figure(figsize=(8, 4.5))
    ax = fig.subplots()
    it = np.arange(len(j_values))
    ax.semilogy(it, j_values, "o-", color="tab:blue", label="objective Σ (y_k − 0.9)²")
    v = np.asarray(worst_violation, dtype=float)
    shown = v > 0
    if shown.any():
        ax.semilogy(it[shown], v[shown], "s", color="tab:red", label="worst violation 0.9 − min y_k")
    ax.set_xlabel("SLSQP iterate (0 = nominal vehicle)")
    ax.set_ylabel("value")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return _save(fig, path)


def within_band(p: CwcPoint, band_ms: float = TABLE_BAND_MS) -> bool:
    return p.margin_ms is not None and -band_ms <= p.margin_ms <= 0.0


def table_compliance(points: list[CwcPoint], constrain: str) -> Table:
    """Every grid point of the gradient vehicle against [RCWC − 0.35, RCWC]; rows outside are highlighted."""
    inside = sum(within_band(p) for p in points)
    return Table(f"CWC of the gradient-calibrated vehicle at all {len(points)} grid points (constrained: "
                 f"{constrain}; {inside} of {len(points)} within [RCWC - {TABLE_BAND_MS:g}, RCWC])",
                 ["a_nc", "β_w", "speed", "mark", "CWC", "RCWC", "CWC - RCWC", "in band", "status"],
                 [[f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, fmt(p.cwc_ms),
                   fmt(p.rcwc_ms), "--" if p.margin_ms is None else f"{p.margin_ms:+.2f}",
                   "yes" if within_band(p) else "no", str(p.status)] for p in points],
                 "rrrlrrrll", [not within_band(p) for p in points])


def _settings(s: GradientFacts) -> str:
    text = (f"variables {s.variables} ({len(s.active)}), margin {s.margin:g}, stop when J improves by less than "
            f"{s.rel_tol:g} over {s.patience} iterations, at most {s.max_iterations} iterations")
    return text if s.constrain == "calibration" else (
        f"{text}; objective and hard constraints over {CONSTRAINED_SETS[s.constrain]} ({len(s.points)} points)")


def gradient_section(ctx: CalibrationContext, s: GradientFacts) -> tuple[str, list]:
    derivative = ("exact adjoint sensitivities through the compiled model" if s.jacobian == "exact"
                  else "forward finite differences (one batch of simulations per Jacobian)")
    blocks = [
        f"Objective Σ (y_k − 0.9)² = {s.J:.4g} after {len(s.iterations) - 1} iterations ({s.message}); "
        f"{s.evaluations} response sets, {s.simulations} response simulations and {s.sensitivity_simulations} "
        f"sensitivity simulations; Jacobians by {derivative}. Car-body frequency {s.frequency_hz:.3f} Hz. Settings: "
        f"{_settings(s)}. Every value reported is simulated.",
        (s.convergence, "Objective and worst constraint violation at each iterate."),
        responses_table(response_rows(s.points, [s.y], s.statuses)),
        calibration_cwc_table(s.cwc, "gradient-calibrated"),
        variables_table(variable_rows(ctx.variables, s.values, set(s.active)), "Nominal and gradient-calibrated "
                        "parameters (moved: the optimiser's variables; the others stay at nominal)", "gradient")]
    if s.table is not None:
        blocks.append(table_compliance(s.table, s.constrain))
    return "Gradient calibration (SLSQP with simulated constraints)", blocks


def gradient_report(ctx: CalibrationContext, s: GradientFacts) -> CalibrationReportData:
    return report_data(ctx, [gradient_section(ctx, s)],
                       {"wall time": f"{s.wall_s:.1f} s", "simulations": str(s.simulations),
                        "sensitivity simulations": str(s.sensitivity_simulations), "method": "gradient (SLSQP)"}
                       | ({} if s.constrain == "calibration" else {"constrained points": s.constrain}),
                       f"gradient calibration of '{ctx.baseline}' against '{ctx.targets}'")
