"""The design space of the calibration (calibration.md §1): 24 candidate variables,
their bounds, the car-body frequency band, and the one mapping between the unit
cube and physical values that every stage shares."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.parameters import Vehicle, flatten, with_values


@dataclass(frozen=True)
class DesignVariable:
    name: str  # short symbol used in tables (M_c, k_v2, C_Mx, ...)
    field: str  # dotted vehicle path (car_body.mass_kg, aero_scale.C_Mx, ...)
    nominal: float
    lower: float
    upper: float
    rule: str  # how the bounds were set: "fleet", "±15 %", ...

    @property
    def span(self) -> float:
        return self.upper - self.lower


def nominal_value(vehicle: Vehicle, field: str) -> float:
    if field.startswith("aero_scale."):
        return float(vehicle.aero_scale.get(field.split(".", 1)[1], 1.0))
    head = field.split(".", 1)[0]
    return float(flatten(getattr(vehicle, head), head + ".")[field])


def apply_values(vehicle: Vehicle, values: dict[str, float]) -> Vehicle:
    """A copy of ``vehicle`` with dotted fields replaced (aero_scale.* included)."""
    scale = dict(vehicle.aero_scale)
    fields = {}
    for field, value in values.items():
        if field.startswith("aero_scale."):
            scale[field.split(".", 1)[1]] = float(value)
        else:
            fields[field] = float(value)
    out = with_values(vehicle, fields) if fields else vehicle
    return replace(out, aero_scale={c: scale.get(c, 1.0) for c in COEFFICIENTS})


def bounce_frequency_hz(values: dict[str, float]) -> float:
    """(1/2π)·sqrt(K_eq/M_c), K_eq = 2·k1·k2/(k1 + k2) with per-bogie k1, k2 (vehicle.md §8 test 5)."""
    k1 = values["primary.vertical_stiffness_per_bogie_n_m"]
    k2 = values["secondary.vertical_stiffness_per_bogie_n_m"]
    return math.sqrt(2.0 * k1 * k2 / (k1 + k2) / values["car_body.mass_kg"]) / (2.0 * math.pi)


_FREQUENCY_FIELDS = ("primary.vertical_stiffness_per_bogie_n_m", "secondary.vertical_stiffness_per_bogie_n_m",
                     "car_body.mass_kg")


@dataclass(frozen=True)
class DesignSpace:
    """Active variables (the optimiser's coordinates) over a baseline vehicle."""

    baseline: Vehicle
    variables: tuple  # all candidates, DesignVariable
    active: tuple  # names of the variables the optimiser moves
    frequency_band_hz: tuple = (0.75, 1.40)

    @property
    def dim(self) -> int:
        return len(self.active)

    def variable(self, name: str) -> DesignVariable:
        return next(v for v in self.variables if v.name == name)

    @property
    def active_variables(self) -> list[DesignVariable]:
        return [self.variable(n) for n in self.active]

    def with_active(self, names) -> DesignSpace:
        unknown = [n for n in names if n not in {v.name for v in self.variables}]
        if unknown:
            raise ValueError(f"unknown design variables: {', '.join(unknown)}")
        return replace(self, active=tuple(n for n in (v.name for v in self.variables) if n in set(names)))

    # ---- the one mapping between the unit cube and physical values
    def to_physical(self, unit) -> np.ndarray:
        u = np.asarray(unit, dtype=float)
        lo = np.array([v.lower for v in self.active_variables])
        span = np.array([v.span for v in self.active_variables])
        return lo + u * span

    def to_unit(self, physical) -> np.ndarray:
        x = np.asarray(physical, dtype=float)
        lo = np.array([v.lower for v in self.active_variables])
        span = np.array([v.span for v in self.active_variables])
        return (x - lo) / span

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
        return bounce_frequency_hz({f: fv.get(f, base[f]) for f in _FREQUENCY_FIELDS})

    def feasible(self, unit) -> bool:
        u = np.asarray(unit, dtype=float)
        if np.any(u < -1e-12) or np.any(u > 1 + 1e-12):
            return False
        lo, hi = self.frequency_band_hz
        return lo <= self.frequency_hz(u) <= hi

    def violation(self, unit) -> float:
        """Distance outside the frequency band [Hz] (0 when feasible); for penalties."""
        lo, hi = self.frequency_band_hz
        f = self.frequency_hz(np.clip(unit, 0, 1))
        return max(lo - f, 0.0, f - hi)

    def nominal_unit(self) -> np.ndarray:
        return self.to_unit([v.nominal for v in self.active_variables])

