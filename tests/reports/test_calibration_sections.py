"""The calibration report sections, built in reports/ from the optimisers' records and plain data."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.results import BOEntry, Iteration
from crosswind.reports.calibration import (
    CalibrationContext,
    GradientFacts,
    Stage1Facts,
    gradient_section,
    response_rows,
)
from crosswind.reports.calibration.gradient import table_compliance
from crosswind.reports.calibration.stage1 import stage1_section
from crosswind.reports.latex import Table
from crosswind.symbolic.cwc_table import CwcPoint
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.status import CwcStatus


@dataclass(frozen=True)
class _Point:  # what the application passes: a grid point and its target gust
    point: GridPoint
    gust_peak_ms: float


@dataclass(frozen=True)
class _Variable:
    name: str
    lower: float
    nominal: float
    upper: float
    rule: str


POINTS = (_Point(GridPoint(0.0, 90.0, 300.0, "C*"), 31.7), _Point(GridPoint(0.5, 90.0, 250.0, "C"), 30.2))
VARIABLES = (_Variable("C_Mx", 0.6, 1.0, 1.4, "±40 %"), _Variable("M_c", 3.4e4, 4.0e4, 4.6e4, "±15 %"))
CTX = CalibrationContext("cal", "base", "targets", [], POINTS, VARIABLES)


def _cwc(margin: float | None, mark: str = "C") -> CwcPoint:
    cwc = None if margin is None else 30.0 + margin
    return CwcPoint(0.0, 90.0, 300.0, mark, cwc, 30.0, margin, 4, 1, CwcStatus("ok"))


def test_one_response_table_for_every_stage():
    rows = response_rows(POINTS, [(0.899, None), (0.9012, 0.93)], ["ok", "failed"])
    assert rows[0] == ["0", "90", "300", "C*", "31.7", "0.8990", "0.9012", "ok"]
    assert rows[1][5:] == ["--", "0.9300", "failed"]  # a failed simulation shows as --, not as a number


def test_stage1_section_reads_the_best_record():
    best = BOEntry(7, 2, "ei", (0.5, 0.5), 1.25e-4, "ok", (0.9, 0.91), ("ok", "ok"), {"C_Mx": 1.2, "M_c": 4.0e4})
    facts = Stage1Facts(best, 20, 1, 0, 1.05, ("C_Mx",), [_cwc(-0.1)], Path("c.png"), 20, 2, 5, "ei", 1.0, 10.0, 7)
    title, blocks = stage1_section(CTX, facts)
    assert "J = 0.000125 at evaluation 8 of 20" in blocks[0]
    variables = blocks[-1]
    assert variables.rows[0][4:6] == ["1.2", "+20.0 %"] and variables.rows[0][-1] == "yes"
    assert variables.rows[1][-1] == "no"


def test_gradient_compliance_covers_every_table_point_and_marks_those_outside_the_band():
    table = [_cwc(-0.1), _cwc(0.02, "V*"), _cwc(-0.4, "V"), _cwc(None, "V")]
    t = table_compliance(table, "all")
    assert isinstance(t, Table) and len(t.rows) == 4
    assert t.highlight == [False, True, True, True]  # above the RCWC, too far below it, no CWC
    assert "1 of 4 within" in t.caption
    facts = GradientFacts(2e-4, [Iteration(1e-2, 0.0, 1.0), Iteration(2e-4, 0.0, 1.0)], "converged", 6, 64, 32,
                          "exact", 1.0, POINTS, (0.9, 0.91), ("ok", "ok"), {"C_Mx": 1.1, "M_c": 4.1e4}, ("C_Mx", "M_c"),
                          [_cwc(-0.1)], Path("c.png"), "all", 2e-4, 0.02, 3, 40, "all", table)
    _, blocks = gradient_section(CTX, facts)
    assert blocks[-1].rows == t.rows
    assert "every grid point (2 points)" in blocks[0]
