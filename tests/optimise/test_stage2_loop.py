"""Stage 2 on the real model with tiny budgets: it ends compliant (simulated), and kill + resume changes nothing."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from crosswind.optimise.evaluation import Evaluator, ResponsePoint
from crosswind.optimise.log import EvaluationLog
from crosswind.optimise.stage2 import Stage2Settings, curve_constraints, knot_space, knotted_vehicle, refine
from crosswind.scenarios.execution.executors import SerialExecutor

# C_Mx only, knots on table angles (so the compiled model of the table is reused), a few points
SETTINGS = Stage2Settings(knots_deg=(15.0, 20.0, 25.0), coefficients=("C_Mx",), half_width=0.06, iterations=6,
                          initial_points=7, seed=3)


@pytest.fixture(scope="module")
def setup(calibration):
    # a stage-1 vehicle whose rolling moment is 7 % short: two of the four responses sit below 0.9 (CWC above
    # the RCWC; 0.894 and 0.899 measured with the S1002 / 60E1 pair, which unloads more than the linearised
    # contact, where 3 % sufficed)
    base = calibration.scenario.vehicle
    stage1 = dataclasses.replace(base, aero_scale={**base.aero_scale, "C_Mx": 0.93})
    start = knotted_vehicle(stage1, SETTINGS.knots_deg, SETTINGS.coefficients)
    space = knot_space(start, SETTINGS.half_width)
    points = [p for p in calibration.calibration_points if p.point.anc_ms2 in (0.0, 1.0)
              and p.point.wind_angle_deg == 90.0 and p.point.speed_kmh in (280.0, 300.0)]
    assert len(points) == 4
    return calibration, start, space, points


def _refine(setup, log, resume=False, progress=None):
    calibration, start, space, points = setup
    sc = calibration.scenario
    evaluator = Evaluator(space, sc.env, sc.wind, [ResponsePoint(p.point, p.gust_peak_ms) for p in points],
                          SerialExecutor(), sc.settings)
    return refine(space, evaluator, curve_constraints(start), SETTINGS, log, resume, progress)


def test_small_stage2_ends_with_simulated_constraints_satisfied(setup, tmp_path):
    result = _refine(setup, EvaluationLog(tmp_path / "log.jsonl", "k"))
    first = result.entries[0]  # the start: factors 1
    assert first.violation > 0.0, "the test start must violate a constraint, or it proves nothing"
    best = result.best
    assert best.source == "nlp"
    assert best.violation == 0.0 and min(best.y) >= 0.9
    # the start is infeasible, so a feasible point may cost more than it (here two responses must rise above
    # 0.9, taking the other two further up); what the method promises is the least J among feasible points
    feasible = [e for e in result.entries if e.status == "ok" and e.violation == 0.0]
    assert best.J == min(e.J for e in feasible)
    # the written vehicle is the simulated one, within ±40 % of the original and inside the knot box
    factors = np.asarray(best.factors)
    assert np.all(factors >= 1 - SETTINGS.half_width - 1e-12) and np.all(factors <= 1 + SETTINGS.half_width + 1e-12)
    assert curve_constraints(setup[1]).violation(factors) < 1e-7
    # every NLP point was simulated: the reported y are simulations, not predictions
    for e in result.entries:
        if e.source == "nlp":
            assert e.y != e.predicted


class _Kill(Exception):
    pass


def _essential(entries):
    return [(e.index, e.source, e.x_unit, e.y, e.tighten) for e in entries]


def test_killed_and_resumed_stage2_equals_an_uninterrupted_one(setup, tmp_path):
    whole = _refine(setup, EvaluationLog(tmp_path / "whole.jsonl", "k"))
    log = EvaluationLog(tmp_path / "killed.jsonl", "k")

    def kill_after(n, _total):
        if n >= SETTINGS.initial_points + 2:  # inside the verify loop
            raise _Kill

    with pytest.raises(_Kill):
        _refine(setup, log, progress=kill_after)
    kept = log.read()
    assert SETTINGS.initial_points + 2 <= len(kept) < len(whole.entries)
    resumed = _refine(setup, log, resume=True)
    assert _essential(resumed.entries) == _essential(whole.entries)
    assert resumed.best.index == whole.best.index
