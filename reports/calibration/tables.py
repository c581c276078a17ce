"""Tables every calibration section shares: responses y_k, root-searched CWCs, parameter values against bounds.

The calibration points arrive as objects with ``point`` (a ``GridPoint``) and
``gust_peak_ms`` (the target gust that drives it), the design variables as
objects with ``name``, ``lower``, ``nominal``, ``upper`` and ``rule``: plain
data of the application layer, read by attribute.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from crosswind.symbolic.cwc_table import CwcPoint

from ..cwc_report import fmt
from ..latex import Table


@dataclass(frozen=True)
class VariableRow:
    name: str
    lower: float
    nominal: float
    upper: float
    value: float
    rule: str
    moved: bool


def variable_rows(variables: Sequence, values: Mapping[str, float], moved) -> list[VariableRow]:
    """One row per candidate variable: its bounds, nominal and ``values[name]``; ``moved``: the names calibrated."""
    return [VariableRow(d.name, d.lower, d.nominal, d.upper, values[d.name], d.rule, d.name in moved)
            for d in variables]


def _y(value) -> str:
    return "--" if value is None else f"{value:.4f}"


def response_rows(points: Sequence, responses: Sequence[Sequence], statuses: Sequence[str]) -> list[list]:
    """a_nc, β_w, speed, mark, target gust, then one y_k column per response set in ``responses``, status."""
    return [[f"{rp.point.anc_ms2:g}", f"{rp.point.wind_angle_deg:g}", f"{rp.point.speed_kmh:g}", rp.point.mark,
             f"{rp.gust_peak_ms:.1f}", *(_y(y[k]) for y in responses), st]
            for k, (rp, st) in enumerate(zip(points, statuses))]


def responses_table(y_rows: list[list], columns: Sequence[str] = ("y_k",)) -> Table:
    """y_k at the calibration points (rows of :func:`response_rows`)."""
    return Table("Responses y_k = max ΔQ/Q0 at the calibration points, driven by their target gusts",
                 ["a_nc", "β_w", "speed", "mark", "target gust [m/s]", *columns, "status"], y_rows,
                 "rrrlr" + "r" * len(columns) + "l")


def cwc_rows(points: list[CwcPoint]) -> list[list]:
    return [[f"{p.anc_ms2:g}", f"{p.wind_angle_deg:g}", f"{p.speed_kmh:g}", p.mark, fmt(p.cwc_ms), fmt(p.rcwc_ms),
             "--" if p.margin_ms is None else f"{p.margin_ms:+.2f}", str(p.status)] for p in points]


def calibration_cwc_table(points: list[CwcPoint], vehicle: str) -> Table:
    """The root-searched CWCs of a calibrated vehicle at the calibration points, against the goal band."""
    return Table(f"CWC of the {vehicle} vehicle at the calibration points (goal: within [RCWC - 0.25, RCWC])",
                 ["a_nc", "β_w", "speed", "mark", "CWC", "RCWC", "CWC - RCWC", "status"], cwc_rows(points), "rrrlrrrl")


def variables_table(rows: list[VariableRow], caption: str, column: str) -> Table:
    return Table(caption, ["variable", "lower", "nominal", "upper", column, "change", "bound rule", "moved"],
                 [[r.name, f"{r.lower:.6g}", f"{r.nominal:.6g}", f"{r.upper:.6g}", f"{r.value:.6g}",
                   f"{(r.value / r.nominal - 1) * 100:+.1f} %", r.rule, "yes" if r.moved else "no"] for r in rows],
                 "lrrrrrll")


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


def final_parameters_section(variables: Sequence, values: Mapping[str, float], moved,
                             knotted: list[str]) -> tuple[str, list]:
    return "Final parameters", [final_parameters_table(variable_rows(variables, values, moved), knotted)]
