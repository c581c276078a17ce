"""The stage-2 section (constrained refinement over spline knots), from the verify loop's records."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.results import Stage2Entry, Stage2Iteration
from crosswind.symbolic.cwc_table import CwcPoint

from ..latex import Table
from .context import CalibrationContext
from .tables import calibration_cwc_table, response_rows, responses_table


@dataclass(frozen=True)
class Stage2Facts:
    """A finished stage 2: its start (the stage-1 point) and best entries, iterations, settings, final knots."""

    start: Stage2Entry
    best: Stage2Entry
    evaluations: int
    converged: bool
    history: list[Stage2Iteration]
    factors: dict[str, list[float]]  # coefficient -> knot factors of the final vehicle
    cwc: list[CwcPoint]  # the final vehicle's, root-searched at the calibration points
    convergence: Path
    knots_deg: tuple[float, ...]
    coefficients: tuple[str, ...]
    initial: int
    half_width: float
    iterations: int
    kappa: float
    margin: float
    tighten: bool
    max_change: float


def _settings(s: Stage2Facts) -> str:
    return (f"knots at {', '.join(f'{b:g}' for b in s.knots_deg)}° on {', '.join(s.coefficients)}; box ±"
            f"{s.half_width * 100:g} %; {s.initial} initial points; up to {s.iterations} verify iterations; κ = "
            f"{s.kappa:g}; margin {s.margin:g}; tighten {'on' if s.tighten else 'off'}; cumulative change within ±"
            f"{s.max_change * 100:g} %")


def _history_rows(history: list[Stage2Iteration]) -> list[list]:
    return [[h.iteration, "--" if h.J is None else f"{h.J:.3g}",
             "--" if h.predicted_J is None else f"{h.predicted_J:.3g}",
             "--" if h.violation is None else f"{h.violation:.4f}", h.nlp] for h in history]


def stage2_section(ctx: CalibrationContext, s: Stage2Facts) -> tuple[str, list]:
    best = s.best
    state = ("every simulated y_k at or above 0.9: all 16 CWCs at or below their RCWC" if best.violation == 0
             else f"NOT met: the smallest simulated shortfall reached is {best.violation:.4f} (y_k below 0.9)")
    knots = [[c] + [f"{f:.3f}" for f in v] for c, v in s.factors.items()]
    y_rows = response_rows(ctx.points, [s.start.y, best.y], best.statuses)
    return ("Stage 2: constrained refinement over spline knots", [
        f"Objective Σ(y_k − 0.9)² = {best.J:.3g} at evaluation {best.index + 1} of {s.evaluations} "
        f"({s.initial} in the initial design around the stage-1 point, then one NLP optimum per verify iteration); "
        f"hard constraints: {state}. The loop {'converged' if s.converged else 'ended at its iteration budget'}. "
        f"Only simulated values are reported. Settings: {_settings(s)}.",
        (s.convergence, "Stage 2: simulated objective, the GPs' prediction of it, and the worst simulated shortfall "
                        "per verify iteration."),
        Table("Verify iterations", ["iteration", "J simulated", "J predicted", "worst shortfall", "Ipopt"],
              _history_rows(s.history), "rrrrl"),
        Table("Final knot factors on the stage-1 curves (held constant below the first and above the last knot)",
              ["coefficient"] + [f"{b:g}°" for b in s.knots_deg], knots, "l" + "r" * len(s.knots_deg)),
        responses_table(y_rows, ("y_k start", "y_k final")),
        calibration_cwc_table(s.cwc, "final")])
