"""Design space: bounds from the rules of data.md §2, the unit-cube mapping, the frequency band."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from crosswind.optimise.bayesopt import BOSettings, run
from crosswind.optimise.log import EvaluationLog
from crosswind.optimise.screening import sample as morris_sample
from crosswind.optimise.space import DesignVariable
from crosswind.optimise.stage2 import Stage2Settings
from crosswind.symbolic.parameters import bounce_frequency_hz
from crosswind.symbolic.quantities import Invalid


def test_24_candidates_with_their_bound_rules(calibration):
    space = calibration.space
    assert space.dim == 24
    v = {d.name: d for d in space.variables}
    for c in ("C_Fx", "C_Fy", "C_Fz", "C_Mx", "C_My", "C_Mz"):
        assert (v[c].lower, v[c].nominal, v[c].upper) == pytest.approx((0.6, 1.0, 1.4))
    assert (v["delta_b"].lower, v["delta_b"].upper) == pytest.approx((0.75, 1.25))
    assert (v["M_c"].lower, v["M_c"].upper) == pytest.approx((0.85 * 54840, 1.15 * 54840))
    assert (v["h_c"].lower, v["h_c"].upper) == pytest.approx((1.5, 1.75))
    assert (v["k_v2"].lower, v["k_v2"].upper) == pytest.approx((700000, 2452000))
    assert (v["I_yb"].lower, v["I_yb"].upper) == pytest.approx((1449, 5168))  # nominal on a fleet bound
    assert v["h_b"].upper == v["h_b"].nominal == 0.65  # one-sided interval
    assert v["M_c"].field == "car_body.mass_kg" and v["C_Mx"].field == "aero_scale.C_Mx"


def test_unit_cube_round_trip_and_vehicle(calibration):
    space = calibration.space
    rng = np.random.default_rng(0)
    for u in rng.random((20, space.dim)):
        assert np.allclose(space.to_unit(space.to_physical(u)), u, atol=1e-14)
    assert np.allclose(space.to_physical(space.nominal_unit()), [d.nominal for d in space.variables])
    u = rng.random(space.dim)
    values = space.named_values(u)
    vehicle = space.vehicle(u)
    assert vehicle.car_body.mass_kg == pytest.approx(values["M_c"])
    assert vehicle.secondary.vertical_stiffness_per_bogie_n_m == pytest.approx(values["k_v2"])
    assert vehicle.aero_scale["C_Mx"] == pytest.approx(values["C_Mx"])
    assert vehicle.bump_stop.scale == pytest.approx(values["delta_b"])
    assert vehicle.wheelset == calibration.space.baseline.wheelset  # untouched groups stay


def test_subspace_keeps_the_others_at_nominal(calibration):
    sub = calibration.space.with_active(["C_Mx", "M_c"])
    assert sub.dim == 2 and sub.active == ("C_Mx", "M_c")
    v = sub.vehicle(np.array([1.0, 0.0]))
    assert v.aero_scale["C_Mx"] == pytest.approx(1.4) and v.car_body.mass_kg == pytest.approx(46614)
    assert v.bogie.mass_kg == 3150 and v.aero_scale["C_Fz"] == 1.0
    with pytest.raises(ValueError, match="unknown"):
        calibration.space.with_active(["nope"])


def test_frequency_band_is_a_real_constraint_and_samplers_respect_it(calibration):
    space = calibration.space
    assert space.frequency_hz(space.nominal_unit()) == pytest.approx(calibration.space.baseline.bounce_frequency_hz())
    # by hand: K_eq = 2·9.68e6·1.79e6/(9.68e6 + 1.79e6) = 3.0210e6 N/m, f = sqrt(K_eq/54840)/2π = 1.1813 Hz
    assert space.frequency_hz(space.nominal_unit()) == pytest.approx(bounce_frequency_hz(9.68e6, 1.79e6, 54840))
    assert bounce_frequency_hz(9.68e6, 1.79e6, 54840) == pytest.approx(1.1813, abs=5e-4)
    # soft springs on a heavy body: below 0.75 Hz, so some corners are infeasible
    corner = space.to_unit([d.nominal for d in space.variables])
    i = {d.name: k for k, d in enumerate(space.variables)}
    corner[i["k_v1"]], corner[i["k_v2"]], corner[i["M_c"]] = 0.0, 0.0, 1.0
    assert not space.feasible(corner) and space.violation(corner) > 0
    rng = np.random.default_rng(1)
    raw = rng.random((2000, space.dim))
    assert 0 < sum(not space.feasible(u) for u in raw) < 2000  # the band cuts the box
    x = morris_sample(space, trajectories=10, levels=4, seed=3)
    assert x.shape == (10 * 25, 24) and all(space.feasible(u) for u in x)


def test_bo_samples_and_proposals_stay_in_the_band(calibration, tmp_path):
    """The initial design and every proposal, on the real constraint, pushed towards the corner that breaks it."""
    space = calibration.space.with_active(["M_c", "k_v1", "k_v2", "C_Mx"])

    def soft_heavy(points):  # minimum at heavy body, soft springs: outside the band
        return [(float(1 - p[0] + p[1] + p[2] + 0.1 * p[3]), {}) for p in points]

    result = run(soft_heavy, space.dim, BOSettings(budget=16, initial_points=8, seed=4),
                 EvaluationLog(tmp_path / "log.jsonl"), space.feasible, space.violation)
    assert len(result.entries) == 16
    assert all(space.feasible(np.array(e.x_unit)) for e in result.entries)
    lo = calibration.space.frequency_band_hz[0]
    best_hz = space.frequency_hz(np.array(result.best.x_unit))
    assert lo <= best_hz < 1.0  # pushed from 1.18 Hz towards the band's edge, never past it


def test_feasibility_vectorised_agrees_with_the_pointwise_check(calibration):
    space = calibration.space
    raw = np.random.default_rng(5).random((500, space.dim))
    assert np.array_equal(space.feasible_many(raw), np.array([space.feasible(u) for u in raw]))
    assert np.allclose(space.frequencies_hz(raw), [space.frequency_hz(u) for u in raw], rtol=1e-13)


def test_paths_reach_fields_scale_factors_and_knot_factors(calibration):
    from crosswind.optimise.space import apply_values, nominal_value, path_kind
    from crosswind.symbolic.parameters import AeroKnots

    base = calibration.space.baseline
    assert [path_kind(f) for f in ("car_body.mass_kg", "aero_scale.C_Mx", "aero_knots.C_Mx[3]")] == \
        ["field", "scale", "knot"]
    for bad in ("car_body.colour", "aero_scale.C_Qx", "aero_knots.C_Mx", "nothing.mass_kg"):
        with pytest.raises((ValueError, KeyError)):
            nominal_value(base, bad)
    with pytest.raises(ValueError, match="no knot factors"):
        apply_values(base, {"aero_knots.C_Mx[0]": 1.1})
    knotted = dataclasses.replace(base, aero_knots=AeroKnots.identity((10.0, 20.0, 30.0), ("C_Mx", "C_Fy")))
    moved = apply_values(knotted, {"aero_knots.C_Mx[1]": 1.2, "aero_scale.C_Fy": 0.9, "car_body.mass_kg": 50000.0})
    assert moved.aero_knots.factors["C_Mx"] == (1.0, 1.2, 1.0) and moved.aero_scale["C_Fy"] == 0.9
    assert moved.car_body.mass_kg == 50000.0
    assert moved.aerodynamics == base.aerodynamics  # the original table stays beside the factors
    # the model's table: knot factors applied at the union of table and knot angles
    table = moved.model_coefficients()
    assert set(base.aerodynamics.beta_deg) <= set(table.beta_deg)
    i20 = table.beta_deg.index(20.0)
    assert table.curves["C_Mx"][i20] == pytest.approx(1.2 * base.aerodynamics.curves["C_Mx"][4])
    assert table.curves["C_Fz"] == tuple(base.aerodynamics.values_at("C_Fz", table.beta_deg))


def test_objects_made_in_python_refuse_what_a_file_would(calibration):
    """The checks a calibration file gets are the objects' own: bounds, band, stage-2 knots and coefficients."""
    m_c = DesignVariable.around("M_c", "car_body.mass_kg", 54840.0, relative=0.15)
    assert (m_c.lower, m_c.upper) == pytest.approx((46614.0, 63066.0)) and m_c.rule == "±15 %"
    with pytest.raises(Invalid, match="fraction below 1") as err:
        DesignVariable.around("M_c", "car_body.mass_kg", 54840.0, relative=1.5)
    assert err.value.field == "relative"
    with pytest.raises(Invalid, match="some width"):
        DesignVariable.around("r_v1", "primary.vertical_damping_per_bogie_ns_m", 40000.0, fleet=[40000.0])
    with pytest.raises(Invalid, match="bounds within"):  # a fleet mass in tonnes
        DesignVariable.around("M_b", "bogie.mass_kg", 3150.0, fleet=[2.4])
    assert DesignVariable("C_Mx@15", "aero_knots.C_Mx[2]", 1.0, 0.96, 1.04, "box").span == pytest.approx(0.08)
    with pytest.raises(Invalid, match="containing the baseline") as err:
        dataclasses.replace(calibration.space, frequency_band_hz=(1.3, 1.4))
    assert err.value.field == "frequency_band_hz"
    with pytest.raises(Invalid, match="lower < upper"):
        dataclasses.replace(calibration.space, frequency_band_hz=(1.4, 0.75))
    with pytest.raises(Invalid, match="increasing yaw angles") as err:
        Stage2Settings(knots_deg=(10.0, 20.0, 15.0))
    assert err.value.field == "knots_deg"
    with pytest.raises(Invalid, match="distinct coefficient names"):
        Stage2Settings(coefficients=("C_Mx", "C_Mx"))
    with pytest.raises(Invalid, match="coefficient names") as err:
        Stage2Settings(coefficients=("C_Xy",))
    assert err.value.found == "C_Xy"


def test_review_fixes_bounds_around_the_nominal_known_active_names_and_knots_the_vehicle_has(calibration):
    with pytest.raises(Invalid, match="bounds around the nominal 3") as err:
        DesignVariable("h_c", "car_body.cg_height_m", 3.0, 1.0, 2.0, "fleet")  # variables left out sit at nominal
    assert str(err.value).startswith("expected bounds around")  # the object as a whole: no field prefix
    with pytest.raises(Invalid, match="names of the variables") as err:
        dataclasses.replace(calibration.space, active=("M_c", "nope"))
    assert (err.value.field, err.value.found) == ("active", "nope")
    from crosswind.optimise.space import nominal_value

    with pytest.raises(ValueError, match="no such knot factor"):  # stage 2 adds the knots; a file cannot name them
        nominal_value(calibration.space.baseline, "aero_knots.C_Mx[0]")
