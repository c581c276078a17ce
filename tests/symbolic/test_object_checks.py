"""Objects made in Python refuse fields that do not fit together, with the field below the object and the rule."""

from __future__ import annotations

from dataclasses import replace

import pytest
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.parameters import Environment
from crosswind.symbolic.quantities import Invalid
from crosswind.symbolic.wind import ChineseHatGust, TurbulentWind


def _refused(build, field: str, expected: str):
    with pytest.raises(Invalid) as exc:
        build()
    assert exc.value.field == field and expected in exc.value.expected
    return exc.value


def test_coefficient_yaw_angles_must_increase(scenario):
    aero = scenario.vehicle.aerodynamics
    beta = list(aero.beta_deg)
    beta[3] = beta[2]
    err = _refused(lambda: replace(aero, beta_deg=tuple(beta)), "beta_deg[3]", "strictly increasing yaw angles")
    assert err.found == beta[2]


def test_coefficient_grid_must_cover_the_quadrant(scenario):
    aero = scenario.vehicle.aerodynamics
    half = tuple(b for b in aero.beta_deg if b <= 60)
    curves = {c: aero.curves[c][:len(half)] for c in COEFFICIENTS}
    err = _refused(lambda: replace(aero, beta_deg=half, curves=curves), "beta_deg", "a grid covering 0 to 90 degrees")
    assert err.found == f"0 to {half[-1]:g}"


def test_coefficient_curves_need_one_value_per_point(scenario):
    aero = scenario.vehicle.aerodynamics
    curves = {**aero.curves, COEFFICIENTS[1]: aero.curves[COEFFICIENTS[1]][:-1]}
    n = len(aero.beta_deg)
    err = _refused(lambda: replace(aero, curves=curves), COEFFICIENTS[1], f"{n} values (one per table point)")
    assert err.found == f"{n - 1} values"


def test_bump_stop_needs_one_force_per_deflection(scenario):
    v = scenario.vehicle
    stop = replace(v.bump_stop, force_n=v.bump_stop.force_n[:-1])
    _refused(lambda: replace(v, bump_stop=stop), "bump_stop.force_n", f"{len(v.bump_stop.deflection_m)} values")


def test_bump_stop_deflections_start_at_rest_and_increase(scenario):
    v = scenario.vehicle
    xs = (0.01, *v.bump_stop.deflection_m[1:])
    err = _refused(lambda: replace(v, bump_stop=replace(v.bump_stop, deflection_m=xs)), "bump_stop.deflection_m",
                   "at least two strictly increasing deflections starting at 0")
    assert err.found == list(xs)


def test_bump_stop_forces_start_at_zero_and_never_fall(scenario):
    v = scenario.vehicle
    fs = (*v.bump_stop.force_n[:-1], v.bump_stop.force_n[-2] - 1.0)
    _refused(lambda: replace(v, bump_stop=replace(v.bump_stop, force_n=fs)), "bump_stop.force_n",
             "non-decreasing forces starting at 0")


def test_bogie_spacing_at_least_the_wheelbase(scenario):
    v = scenario.vehicle
    bogie = replace(v.bogie, centre_spacing_m=0.9 * v.bogie.wheelbase_m)
    err = _refused(lambda: replace(v, bogie=bogie), "bogie.centre_spacing_m",
                   f"at least the wheelbase ({v.bogie.wheelbase_m:g} m)")
    assert err.found == pytest.approx(0.9 * v.bogie.wheelbase_m)


def test_bogies_within_the_car_body(scenario):
    v = scenario.vehicle
    bogie = replace(v.bogie, centre_spacing_m=1.5 * v.car_body.length_m)
    _refused(lambda: replace(v, bogie=bogie), "bogie.centre_spacing_m",
             f"bogies within the car body ({v.car_body.length_m:g} m long)")


def test_calibration_scaling_keeps_a_valid_vehicle(scenario):
    """What calibration varies (the bump-stop factor, masses, the coefficient curves) is never refused."""
    v = scenario.vehicle
    scaled = replace(v, bump_stop=replace(v.bump_stop, scale=1.25), car_body=replace(v.car_body, mass_kg=4e4),
                     aerodynamics=v.aerodynamics.scaled({c: 1.2 for c in COEFFICIENTS}))
    assert scaled.bump_stop.scale == 1.25 and scaled.final_coefficients().beta_deg == v.aerodynamics.beta_deg


def test_wind_model_history_must_fit_in_memory():
    (field, expected, found), = ChineseHatGust(decay_constant=1e-3).problems()
    assert field == ", ".join(ChineseHatGust().constants())
    assert expected.startswith("constants whose gust history stays below 2e+06 samples (at 80 m/s and 108 km/h")
    assert found == "6.98e+06 samples"
    assert not ChineseHatGust().problems() and not TurbulentWind().problems()


def test_filter_cutoff_below_the_nyquist_frequency():
    (field, expected, found), = Environment(filter_hz=60.0).problems()  # the default integration: 10 ms
    assert (field, expected, found) == ("filter_hz", "a cutoff below the Nyquist frequency of the 100 Hz samples "
                                        "(50 Hz)", 60.0)
    assert not Environment(filter_hz=60.0).problems(0.005) and not Environment(filter_hz=None).problems(0.01)


def test_a_simulator_refuses_a_filter_its_samples_cannot_carry(scenario):
    # a Python-made environment never meets the wind file's check: without this the run gave 2e+289
    env = replace(scenario.env, filter_hz=80.0)
    with pytest.raises(Invalid, match="Nyquist") as err:
        replace(scenario, env=env).simulator()
    assert err.value.field == "filter_hz" and str(err.value).endswith("found 80.0")


def test_yaw_angles_given_as_an_array_are_checked_like_a_tuple(scenario):
    import numpy as np

    aero = scenario.vehicle.aerodynamics
    assert replace(aero, beta_deg=np.asarray(aero.beta_deg)).curves == aero.curves
    err = _refused(lambda: replace(aero, beta_deg=np.asarray(aero.beta_deg)[::-1]), "beta_deg[1]",
                   "strictly increasing")
    assert "found" in str(err) and not str(err).startswith(":")


def test_a_scenario_made_in_python_says_so_where_reports_name_its_files(scenario):
    from crosswind.symbolic.scenario import MADE_IN_PYTHON, Scenario

    made = Scenario(scenario.vehicle, scenario.wind, scenario.env)
    assert made.vehicle_file == made.wind_file == MADE_IN_PYTHON == "(made in Python)"
