"""The profile pair in the equations of motion (issue 25, item 3): the tables, and what they change.

The tables come from the rigid geometry that ``test_contact_geometry`` checks against EN 15302; here: that
they keep its symmetry and its centre values, that the vehicle file's profile pair reaches the model, and that
the model responds the way the geometry says it must.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from crosswind.scenarios.errors import ScenarioError
from crosswind.scenarios.inputs.scenario import DATA, load_vehicle
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.contact_tables import TABLES
from crosswind.symbolic.model import structure_for

LINEAR = DATA / "vehicles" / "hs-baseline-linear.yaml"


@pytest.fixture(scope="module")
def tables(sim):
    return sim.model.structure.contact


def test_the_baseline_names_the_s1002_60e1_pair_and_its_twin_none(sim, linear_sim):
    assert "S1002" in sim.vehicle.wheel_rail.label and "60E1" in sim.vehicle.wheel_rail.label
    assert sim.model.structure.contact is not None
    assert linear_sim.vehicle.wheel_rail is None and linear_sim.model.structure.contact is None
    # the twin differs in nothing else
    assert dataclasses.replace(sim.vehicle, name="hs-baseline-linear", wheel_rail=None) == linear_sim.vehicle


def test_the_tables_are_mirror_symmetric(tables):
    """The pair is the same on both rails: side a at +y is side b at -y, the roll odd and the rise even.  The
    geometry mirrors exactly and the smoothing is symmetric, so only rounding remains (1e-12 of the values)."""
    y = np.asarray(tables.y_m)
    assert np.allclose(y, -y[::-1], atol=1e-15)
    t = {n: tables.table(n) for n in TABLES}
    for a, b, parity in (("radius_a", "radius_b", 1), ("angle_a", "angle_b", 1), ("arm_a", "arm_b", -1)):
        scale = np.max(np.abs(t[a]))
        assert np.allclose(t[a], parity * t[b][::-1], atol=1e-12 * scale), a
    assert np.allclose(t["roll"], -t["roll"][::-1], atol=1e-15)
    assert np.allclose(t["rise"], t["rise"][::-1], atol=1e-15)


def test_centre_values_and_the_flange(tables):
    """At y = 0 the changes are zero and the angle is the geometry's tread angle (the 1:40 inclination,
    1.40 deg); towards the flange the flanging wheel's radius and angle grow, the other's shrink."""
    y = np.asarray(tables.y_m)
    centre = int(np.argmin(np.abs(y)))
    for name in ("radius_a", "arm_a", "roll", "rise"):
        assert abs(tables.table(name)[centre]) < 1e-15, name
    # the smoothing averages the contact point's jump across y = 0: the rigid angle is 1.40 deg at the centre,
    # 4.1 deg a millimetre towards the flange and under 1 deg a millimetre away from it, so the averaged
    # centre angle lies between the first two (2.47 deg measured)
    assert 1.40 < math.degrees(tables.angle_at_centre_rad) < 4.1
    # the flange clearance of S1002 on 60E1 at 1435/1360 mm: 5 mm between flange and gauge face at the
    # gauge height, somewhat more until the angle passes 30 deg on the flange root
    assert 4.5e-3 < tables.clearance_m < 7.5e-3
    edge = -1
    assert tables.table("radius_a")[edge] > 3e-3 > 0 > tables.table("radius_b")[edge]
    assert tables.table("angle_a")[edge] > math.radians(20) > math.radians(2) > tables.table("angle_b")[edge]
    assert tables.table("arm_a")[edge] < -0.02  # the leeward contact moves in to the flange root
    assert tables.table("roll")[edge] > 0  # the flanging wheel rides up


def test_the_profiles_unload_the_windward_wheels_more_than_the_linearised_contact(sim, linear_sim):
    """Under a steady wind the wheelsets run towards the leeward rail; there the S1002 / 60E1 contact points
    move: the leeward one in towards the flange root, the windward one out, which shortens the arm the roll
    moment is carried on (the linearised contact keeps them at ±b0)."""
    op = OperatingPoint.from_kmh(300, 90)
    profiles, eq = sim.steady_unloading(op, 25.0)
    linear, _ = linear_sim.steady_unloading(op, 25.0)
    assert np.all(profiles > linear + 0.002)
    lateral = eq.state[[sim.model.states.index(f"wheelset{i}.y") for i in range(1, 5)]]
    assert lateral.mean() > 1e-3  # leeward on the whole (each bogie's yaw sets its two wheelsets apart)
    P = {n: float(np.interp(y, sim.model.structure.contact.y_m, sim.model.structure.contact.table(n)))
         for y in lateral[lateral > 1e-3] for n in ("arm_a", "arm_b")}
    assert P["arm_a"] < 0 and P["arm_b"] < 0


def test_a_vehicle_names_both_profiles_or_neither(tmp_path):
    text = (DATA / "vehicles" / "hs-baseline.yaml").read_text()
    only_wheel = tmp_path / "v.yaml"
    rail_line = next(line for line in text.splitlines(True) if line.startswith("  rail:"))
    only_wheel.write_text(text.replace(rail_line, "").replace("../", f"{DATA}/"))
    with pytest.raises(ScenarioError, match=r"contact.*a wheel and a rail profile, or neither.*only a wheel"):
        load_vehicle(only_wheel)
    swapped = tmp_path / "w.yaml"
    swapped.write_text(text.replace("wheel: s1002", "wheel: uic60").replace("../", f"{DATA}/"))
    with pytest.raises(ScenarioError, match=r"w.yaml: contact\.wheel: expected a wheel profile, found the rail profile uic60.yaml"):
        load_vehicle(swapped)
    missing = tmp_path / "x.yaml"
    missing.write_text(text.replace("wheel: s1002", "wheel: no-such.yaml").replace("../", f"{DATA}/"))
    with pytest.raises(ScenarioError, match=r"contact\.wheel.*existing wheel profile file.*embedded profile \(s1002, "
                       r"uic60\).*no-such"):
        load_vehicle(missing)


def test_one_library_per_profile_pair(sim):
    """The tables are part of the model's structure: the same pair gives the same structure (and library)."""
    again = load_vehicle()
    assert structure_for(again) == sim.model.structure
    assert repr(sim.model.structure).count(sim.model.structure.contact.digest) == 1


