"""The design space of the calibration (calibration.md §1): candidate variables, their bounds, the
car-body frequency band, and the one mapping between the unit cube and physical values that every
stage shares.

A variable is a named path into the vehicle:

* a scalar field — ``car_body.mass_kg``, ``bump_stop.scale``;
* a whole-curve aerodynamic scale factor — ``aero_scale.C_Mx``;
* a stage-2 knot factor of one coefficient curve — ``aero_knots.C_Mx[3]`` (0-based knot index).

The vehicle keeps its original coefficient table beside the factors, so any
stage can bound the cumulative change against the original.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields, replace
from functools import cached_property

import numpy as np
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.parameters import (
    VEHICLE_GROUP_NAMES,
    AeroKnots,
    Vehicle,
    bounce_frequency_hz,
    flatten,
    with_values,
)
from crosswind.symbolic.quantities import QUANTITIES, Invalid

_KNOT = re.compile(r"^aero_knots\.(C_[FM][xyz])\[(\d+)\]$")


@dataclass(frozen=True)
class DesignVariable:
    name: str  # short symbol used in tables (M_c, k_v2, C_Mx, ...)
    field: str  # path into the vehicle (see the module docstring)
    nominal: float
    lower: float
    upper: float
    rule: str  # how the bounds were set: "fleet", "±15 %", ...

    def __post_init__(self):
        if self.upper <= self.lower:
            raise Invalid("", "bounds with some width (the fleet values all equal the nominal)",
                          [self.lower, self.upper])
        if not self.lower <= self.nominal <= self.upper:  # variables left out are held there
            raise Invalid("", f"bounds around the nominal {self.nominal:g}", [self.lower, self.upper])
        # scale and knot factors share the factor's range; a fleet value in grams is a typo
        factor = self.field.startswith(("aero_scale.", "aero_knots."))
        q = QUANTITIES.get("aero_scale.factor" if factor else self.field)
        if q is not None and (q.problem(self.lower) or q.problem(self.upper)):
            raise Invalid("", f"bounds within {q.low:g}-{q.high:g} {q.unit} ({q.why or 'plausible'})",
                          f"{self.lower:g} to {self.upper:g}")

    @classmethod
    def around(cls, name: str, field: str, nominal: float, relative: float | None = None,
               fleet=()) -> DesignVariable:
        """Bounds nominal·(1 ± ``relative``) or, without it, the span of the nominal and the other ``fleet``
        trains' values (calibration.md §1)."""
        if relative is None:
            return cls(name, field, nominal, min([nominal, *fleet]), max([nominal, *fleet]), "fleet min-max")
        if relative >= 1:
            raise Invalid("relative", "a fraction below 1", relative)
        return cls(name, field, nominal, nominal * (1 - relative), nominal * (1 + relative),
                   f"±{relative * 100:g} %")

    @property
    def span(self) -> float:
        return self.upper - self.lower


def path_kind(field: str) -> str:
    """'scale', 'knot' or 'field'; ValueError for a path that names nothing a vehicle has."""
    if field.startswith("aero_scale."):
        if field.split(".", 1)[1] not in COEFFICIENTS:
            raise ValueError(f"unknown coefficient in {field!r}")
        return "scale"
    if field.startswith("aero_knots."):
        if not _KNOT.match(field):
            raise ValueError(f"{field!r} is not aero_knots.<coefficient>[<knot index>]")
        return "knot"
    if field.split(".", 1)[0] not in VEHICLE_GROUP_NAMES:
        raise ValueError(f"{field!r} is not in a vehicle group ({', '.join(VEHICLE_GROUP_NAMES)})")
    return "field"


