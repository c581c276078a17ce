"""Plain typed parameter objects of the physics layer (SI units throughout).

Field names are also the YAML keys and the names of the model's parameter
variables (``car_body.mass_kg``), so a quantity has one name everywhere.  The
physics never reads files: ``crosswind.scenarios`` builds these objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, is_dataclass, replace

import numpy as np

from . import splines
from .arguments import number
from .conventions import COEFFICIENTS, GRAVITY_MS2
from .quantities import MIN_SPEED_KMH, MIN_SPEED_MS, Invalid, quantity  # noqa: F401 - the speed range lives there
from .structure import Integration

PROVENANCE_STATUSES = ("published", "assumed", "illustrative", "reconstructed")


@dataclass(frozen=True)
class Provenance:
    """Where numbers come from; ``status`` is one of PROVENANCE_STATUSES.

    ``field_status`` overrides the status for named fields (dotted paths),
    e.g. geometry that is ``assumed`` in an otherwise ``published`` vehicle.
    """

    source: str
    status: str
    field_status: dict[str, str] = field(default_factory=dict)

    def statuses(self) -> list[str]:
        return sorted({self.status, *self.field_status.values()})

    def summary(self) -> str:
        extra = sorted(set(self.field_status.values()) - {self.status})
        if not extra:
            return self.status
        return f"{self.status} (some fields {', '.join(extra)})"


@dataclass(frozen=True)
class CarBody:
    mass_kg: float = quantity("car_body.mass_kg")
    cg_height_m: float = quantity("car_body.cg_height_m")
    roll_inertia_kgm2: float = quantity("car_body.roll_inertia_kgm2")
    pitch_inertia_kgm2: float = quantity("car_body.pitch_inertia_kgm2")
    yaw_inertia_kgm2: float = quantity("car_body.yaw_inertia_kgm2")
    length_m: float = quantity("car_body.length_m")


@dataclass(frozen=True)
class Bogie:
    mass_kg: float = quantity("bogie.mass_kg")
    cg_height_m: float = quantity("bogie.cg_height_m")
    roll_inertia_kgm2: float = quantity("bogie.roll_inertia_kgm2")
    pitch_inertia_kgm2: float = quantity("bogie.pitch_inertia_kgm2")
    yaw_inertia_kgm2: float = quantity("bogie.yaw_inertia_kgm2")
    centre_spacing_m: float = quantity("bogie.centre_spacing_m")  # 2·a2
    wheelbase_m: float = quantity("bogie.wheelbase_m")  # 2·a1


@dataclass(frozen=True)
class Wheelset:
    mass_kg: float = quantity("wheelset.mass_kg")
    roll_inertia_kgm2: float = quantity("wheelset.roll_inertia_kgm2")
    yaw_inertia_kgm2: float = quantity("wheelset.yaw_inertia_kgm2")
    rolling_radius_m: float = quantity("wheelset.rolling_radius_m")  # r0
    contact_half_distance_m: float = quantity("wheelset.contact_half_distance_m")  # b0


@dataclass(frozen=True)
class Primary:
    vertical_stiffness_per_bogie_n_m: float = quantity("primary.vertical_stiffness_per_bogie_n_m")
    vertical_damping_per_bogie_ns_m: float = quantity("primary.vertical_damping_per_bogie_ns_m")
    lateral_stiffness_per_axle_box_n_m: float = quantity("primary.lateral_stiffness_per_axle_box_n_m")
    longitudinal_stiffness_per_axle_box_n_m: float = quantity("primary.longitudinal_stiffness_per_axle_box_n_m")
    half_spacing_m: float = quantity("primary.half_spacing_m")  # d_p
    height_above_axle_m: float = quantity("primary.height_above_axle_m")  # h_p


@dataclass(frozen=True)
class Secondary:
    vertical_stiffness_per_bogie_n_m: float = quantity("secondary.vertical_stiffness_per_bogie_n_m")
    vertical_damping_per_bogie_ns_m: float = quantity("secondary.vertical_damping_per_bogie_ns_m")
    lateral_stiffness_per_bogie_n_m: float = quantity("secondary.lateral_stiffness_per_bogie_n_m")
    lateral_damping_per_bogie_ns_m: float = quantity("secondary.lateral_damping_per_bogie_ns_m")
    longitudinal_stiffness_per_spring_n_m: float = quantity("secondary.longitudinal_stiffness_per_spring_n_m")
    half_spacing_m: float = quantity("secondary.half_spacing_m")  # b2
    height_m: float = quantity("secondary.height_m")  # air-spring height above rail
    lateral_damper_height_m: float = quantity("secondary.lateral_damper_height_m")
    yaw_damping_per_bogie_ns_m: float = quantity("secondary.yaw_damping_per_bogie_ns_m")
    yaw_damper_half_spacing_m: float = quantity("secondary.yaw_damper_half_spacing_m")
    yaw_damper_height_m: float = quantity("secondary.yaw_damper_height_m")
    anti_roll_stiffness_per_bogie_nm_rad: float = quantity("secondary.anti_roll_stiffness_per_bogie_nm_rad", 0.0)


@dataclass(frozen=True)
class BumpStop:
    clearance_m: float = quantity("bump_stop.clearance_m")
    height_m: float = quantity("bump_stop.height_m")
    deflection_m: tuple[float, ...] = quantity("bump_stop.deflection_m")  # deflection beyond the clearance, increasing from 0
    force_n: tuple[float, ...] = quantity("bump_stop.force_n")  # force at each deflection
    scale: float = quantity("bump_stop.scale", 1.0)  # bump-stop curve factor (design variable)


@dataclass(frozen=True)
class Kalker:
    f11_n: float = quantity("contact.kalker.f11_n")
    f22_n: float = quantity("contact.kalker.f22_n")
    f23_nm: float = quantity("contact.kalker.f23_nm")
    f33_nm2: float = quantity("contact.kalker.f33_nm2")
    reference_load_n: float = quantity("contact.kalker.reference_load_n")  # wheel load at which the f_ij are given


@dataclass(frozen=True)
class Contact:
    friction_coefficient: float = quantity("contact.friction_coefficient")
    conicity: float = quantity("contact.conicity")
    contact_angle_rad: float = quantity("contact.contact_angle_rad")
    contact_angle_parameter: float = quantity("contact.contact_angle_parameter")  # epsilon: d(delta)/d(y/b0)
    flange_clearance_m: float = quantity("contact.flange_clearance_m")
    flange_stiffness_n_m: float = quantity("contact.flange_stiffness_n_m")
    kalker: Kalker


@dataclass(frozen=True)
class AeroCoefficients:
    """Quasi-steady coefficient curves over yaw angle, tunnel sign convention."""

    name: str
    beta_deg: tuple[float, ...] = quantity("aero.beta_deg")
    curves: dict[str, tuple[float, ...]] = quantity("aero.coefficient")  # coefficient name -> values on beta_deg
    reference_area_m2: float = quantity("aero.reference_area_m2", 10.0)
    reference_length_m: float = quantity("aero.reference_length_m", 3.0)
    provenance: Provenance = Provenance("unspecified", "assumed")

    def __post_init__(self):
        # the model's spline needs the yaw angles in order and the table the whole 0-90° quadrant
        beta = self.beta_deg
        bad = next((i for i, (b1, b2) in enumerate(zip(beta, beta[1:]), start=1) if b2 <= b1), None)
        if bad is not None:
            raise Invalid(f"beta_deg[{bad}]", "strictly increasing yaw angles", beta[bad])
        if len(beta) == 0 or beta[0] > 0 or beta[-1] < 90:
            raise Invalid("beta_deg", "a grid covering 0 to 90 degrees", f"{beta[0]:g} to {beta[-1]:g}" if beta
                          else "no angles")
        for name in COEFFICIENTS:
            if len(self.curves.get(name, ())) != len(beta):
                raise Invalid(name, f"{len(beta)} values (one per table point)",
                              f"{len(self.curves.get(name, ()))} values")

    def curve(self, name: str) -> np.ndarray:
        return np.asarray(self.curves[name], dtype=float)

    def values_at(self, name: str, beta_deg) -> np.ndarray:
        """The model's C¹ spline of one curve at ``beta_deg`` (held at the end values outside the table)."""
        return splines.evaluate(beta_deg, self.beta_deg, self.curves[name])

    def scaled(self, factors: dict[str, float]) -> AeroCoefficients:
        """The same table with whole curves multiplied by ``factors``."""
        curves = {c: tuple(float(factors.get(c, 1.0)) * v for v in self.curves[c]) for c in COEFFICIENTS}
        return replace(self, curves=curves)


