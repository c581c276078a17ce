"""Plain typed parameter objects of the physics layer (SI units throughout).

Field names are also the YAML keys and the names of the model's parameter
variables (``car_body.mass_kg``), so a quantity has one name everywhere.  The
physics never reads files: ``crosswind.scenarios`` builds these objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, is_dataclass, replace

import numpy as np

from .conventions import COEFFICIENTS, GRAVITY_MS2

PROVENANCE_STATUSES = ("published", "assumed", "illustrative", "reconstructed")


@dataclass(frozen=True)
class Provenance:
    """Where numbers come from; ``status`` is one of PROVENANCE_STATUSES.

    ``field_status`` overrides the status for named fields (dotted paths),
    e.g. geometry that is ``assumed`` in an otherwise ``published`` vehicle.
    """

    source: str
    status: str
    field_status: dict = field(default_factory=dict)

    def statuses(self) -> list[str]:
        return sorted({self.status, *self.field_status.values()})

    def summary(self) -> str:
        extra = sorted(set(self.field_status.values()) - {self.status})
        if not extra:
            return self.status
        return f"{self.status} (some fields {', '.join(extra)})"


@dataclass(frozen=True)
class CarBody:
    mass_kg: float
    cg_height_m: float
    roll_inertia_kgm2: float
    pitch_inertia_kgm2: float
    yaw_inertia_kgm2: float
    length_m: float


@dataclass(frozen=True)
class Bogie:
    mass_kg: float
    cg_height_m: float
    roll_inertia_kgm2: float
    pitch_inertia_kgm2: float
    yaw_inertia_kgm2: float
    centre_spacing_m: float  # 2·a2
    wheelbase_m: float  # 2·a1


@dataclass(frozen=True)
class Wheelset:
    mass_kg: float
    roll_inertia_kgm2: float
    yaw_inertia_kgm2: float
    rolling_radius_m: float  # r0
    contact_half_distance_m: float  # b0


@dataclass(frozen=True)
class Primary:
    vertical_stiffness_per_bogie_n_m: float
    vertical_damping_per_bogie_ns_m: float
    lateral_stiffness_per_axle_box_n_m: float
    longitudinal_stiffness_per_axle_box_n_m: float
    half_spacing_m: float  # d_p
    height_above_axle_m: float  # h_p


@dataclass(frozen=True)
class Secondary:
    vertical_stiffness_per_bogie_n_m: float
    vertical_damping_per_bogie_ns_m: float
    lateral_stiffness_per_bogie_n_m: float
    lateral_damping_per_bogie_ns_m: float
    longitudinal_stiffness_per_spring_n_m: float
    half_spacing_m: float  # b2
    height_m: float  # air-spring height above rail
    lateral_damper_height_m: float
    yaw_damping_per_bogie_ns_m: float
    yaw_damper_half_spacing_m: float
    yaw_damper_height_m: float
    anti_roll_stiffness_per_bogie_nm_rad: float = 0.0


@dataclass(frozen=True)
class BumpStop:
    clearance_m: float
    height_m: float
    deflection_m: tuple  # deflection beyond the clearance, increasing from 0
    force_n: tuple  # force at each deflection
    scale: float = 1.0  # bump-stop curve factor (design variable)


@dataclass(frozen=True)
class Kalker:
    f11_n: float
    f22_n: float
    f23_nm: float
    f33_nm2: float
    reference_load_n: float  # wheel load at which the f_ij are given


@dataclass(frozen=True)
class Contact:
    friction_coefficient: float
    conicity: float
    contact_angle_rad: float
    contact_angle_parameter: float  # epsilon: d(delta)/d(y/b0)
    flange_clearance_m: float
    flange_stiffness_n_m: float
    kalker: Kalker


@dataclass(frozen=True)
class AeroCoefficients:
    """Quasi-steady coefficient curves over yaw angle, tunnel sign convention."""

    name: str
    beta_deg: tuple
    curves: dict  # coefficient name -> tuple of values on beta_deg
    reference_area_m2: float = 10.0
    reference_length_m: float = 3.0
    provenance: Provenance = Provenance("unspecified", "assumed")

    def curve(self, name: str) -> np.ndarray:
        return np.asarray(self.curves[name], dtype=float)

    def scaled(self, factors: dict) -> AeroCoefficients:
        """The same table with whole curves multiplied by ``factors``."""
        curves = {c: tuple(float(factors.get(c, 1.0)) * v for v in self.curves[c]) for c in COEFFICIENTS}
        return replace(self, curves=curves)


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
    aerodynamics: AeroCoefficients
    #: whole-curve factors on the coefficient table (calibration variables)
    aero_scale: dict = field(default_factory=lambda: {c: 1.0 for c in COEFFICIENTS})
    provenance: Provenance = Provenance("unspecified", "assumed")

    @property
    def total_mass_kg(self) -> float:
        return self.car_body.mass_kg + 2 * self.bogie.mass_kg + 4 * self.wheelset.mass_kg

    @property
    def static_wheel_load_n(self) -> float:
        """Q0: static wheel load on straight track without wind."""
        return self.total_mass_kg * GRAVITY_MS2 / 8.0

    def bounce_frequency_hz(self) -> float:
        """Car-body vertical frequency of the series primary–secondary springs."""
        k1 = self.primary.vertical_stiffness_per_bogie_n_m
        k2 = self.secondary.vertical_stiffness_per_bogie_n_m
        k_eq = 2.0 * k1 * k2 / (k1 + k2)
        return math.sqrt(k_eq / self.car_body.mass_kg) / (2.0 * math.pi)


@dataclass(frozen=True)
class Environment:
    """Air and gravity, and the assessment settings shared by all points."""

    air_density_kg_m3: float = 1.225
    gravity_ms2: float = GRAVITY_MS2
    default_cant_m: float = 0.150
    unloading_limit: float = 0.90
    filter_hz: float | None = 2.0  # None: no filter
    filter_order: int = 2


@dataclass(frozen=True)
class OperatingPoint:
    """One point of the CWC table; SI inside (km/h only at the edges)."""

    speed_ms: float
    wind_angle_deg: float
    anc_ms2: float = 0.0
    cant_m: float = 0.150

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
