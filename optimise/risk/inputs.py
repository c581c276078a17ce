"""The line, its sections and its wind climates as plain typed objects (line-risk.md §1).

SI-free edges as in the files (km, km/h, degrees); the risk mathematics turns
them into arrays once (``Line.arrays``).
"""

from __future__ import annotations

import math
from dataclasses import InitVar, dataclass, field

import numpy as np
from crosswind.symbolic.conventions import GRAVITY_MS2
from crosswind.symbolic.parameters import Provenance
from crosswind.symbolic.quantities import Invalid

#: the directions the wind comes from: centres of the 12 sectors, 30° wide, clockwise from north
SECTOR_FROM_DEG = tuple(float(30 * i) for i in range(12))
#: curve turning -> sign used by the method: +1 right, -1 left, 0 straight (for the "up" direction)
CURVE_SIGN = {"right": 1.0, "left": -1.0, "straight": 0.0}
#: how far the sector frequencies may sum from 1 (data rounded to a few digits), and sections be from touching
FREQUENCY_TOLERANCE = 0.005
CHAINAGE_TOLERANCE_KM = 1e-6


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
    #: the directions the data gives its sectors (a climate file does): refused unless those of SECTOR_FROM_DEG
    from_deg: InitVar[tuple[float, ...]] = SECTOR_FROM_DEG

    def __post_init__(self, from_deg: tuple[float, ...]) -> None:
        counts = {len(self.frequency), len(self.weibull_a_ms), len(self.weibull_k), len(from_deg)}
        if counts != {len(SECTOR_FROM_DEG)}:
            raise Invalid("sectors", "a list of 12 sectors (from_deg 0, 30, ..., 330)",
                          " or ".join(f"{n} entries" for n in sorted(counts - {len(SECTOR_FROM_DEG)})))
        for i, (deg, start) in enumerate(zip(from_deg, SECTOR_FROM_DEG)):
            if abs(deg - start) > 1e-9:
                raise Invalid(f"sectors[{i}].from_deg", f"{start:g} (sectors in order, 30° apart from north)", deg)
        total = sum(self.frequency)
        if abs(total - 1.0) > FREQUENCY_TOLERANCE:
            raise Invalid("sectors[*].frequency", "frequencies summing to 1", f"a sum of {total:.4g}")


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

    def __post_init__(self) -> None:
        if self.curve not in CURVE_SIGN:
            raise Invalid("curve", "left, right or straight", self.curve)
        if self.to_km <= self.from_km:
            raise Invalid("to_km", f"a chainage beyond from_km ({self.from_km:g} km)", self.to_km)
        if self.curve == "straight" and self.anc_ms2 > 0:
            raise Invalid("anc_ms2", "0 on straight track (or a curve: left or right)", self.anc_ms2)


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

    def __post_init__(self) -> None:
        for i, s in enumerate(self.sections):
            if s.climate not in self.climates:
                raise Invalid(f"sections[{i}].climate", f"one of the line's climates ({', '.join(self.climates)})",
                              s.climate)
        for i, (a, b) in enumerate(zip(self.sections, self.sections[1:]), start=1):
            if not math.isclose(b.from_km, a.to_km, abs_tol=CHAINAGE_TOLERANCE_KM):
                raise Invalid(f"sections[{i}].from_km", f"{a.to_km:g} (sections contiguous and increasing: the "
                              "previous to_km)", f"{b.from_km:g} ({'overlapping' if b.from_km < a.to_km else 'a gap'})")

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