@dataclass(frozen=True)
class AeroKnots:
    """Stage-2 factor curves: per coefficient, factors at knot yaw angles.

    The factor curve is a C¹ Hermite spline through the knots with zero end
    slopes, held constant beyond the first and last knot (the "below" and
    "above" factors).  Coefficients not listed keep factor 1.
    """

    beta_deg: tuple[float, ...]
    factors: dict[str, tuple[float, ...]]

    def factor(self, coefficient: str, beta_deg) -> np.ndarray:
        beta = np.atleast_1d(np.asarray(beta_deg, dtype=float))
        if coefficient not in self.factors:
            return np.ones(len(beta))
        return splines.evaluate(beta, self.beta_deg, self.factors[coefficient], zero_end_slopes=True)

    def basis(self, beta_deg, derivative: bool = False) -> np.ndarray:
        """factor(β) = B @ knot factors (the spline is linear in them)."""
        return splines.basis(beta_deg, self.beta_deg, zero_end_slopes=True, derivative=derivative)

    @classmethod
    def identity(cls, beta_deg, coefficients) -> AeroKnots:
        return cls(tuple(float(b) for b in beta_deg), {c: tuple(1.0 for _ in beta_deg) for c in coefficients})


def refined_grid(table_beta_deg, knot_beta_deg) -> tuple[float, ...]:
    """The table's yaw angles and the knots' (within the table), sorted: where a knot curve is sampled."""
    top = table_beta_deg[-1]
    inside = [b for b in knot_beta_deg if table_beta_deg[0] <= b <= top]
    return tuple(sorted({round(float(b), 9) for b in (*table_beta_deg, *inside)}))


