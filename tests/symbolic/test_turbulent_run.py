"""Turbulent records on the real model: reproducible, censored where they have no maximum, and (slow) the p = 0.5
gust-equivalent CWC against the deterministic one (stochastic-wind.md §5: expected within ±15 %; a defect outside
0.5-1.5)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from crosswind.optimise.fragility import LevelPlan, point_fragility
from crosswind.scenarios.inputs import DATA, load_wind
from crosswind.symbolic import OperatingPoint, SimulationStatus
from crosswind.symbolic.cwc import critical_gust
from crosswind.symbolic.turbulent_run import level_maxima, record_keys, record_time_grid_s, run_records, wind_samples_ms

FILE = DATA / "wind" / "turbulent-reconstructed.yaml"


@pytest.fixture(scope="module")
def turbulent():
    return load_wind(FILE)[0]


def test_records_are_reproducible_and_assess_the_record_only(sim, op300, turbulent):
    keys = record_keys(5, op300, 20.0, [0, 1])
    first = run_records(sim, op300, 20.0, keys, turbulent)
    again = run_records(sim, op300, 20.0, keys[::-1], turbulent)[::-1]
    assert [r.max_dq_q0 for r in first] == [r.max_dq_q0 for r in again]
    assert first[0].max_dq_q0 != first[1].max_dq_q0
    steady = sim.steady_unloading(op300, 20.0)[0][:2].max()
    for r in first:
        assert r.status == SimulationStatus.OK and not r.censored and r.key in keys
        assert r.t_max_s >= turbulent.run_in_s
        assert steady < r.max_dq_q0 < 0.9 + 0.2  # turbulence adds to the steady unloading
    winds = wind_samples_ms(sim, turbulent, op300, 20.0, keys)
    t = record_time_grid_s(turbulent, sim.model.structure.macro_dt_s)
    assert winds.shape == (2, len(t)) and t[-1] >= turbulent.run_in_s + turbulent.record_s - 1e-9
    assert np.std(winds[0]) == pytest.approx(0.1 * 20.0, rel=0.5)


def test_records_without_a_maximum_are_censored_not_failed(sim, op300, turbulent):
    results = run_records(sim, op300, 45.0, record_keys(5, op300, 45.0, range(3)), turbulent)
    assert all(r.censored for r in results)
    maxima, censored, failures = level_maxima(results)
    assert len(maxima) == 3 and censored.all() and failures == 0


def test_a_gust_model_is_refused(sim, op300):
    with pytest.raises(TypeError, match="turbulent"):
        run_records(sim, op300, 20.0, record_keys(0, op300, 20.0, [0]))


@pytest.mark.slow
def test_median_gust_equivalent_cwc_is_near_the_deterministic_one(sim, turbulent):
    op = OperatingPoint.from_kmh(300, 90, 0.0)
    det = critical_gust(lambda u: (lambda r: (r.max_dq_q0, r.bogie))(sim.simulate(op, u)), 0.9, 30.0)
    t0 = time.perf_counter()
    curve = point_fragility(sim, turbulent, op, det.cwc_ms, base_seed=2026, plan=LevelPlan(budget=48, pilot=12, batch=12),
                            replicates=100)
    wall = time.perf_counter() - t0
    c = curve.cwc(0.5)
    ratio = c.gust_equivalent_ms / det.cwc_ms
    print(f"\ndeterministic CWC {det.cwc_ms:.2f} m/s; U_0.5 {c.mean_wind_ms:.2f} m/s [{c.low_ms:.2f}, {c.high_ms:.2f}]"
          f", gust equivalent {c.gust_equivalent_ms:.2f} m/s, ratio {ratio:.3f}; {curve.meta['realisations']} records "
          f"at {len(curve.levels)} levels, {wall / curve.meta['realisations']:.3f} s per record (fit and bootstrap "
          f"included); GOF p {curve.goodness_of_fit.p_value:.2f}")
    assert curve.meta["realisations"] == 48 and curve.failures == 0
    assert 0.5 <= ratio <= 1.5
    assert c.low_ms <= c.mean_wind_ms <= c.high_ms
    assert min(lv.p_exceed for lv in curve.levels) < 0.5 < max(lv.p_exceed for lv in curve.levels)


def test_records_go_through_the_batched_march_and_equal_one_call_each():
    from crosswind.scenarios.inputs import load_scenario
    from crosswind.symbolic.turbulent_run import integrate_histories, integrate_one_by_one
    from crosswind.symbolic.wind.turbulent import TurbulentWind

    scenario = load_scenario()
    sim = scenario.simulator()
    op = OperatingPoint.from_kmh(300, 90)
    wind = TurbulentWind(record_s=5.0, run_in_s=1.0)
    eq = sim.equilibrium(op, 20.0)
    keys = record_keys(3, op, 20.0, range(4))
    winds = wind_samples_ms(sim, wind, op, 20.0, keys)
    batched = integrate_histories(sim, op, eq.state, eq.wheel_loads_n, winds)
    single = integrate_one_by_one(sim, op, eq.state, eq.wheel_loads_n, winds)
    assert len(batched) == len(single) == 4
    for b, s in zip(batched, single, strict=True):
        assert b.shape == s.shape
        assert np.max(np.abs(b - s)) <= 1e-6 * np.max(np.abs(s))
