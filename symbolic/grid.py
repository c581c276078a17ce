"""The operating-point table and target curves as plain typed objects (method.md §5–6)."""

from __future__ import annotations

from dataclasses import dataclass

from .parameters import OperatingPoint, Provenance

#: C = calibration point, V = validation point, * = required by the standard for compliance
MARKS = ("C", "V", "C*", "V*")


@dataclass(frozen=True)
class GridPoint:
    """One entry of the CWC table: a condition, a speed and its mark (C/V, * if required)."""

    anc_ms2: float
    wind_angle_deg: float
    speed_kmh: float
    mark: str  # one of MARKS

    @property
    def calibration(self) -> bool:
        return self.mark.startswith("C")

    @property
    def required(self) -> bool:
        return self.mark.endswith("*")

    @property
    def condition(self) -> tuple[float, float]:
        return (self.anc_ms2, self.wind_angle_deg)

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.anc_ms2, self.wind_angle_deg, self.speed_kmh)

    def operating_point(self, cant_m: float) -> OperatingPoint:
        return OperatingPoint.from_kmh(self.speed_kmh, self.wind_angle_deg, self.anc_ms2, cant_m)


@dataclass(frozen=True)
class Grid:
    name: str
    points: tuple[GridPoint, ...]  # condition by condition, speeds increasing
    provenance: Provenance

    def conditions(self) -> list[tuple[float, float]]:
        seen: list[tuple[float, float]] = []
        for p in self.points:
            if p.condition not in seen:
                seen.append(p.condition)
        return seen

    def select(self, which: str) -> tuple[GridPoint, ...]:
        """'all', 'calibration' (C marks) or 'required' (* marks)."""
        if which == "all":
            return self.points
        if which == "calibration":
            return tuple(p for p in self.points if p.calibration)
        if which == "required":
            return tuple(p for p in self.points if p.required)
        raise ValueError(f"unknown point selection {which!r} (all, calibration, required)")


@dataclass(frozen=True)
class TargetSet:
    """Reference CWCs: the target gust peak [m/s] per (a_nc, beta_w, speed km/h)."""

    name: str
    rcwc_ms: dict[tuple[float, float, float], float]  # GridPoint.key -> RCWC
    provenance: Provenance

    def target(self, point: GridPoint) -> float:
        return self.rcwc_ms[point.key]