@dataclass(frozen=True)
class Vehicle:
    name: str
    car_body: CarBody
    bogie: Bogie
    wheelset: Wheelset
    primary: Primary
    secondary: Secondary
    bump_stop: BumpStop
    contact: Contact
    #: the original (baseline) coefficient table; calibration factors are kept beside it
    aerodynamics: AeroCoefficients
    #: whole-curve factors on the coefficient table (stage-1 calibration variables)
    aero_scale: dict[str, float] = quantity("aero_scale.factor", default_factory=lambda: {c: 1.0 for c in COEFFICIENTS})
    #: factor curves over yaw angle (stage-2 calibration variables); None: no knot factors
    aero_knots: AeroKnots | None = None
    provenance: Provenance = Provenance("unspecified", "assumed")
    #: factors that were already folded into ``aerodynamics`` when this vehicle was written (for the record)
    calibration_factors: dict = field(default_factory=dict)
    #: the wheel and rail profiles (``contact_tables.WheelRail``); None: the linearised contact of ``contact``
    wheel_rail: object | None = None

    def __post_init__(self):
        """The bump stop must be a curve that starts at rest and the bogies must fit under the car body."""
        xs, fs = self.bump_stop.deflection_m, self.bump_stop.force_n
        if len(fs) != len(xs):
            raise Invalid("bump_stop.force_n", f"{len(xs)} values (one per deflection)", f"{len(fs)} values")
        if len(xs) < 2 or xs[0] != 0 or any(b <= a for a, b in zip(xs, xs[1:])):
            raise Invalid("bump_stop.deflection_m", "at least two strictly increasing deflections starting at 0",
                          list(xs))
        if any(b < a for a, b in zip(fs, fs[1:])) or fs[0] != 0:
            raise Invalid("bump_stop.force_n", "non-decreasing forces starting at 0", list(fs))
        b, length_m = self.bogie, self.car_body.length_m
        if b.centre_spacing_m < b.wheelbase_m:
            raise Invalid("bogie.centre_spacing_m", f"a bogie spacing of at least the wheelbase "
                          f"({b.wheelbase_m:g} m): the wheelsets of the two bogies would overlap", b.centre_spacing_m)
        if b.centre_spacing_m + b.wheelbase_m > 1.5 * length_m:
            raise Invalid("bogie.centre_spacing_m", f"bogies within the car body ({length_m:g} m long)",
                          b.centre_spacing_m)

    @property
    def total_mass_kg(self) -> float:
        return self.car_body.mass_kg + 2 * self.bogie.mass_kg + 4 * self.wheelset.mass_kg

    @property
    def static_wheel_load_n(self) -> float:
        """Q0: static wheel load on straight track without wind."""
        return self.total_mass_kg * GRAVITY_MS2 / 8.0

    def bounce_frequency_hz(self) -> float:
        """Car-body vertical frequency of the series primary–secondary springs."""
        return bounce_frequency_hz(self.primary.vertical_stiffness_per_bogie_n_m,
                                   self.secondary.vertical_stiffness_per_bogie_n_m, self.car_body.mass_kg)

    def model_coefficients(self) -> AeroCoefficients:
        """The table the model interpolates: the original one, or with knot factors sampled onto a refined grid.

        Whole-curve scale factors stay separate model parameters; knot factors
        multiply the table values at the union of the table's and the knots'
        yaw angles, so the written vehicle (final curves on that grid) is
        exactly the simulated one.
        """
        aero = self.aerodynamics
        if self.aero_knots is None:
            return aero
        grid = refined_grid(aero.beta_deg, self.aero_knots.beta_deg)
        curves = {c: tuple(float(v) for v in aero.values_at(c, grid) * self.aero_knots.factor(c, grid))
                  for c in COEFFICIENTS}
        return replace(aero, beta_deg=grid, curves=curves)

    def final_coefficients(self) -> AeroCoefficients:
        """Every factor applied: the curves as the model sees them, on the model's table grid."""
        return self.model_coefficients().scaled(self.aero_scale)


