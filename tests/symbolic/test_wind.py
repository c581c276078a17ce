"""The reconstructed gust (method.md §2): mean wind, start condition, duration, averaging along the car."""

from __future__ import annotations

import numpy as np
import pytest
from crosswind.symbolic import OperatingPoint, SimulationSettings, Simulator
from crosswind.symbolic.wind import WIND_MODELS, ChineseHatGust, SampledHistory, WindModel, evaluation_offsets_m


def test_gust_shape_and_timing():
    gust = ChineseHatGust()
    peak, v = 30.0, 300 / 3.6
    assert gust.mean_wind_ms(peak) == pytest.approx(30.0 / 1.3)
    assert gust.gust_factor() == pytest.approx(1.3)
    history = gust.history(peak, v, 20.48)
    t = np.linspace(0.0, history.duration_s, 4001)
    u = history.wind_ms(t, np.zeros(1))
    ubar = gust.mean_wind_ms(peak)
    assert history.equilibrium_wind_ms == ubar
    assert u[0] == pytest.approx(ubar * 1.01, rel=1e-9)  # starts within 1 % of the mean wind
    assert u.max() == pytest.approx(peak, rel=1e-3)  # a fine grid, not aligned with the cusp
    t_peak = history.align_time_s
    assert t[np.argmax(u)] == pytest.approx(t_peak, abs=t[1] - t[0])
    # runs on 2 s after the gust centre has passed the rear of the car
    assert t[-1] - t_peak == pytest.approx(10.24 / v + 2.0, abs=1e-9)
    assert np.all(u >= ubar - 1e-12)
    assert np.all(gust.history(0.0, v, 20.48).wind_ms(t, np.zeros(1)) == 0.0)
    assert "Chinese-hat" in gust.describe() and "gust factor 1.3" in gust.describe()


def test_simulation_samples_hit_the_gust_peak(sim):
    for kmh, peak in ((160, 41.3), (300, 31.7), (360, 29.5)):
        op = OperatingPoint.from_kmh(kmh, 90)
        history = sim.history(op, peak)
        t = sim.time_grid_s(history)
        assert -sim.model.structure.macro_dt_s < t[0] <= 0.0
        assert history.wind_ms(t, sim.offsets_m).max() == pytest.approx(peak, rel=1e-12)


class _SeededNoise(WindModel):
    """A stochastic model made up for the test: the history depends on the seed, not on the peak alone."""

    key = "test-noise"
    name = "test-noise"
    stochastic = True

    def gust_factor(self):
        return 1.3

    def history(self, gust_peak_ms, speed_ms, car_length_m, seed=None):
        rng = np.random.default_rng(seed)
        t = np.linspace(0.0, 3.0, 301)
        mean = self.mean_wind_ms(gust_peak_ms)
        return SampledHistory(t, mean + 0.5 * rng.standard_normal(len(t)), mean, 3.0)

    def describe(self):
        return "seeded noise around the mean wind (test only)"

    def constants(self):
        return {}


def test_the_interface_admits_a_seeded_stochastic_history(scenario):
    from crosswind.symbolic.parameters import Provenance

    model = _SeededNoise()
    model.provenance = Provenance("test", "assumed")
    sim = Simulator(scenario.vehicle, scenario.env, model)
    op = OperatingPoint.from_kmh(300, 90)
    a, b, c = (sim.simulate(op, 28.0, seed=s) for s in (1, 1, 2))
    assert a.status == "ok" and a.max_dq_q0 == b.max_dq_q0 != c.max_dq_q0
    assert sim.time_grid_s(sim.history(op, 28.0, 1))[0] == 0.0  # no alignment time: the grid starts at 0
    assert "test-noise" not in WIND_MODELS and list(WIND_MODELS) == ["chinese-hat", "turbulent"]


def test_averaging_over_the_car_lowers_the_peak(scenario, sim):
    offsets = evaluation_offsets_m(20.48, 5)
    assert offsets.mean() == pytest.approx(0.0) and offsets.max() < 10.24
    averaged = Simulator(scenario.vehicle, scenario.env, scenario.wind, SimulationSettings(wind_points=5))
    op = OperatingPoint.from_kmh(300, 90)
    point, spread = sim.simulate(op, 31.7), averaged.simulate(op, 31.7)
    assert spread.wind_ms.max() < point.wind_ms.max()
    assert spread.max_dq_q0 < point.max_dq_q0
    assert point.max_dq_q0 - spread.max_dq_q0 < 0.05  # a 20 m car against a ~50 m decay length
