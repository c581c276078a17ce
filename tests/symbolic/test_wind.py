"""The reconstructed gust (method.md §2): mean wind, start condition, duration, averaging along the car."""

from __future__ import annotations

import numpy as np
import pytest
from crosswind.symbolic import OperatingPoint, SimulationSettings, Simulator
from crosswind.symbolic.wind import ChineseHatGust, evaluation_offsets_m


def test_gust_shape_and_timing():
    gust = ChineseHatGust()
    peak, v = 30.0, 300 / 3.6
    assert gust.mean_wind_ms(peak) == pytest.approx(30.0 / 1.3)
    t = np.linspace(0.0, gust.duration_s(peak, v, 20.48), 4001)
    u = gust.history_ms(peak, v, t, np.zeros(1))
    ubar = gust.mean_wind_ms(peak)
    assert u[0] == pytest.approx(ubar * 1.01, rel=1e-9)  # starts within 1 % of the mean wind
    assert u.max() == pytest.approx(peak, rel=1e-3)  # a fine grid, not aligned with the cusp
    t_peak = gust.peak_time_s(peak, v)
    assert t[np.argmax(u)] == pytest.approx(t_peak, abs=t[1] - t[0])
    # runs on 2 s after the gust centre has passed the rear of the car
    assert t[-1] - t_peak == pytest.approx(10.24 / v + 2.0, abs=1e-9)
    assert np.all(u >= ubar - 1e-12)
    assert np.all(gust.history_ms(0.0, v, t, np.zeros(1)) == 0.0)


def test_simulation_samples_hit_the_gust_peak(sim):
    for kmh, peak in ((160, 41.3), (300, 31.7), (360, 29.5)):
        op = OperatingPoint.from_kmh(kmh, 90)
        t = sim.time_grid_s(op, peak)
        assert -sim.model.structure.macro_dt_s < t[0] <= 0.0
        assert sim.wind.history_ms(peak, op.speed_ms, t, sim.offsets_m).max() == pytest.approx(peak, rel=1e-12)


def test_averaging_over_the_car_lowers_the_peak(scenario, sim):
    offsets = evaluation_offsets_m(20.48, 5)
    assert offsets.mean() == pytest.approx(0.0) and offsets.max() < 10.24
    averaged = Simulator(scenario.vehicle, scenario.env, scenario.wind, SimulationSettings(wind_points=5))
    op = OperatingPoint.from_kmh(300, 90)
    point, spread = sim.simulate(op, 31.7), averaged.simulate(op, 31.7)
    assert spread.wind_ms.max() < point.wind_ms.max()
    assert spread.max_dq_q0 < point.max_dq_q0
    assert point.max_dq_q0 - spread.max_dq_q0 < 0.05  # a 20 m car against a ~50 m decay length