#: the vehicle's parameter groups, in file, layout and report order (one list for the whole project)
VEHICLE_GROUPS: tuple[tuple[str, type], ...] = (
    ("car_body", CarBody), ("bogie", Bogie), ("wheelset", Wheelset), ("primary", Primary),
    ("secondary", Secondary), ("bump_stop", BumpStop), ("contact", Contact))
VEHICLE_GROUP_NAMES: tuple[str, ...] = tuple(name for name, _ in VEHICLE_GROUPS)


def bounce_frequency_hz(primary_per_bogie_n_m: float, secondary_per_bogie_n_m: float, car_body_mass_kg: float) -> float:
    """(1/2π)·sqrt(K_eq/M_c) with K_eq = 2·k1·k2/(k1 + k2), per-bogie k1, k2 (vehicle.md §8 test 5)."""
    k1, k2 = primary_per_bogie_n_m, secondary_per_bogie_n_m
    return math.sqrt(2.0 * k1 * k2 / (k1 + k2) / car_body_mass_kg) / (2.0 * math.pi)


@dataclass(frozen=True)
class Environment:
    """Air and gravity, and the assessment settings shared by all points."""

    air_density_kg_m3: float = quantity("env.air_density_kg_m3", 1.225)
    gravity_ms2: float = quantity("env.gravity_ms2", GRAVITY_MS2)
    default_cant_m: float = quantity("env.default_cant_m", 0.150)
    unloading_limit: float = quantity("env.unloading_limit", 0.90)
    filter_hz: float | None = quantity("env.filter_hz", 2.0)  # None: no filter
    filter_order: int = quantity("env.filter_order", 2)

    def problems(self, sample_interval_s: float = Integration().macro_dt_s) -> list[tuple[str, str, object]]:
        """(field, expected, found) of each setting that wind and loads sampled every ``sample_interval_s``
        (the default integration's) cannot have; empty when usable.  The interval is the simulation's, not
        a field: an input file's settings are for the default integration, as its wind model's are."""
        nyquist_hz = 0.5 / sample_interval_s
        if self.filter_hz is not None and self.filter_hz >= nyquist_hz:
            return [("filter_hz", f"a cutoff below the Nyquist frequency of the {1 / sample_interval_s:g} Hz "
                     f"samples ({nyquist_hz:g} Hz)", self.filter_hz)]
        return []


@dataclass(frozen=True)
class OperatingPoint:
    """One point of the CWC table; SI inside (km/h only at the edges)."""

    speed_ms: float = quantity("speed_ms")
    wind_angle_deg: float = quantity("wind_angle_deg")
    anc_ms2: float = quantity("anc_ms2", 0.0)
    cant_m: float = quantity("cant_m", 0.150)

    def __post_init__(self):
        """Each value a number within its quantity's range (``OperatingPoint(nan, ...)`` is no point)."""
        for name in ("speed_ms", "wind_angle_deg", "anc_ms2", "cant_m"):
            number(name, getattr(self, name), name)

    @property
    def speed_kmh(self) -> float:
        return self.speed_ms * 3.6

    @classmethod
    def from_kmh(cls, speed_kmh: float, wind_angle_deg: float, anc_ms2: float = 0.0, cant_m: float = 0.150):
        return cls(speed_kmh / 3.6, wind_angle_deg, anc_ms2, cant_m)


def flatten(obj, prefix: str = "") -> dict[str, object]:
    """Nested dataclass -> {dotted field path: value} (leaves only)."""
    out: dict[str, object] = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        path = f"{prefix}{f.name}"
        if is_dataclass(value):
            out.update(flatten(value, path + "."))
        else:
            out[path] = value
    return out


def with_values(obj, values: dict[str, float]):
    """Copy of a nested dataclass with dotted-path fields replaced."""
    grouped: dict[str, dict] = {}
    direct = {}
    for path, v in values.items():
        head, _, rest = path.partition(".")
        if rest:
            grouped.setdefault(head, {})[rest] = v
        else:
            direct[head] = v
    for head, sub in grouped.items():
        direct[head] = with_values(getattr(obj, head), sub)
    return replace(obj, **direct)
