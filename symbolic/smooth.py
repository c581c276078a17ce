"""Overflow-safe smooth approximations, valid for CasADi SX/MX and floats.

Everything the optimisers differentiate through must be C¹, and every
exponential must be safe for large arguments (vehicle.md §6).
"""

from __future__ import annotations

import casadi as ca


def softplus(z, width):
    """Smooth ``max(z, 0)`` of transition ``width``; never overflows."""
    s = z / width
    return width * (ca.fmax(s, 0) + ca.log1p(ca.exp(-ca.fabs(s))))


def smooth_abs(z, eps):
    """Smooth ``|z|``, within ``eps`` of it, C^∞."""
    return ca.sqrt(z * z + eps * eps)


def smooth_sign(z, eps):
    """Smooth sign, ``z / smooth_abs(z)``."""
    return z / smooth_abs(z, eps)


def smooth_positive(z, floor):
    """A strictly positive version of ``z`` (≈ ``z`` when ``z ≫ floor``)."""
    return softplus(z, floor) + 1e-3 * floor
