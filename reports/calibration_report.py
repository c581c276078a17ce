"""The calibration report: screening (Table 3 layout), stage 1, data provenance and run information.

Everything arrives as plain data built by the application layer; nothing is
read back from files here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from crosswind.symbolic.cwc_table import CwcPoint

from .cwc_report import fmt
from .latex import Report, Table, tex
from .provenance import provenance_rows, provenance_table, run_rows


@dataclass(frozen=True)
class ScreeningSummary:
    """What a screening found, as its retained-set file records it."""

    rows: list[dict]  # rank, name, mu_star, mu, sigma, mu_star_conf
    retained: list[str]
    trajectories: int
    levels: int
    seed: int
    simulations: int
    no_equilibrium: int
    point: str  # the condition screened, in words
    source: str  # the file it was read from
    figure: Path | None = None


@dataclass(frozen=True)
class VariableRow:
    name: str
    lower: float
    nominal: float
    upper: float
    value: float
    rule: str
    moved: bool


@dataclass(frozen=True)
class Stage1Summary:
    best_j: float
    best_index: int
    evaluations: int
    failed: int
    duplicates_dropped: int
    frequency_hz: float
    y_rows: list[list]  # a_nc, β_w, speed, mark, target gust, y_k, status
    cwc: list[CwcPoint]
    variables: list[VariableRow]
    convergence: Path
    settings: str
    seed: int


def screening_table_tex(rows: list[dict], retained: list[str]) -> str:
    """Table 3 layout of the reference paper: rank, variable, μ*, μ, σ; retained rows shaded."""
    lines = [r"\begin{tabular}{rlrrr}", r"\toprule", r"rank & variable & $\mu^*$ & $\mu$ & $\sigma$ \\", r"\midrule"]
    for r in rows:
        shade = r"\rowcolor{blue!10}" if r["name"] in retained else ""
        lines.append(f"{shade}{r['rank']} & {tex(r['name'])} & {r['mu_star']:.3g} & {r['mu']:.3g} & "
                     f"{r['sigma']:.3g} \\\\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def screening_section(s: ScreeningSummary) -> tuple[str, list]:
    blocks = [f"Morris one-at-a-time screening with r = {s.trajectories} trajectories and {s.levels} levels "
              f"({s.simulations} simulations, {s.no_equilibrium} of them without equilibrium under the mean wind, "
              f"valued 1.0), seed {s.seed}, on {s.point}. Read from {s.source}.",
              Table("Morris screening, ranked by μ* (Table 3 layout)", ["rank", "variable", "μ*", "μ", "σ", "retained"],
                    [[r["rank"], r["name"], f"{r['mu_star']:.4g}", f"{r['mu']:.4g}", f"{r['sigma']:.4g}",
                      "yes" if r["name"] in s.retained else "no"] for r in s.rows], "rlrrrl")]
    if s.figure is not None and Path(s.figure).exists():
        blocks.append((s.figure, "Morris μ* per candidate variable."))
    return "Screening", blocks


def cwc_rows(points: list[CwcPoint]) -> list[list]:
    return [[f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, fmt(p.cwc_ms), fmt(p.rcwc_ms),
             "--" if p.margin_ms is None else f"{p.margin_ms:+.2f}", str(p.status)] for p in points]


def responses_table(y_rows: list[list]) -> Table:
    """y_k at the calibration points (rows: a_nc, β_w, speed, mark, target gust, y_k, status)."""
    return Table("Responses y_k = max ΔQ/Q0 at the calibration points, driven by their target gusts",
                 ["a_nc", "β_w", "speed", "mark", "target gust [m/s]", "y_k", "status"], y_rows, "rrrlrrl")


def calibration_cwc_table(points: list[CwcPoint], vehicle: str) -> Table:
    """The root-searched CWCs of a calibrated vehicle at the calibration points, against the goal band."""
    return Table(f"CWC of the {vehicle} vehicle at the calibration points (goal: within [RCWC - 0.25, RCWC])",
                 ["a_nc", "β_w", "speed", "mark", "CWC", "RCWC", "CWC - RCWC", "status"], cwc_rows(points), "rrrlrrrl")


def variables_table(rows: list[VariableRow], caption: str, column: str) -> Table:
    return Table(caption, ["variable", "lower", "nominal", "upper", column, "change", "bound rule", "moved"],
                 [[r.name, f"{r.lower:.6g}", f"{r.nominal:.6g}", f"{r.upper:.6g}", f"{r.value:.6g}",
                   f"{(r.value / r.nominal - 1) * 100:+.1f} %", r.rule, "yes" if r.moved else "no"] for r in rows],
                 "lrrrrrll")


def stage1_section(s: Stage1Summary) -> tuple[str, list]:
    return ("Stage 1: Bayesian optimisation", [
        f"Best objective J = {s.best_j:.4g} at evaluation {s.best_index + 1} of {s.evaluations}; car-body "
        f"frequency {s.frequency_hz:.3f} Hz. Settings: {s.settings}.",
        (s.convergence, "Objective of each evaluation and the best so far."),
        responses_table(s.y_rows),
        calibration_cwc_table(s.cwc, "stage-1"),
        variables_table(s.variables, "Nominal and stage-1 parameters (moved: retained by the screening; the others "
                        "stay at nominal)", "stage 1")])


@dataclass(frozen=True)
class CalibrationReportData:
    name: str
    baseline: str
    targets: str
    data: list[tuple]  # (kind, name, Provenance) of every input
    sections: list[tuple[str, list]]  # stage sections in order (screening, stage 1, ...)
    run: dict[str, str] = field(default_factory=dict)
    subtitle: str = ""


def calibration_report(d: CalibrationReportData) -> Report:
    prov_rows, warnings = provenance_rows(d.data)
    warnings.append("the calibrated vehicle itself is marked illustrative: it is fitted to illustrative targets.")
    sections = list(d.sections) + [
        ("Data provenance", [provenance_table(prov_rows)]),
        ("Run information", [Table("Run", ["item", "value"], run_rows(d.run), "lp{13cm}")]),
    ]
    return Report(f"Interoperable vehicle calibration: {d.name}",
                  d.subtitle or f"on '{d.baseline}' against '{d.targets}'", warnings, sections)


# ---------------------------------------------------------------- stage 2, validation, final parameters
@dataclass(frozen=True)
class Stage2Summary:
    best_j: float
    best_violation: float
    best_index: int
    evaluations: int
    initial: int
    converged: bool
    history: list[dict]  # iteration, J, violation, nlp, predicted_J
    knots_deg: list[float]
    factors: dict[str, list[float]]  # coefficient -> knot factors of the final vehicle
    y_rows: list[list]  # a_nc, β_w, speed, mark, target gust, y_k (stage 1 point), y_k (final), status
    cwc: list[CwcPoint]
    convergence: Path
    settings: str


def stage2_section(s: Stage2Summary) -> tuple[str, list]:
    state = ("every simulated y_k at or above 0.9: all 16 CWCs at or below their RCWC" if s.best_violation == 0
             else f"NOT met: the smallest simulated shortfall reached is {s.best_violation:.4f} (y_k below 0.9)")
    hist = [[h["iteration"], "--" if h["J"] is None else f"{h['J']:.3g}",
             "--" if h.get("predicted_J") is None else f"{h['predicted_J']:.3g}",
             "--" if h["violation"] is None else f"{h['violation']:.4f}", h["nlp"]] for h in s.history]
    knots = [[c] + [f"{f:.3f}" for f in v] for c, v in s.factors.items()]
    return ("Stage 2: constrained refinement over spline knots", [
        f"Objective Σ(y_k − 0.9)² = {s.best_j:.3g} at evaluation {s.best_index + 1} of {s.evaluations} "
        f"({s.initial} in the initial design around the stage-1 point, then one NLP optimum per verify iteration); "
        f"hard constraints: {state}. The loop {'converged' if s.converged else 'ended at its iteration budget'}. "
        f"Only simulated values are reported. Settings: {s.settings}.",
        (s.convergence, "Stage 2: simulated objective, the GPs' prediction of it, and the worst simulated shortfall "
                        "per verify iteration."),
        Table("Verify iterations", ["iteration", "J simulated", "J predicted", "worst shortfall", "Ipopt"], hist,
              "rrrrl"),
        Table("Final knot factors on the stage-1 curves (held constant below the first and above the last knot)",
              ["coefficient"] + [f"{b:g}°" for b in s.knots_deg], knots, "l" + "r" * len(s.knots_deg)),
        Table("Responses y_k = max ΔQ/Q0 at the calibration points, driven by their target gusts",
              ["a_nc", "β_w", "speed", "mark", "target gust [m/s]", "y_k start", "y_k final", "status"], s.y_rows,
              "rrrlrrrl"),
        calibration_cwc_table(s.cwc, "final")])


@dataclass(frozen=True)
class ValidationSummary:
    figure: Path  # six panels, Figure 2 layout
    coefficients: Path  # six coefficients, Figure 3 layout
    labels: list[str]  # vehicles compared, in column order
    rows: list[list]  # one per grid point: a_nc, β_w, speed, mark, RCWC, CWC of each vehicle, last margin
    extremes: list[list]  # vehicle, a_nc, β_w, smallest and largest validation margin
    compliant: int  # calibration points of the final vehicle at or below the RCWC
    calibration_points: int


def validation_section(v: ValidationSummary) -> tuple[str, list]:
    head = ["a_nc", "β_w", "speed", "mark", "RCWC"] + v.labels + [f"{v.labels[-1]} − RCWC"]
    return ("Validation at every grid point", [
        f"The full CWC table of each vehicle ({len(v.rows)} points). Calibration points (C) were fitted; the "
        f"others validate. Final vehicle: {v.compliant} of {v.calibration_points} calibration CWCs at or below "
        "the RCWC. Grey bands in the figure: speed ranges the standard requires.",
        (v.figure, "CWCs of the nominal, stage-1 and stage-2 vehicles against the RCWC (Figure 2 layout); squares: "
                   "calibration points, circles: validation points."),
        (v.coefficients, "Aerodynamic coefficients of the baseline, stage-1 and stage-2 vehicles with the ±40 % "
                         "envelope (Figure 3 layout)."),
        Table("Smallest and largest CWC − RCWC at the validation points, per condition [m/s]",
              ["vehicle", "a_nc", "β_w", "min", "max"], v.extremes, "lrrrr"),
        Table("Compliance at all points: CWC [m/s] per vehicle (C: calibration, *: required by the standard)",
              head, v.rows, "rrrlr" + "r" * len(v.labels) + "r")])


def final_parameters_table(rows: list[VariableRow], knotted: list[str]) -> Table:
    """Table 4 layout: every candidate with its nominal and final value and the change."""
    body = []
    for r in rows:
        note = " (× knot factors)" if r.name in knotted else ""
        body.append([r.name + note, f"{r.nominal:.6g}", f"{r.value:.6g}", f"{(r.value / r.nominal - 1) * 100:+.1f} %",
                     r.rule, "yes" if r.moved else "no"])
    return Table("Final parameters of the interoperable vehicle against nominal (Table 4 layout); aerodynamic rows "
                 "are whole-curve scales, and the knotted curves carry the stage-2 factors on top",
                 ["parameter", "nominal", "final", "change", "bounds", "calibrated"], body, "lrrrll")
