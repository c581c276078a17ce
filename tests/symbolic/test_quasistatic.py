"""The quasi-static three-mass model (vehicle.md §7), assembled from the elements' counterparts."""

from __future__ import annotations

import dataclasses

import pytest
from crosswind.symbolic import OperatingPoint, quasistatic


def test_no_wind_on_straight_track_unloads_nothing(scenario):
    r = quasistatic.unloading(scenario.vehicle, scenario.env, OperatingPoint.from_kmh(300, 90), 0.0)
    assert (r.front, r.rear, r.vehicle) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_the_stages_sum_their_elements(scenario):
    v = scenario.vehicle
    st = quasistatic.stages(v)
    assert st["primary"].lateral_stiffness_n_m == 4 * v.primary.lateral_stiffness_per_axle_box_n_m
    assert st["primary"].roll_stiffness_nm_rad == pytest.approx(
        v.primary.vertical_stiffness_per_bogie_n_m * v.primary.half_spacing_m**2)
    assert st["secondary"].lateral_stiffness_n_m == v.secondary.lateral_stiffness_per_bogie_n_m
    assert len(st["secondary"].laws) == 1  # the bump stop
    bar = dataclasses.replace(v, secondary=dataclasses.replace(v.secondary, anti_roll_stiffness_per_bogie_nm_rad=1e6))
    assert quasistatic.stages(bar)["secondary"].roll_stiffness_nm_rad == pytest.approx(
        st["secondary"].roll_stiffness_nm_rad + 1e6)


def test_the_whole_vehicle_balance_by_hand_without_compliance(scenario):
    """Stiff suspension: ΔQ/Q0 = M_lee / (b0·m·g) per bogie share, the textbook roll balance."""
    v = scenario.vehicle
    stiff = dataclasses.replace(
        v, primary=dataclasses.replace(v.primary, lateral_stiffness_per_axle_box_n_m=1e15,
                                       vertical_stiffness_per_bogie_n_m=1e15),
        secondary=dataclasses.replace(v.secondary, lateral_stiffness_per_bogie_n_m=1e15,
                                      vertical_stiffness_per_bogie_n_m=1e15))
    op = OperatingPoint.from_kmh(300, 90)
    loads = quasistatic.steady_loads(stiff, scenario.env, op, 25.0)
    r = quasistatic.unloading(stiff, scenario.env, op, 25.0)
    by_hand = loads.lee_rail_moment_nm / (v.wheelset.contact_half_distance_m * v.total_mass_kg * 9.81)
    assert r.vehicle == pytest.approx(by_hand, rel=1e-9)


def test_more_mass_less_unloading_more_moment_more(scenario):
    op = OperatingPoint.from_kmh(300, 90)
    v = scenario.vehicle
    base = quasistatic.unloading(v, scenario.env, op, 25.0).max_dq_q0
    heavy = dataclasses.replace(v, car_body=dataclasses.replace(v.car_body, mass_kg=1.1 * v.car_body.mass_kg))
    strong = dataclasses.replace(v, aero_scale={**v.aero_scale, "C_Mx": 1.2})
    assert quasistatic.unloading(heavy, scenario.env, op, 25.0).max_dq_q0 < base
    assert quasistatic.unloading(strong, scenario.env, op, 25.0).max_dq_q0 > base