def nominal_value(vehicle: Vehicle, field: str) -> float:
    kind = path_kind(field)
    if kind == "scale":
        return float(vehicle.aero_scale.get(field.split(".", 1)[1], 1.0))
    if kind == "knot":
        coef, index = _KNOT.match(field).groups()
        knots = vehicle.aero_knots
        if not knots or coef not in knots.factors or int(index) >= len(knots.factors[coef]):
            raise ValueError(f"{field}: the vehicle has no such knot factor (stage 2 adds them: stage2.knots_deg)")
        return float(knots.factors[coef][int(index)])
    head = field.split(".", 1)[0]
    value = flatten(getattr(vehicle, head), head + ".")[field]
    if not isinstance(value, (int, float)):
        raise ValueError(f"{field!r} is not a scalar field")
    return float(value)


def apply_values(vehicle: Vehicle, values: dict[str, float]) -> Vehicle:
    """A copy of ``vehicle`` with the given paths set (fields, scale factors and knot factors)."""
    scale = dict(vehicle.aero_scale)
    knots = {c: list(f) for c, f in vehicle.aero_knots.factors.items()} if vehicle.aero_knots else None
    fields = {}
    for field, value in values.items():
        kind = path_kind(field)
        if kind == "scale":
            scale[field.split(".", 1)[1]] = float(value)
        elif kind == "knot":
            if knots is None:
                raise ValueError(f"{field}: the vehicle has no knot factors (give it AeroKnots first)")
            coef, index = _KNOT.match(field).groups()
            knots[coef][int(index)] = float(value)
        else:
            fields[field] = float(value)
    out = with_values(vehicle, fields) if fields else vehicle
    out = replace(out, aero_scale={c: scale.get(c, 1.0) for c in COEFFICIENTS})
    if knots is not None:
        out = replace(out, aero_knots=AeroKnots(vehicle.aero_knots.beta_deg,
                                                {c: tuple(f) for c, f in knots.items()}))
    return out


_FREQUENCY_FIELDS = ("primary.vertical_stiffness_per_bogie_n_m", "secondary.vertical_stiffness_per_bogie_n_m",
                     "car_body.mass_kg")


