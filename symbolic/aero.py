"""Quasi-steady aerodynamic loads from the relative wind and the coefficient curves (method.md §1).

The curves are the C¹ Hermite splines of ``splines`` through the table,
whose values and yaw angles are model parameters, times the whole-curve
scale factors.
"""

from __future__ import annotations

import casadi as ca

from .conventions import AERO_LOAD_COEFFICIENT, AERO_LOAD_SIGN, AERO_LOADS, AERO_MOMENTS, COEFFICIENTS
from .splines import hermite_spline

#: parameters the aerodynamic loads read
PARAMETERS = ("op.speed_ms", "op.wind_angle_rad", "env.air_density_kg_m3", "aero.reference_area_m2",
              "aero.reference_length_m", "aero.beta_deg", *(f"aero.{c}" for c in COEFFICIENTS),
              *(f"aero_scale.{c}" for c in COEFFICIENTS))


def relative_wind(wind_ms, speed_ms, wind_angle_rad):
    """Air speed squared and yaw angle [deg] seen by the vehicle (method.md §1)."""
    ax = speed_ms + wind_ms * ca.cos(wind_angle_rad)
    ay = wind_ms * ca.sin(wind_angle_rad)
    return ax * ax + ay * ay, ca.atan2(ay, ax) * 180.0 / ca.pi


def aero_loads(wind_ms, P):
    """Five loads (conventions.AERO_LOADS) at the aerodynamic reference point, and the yaw angle [deg].

    ``P`` is a parameter View; the coefficient tables, scale factors, reference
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
    knots = P.vector("aero.beta_deg")
    return ca.vertcat(
        *[P[f"aero_scale.{c}"] * hermite_spline(beta_deg, knots, P.vector(f"aero.{c}")) for c in COEFFICIENTS]
    )
