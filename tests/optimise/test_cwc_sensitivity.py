"""dCWC/du of surface nodes and dp/du of line sections on the real model, against central differences in u.

Four design variables of the calibration file (C_Mx, M_c, h_c, k_v2) keep it fast.  The finite differences
re-run the root search with a tolerance of 1e-8 m/s at u ± δ.  Error budget of the difference:

* the searches' root errors e = |y − 0.9|/(∂y/∂û): |y − 0.9| ≲ 1e-10 at this tolerance, ∂y/∂û ≈ 0.03–0.04
  per m/s, so e ≲ 3e-9 m/s; they enter as e/δ ≲ 1.2e-4 m/s per unit (δ ≥ 2.5e-5), against derivatives of
  0.4–27 m/s per unit (at 1e-6 m/s the residuals were ~4e-9, e ~1e-7: too much for the small components);
* truncation (third derivative)·δ²/6: the S1002 / 60E1 tables bend the response more sharply than the
  linearised contact did (measured at 90°, 200 km/h, C_Mx: δ = 1e-3 read −15.68 for −15.2121, δ = 1e-4 and
  1e-5 both −15.2121), so the steps are ten times smaller than they were: ~1e-6 relative at δ ≤ 1e-4;
* the CWC is only piecewise smooth: where the gust history's count of samples before the peak,
  ceil(lead/(V·h)) with the lead ∝ û, steps by one (every ~0.13–0.2 m/s of CWC), the start of the run moves by
  one step and the start transient with it (the run starts at the equilibrium of ū while the first sample's
  wind is 1 % of û − ū above it): a step of ~4e-4 m/s in the CWC (measured at 90°, 200 km/h: the
  difference with δ = 1e-3 crossed 344 → 345 samples and read −15.83 for −16.02).  The exact derivative is
  that of the smooth piece; the difference is taken with the largest δ of 1e-4, 5e-5, 2.5e-5 whose
  searches all keep the centre's sample count, else one-sided (Richardson) on the side that keeps it.

The exact side is evaluated at the returned root (first-order error ~1e-10 relative).  So 1e-3 relative
(issue 24's requirement) holds with a wide margin on every component larger than 1 % of the largest; smaller
components are held to 1e-3 of 1 % of the largest.
"""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from crosswind.optimise.cwc_sensitivity import (
    NOT_DIFFERENTIABLE,
    CwcSensitivityTask,
    cwc_sensitivities,
    node_tasks,
    run_cwc_sensitivity,
)
from crosswind.optimise.risk import CwcSurface, assess_line
from crosswind.optimise.risk.sensitivity import design_jacobian, node_gradients, risk_node_jacobian
from crosswind.optimise.risk.surface import surface_nodes
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.simulate import cached_simulator

from ..tables import quadrant
from .test_risk import arrays, climate, section

VARIABLES = ["C_Mx", "M_c", "h_c", "k_v2"]
TOL_MS = 1e-8
STEPS = (1e-4, 5e-5, 2.5e-5)
CANT = 0.15
REL = 1e-3


@pytest.fixture(scope="module")
def space(calibration):
    return calibration.space.with_active(VARIABLES)


def _task(calibration, space, unit, point, **kw) -> CwcSensitivityTask:
    sc = calibration.scenario
    return CwcSensitivityTask(space, tuple(float(x) for x in unit), kw.pop("env", sc.env), sc.wind, point, CANT,
                              sc.settings, tolerance_ms=TOL_MS, **kw)


def _close(exact, fd) -> float:
    exact, fd = np.asarray(exact), np.asarray(fd)
    scale = np.max(np.abs(fd))
    err = np.abs(exact - fd) / np.maximum(np.abs(fd), 1e-2 * scale)
    assert np.all(err <= REL), err
    return float(err.max())


def _peak_samples(calibration, space, unit, point, cwc_ms) -> int:
    """Samples before the gust peak at this CWC: the integer the CWC is piecewise smooth between."""
    sc = calibration.scenario
    sim = cached_simulator(space.vehicle(np.asarray(unit)), sc.env, sc.wind, sc.settings)
    align = sim.history(point.operating_point(CANT), cwc_ms).align_time_s
    return math.ceil(align / sim.model.structure.macro_dt_s - 1e-9)


def _central(evaluate, u0, i, counts0):
    """df/du_i by a central difference at the largest δ of STEPS whose sample counts all equal ``counts0``,
    else (the centre within δ of a step of the count) by a one-sided difference with Richardson's
    extrapolation, 2·D(δ/2) − D(δ) (second order as the central one), on the side that keeps the count;
    ``evaluate(u) -> (value, counts)``."""
    def at(step):
        u = u0.copy()
        u[i] += step
        return evaluate(u)

    for step in STEPS:
        pair = [at(step), at(-step)]
        if all(c == counts0 for _, c in pair):
            return (pair[0][0] - pair[1][0]) / (2 * step)
    centre = evaluate(u0)[0]
    for side in (1.0, -1.0):
        far, near = at(side * STEPS[0]), at(side * STEPS[1])
        if far[1] == near[1] == counts0:
            return side * (2 * (near[0] - centre) / STEPS[1] - (far[0] - centre) / STEPS[0])
    raise AssertionError(f"both sides cross a sample count of the gust history (variable {i})")


