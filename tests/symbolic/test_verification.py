"""The verification tests of vehicle.md §8 (numbered as there), with the spec's tolerances."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from crosswind.symbolic import Integration, OperatingPoint, SimulationSettings, Simulator
from crosswind.symbolic import quasistatic as qs
from crosswind.symbolic.cwc import critical_gust
from crosswind.symbolic.equilibrium import newton_static
from crosswind.symbolic.layout import COORDINATES, N_DOF
from crosswind.symbolic.reference import reference_max_unloading


def test_1_straight_track_no_wind_is_static(sim, op300):
    p = sim.parameters(op300)
    loads = np.asarray(sim.model.functions["aero"](0.0, p)[0]).ravel()
    xdot, wheel = (np.asarray(o).ravel() for o in sim.model.functions["rhs"](np.zeros(2 * N_DOF), loads, p))
    assert np.max(np.abs(xdot)) < 1e-12  # smooth-law epsilons leave ~1e-17
    q0 = sim.vehicle.static_wheel_load_n
    assert np.max(np.abs(wheel / q0 - 1.0)) < 1e-12
    weight = sim.vehicle.total_mass_kg * sim.env.gravity_ms2
    assert abs(wheel.sum() / weight - 1.0) < 1e-9
    # and it stays there: a run through a zero gust keeps every wheel load static
    result = sim.simulate(op300, 0.0, duration_s=1.0)
    assert np.max(np.abs(result.wheel_loads_n / q0 - 1.0)) < 1e-9


def _mirror_state(x):
    """Wind from the other side: lateral, roll and yaw coordinates change sign."""
    sign = np.array([1.0 if c.split(".")[1] in ("z", "pitch") else -1.0 for c in COORDINATES] * 2)
    return sign * x


MIRROR_LOADS = np.array([-1.0, 1.0, -1.0, 1.0, -1.0])  # F_y, F_z, M_x, M_y, M_z


def test_2_mirror_symmetry(sim, op300):
    p = sim.parameters(op300)
    fns = sim.model.functions
    loads = np.asarray(fns["aero"](28.0, p)[0]).ravel()
    q, ok, _ = newton_static(fns["statics"], np.zeros(N_DOF), loads, p)
    qm, okm, _ = newton_static(fns["statics"], np.zeros(N_DOF), MIRROR_LOADS * loads, p)
    assert ok and okm
    wheel = np.asarray(fns["statics"](q, loads, p)[2]).ravel()
    wheel_m = np.asarray(fns["statics"](qm, MIRROR_LOADS * loads, p)[2]).ravel()
    swap = np.arange(8).reshape(4, 2)[:, ::-1].ravel()  # a <-> b on every wheelset
    assert np.allclose(wheel_m, wheel[swap], rtol=1e-9, atol=1e-6)
    assert np.allclose(qm, _mirror_state(np.concatenate([q, q]))[:N_DOF], atol=1e-12)
    # the dynamics too: at an arbitrary state the mirrored state has the mirrored rate
    rng = np.random.default_rng(3)
    x = np.concatenate([q, np.zeros(N_DOF)]) + 1e-3 * rng.standard_normal(2 * N_DOF)
    xdot = np.asarray(fns["rhs"](x, loads, p)[0]).ravel()
    xdot_m = np.asarray(fns["rhs"](_mirror_state(x), MIRROR_LOADS * loads, p)[0]).ravel()
    assert np.allclose(xdot_m, _mirror_state(xdot), rtol=1e-9, atol=1e-9)


# 35 m/s steady overturns at 90°; at 120 km/h from 150° the 45-60 m/s winds overtake the train (yaw 104-122°):
# the wind from behind, where the quasi-static model's PCHIP and the model's spline read the table's 90-180° half
@pytest.mark.parametrize("speed_kmh, wind_angle_deg, winds_ms", [(300, 90.0, (10.0, 15.0, 20.0, 25.0, 30.0)),
                                                                  (300, 60.0, (10.0, 15.0, 20.0, 25.0, 30.0)),
                                                                  (120, 150.0, (45.0, 50.0, 55.0, 60.0))])
def test_3_steady_wind_matches_quasi_static(scenario, sim, speed_kmh, wind_angle_deg, winds_ms):
    op = OperatingPoint.from_kmh(speed_kmh, wind_angle_deg)
    margins = []
    for wind in winds_ms:
        (front, rear, average), eq = sim.steady_unloading(op, wind)
        assert eq.status == "ok"
        ref = qs.unloading(scenario.vehicle, scenario.env, op, wind)
        assert abs(average / ref.vehicle - 1.0) < 0.05, (wind, average, ref.vehicle)
        assert front <= ref.front + 0.02, (wind, front, ref.front)
        margins.append(ref.front - front)
    # the three-mass split is the conservative side: say by how much
    print(f"beta_w {wind_angle_deg:g}: MBD front bogie below the three-mass value by "
          f"{min(margins):.3f} to {max(margins):.3f}")


@pytest.mark.parametrize("anc", [0.5, 1.0])
def test_4_curve_without_wind_matches_quasi_static(linear_scenario, linear_sim, anc):
    """The three-mass model keeps the contact points at ±b0: it is the linearised contact's counterpart (with
    the S1002 / 60E1 pair the contact points shift and the curve unloads the inner wheels 5-6 % more)."""
    scenario, sim = linear_scenario, linear_sim
    op = OperatingPoint.from_kmh(300, 90, anc, 0.150)
    (front, rear, average), eq = sim.steady_unloading(op, 0.0)
    ref = qs.unloading(scenario.vehicle, scenario.env, op, 0.0)
    assert front > 0.05  # inner (windward-side) wheels are unloaded
    for mbd in (front, rear):
        assert abs(mbd / ref.vehicle - 1.0) < 0.05, (mbd, ref.vehicle)


def test_5_bounce_frequency(sim, op300):
    p = sim.parameters(op300)
    statics = sim.model.functions["statics"]
    jac = np.asarray(statics(np.zeros(N_DOF), np.zeros(5), p)[1])  # d(acc)/dq = -M⁻¹K
    eigval, eigvec = np.linalg.eig(-jac)
    iz = COORDINATES.index("car_body.z")
    mode = int(np.argmax(np.abs(eigvec[iz, :]) / np.linalg.norm(eigvec, axis=0)))
    f_model = np.sqrt(eigval[mode].real) / (2 * np.pi)
    f_formula = sim.vehicle.bounce_frequency_hz()
    assert abs(f_model / f_formula - 1.0) < 0.03, (f_model, f_formula)


def test_6_step_size_convergence(scenario, sim, op300):
    fine = Simulator(scenario.vehicle, scenario.env, scenario.wind,
                     SimulationSettings(Integration(dt_s=sim.settings.integration.dt_s / 2, substeps=2 * sim.settings.integration.substeps)))
    coarse_value = sim.simulate(op300, 31.7).max_dq_q0
    fine_value = fine.simulate(op300, 31.7).max_dq_q0
    assert abs(coarse_value - fine_value) < 1e-3


def test_7_compiled_vm_and_adaptive_reference(scenario, sim, op300):
    assert sim.model.backend == "compiled"
    vm = scenario.simulator("vm")
    assert vm.model.backend == "vm"
    a = sim.simulate(op300, 31.7)
    b = vm.simulate(op300, 31.7)
    assert abs(a.max_dq_q0 - b.max_dq_q0) < 1e-10
    assert np.max(np.abs(a.wheel_loads_n - b.wheel_loads_n)) / sim.vehicle.static_wheel_load_n < 1e-10
    ref, _ = reference_max_unloading(sim, op300, 31.7)
    assert abs(a.max_dq_q0 - ref) < 1e-3


#: ten points spread over the 77-point table, each at (about) its CWC: (a_nc, beta_w, km/h, gust m/s)
SPREAD = [(0.0, 90, 160, 40.1), (0.0, 90, 280, 32.1), (0.0, 90, 360, 29.4), (0.0, 80, 320, 30.4),
          (0.0, 60, 280, 34.4), (0.0, 60, 360, 32.1), (0.0, 40, 320, 42.5), (0.5, 90, 280, 29.8),
          (0.5, 90, 360, 27.4), (1.0, 90, 320, 26.2)]


@pytest.mark.parametrize("anc, wind_angle_deg, speed_kmh, gust_ms", SPREAD)
def test_the_fixed_step_scheme_agrees_with_bdf_over_the_table(scenario, sim, anc, wind_angle_deg, speed_kmh,
                                                               gust_ms):
    """RK4 at the default step (10 ms since issue 18) against BDF at rtol 1e-8: max ΔQ/Q0 within 1e-4."""
    op = OperatingPoint.from_kmh(speed_kmh, wind_angle_deg, anc, scenario.env.default_cant_m)
    fixed = sim.simulate(op, gust_ms).max_dq_q0
    reference, _ = reference_max_unloading(sim, op, gust_ms, rtol=1e-8)
    assert abs(fixed - reference) < 1e-4, (fixed, reference)


def _cwc(simulator, op):
    limit = simulator.env.unloading_limit

    def response(u):
        r = simulator.simulate(op, u)
        return r.max_dq_q0, r.bogie

    return critical_gust(response, limit, 30.0).cwc_ms


def test_8_monotonicity(scenario, sim, op300):
    values = [sim.simulate(op300, u).max_dq_q0 for u in (20.0, 25.0, 30.0, 33.0)]
    assert np.all(np.diff(values) > 0), values
    cwc = [_cwc(sim, OperatingPoint.from_kmh(300, 90, anc, 0.150)) for anc in (0.0, 0.5, 1.0)]
    assert np.all(np.diff(cwc) < 0), cwc
    heavy = dataclasses.replace(scenario.vehicle, car_body=dataclasses.replace(
        scenario.vehicle.car_body, mass_kg=1.1 * scenario.vehicle.car_body.mass_kg))
    heavy_sim = Simulator(heavy, scenario.env, scenario.wind)
    assert _cwc(heavy_sim, op300) > cwc[0]


def test_algebraic_loop_choice_is_immaterial(scenario, sim, op300):
    """vehicle.md §5: one more fixed-point pass on the wheel loads changes max ΔQ/Q0 by < 1e-3."""
    iterated = Simulator(scenario.vehicle, scenario.env, scenario.wind, SimulationSettings(Integration(load_iterations=1)))
    assert abs(iterated.simulate(op300, 31.7).max_dq_q0 - sim.simulate(op300, 31.7).max_dq_q0) < 1e-3


def test_equilibrium_start_matches_ramp_and_hold(linear_sim, op300):
    """vehicle.md §6: starting in equilibrium equals a long ramp to the mean wind and a hold.

    On the linearised contact.  With the S1002 / 60E1 pair the equilibrium under the mean wind is stable (the
    CWC's start) but not the only attractor: from the ramp's start at rest the front bogie settles into a
    hunting limit cycle (lateral wheelset amplitude about 2-3 mm at 300 km/h, 24 m/s), and the gust from
    there reads max ΔQ/Q0 about 0.01 lower (README, "The wheel-rail contact")."""
    sim = linear_sim
    gust = 31.7
    direct = sim.simulate(op300, gust)
    h = sim.model.structure.macro_dt_s
    ramp_s, hold_s = 4.0, 6.0
    t_pre = np.arange(int(round((ramp_s + hold_s) / h))) * h
    mean = sim.history(op300, gust).equilibrium_wind_ms
    pre = mean * np.clip(t_pre / ramp_s, 0.0, 1.0)
    gust_part = direct.wind_ms
    wind = np.concatenate([pre, gust_part])
    p = sim.parameters(op300)
    q0 = sim.vehicle.static_wheel_load_n
    wheel, _ = sim.integrate(p, np.zeros(2 * N_DOF), wind, np.full(8, q0))
    from crosswind.symbolic.assessment import lowpass, unloading

    dq = lowpass(unloading(wheel, q0), 1.0 / h, sim.env.filter_hz, sim.env.filter_order)
    ramped = dq[:, len(pre) + int(0.5 / h):].max()  # after the hold, through the gust
    assert abs(ramped - direct.max_dq_q0) < 1e-3


def test_no_equilibrium_is_a_result_not_an_error(scenario):
    weak = dataclasses.replace(scenario.vehicle, aero_scale={c: 3.0 for c in scenario.vehicle.aero_scale})
    sim = Simulator(weak, scenario.env, scenario.wind)
    result = sim.simulate(OperatingPoint.from_kmh(300, 90), 45.0)
    assert result.status == "no-equilibrium"
    assert result.max_dq_q0 == 1.0