def test_a_written_vehicle_keeps_its_profile_pair(tmp_path):
    """Calibrated and variant vehicles are written and read back: the pair must come back with them (the
    files as read, by absolute path: the written vehicle may live anywhere)."""
    from crosswind.scenarios.outputs.writer import write_vehicle

    vehicle = load_vehicle()
    path = write_vehicle(tmp_path / "deep" / "v.yaml", vehicle, vehicle.provenance, vehicle.aerodynamics.provenance)
    again = load_vehicle(path)
    assert again.wheel_rail == vehicle.wheel_rail and again.wheel_rail.wheel_source == vehicle.wheel_rail.wheel_source
    assert load_vehicle(write_vehicle(tmp_path / "l.yaml", dataclasses.replace(vehicle, wheel_rail=None),
                                      vehicle.provenance, vehicle.aerodynamics.provenance)).wheel_rail is None


def test_the_tables_are_cached_on_disk_and_a_damaged_file_is_computed_again(tmp_path, monkeypatch, tables):
    from crosswind.symbolic.contact_cache import cached_tables

    monkeypatch.setenv("CROSSWIND_CACHE", str(tmp_path))
    pair = load_vehicle().wheel_rail
    first = cached_tables(pair)
    (stored,) = (tmp_path / "contact").glob("*.json")
    assert first == tables and cached_tables(pair) == tables  # the second read back from the file, bit for bit
    stored.write_text(stored.read_text()[:100])  # truncated
    assert cached_tables(pair) == tables
