"""Wheel unloading ΔQ/Q0 per bogie, the low-pass filter and the assessed maximum (method.md §3)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .conventions import WINDWARD_SIDE
from .filtering import butter_sos, sosfiltfilt

#: wheel-load rows (see vehicle.WHEEL_LOADS) of the windward wheels of each bogie
WINDWARD_ROWS = ((2 * 0 + WINDWARD_SIDE, 2 * 1 + WINDWARD_SIDE), (2 * 2 + WINDWARD_SIDE, 2 * 3 + WINDWARD_SIDE))


def unloading(wheel_loads_n: np.ndarray, static_wheel_load_n: float) -> np.ndarray:
    """ΔQ/Q0 of each bogie's windward wheels: rows (front, rear) over time."""
    q = np.asarray(wheel_loads_n)
    return np.vstack([1.0 - (q[a] + q[b]) / (2.0 * static_wheel_load_n) for a, b in WINDWARD_ROWS])


def lowpass(signal: np.ndarray, sample_hz: float, cutoff_hz: float | None, order: int = 2) -> np.ndarray:
    """Zero-phase Butterworth low-pass along the last axis (None: unfiltered)."""
    if cutoff_hz is None:
        return np.asarray(signal, dtype=float)
    return sosfiltfilt(butter_sections(order, float(cutoff_hz), float(sample_hz)), signal)


@lru_cache(maxsize=16)
def butter_sections(order: int, cutoff_hz: float, sample_hz: float) -> np.ndarray:
    """The Butterworth second-order sections (designing them took a tenth of a simulation)."""
    sos = butter_sos(order, cutoff_hz, sample_hz)
    sos.flags.writeable = False
    return sos


def governing(dq_q0: np.ndarray, t_s: np.ndarray) -> tuple[float, int, float]:
    """(max ΔQ/Q0, governing bogie 1 = front / 2 = rear, time of the maximum [s])."""
    j, k = np.unravel_index(int(np.argmax(dq_q0)), dq_q0.shape)
    return float(dq_q0[j, k]), int(j) + 1, float(t_s[k])
