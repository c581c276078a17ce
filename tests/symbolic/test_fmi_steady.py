"""The Model Exchange FMU's Newton start (symbolic.fmi.steady): the FMU placed at its own rest before the settling.

The profile-pair baseline hunts at high speed once kicked: its FMU, built at rest at 300 km/h on straight track
and asked for another point, never settles by simulation alone.  The Newton start puts it at the native
equilibrium, and the CWC then agrees with the native one (B12 runs all 16 calibration points).  Newton's fallback
(settling by simulation from the FMU's own start) is checked on small systems and on the Modelica Reference
FMU BouncingBall, whose free fall has no rest at all.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from crosswind.symbolic.cwc_table import CwcJob, PointTask, solve_point
from crosswind.symbolic.fmi import SettleSettings, load_fmu_vehicle, read_fmu
from crosswind.symbolic.fmi.driver import FmuInstance
from crosswind.symbolic.fmi.gust import Run, _crosswind_rows, parameters_si, simulate_gust
from crosswind.symbolic.fmi.loads import load_inputs
from crosswind.symbolic.fmi.steady import NewtonSettings, newton_rest
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.status import CwcStatus

from tests.fmi.toys import bouncing_ball, crosswind_fmu

pytest.importorskip("fmpy", reason="fmpy is needed to import an FMU")
#: far from the FMU's export point (300 km/h, straight, no wind): fast, in a curve, under wind
POINT = GridPoint(0.5, 90.0, 350.0, "C")
MEAN_WIND_MS = 20.0


class Equations:
    """``steady.States`` of dx/dt = f(x) in plain Python, counting the derivative calls."""

    def __init__(self, f, x0, nominals=None):
        self.f, self.x = f, np.array(x0, dtype=float)
        self.nominal = np.ones(len(self.x)) if nominals is None else np.array(nominals, dtype=float)

    def get(self):
        return self.x.copy()

    def set(self, x):
        self.x = np.array(x, dtype=float)

    def derivatives(self):
        return np.asarray(self.f(self.x), dtype=float)

    def nominals(self):
        return self.nominal.copy()


def test_newton_is_damped_to_the_rest_where_a_full_step_overshoots():
    """A mass on a spring of force atan(y - 5) (a full Newton step from y = 0 lands ever farther away), its
    position in mm (nominal 1e-3): the natural monotonicity test damps the first steps, then the full steps
    converge to the rest at y = 5, at rest."""
    eq = Equations(lambda x: [x[1], -math.atan((x[0] - 5e-3) / 1e-3) - 10.0 * x[1]], [0.0, 0.0], [1e-3, 1e-3])
    start = newton_rest(eq)
    assert start.method == "newton" and start.reason == "" and start.iterations > 3
    assert eq.x == pytest.approx([5e-3, 0.0], abs=1e-3 * NewtonSettings().step_tolerance)


@pytest.mark.parametrize("f, words", [(lambda x: [1.0, -x[1]], "singular Jacobian"),
                                      (lambda x: [x[1], -x[0] * x[0] - 1.0 - x[1]], "no decrease")])
def test_without_a_rest_newton_gives_up_and_puts_the_states_back(f, words):
    """An integrator with a constant derivative (no isolated rest) and a spring without a root (-y² - 1): the
    fallback, saying why, with the start states back in place for the settling by simulation."""
    eq = Equations(f, [0.3, 0.1])
    start = newton_rest(eq)
    assert start.method == "simulation" and words in start.reason, start
    assert list(eq.x) == [0.3, 0.1] and "settled by simulation (Newton failed: " in start.describe()


def test_a_third_party_fmu_without_a_rest_falls_back_to_its_own_start(tmp_path):
    """BouncingBall (FMI 3.0 ME) in free fall: dv/dt = -g whatever its states, a singular Jacobian; the FMU is
    left at its own start and then runs exactly as without the Newton start (bouncing at 0.4515 s)."""
    info = read_fmu(bouncing_ball(tmp_path))
    heights = []
    for newton in (NewtonSettings(), None):
        run = FmuInstance(info, "model-exchange", [], ["h", "v"], 1e-8, 1)
        try:
            run.start({}, lambda t: np.zeros(0), newton)
            if newton is not None:
                assert run.steady_start.method == "simulation", run.steady_start
                assert "singular Jacobian" in run.steady_start.reason
                assert list(run.outputs()) == [1.0, 0.0]
            run.advance(0.6)
            heights.append(run.outputs())
        finally:
            run.close()
    assert heights[0][1] > 0.0 and np.array_equal(heights[0], heights[1])


@pytest.fixture(scope="module")
def baseline_fmu(scenario):
    return load_fmu_vehicle(crosswind_fmu(Path(os.environ["CROSSWIND_CACHE"])), None, scenario.vehicle)


def test_the_newton_start_is_the_native_equilibrium(baseline_fmu, scenario, sim):
    """crosswind's ME FMU of the baseline, far from its export point: Newton's rest carries the native
    equilibrium's wheel loads (each within the settling's own tolerance of Q0; measured: 2e-6 N), and the
    settling check passes in its first window from there."""
    v, env = baseline_fmu, scenario.env
    op = POINT.operating_point(env.default_cant_m)
    run = Run(v, env)
    try:
        run.start(parameters_si(v, op, env.gravity_ms2),
                  load_inputs(v, env, op, lambda t: np.full(1, MEAN_WIND_MS), MEAN_WIND_MS))
        start = run.fmu.steady_start
        loads = _crosswind_rows(v, run.names, run.loads_n()[:, None])[:, 0]
        settled_s = run.settle(0.01, sim.q0_n)
    finally:
        run.close()
    native = sim.equilibrium(op, MEAN_WIND_MS)
    assert start.method == "newton" and start.iterations > 1, start
    assert np.max(np.abs(loads - native.wheel_loads_n)) <= SettleSettings().tolerance * sim.q0_n
    assert settled_s == pytest.approx(SettleSettings().window_s - 0.01)


def test_the_baseline_fmu_gives_the_native_cwc_with_the_newton_start_and_none_without(baseline_fmu, scenario):
    """The issue's round trip at one point (within 0.05 m/s; B12 runs the 16); settled by simulation only, the
    FMU started at its export point's rest is kicked into hunting and never steady."""
    native_job = CwcJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings)
    fmu_job = CwcJob(baseline_fmu, scenario.env, scenario.wind, scenario.settings)
    native, fmu = (solve_point(PointTask(job, POINT, 30.0, math.nan, 1.0)) for job in (native_job, fmu_job))
    assert fmu.status == native.status == CwcStatus.OK and abs(fmu.cwc_ms - native.cwc_ms) <= 0.05, (fmu, native)
    plain = load_fmu_vehicle(baseline_fmu.info.path, None, scenario.vehicle, settle=SettleSettings(newton=None))
    r = simulate_gust(plain, scenario.env, scenario.wind, POINT.operating_point(scenario.env.default_cant_m),
                      native.cwc_ms)
    assert r.status == "failed" and "not steady within 30 s" in r.reason, r.reason
