"""Ranges within which a quantity describes a real railway vehicle; far outside them it is a typo.

The ranges are deliberately wide (about an order of magnitude around any
known vehicle): they catch a mass in grams or a stiffness in kN/m, not an
unusual design.  The same table serves files and the command line.
"""

from __future__ import annotations

from crosswind.symbolic.parameters import VEHICLE_GROUP_NAMES, Vehicle, flatten
from crosswind.symbolic.variables import unit_of

from ..errors import ScenarioError

#: dotted field -> (lowest, highest) plausible value, SI
RANGES: dict[str, tuple[float, float]] = {
    "car_body.mass_kg": (5e3, 2e5), "car_body.cg_height_m": (0.3, 4.0), "car_body.roll_inertia_kgm2": (1e3, 1e7),
    "car_body.pitch_inertia_kgm2": (1e4, 1e8), "car_body.yaw_inertia_kgm2": (1e4, 1e8), "car_body.length_m": (5, 50),
    "bogie.mass_kg": (300, 2e4), "bogie.cg_height_m": (0.2, 1.5), "bogie.roll_inertia_kgm2": (100, 1e5),
    "bogie.pitch_inertia_kgm2": (100, 1e5), "bogie.yaw_inertia_kgm2": (100, 1e5),
    "bogie.centre_spacing_m": (2.0, 40.0), "bogie.wheelbase_m": (1.0, 5.0),
    "wheelset.mass_kg": (300, 5000), "wheelset.roll_inertia_kgm2": (50, 1e4), "wheelset.yaw_inertia_kgm2": (50, 1e4),
    "wheelset.rolling_radius_m": (0.2, 0.7), "wheelset.contact_half_distance_m": (0.45, 0.9),
    "primary.vertical_stiffness_per_bogie_n_m": (1e5, 1e9), "primary.vertical_damping_per_bogie_ns_m": (0, 1e7),
    "primary.lateral_stiffness_per_axle_box_n_m": (1e4, 1e9),
    "primary.longitudinal_stiffness_per_axle_box_n_m": (1e4, 1e9), "primary.half_spacing_m": (0.3, 1.5),
    "primary.height_above_axle_m": (-0.5, 0.5),
    "secondary.vertical_stiffness_per_bogie_n_m": (1e4, 1e8), "secondary.vertical_damping_per_bogie_ns_m": (0, 1e7),
    "secondary.lateral_stiffness_per_bogie_n_m": (1e3, 1e8), "secondary.lateral_damping_per_bogie_ns_m": (0, 1e7),
    "secondary.longitudinal_stiffness_per_spring_n_m": (1e3, 1e8), "secondary.half_spacing_m": (0.3, 1.5),
    "secondary.height_m": (0.3, 2.5), "secondary.lateral_damper_height_m": (0.2, 2.5),
    "secondary.yaw_damping_per_bogie_ns_m": (0, 1e7), "secondary.yaw_damper_half_spacing_m": (0.3, 2.0),
    "secondary.yaw_damper_height_m": (0.2, 2.5), "secondary.anti_roll_stiffness_per_bogie_nm_rad": (0, 1e8),
    "bump_stop.clearance_m": (1e-3, 0.2), "bump_stop.height_m": (0.2, 2.5), "bump_stop.scale": (0, 10),
    "contact.friction_coefficient": (0.01, 1.0), "contact.conicity": (0, 1.0), "contact.contact_angle_rad": (0, 1.2),
    "contact.contact_angle_parameter": (0, 1000), "contact.flange_clearance_m": (1e-3, 0.05),
    "contact.flange_stiffness_n_m": (1e5, 1e10), "contact.kalker.f11_n": (1e5, 1e9), "contact.kalker.f22_n": (1e5, 1e9),
    "contact.kalker.f23_nm": (0, 1e6), "contact.kalker.f33_nm2": (0, 1e4), "contact.kalker.reference_load_n": (1e3, 5e5),
}
#: factors on the coefficient table (calibration moves them by tens of per cent)
AERO_SCALE_RANGE = (0.01, 100.0)
#: bounds on the entries of vector fields
VECTOR_RANGES = {"bump_stop.deflection_m": (0.0, 0.5), "bump_stop.force_n": (0.0, 1e7)}


def check_value(field: str, value: float, file) -> None:
    """A ScenarioError naming the plausible range when ``value`` is outside it."""
    low, high = RANGES[field]
    if not low <= value <= high:
        raise ScenarioError(file, field, f"a value within {low:g}-{high:g} {unit_of(field)} (plausible for a "
                            "railway vehicle)", value)


def check_vehicle(vehicle: Vehicle, file) -> None:
    for group in VEHICLE_GROUP_NAMES:
        for field, value in flatten(getattr(vehicle, group), f"{group}.").items():
            if field in VECTOR_RANGES:
                low, high = VECTOR_RANGES[field]
                bad = next((v for v in value if not low <= v <= high), None)
                if bad is not None:
                    raise ScenarioError(file, field, f"entries within {low:g}-{high:g} {unit_of(field)}", bad)
            elif field in RANGES:
                check_value(field, value, file)
    low, high = AERO_SCALE_RANGE
    for c, factor in vehicle.aero_scale.items():
        if not low <= factor <= high:
            raise ScenarioError(file, f"aero_scale.{c}", f"a factor within {low:g}-{high:g}", factor)
    b = vehicle.bogie
    if b.centre_spacing_m < b.wheelbase_m:
        raise ScenarioError(file, "bogie.centre_spacing_m", f"a bogie spacing of at least the wheelbase "
                            f"({b.wheelbase_m:g} m): the wheelsets of the two bogies would overlap", b.centre_spacing_m)
    if b.centre_spacing_m + b.wheelbase_m > 1.5 * vehicle.car_body.length_m:
        raise ScenarioError(file, "bogie.centre_spacing_m", f"bogies within the car body "
                            f"({vehicle.car_body.length_m:g} m long)", b.centre_spacing_m)


def check_bounds(field: str, low: float, high: float, file, where: str) -> None:
    """Design-variable bounds on ``field`` stay within its plausible range (a fleet value in grams is a typo)."""
    if field.startswith("aero_scale."):
        lo, hi = AERO_SCALE_RANGE
    elif field in RANGES:
        lo, hi = RANGES[field]
    else:
        return
    if low < lo or high > hi:
        raise ScenarioError(file, where, f"bounds within {lo:g}-{hi:g} {unit_of(field)} (plausible for a railway "
                            f"vehicle)", f"{low:g} to {high:g}")
