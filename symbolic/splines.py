"""C¹ cubic Hermite splines with Bessel tangents: symbolic (CasADi) and numeric (NumPy).

Knot *values and positions* may be symbolic, so one compiled library serves
every table with the same number of points and derivatives with respect to
the values are exact (no ``casadi.interpolant`` pitfalls with parametric
data).  The spline is linear in the knot values, which the numeric side
exposes as a basis matrix: ``values_at(xq) = basis(xq, x) @ y``.

Outside ``[x_0, x_n]`` the spline is held at its end values (callers check
the range and refuse to extrapolate where that matters).
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def hermite_tangents(x, y, zero_end_slopes: bool = False):
    """Interval widths and three-point weighted (Bessel) slopes: C¹, linear in the values.

    ``zero_end_slopes`` makes the spline join its constant extension
    smoothly (used for factor curves held constant beyond their end knots).
    """
    n = len(x)
    h = [x[i + 1] - x[i] for i in range(n - 1)]
    d = [(y[i + 1] - y[i]) / h[i] for i in range(n - 1)]
    m = [0 * d[0] if zero_end_slopes else d[0]]
    for i in range(1, n - 1):
        m.append((d[i] * h[i - 1] + d[i - 1] * h[i]) / (h[i - 1] + h[i]))
    m.append(0 * d[-1] if zero_end_slopes else d[-1])
    return h, m


def hermite_spline(xq, x, y, zero_end_slopes: bool = False):
    """Symbolic C¹ piecewise-cubic through (x_i, y_i) at ``xq`` (CasADi SX/MX or numbers)."""
    n = len(x)
    h, m = hermite_tangents(x, y, zero_end_slopes)
    xc = ca.fmin(ca.fmax(xq, x[0]), x[n - 1])
    out = 0
    for i in range(n - 1):
        t = (xc - x[i]) / h[i]
        t2 = t * t
        t3 = t2 * t
        seg = (
            (2 * t3 - 3 * t2 + 1) * y[i]
            + (t3 - 2 * t2 + t) * h[i] * m[i]
            + (-2 * t3 + 3 * t2) * y[i + 1]
            + (t3 - t2) * h[i] * m[i + 1]
        )
        inside = xc < x[i + 1] if i < n - 2 else xc <= x[i + 1]
        lower = xc >= x[i]
        out = out + ca.if_else(ca.logic_and(lower, inside), seg, 0)
    return out


def basis(xq, x, zero_end_slopes: bool = False, derivative: bool = False) -> np.ndarray:
    """Matrix B (len(xq) × len(x)) with spline(xq) = B @ y, or its derivative d/dxq with ``derivative``.

    Built by pushing unit vectors through the same formula, so it is exact
    for the spline above.
    """
    xq = np.atleast_1d(np.asarray(xq, dtype=float))
    x = np.asarray(x, dtype=float)
    return np.column_stack([_evaluate(xq, x, np.eye(len(x))[j], zero_end_slopes, derivative)
                            for j in range(len(x))])


def evaluate(xq, x, y, zero_end_slopes: bool = False, derivative: bool = False) -> np.ndarray:
    """Numeric spline (or its derivative) at ``xq``; vectorised."""
    return _evaluate(np.atleast_1d(np.asarray(xq, dtype=float)), np.asarray(x, dtype=float),
                     np.asarray(y, dtype=float), zero_end_slopes, derivative)


def _evaluate(xq: np.ndarray, x: np.ndarray, y: np.ndarray, zero_end_slopes: bool, derivative: bool) -> np.ndarray:
    h, m = hermite_tangents(list(x), list(y), zero_end_slopes)
    h, m = np.asarray(h), np.asarray(m)
    xc = np.clip(xq, x[0], x[-1])
    i = np.clip(np.searchsorted(x, xc, side="right") - 1, 0, len(x) - 2)
    t = (xc - x[i]) / h[i]
    if derivative:
        dt = np.where((xq < x[0]) | (xq > x[-1]), 0.0, 1.0 / h[i])  # flat beyond the ends
        t2 = t * t
        d = ((6 * t2 - 6 * t) * y[i] + (3 * t2 - 4 * t + 1) * h[i] * m[i] + (-6 * t2 + 6 * t) * y[i + 1]
             + (3 * t2 - 2 * t) * h[i] * m[i + 1])
        return d * dt
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * y[i] + (t3 - 2 * t2 + t) * h[i] * m[i] + (-2 * t3 + 3 * t2) * y[i + 1]
            + (t3 - t2) * h[i] * m[i + 1])
