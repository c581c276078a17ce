"""Issue 18: the faster paths compute what the former ones computed.

Buffered calls, warm starts, the batched march, the scipy-free filter /
PCHIP / brentq and the cache index, each against its reference.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from crosswind.symbolic import Integration, OperatingPoint, Simulator
from crosswind.symbolic.assessment import lowpass, unloading
from crosswind.symbolic.calls import BufferedCall
from crosswind.symbolic.cwc_table import CwcJob, PointTask, solve_point
from crosswind.symbolic.elements.aero_load import Pchip
from crosswind.symbolic.ensemble import LANES
from crosswind.symbolic.filtering import butter_sos, sosfiltfilt
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.model import VehicleModel
from crosswind.symbolic.quasistatic import brentq
from scipy import optimize, signal
from scipy.interpolate import PchipInterpolator


def test_buffered_calls_return_what_plain_calls_return(sim, op300):
    p = sim.parameters(op300)
    eq = sim.equilibrium(op300, 25.0)
    loads = np.asarray(sim.model.functions["aero"](25.0, p)[0]).ravel()
    wind = np.linspace(20.0, 30.0, sim.model.structure.chunk_steps + 1)[None, :]
    for name, args in (("statics", (eq.q, loads, p)), ("chunk", (eq.state, wind, p)), ("aero", (25.0, p))):
        call = sim.model.calls[name]
        assert isinstance(call, BufferedCall)
        for plain, fast in zip(sim.model.functions[name](*args), call(*args)):
            assert np.array_equal(np.asarray(plain), fast)


def test_warm_starts_reach_the_cold_root_and_leave_no_trace(sim, op300):
    cold = [sim.simulate(op300, g).max_dq_q0 for g in (31.0, 31.4, 31.2)]
    with sim.warm_starts():
        warm = [sim.simulate(op300, g).max_dq_q0 for g in (31.0, 31.4, 31.2)]
    assert np.max(np.abs(np.array(warm) - cold)) < 1e-10
    assert [sim.simulate(op300, g).max_dq_q0 for g in (31.0, 31.4, 31.2)] == cold  # outside: no memory


def test_the_former_path_is_callable_and_agrees(scenario, sim, op300):
    before = Simulator(scenario.vehicle, scenario.env, scenario.wind,
                       dataclasses.replace(sim.settings, integration=Integration(0.005, 2, 100), legacy=True))
    assert before.model.structure.legacy and before.model.library != sim.model.library
    assert abs(before.simulate(op300, 31.7).max_dq_q0 - sim.simulate(op300, 31.7).max_dq_q0) < 1e-6


@pytest.fixture(params=["lanes, linearised contact", "one by one, profile pair"])
def march_sim(request):
    """The batched march has two paths: the lanes (the linearised contact) and, for a profile pair, whose
    tables the lane writer cannot call, one history after another (``Simulator._march_one_by_one``)."""
    return request.getfixturevalue("linear_sim" if request.param.startswith("lanes") else "sim")


@pytest.mark.parametrize("k", [1, LANES + 3])
def test_the_batched_march_agrees_with_single_histories(march_sim, op300, k):
    p = march_sim.parameters(op300)
    eq = march_sim.equilibrium(op300, 25.0)
    rng = np.random.default_rng(k)
    wind = 25.0 + np.cumsum(rng.normal(0.0, 0.05, (k, 301)), axis=1)
    wind[:, 0] = 25.0
    starts = np.repeat(eq.state[None, :], k, axis=0)
    starts[:, 23] += rng.normal(0.0, 1e-3, k)  # each history its own start (a small car-body sway rate)
    march = march_sim.march_batch(op300, wind, starts)
    assert march.wheel_loads_n.shape == (k, 8, 301) and march.finite.all()
    for i in range(k):
        single, _ = march_sim.integrate(p, starts[i], wind[i], eq.wheel_loads_n)
        assert np.max(np.abs(march.wheel_loads_n[i, :, 1:] - single[:, 1:])) < 1e-6 * march_sim.q0_n
    batch = march_sim.assess_batch(op300, wind, starts)
    h = march_sim.model.structure.macro_dt_s
    for i in range(k):
        single, _ = march_sim.integrate(p, starts[i], wind[i], eq.wheel_loads_n)
        single[:, 0] = march.wheel_loads_n[i, :, 0]  # sample 0: from the start state under the first sample
        filtered = lowpass(unloading(single, march_sim.q0_n), 1.0 / h, march_sim.env.filter_hz, march_sim.env.filter_order)
        assert abs(batch.max_dq_q0[i] - np.max(filtered)) < 1e-9


def test_a_history_that_blows_up_is_flagged(march_sim, op300):
    eq = march_sim.equilibrium(op300, 25.0)
    wind = np.full((2, 101), 25.0)
    starts = np.repeat(eq.state[None, :], 2, axis=0)
    starts[1, :23] += 10.0  # metres off the rails: the stiff contact explodes
    batch = march_sim.assess_batch(op300, wind, starts)
    assert batch.march.finite[0] and not batch.march.finite[1]
    assert math.isfinite(batch.max_dq_q0[0]) and math.isnan(batch.max_dq_q0[1]) and batch.bogie[1] == 0


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_the_filter_is_scipys(order):
    rng = np.random.default_rng(order)
    x = rng.normal(size=(3, 500)) + np.linspace(0.0, 5.0, 500)
    for cutoff_hz, sample_hz in ((2.0, 100.0), (5.0, 200.0)):
        ref = signal.sosfiltfilt(signal.butter(order, cutoff_hz, fs=sample_hz, output="sos"), x, axis=-1)
        assert np.max(np.abs(sosfiltfilt(butter_sos(order, cutoff_hz, sample_hz), x) - ref)) < 1e-12
    sos = signal.butter(2, 2.0, fs=100.0, output="sos")
    assert np.array_equal(sosfiltfilt(sos, x), signal.sosfiltfilt(sos, x, axis=-1))  # same sections: same bits
    with pytest.raises(ValueError, match="padlen"):
        sosfiltfilt(sos, x[:, :9])  # 3 × ntaps = 9 samples of padding need a longer signal


def test_pchip_and_brentq_are_scipys(scenario):
    table = scenario.vehicle.model_coefficients()
    rng = np.random.default_rng(5)
    cases = [(table.beta_deg, table.curve(c)) for c in table.curves]
    cases += [(np.sort(rng.uniform(0.0, 90.0, 9)), rng.normal(size=9)) for _ in range(10)]
    for x, y in cases:
        ref, mine = PchipInterpolator(x, y), Pchip(x, y)
        for v in np.linspace(x[0] - 5.0, x[-1] + 5.0, 97):
            assert mine(v) == float(ref(v))
    for f, a, b, xtol in ((lambda u: u ** 3 - 2 * u - 5, 2.0, 3.0, 1e-12), (lambda u: math.cos(u) - u, 0.0, 1.0, 1e-9),
                          (lambda u: math.exp(u) - 10.0, 0.0, 5.0, 1e-3), (lambda u: math.tanh(50 * (u - 0.31)),
                                                                            -1.0, 1.0, 1e-9)):
        assert brentq(f, a, b, xtol=xtol) == optimize.brentq(f, a, b, xtol=xtol)


def test_the_cache_index_loads_the_same_library_without_the_symbolic_model(sim):
    again = VehicleModel(sim.model.structure)
    assert again.library == sim.model.library
    assert again._symbolic is None  # found through the index
    assert again.symbolic["rhs"].n_instructions() == sim.model.symbolic["rhs"].n_instructions()


def test_a_cwc_search_is_the_same_in_any_order(scenario, sim):
    """Warm starts live in one search: a point's CWC does not depend on what the process did before."""
    job = CwcJob(scenario.vehicle, scenario.env, scenario.wind, scenario.settings)
    a, b = GridPoint(0.0, 90.0, 300.0, "C"), GridPoint(0.0, 90.0, 250.0, "V")
    first = solve_point(PointTask(job, a, 30.0, 30.0))
    solve_point(PointTask(job, b, 30.0, 33.0))
    assert solve_point(PointTask(job, a, 30.0, 30.0)).cwc_ms == first.cwc_ms
    op = OperatingPoint.from_kmh(300, 90)
    assert sim.simulate(op, 31.7).max_dq_q0 == sim.simulate(op, 31.7).max_dq_q0
