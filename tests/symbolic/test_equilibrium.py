"""The equilibrium under a steady wind (vehicle.md §6): Newton, continuation, overturning as a result."""

from __future__ import annotations

import dataclasses

import numpy as np
from crosswind.symbolic import OperatingPoint, Simulator
from crosswind.symbolic.equilibrium import TOL_ACC, newton_static, solve_equilibrium
from crosswind.symbolic.layout import N_DOF


def test_moderate_wind_is_solved_directly_to_the_tolerance(sim, op300):
    p = sim.parameters(op300)
    eq = solve_equilibrium(sim.model, p, 20.0, sim.q0_n)
    assert eq.status == "ok" and eq.method == "newton"
    loads = np.asarray(sim.model.functions["aero"](20.0, p)[0]).ravel()
    acc = np.asarray(sim.model.functions["statics"](eq.q, loads, p)[0]).ravel()
    assert np.max(np.abs(acc)) < TOL_ACC
    assert eq.q[0] > 0  # the car body sways leeward (+y)
    # total wheel load still carries the weight (wind adds lift, not weight)
    assert 0.9 < eq.wheel_loads_n.sum() / (sim.vehicle.total_mass_kg * 9.81) < 1.0


def test_a_warm_start_converges_in_few_iterations(sim, op300):
    p = sim.parameters(op300)
    cold = solve_equilibrium(sim.model, p, 26.0, sim.q0_n)
    warm = solve_equilibrium(sim.model, p, 26.0, sim.q0_n, q_start=cold.q)
    assert warm.iterations <= 1 and np.allclose(warm.q, cold.q, atol=1e-9)


def test_newton_reports_failure_instead_of_a_wrong_answer(sim, op300):
    p = sim.parameters(op300)
    loads = np.asarray(sim.model.functions["aero"](28.0, p)[0]).ravel()
    q, ok, it = newton_static(sim.model.functions["statics"], np.zeros(N_DOF), loads, p, max_iter=1)
    assert not ok and it == 1


def test_overturning_under_the_mean_wind_is_no_equilibrium(scenario):
    weak = dataclasses.replace(scenario.vehicle, aero_scale={c: 3.0 for c in scenario.vehicle.aero_scale})
    sim = Simulator(weak, scenario.env, scenario.wind)
    eq = sim.equilibrium(OperatingPoint.from_kmh(300, 90), 35.0)
    assert eq.status == "no-equilibrium"
    assert np.max(1 - (eq.wheel_loads_n[1::2].reshape(2, 2).sum(1)) / (2 * sim.q0_n)) >= 1.0
