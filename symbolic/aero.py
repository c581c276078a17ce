"""Smooth coefficient curves and quasi-steady aerodynamic loads (symbolic).

The curves are C¹ cubic Hermite splines whose knot *values and positions* are
symbolic parameters, so one compiled library serves every table with the same
number of points, and derivatives with respect to the knot values are exact
(no ``casadi.interpolant`` pitfalls with parametric data).
"""

from __future__ import annotations

import casadi as ca

from .conventions import AERO_LOAD_COEFFICIENT, AERO_LOAD_SIGN, AERO_LOADS, AERO_MOMENTS


def hermite_tangents(x, y):
    """Three-point weighted (Bessel) slopes: C¹, linear in the knot values."""
    n = len(x)
    h = [x[i + 1] - x[i] for i in range(n - 1)]
    d = [(y[i + 1] - y[i]) / h[i] for i in range(n - 1)]
    m = [d[0]]
    for i in range(1, n - 1):
        m.append((d[i] * h[i - 1] + d[i - 1] * h[i]) / (h[i - 1] + h[i]))
    m.append(d[-1])
    return h, m


def hermite_spline(xq, x, y):
    """C¹ piecewise-cubic through (x_i, y_i) at ``xq``; clamped to the end values
    outside [x_0, x_n] (callers check the range and refuse to extrapolate)."""
    n = len(x)
    h, m = hermite_tangents(x, y)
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


def relative_wind(wind_ms, speed_ms, wind_angle_rad):
    """Air speed squared and yaw angle [deg] seen by the vehicle (method.md §1)."""
    ax = speed_ms + wind_ms * ca.cos(wind_angle_rad)
    ay = wind_ms * ca.sin(wind_angle_rad)
    return ax * ax + ay * ay, ca.atan2(ay, ax) * 180.0 / ca.pi


def aero_loads(wind_ms, P):
    """Five loads (conventions.AERO_LOADS) at the aerodynamic reference point.

    ``P`` is a ParameterView; the coefficient tables, scale factors, reference
    area and length, air density, speed and wind angle are all parameters.
    """
    va2, beta_deg = relative_wind(wind_ms, P["op.speed_ms"], P["op.wind_angle_rad"])
    q = 0.5 * P["env.air_density_kg_m3"] * va2
    area = P["aero.reference_area_m2"]
    length = P["aero.reference_length_m"]
    knots = P.vector("aero.beta_deg")
    loads = []
    for load in AERO_LOADS:
        coef = AERO_LOAD_COEFFICIENT[load]
        c = P[f"aero_scale.{coef}"] * hermite_spline(beta_deg, knots, P.vector(f"aero.{coef}"))
        scale = q * area * (length if load in AERO_MOMENTS else 1.0)
        loads.append(AERO_LOAD_SIGN[load] * scale * c)
    return ca.vertcat(*loads), beta_deg


def coefficient_curves(beta_deg, P):
    """The six scaled coefficients at ``beta_deg`` (for plots and checks)."""
    from .conventions import COEFFICIENTS

    knots = P.vector("aero.beta_deg")
    return ca.vertcat(
        *[P[f"aero_scale.{c}"] * hermite_spline(beta_deg, knots, P.vector(f"aero.{c}")) for c in COEFFICIENTS]
    )
