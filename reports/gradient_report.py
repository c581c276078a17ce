"""The gradient calibration's report section: convergence of objective and worst violation, responses, CWCs.

Plain data in (built by the application layer), LaTeX blocks and one figure out.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.symbolic.cwc_table import CwcPoint
from matplotlib.figure import Figure

from .calibration_report import VariableRow, calibration_cwc_table, responses_table, variables_table
from .figures import _save


@dataclass(frozen=True)
class GradientSummary:
    J: float
    iterations: int
    evaluations: int
    simulations: int
    sensitivity_simulations: int
    jacobian: str  # exact | fd
    message: str
    frequency_hz: float
    y_rows: list[list]  # a_nc, β_w, speed, mark, target gust, y_k, status
    cwc: list[CwcPoint]
    variables: list[VariableRow]
    convergence: Path
    settings: str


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


def gradient_section(s: GradientSummary) -> tuple[str, list]:
    derivative = ("exact adjoint sensitivities through the compiled model" if s.jacobian == "exact"
                  else "forward finite differences (one batch of simulations per Jacobian)")
    return ("Gradient calibration (SLSQP with simulated constraints)", [
        f"Objective Σ (y_k − 0.9)² = {s.J:.4g} after {s.iterations} iterations ({s.message}); {s.evaluations} "
        f"response sets, {s.simulations} response simulations and {s.sensitivity_simulations} sensitivity "
        f"simulations; Jacobians by {derivative}. Car-body frequency {s.frequency_hz:.3f} Hz. Settings: "
        f"{s.settings}. Every value reported is simulated.",
        (s.convergence, "Objective and worst constraint violation at each iterate."),
        responses_table(s.y_rows),
        calibration_cwc_table(s.cwc, "gradient-calibrated"),
        variables_table(s.variables, "Nominal and gradient-calibrated parameters (moved: the optimiser's "
                        "variables; the others stay at nominal)", "gradient")])


__all__ = ["GradientSummary", "gradient_convergence", "gradient_section"]