@dataclass(frozen=True)
class DesignSpace:
    """Active variables (the optimiser's coordinates) over a baseline vehicle."""

    baseline: Vehicle
    variables: tuple[DesignVariable, ...]  # all candidates
    active: tuple[str, ...]  # names of the variables the optimiser moves
    frequency_band_hz: tuple[float, float] = (0.75, 1.40)

    def __post_init__(self):
        unknown = sorted(set(self.active) - {v.name for v in self.variables})
        if unknown:
            raise Invalid("active", f"names of the variables ({', '.join(v.name for v in self.variables)})",
                          ", ".join(unknown))
        # the band must hold the baseline: variables left out are held at nominal, and every sampler needs
        # feasible points around it
        band = list(self.frequency_band_hz)
        if len(band) != 2 or band[0] >= band[1]:
            raise Invalid("frequency_band_hz", "[lower, upper] in Hz, lower < upper", band)
        baseline_hz = float(self.frequencies_hz(self.nominal_unit())[0])  # as the samplers judge it
        if not band[0] <= baseline_hz <= band[1]:
            raise Invalid("frequency_band_hz", "a band containing the baseline's frequency",
                          f"{baseline_hz:.3f} Hz outside {band}")

    @property
    def dim(self) -> int:
        return len(self.active)

    def __getstate__(self) -> dict:
        # the fields only: cached lookups must not change the pickled form (it keys the run logs)
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def variable(self, name: str) -> DesignVariable:
        return next(v for v in self.variables if v.name == name)

    @cached_property
    def active_variables(self) -> list[DesignVariable]:
        # cached: the acquisition search maps points to physical values hundreds of thousands of times
        return [self.variable(n) for n in self.active]

    def with_active(self, names) -> DesignSpace:
        unknown = [n for n in names if n not in {v.name for v in self.variables}]
        if unknown:
            raise ValueError(f"unknown design variables: {', '.join(unknown)}")
        return replace(self, active=tuple(n for n in (v.name for v in self.variables) if n in set(names)))

    # ---- the one mapping between the unit cube and physical values
    @cached_property
    def _bounds_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.array([v.lower for v in self.active_variables])
        return lo, np.array([v.span for v in self.active_variables])

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self._bounds_arrays

    def to_physical(self, unit) -> np.ndarray:
        lo, span = self._bounds()
        return lo + np.asarray(unit, dtype=float) * span

    def to_unit(self, physical) -> np.ndarray:
        lo, span = self._bounds()
        return (np.asarray(physical, dtype=float) - lo) / span

    def field_values(self, unit) -> dict[str, float]:
        """Every candidate's field value at a unit-cube point (inactive ones at nominal)."""
        values = {v.field: v.nominal for v in self.variables}
        for v, x in zip(self.active_variables, self.to_physical(unit)):
            values[v.field] = float(x)
        return values

    def named_values(self, unit) -> dict[str, float]:
        fv = self.field_values(unit)
        return {v.name: fv[v.field] for v in self.variables}

    def vehicle(self, unit) -> Vehicle:
        return apply_values(self.baseline, self.field_values(unit))

    # ---- the domain constraint
    def frequency_hz(self, unit) -> float:
        fv = self.field_values(unit)
        base = {f: nominal_value(self.baseline, f) for f in _FREQUENCY_FIELDS}
        return bounce_frequency_hz(*(fv.get(f, base[f]) for f in _FREQUENCY_FIELDS))

    @cached_property
    def _frequency_columns(self) -> list[tuple]:
        """Per frequency field: ("moved", column, lower, span) or ("fixed", value)."""
        out = []
        for f in _FREQUENCY_FIELDS:
            var = next((v for v in self.active_variables if v.field == f), None)
            if var is None:
                out.append(("fixed", next((v.nominal for v in self.variables if v.field == f),
                                          nominal_value(self.baseline, f))))
            else:
                out.append(("moved", self.active.index(var.name), var.lower, var.span))
        return out

    def frequencies_hz(self, units: np.ndarray) -> np.ndarray:
        """The car-body frequency of many unit-cube points at once (vectorised feasibility checks)."""
        units = np.atleast_2d(np.asarray(units, dtype=float))
        cols = [np.full(len(units), c[1]) if c[0] == "fixed" else c[2] + units[:, c[1]] * c[3]
                for c in self._frequency_columns]
        k1, k2, m = cols
        return np.sqrt(2.0 * k1 * k2 / (k1 + k2) / m) / (2.0 * np.pi)

    def feasible(self, unit) -> bool:
        u = np.asarray(unit, dtype=float)
        if np.any(u < -1e-12) or np.any(u > 1 + 1e-12):
            return False
        lo, hi = self.frequency_band_hz
        return bool(lo <= self.frequencies_hz(u)[0] <= hi)

    def feasible_many(self, units: np.ndarray) -> np.ndarray:
        units = np.atleast_2d(np.asarray(units, dtype=float))
        inside = np.all((units >= -1e-12) & (units <= 1 + 1e-12), axis=1)
        f = self.frequencies_hz(np.clip(units, 0.0, 1.0))
        lo, hi = self.frequency_band_hz
        return inside & (f >= lo) & (f <= hi)

    def violation(self, unit) -> float:
        """Distance outside the frequency band [Hz] (0 when feasible); for penalties."""
        return float(self.violation_many(unit)[0])

    def violation_many(self, units: np.ndarray) -> np.ndarray:
        """``violation`` of each row of ``units``, in one call."""
        lo, hi = self.frequency_band_hz
        f = self.frequencies_hz(np.clip(np.atleast_2d(np.asarray(units, dtype=float)), 0.0, 1.0))
        return np.maximum(np.maximum(lo - f, 0.0), f - hi)

    def nominal_unit(self) -> np.ndarray:
        return self.to_unit([v.nominal for v in self.active_variables])
