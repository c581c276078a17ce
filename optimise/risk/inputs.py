"""The line, its sections and its wind climates as plain typed objects (line-risk.md §1).

SI-free edges as in the files (km, km/h, degrees); the risk mathematics turns
them into arrays once (``Line.arrays``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from crosswind.symbolic.conventions import GRAVITY_MS2
from crosswind.symbolic.parameters import Provenance

#: the directions the wind comes from: centres of the 12 sectors, 30° wide, clockwise from north
SECTOR_FROM_DEG = tuple(float(30 * i) for i in range(12))
#: curve turning -> sign used by the method: +1 right, -1 left, 0 straight (for the "up" direction)
CURVE_SIGN = {"right": 1.0, "left": -1.0, "straight": 0.0}


@dataclass(frozen=True)
class WindClimate:
    """Per sector (the direction the wind comes from): frequency and Weibull scale A [m/s] and shape k."""

    name: str
    frequency: tuple[float, ...]  # 12 values summing to 1
    weibull_a_ms: tuple[float, ...]
    weibull_k: tuple[float, ...]
    gust_factor: float  # G = gust peak / mean wind
    gust_factor_source: str  # where G comes from (the wind model's constants, or the climate file)
    provenance: Provenance
    gust_factor_status: str = "reconstructed"


@dataclass(frozen=True)
class Section:
    from_km: float
    to_km: float
    speed_kmh: float
    anc_ms2: float  # uncompensated lateral acceleration at line speed
    curve: str  # left | right | straight (as seen in the "up" direction)
    bearing_deg: float  # heading of the "up" direction, clockwise from north
    exposure: float  # local gust speed-up relative to the climate's reference wind
    climate: str
    trains_per_year: float  # in each direction
    cant_m: float
    barrier: float = 1.0  # sheltering factor on the local wind, (0, 1]


@dataclass(frozen=True)
class Threshold:
    """A risk threshold: per passage (probability) or per year (expected exceedances, per direction)."""

    value: float
    per: str = "passage"  # "passage" | "year"

    def describe(self) -> str:
        return f"{self.value:.3g} per {self.per}" + (" (each direction)" if self.per == "year" else "")


@dataclass(frozen=True)
class Line:
    name: str
    sections: tuple[Section, ...]
    climates: dict[str, WindClimate]
    provenance: Provenance
    restriction_floor_kmh: float = 120.0
    threshold: Threshold | None = None
    file: str = ""
    climate_files: dict[str, str] = field(default_factory=dict)

    @property
    def climate_names(self) -> list[str]:
        return list(self.climates)

    def arrays(self, contact_half_distance_m: float = 0.75) -> SectionArrays:
        return SectionArrays.of(self.sections, self.climate_names, contact_half_distance_m)


@dataclass(frozen=True)
class SectionArrays:
    """The sections as arrays (one entry per section): what the vectorised risk computation reads."""

    from_km: np.ndarray
    to_km: np.ndarray
    speed_kmh: np.ndarray
    anc_ms2: np.ndarray
    curve_sign: np.ndarray
    bearing_deg: np.ndarray
    exposure: np.ndarray
    barrier: np.ndarray
    climate: np.ndarray  # index into the line's climates
    trains_per_year: np.ndarray
    cant_m: np.ndarray
    cant_accel_ms2: np.ndarray  # g·h_t/(2·b0): the lateral acceleration the cant balances

    @classmethod
    def of(cls, sections, climate_names: list[str], contact_half_distance_m: float = 0.75) -> SectionArrays:
        def col(name):
            return np.array([getattr(s, name) for s in sections], dtype=float)

        cant = col("cant_m")
        curve = np.array([CURVE_SIGN[s.curve] for s in sections], dtype=float)
        return cls(col("from_km"), col("to_km"), col("speed_kmh"), col("anc_ms2"), curve, col("bearing_deg"),
                   col("exposure"), col("barrier"), np.array([climate_names.index(s.climate) for s in sections]),
                   col("trains_per_year"), cant,
                   np.where(curve != 0, GRAVITY_MS2 * cant / (2.0 * contact_half_distance_m), 0.0))

    def __len__(self) -> int:
        return len(self.speed_kmh)

    def replace(self, **changes) -> SectionArrays:
        import dataclasses

        return dataclasses.replace(self, **changes)

    def take(self, index: np.ndarray) -> SectionArrays:
        import dataclasses

        return SectionArrays(**{f.name: getattr(self, f.name)[index] for f in dataclasses.fields(self)})


def climate_arrays(climates: list[WindClimate]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(frequency, A, k) of shape (climates, 12) and G of shape (climates,)."""
    return (np.array([c.frequency for c in climates], dtype=float),
            np.array([c.weibull_a_ms for c in climates], dtype=float),
            np.array([c.weibull_k for c in climates], dtype=float),
            np.array([c.gust_factor for c in climates], dtype=float))
