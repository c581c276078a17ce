"""Track geometry and the frame's pseudo-accelerations (vehicle.md §1, method.md §4)."""

from __future__ import annotations

import math

from .conventions import GRAVITY_MS2


def cant_angle_rad(cant_m: float, contact_half_distance_m: float) -> float:
    return math.asin(cant_m / (2.0 * contact_half_distance_m))


def curvature_1_m(speed_ms: float, anc_ms2: float, cant_m: float, contact_half_distance_m: float,
                  gravity_ms2: float = GRAVITY_MS2) -> float:
    """1/R with R = v² / (a_nc + g·h_t/(2·b0)); zero on straight track (a_nc = 0, no cant)."""
    if anc_ms2 == 0.0 and cant_m == 0.0:
        return 0.0
    return (anc_ms2 + gravity_ms2 * cant_m / (2.0 * contact_half_distance_m)) / speed_ms**2


def track_case(speed_ms: float, anc_ms2: float, cant_m: float, contact_half_distance_m: float,
               gravity_ms2: float = GRAVITY_MS2) -> tuple[float, float]:
    """(curvature [1/m], cant angle [rad]) of an operating point.

    Straight track (a_nc = 0) has no cant: the standard's straight-track cases
    are level, the cant belongs to the curve.
    """
    if anc_ms2 == 0.0:
        return 0.0, 0.0
    return (curvature_1_m(speed_ms, anc_ms2, cant_m, contact_half_distance_m, gravity_ms2),
            cant_angle_rad(cant_m, contact_half_distance_m))


def frame_accelerations(speed_ms, curvature_1_m, cant_angle_rad, gravity_ms2, cos=math.cos, sin=math.sin):
    """(a_y, a_z) felt by every body in track axes; works on floats and CasADi symbols."""
    centripetal = speed_ms * speed_ms * curvature_1_m
    a_y = centripetal * cos(cant_angle_rad) - gravity_ms2 * sin(cant_angle_rad)
    a_z = -gravity_ms2 * cos(cant_angle_rad) - centripetal * sin(cant_angle_rad)
    return a_y, a_z