NODES = [GridPoint(0.0, 90.0, 300.0, "S"), GridPoint(0.5, 60.0, 200.0, "S"), GridPoint(1.0, 120.0, 250.0, "S"),
         GridPoint(0.5, 30.0, 350.0, "S"), GridPoint(0.0, 120.0, 160.0, "S"), GridPoint(0.0, 90.0, 200.0, "S")]


@pytest.mark.parametrize("point", NODES, ids=lambda p: f"{p.anc_ms2:g}-{p.wind_angle_deg:g}-{p.speed_kmh:g}")
def test_node_gradient_against_central_differences(calibration, space, point):
    u0 = space.nominal_unit()
    r = run_cwc_sensitivity(_task(calibration, space, u0, point))
    assert r.differentiable and r.status == "ok", r.reason
    assert r.y == pytest.approx(0.9, abs=1e-9)  # the residual the tolerance leaves

    def cwc(u):
        c = run_cwc_sensitivity(_task(calibration, space, u, point)).cwc_ms
        return c, _peak_samples(calibration, space, u, point, c)

    counts0 = _peak_samples(calibration, space, u0, point, r.cwc_ms)
    fd = [_central(cwc, u0, i, counts0) for i in range(u0.size)]
    print(point, "max relative error", _close(r.gradient, fd))
    assert r.gradient[space.active.index("C_Mx")] < 0  # a larger roll moment lowers the CWC


def test_bracket_top_node_is_a_constant(calibration, space):
    # 10° at 350 km/h: the yaw angle stays small, no gust up to 80 m/s reaches the limit
    r = run_cwc_sensitivity(_task(calibration, space, space.nominal_unit(), GridPoint(0.0, 10.0, 350.0, "S")))
    assert (r.status, r.cwc_ms, r.differentiable, r.gradient) == ("below the limit at the bracket top", 80.0, False,
                                                                 (0.0,) * 4)
    assert r.gradient_simulations == 0


def test_exceeds_without_wind_and_beyond_table_nodes(calibration, space):
    # a limit of 0.05 is exceeded by the cant deficiency of a_nc 1.0 alone: CWC 0, a constant
    low = dataclasses.replace(calibration.scenario.env, unloading_limit=0.05)
    r = run_cwc_sensitivity(_task(calibration, space, space.nominal_unit(), GridPoint(1.0, 90.0, 300.0, "S"),
                                  env=low))
    assert (r.status, r.cwc_ms, r.differentiable, r.gradient) == ("exceeds the limit without wind", 0.0, False,
                                                                 (0.0,) * 4)
    # 170° at 120 km/h with a 0-90° table: the relative wind's yaw passes the table — not assessed, NaN
    cut = dataclasses.replace(space, baseline=quadrant(space.baseline))
    r = run_cwc_sensitivity(_task(calibration, cut, cut.nominal_unit(), GridPoint(0.0, 170.0, 120.0, "S")))
    assert r.status == "beyond the coefficient table" and not r.differentiable
    assert np.isnan(r.cwc_ms) and np.all(np.isnan(r.gradient))
    assert NOT_DIFFERENTIABLE != r.status


SPEEDS, ANGLES, ANCS = np.array([200.0, 250.0, 300.0]), np.array([60.0, 90.0, 120.0]), np.array([0.0])


def _surface(calibration, space, unit, executor):
    sc = calibration.scenario
    tasks = node_tasks(space, unit, sc.env, sc.wind, surface_nodes(SPEEDS, ANGLES, ANCS), CANT, sc.settings, TOL_MS)
    results = cwc_sensitivities(tasks, executor)
    surface = CwcSurface.from_points([r.cwc_point() for r in results], SPEEDS, ANGLES, ANCS, CANT, 80.0)
    counts = tuple(_peak_samples(calibration, space, unit, r.point, r.cwc_ms) for r in results)
    return {CANT: surface}, results, counts


def test_section_risk_gradient_end_to_end(calibration, space):
    sections = arrays(section(speed_kmh=220.0, bearing_deg=0.0), section(speed_kmh=265.0, bearing_deg=40.0,
                                                                         exposure=1.2),
                      section(speed_kmh=300.0, bearing_deg=100.0, barrier=0.8))
    climates = [climate(a=7.0, k=2.0, g=1.35)]
    u0 = space.nominal_unit()
    with ThreadPoolExecutor(1) as pool:
        surfaces, results, counts0 = _surface(calibration, space, u0, pool)
        assert all(r.differentiable for r in results)
        p, dp_dnode, layout = risk_node_jacobian(sections, surfaces, climates)
        exact = design_jacobian(dp_dnode, node_gradients(layout, surfaces, results, space.dim))

        def risk(u):
            moved, _, counts = _surface(calibration, space, u, pool)
            return assess_line(sections, moved, climates).p_per_passage, counts

        fd = np.moveaxis(np.array([_central(risk, u0, i, counts0) for i in range(u0.size)]), 0, -1)  # (2, 3, d)
    assert np.all(p > 0)
    worst = max(_close(exact[d, k], fd[d, k]) for d in range(2) for k in range(3))  # six section-directions
    print("dp/du max relative error", worst)
