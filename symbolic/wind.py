"""Wind models: given a gust peak, speed and a point on the car, the wind seen.

The interface is what the vehicle code relies on (method.md §2); new gust
shapes are added as new classes with the same three methods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .parameters import Provenance


class WindModel(Protocol):
    name: str
    provenance: Provenance

    def mean_wind_ms(self, gust_peak_ms: float) -> float: ...

    def duration_s(self, gust_peak_ms: float, speed_ms: float, car_length_m: float) -> float: ...

    def peak_time_s(self, gust_peak_ms: float, speed_ms: float) -> float: ...

    def history_ms(self, gust_peak_ms: float, speed_ms: float, t_s: np.ndarray, offsets_m: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class ChineseHatGust:
    """Stationary 'Chinese hat' gust profile along the track (EN 14067-6:2018 form).

    All constants are reconstructed (the standard's text was not at hand):
    ``u(s) = ū + (û − ū)·exp(−C·n̄·|s − s_g| / ū)`` with ``ū = û / (1 + A·I_u)``.
    The gust centre ``s_g`` is the track origin; the car's middle starts far
    enough before it that the wind there is within ``start_fraction`` of ū.
    """

    name: str = "en14067-6-reconstructed"
    peak_factor: float = 3.0  # A
    turbulence_intensity: float = 0.10  # I_u
    decay_constant: float = 5.0  # C
    frequency_hz: float = 0.10  # n̄
    start_fraction: float = 0.01
    tail_s: float = 2.0  # run on after the gust centre has passed the rear
    provenance: Provenance = Provenance("method.md §2 reconstruction", "reconstructed")

    def mean_wind_ms(self, gust_peak_ms: float) -> float:
        return gust_peak_ms / (1.0 + self.peak_factor * self.turbulence_intensity)

    def decay_length_m(self, gust_peak_ms: float) -> float:
        return self.mean_wind_ms(gust_peak_ms) / (self.decay_constant * self.frequency_hz)

    def lead_distance_m(self, gust_peak_ms: float) -> float:
        """Distance from the car's middle to the gust centre at t = 0."""
        ubar = self.mean_wind_ms(gust_peak_ms)
        if ubar <= 0.0:
            return 0.0
        excess = (gust_peak_ms - ubar) / (self.start_fraction * ubar)
        return self.decay_length_m(gust_peak_ms) * math.log(max(excess, 1.0))

    def duration_s(self, gust_peak_ms: float, speed_ms: float, car_length_m: float) -> float:
        return (self.lead_distance_m(gust_peak_ms) + 0.5 * car_length_m) / speed_ms + self.tail_s

    def peak_time_s(self, gust_peak_ms: float, speed_ms: float) -> float:
        """When the car's middle passes the gust centre."""
        return self.lead_distance_m(gust_peak_ms) / speed_ms

    def wind_at_ms(self, gust_peak_ms: float, distance_to_centre_m: np.ndarray) -> np.ndarray:
        ubar = self.mean_wind_ms(gust_peak_ms)
        decay = np.exp(-np.abs(distance_to_centre_m) / self.decay_length_m(gust_peak_ms))
        return ubar + (gust_peak_ms - ubar) * decay

    def history_ms(self, gust_peak_ms: float, speed_ms: float, t_s: np.ndarray, offsets_m: np.ndarray) -> np.ndarray:
        """Wind seen by the car, averaged over points at ``offsets_m`` from its middle."""
        if gust_peak_ms <= 0.0:  # no wind at all
            return np.zeros(len(t_s))
        s0 = -self.lead_distance_m(gust_peak_ms)
        s = s0 + speed_ms * np.asarray(t_s)[:, None] + np.asarray(offsets_m)[None, :]
        return self.wind_at_ms(gust_peak_ms, s).mean(axis=1)


def evaluation_offsets_m(car_length_m: float, n_points: int) -> np.ndarray:
    """Points spread evenly along the car (one point: its middle)."""
    if n_points <= 1:
        return np.zeros(1)
    return np.linspace(-0.5, 0.5, n_points) * car_length_m * (1.0 - 1.0 / n_points)
