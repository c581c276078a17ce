"""Stage-1 objective (calibration.md §3, reference paper eq. 1)."""

from __future__ import annotations

import numpy as np


def stage1_objective(y, limit: float = 0.9, lam: float = 1.0, theta: float = 10.0) -> float:
    """J = (1/M)·Σ_k [(y_k − limit)² + λ·P1 + θ·P2_k].

    P1 = max_m (y_m − limit)² guards the worst point (the same for every k);
    P2_k = max(0, limit − y_k)² penalises the non-conservative side (CWC above
    the RCWC).  NaN when any response is missing (a failed simulation).
    """
    y = np.asarray(y, dtype=float)
    if not np.all(np.isfinite(y)):
        return float("nan")
    dev2 = (y - limit) ** 2
    p1 = dev2.max()
    p2 = np.maximum(0.0, limit - y) ** 2
    return float(np.mean(dev2 + lam * p1 + theta * p2))
