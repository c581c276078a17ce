"""Aerodynamic loads on the car body (method.md §1).

The five loads (F_y, F_z, M_x, M_y, M_z) arrive as inputs at the
aerodynamic reference point — top of rail, track centre, middle of the car
— and are moved to the car body's centre of gravity, M_cg = M_ref + (r_ref −
r_cg) × F.  Drag is balanced by traction at rail level and adds nothing.
The quasi-static counterpart gives the steady loads the three-mass model needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .base import Compliance
from .kinematics import add, cross

NAME = "aero_load"
SITE = "car-body"
PARAMETERS = ("car_body.cg_height_m",)


def apply(P, ctx, index: int = 0) -> None:
    car, loads = ctx.car, ctx.aero_loads
    f_aero = [0, loads[0], loads[1]]
    car.force = add(car.force, f_aero)
    arm = [0, 0, -P["car_body.cg_height_m"]]
    car.moment = add(car.moment, add([loads[2], loads[3], loads[4]], cross(arm, f_aero)))


@dataclass(frozen=True)
class SteadyLoads:
    """Steady aerodynamic loads for the quasi-static balance (tunnel signs: leeward, overturning positive)."""

    lateral_force_n: float
    rail_moment_nm: float  # overturning about the track-centre, rail-level point
    lee_rail_moment_nm: float  # about the lee rail: C_Mx,lee = C_Mx + (b0/d)·C_Fz
    front_share: float  # the front bogie's share, split by the centre of pressure x_cp = d·C_Mz/C_Fy


def _pchip_edge(h0: float, h1: float, m0: float, m1: float) -> float:
    """One-sided three-point end slope, shape preserving (scipy's PchipInterpolator._edge_case)."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


class Pchip:
    """Monotone piecewise-cubic Hermite interpolation, as scipy's ``PchipInterpolator`` (extrapolating).

    Written out (slopes, cubic coefficients and their evaluation in scipy's order of operations)
    because importing scipy.interpolate was a fifth of every worker process's start.
    """

    def __init__(self, x, y):
        self.x = x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        hk = np.diff(x)
        mk = (y[1:] - y[:-1]) / hk
        d = np.zeros_like(y)
        if len(y) == 2:
            d[:] = mk[0]
        else:
            smk = np.sign(mk)
            flat = (smk[1:] != smk[:-1]) | (mk[1:] == 0) | (mk[:-1] == 0)
            w1, w2 = 2 * hk[1:] + hk[:-1], hk[1:] + 2 * hk[:-1]
            with np.errstate(divide="ignore", invalid="ignore"):
                whmean = (w1 / mk[:-1] + w2 / mk[1:]) / (w1 + w2)
            d[1:-1] = np.where(flat, 0.0, 1.0 / np.where(flat, 1.0, whmean))
            d[0] = _pchip_edge(hk[0], hk[1], mk[0], mk[1])
            d[-1] = _pchip_edge(hk[-1], hk[-2], mk[-1], mk[-2])
        slope = np.diff(y) / hk
        t = (d[:-1] + d[1:] - 2 * slope) / hk
        self.c = np.stack((t / hk, (slope - d[:-1]) / hk - t, d[:-1], y[:-1]))

    def __call__(self, x_new: float) -> float:
        x = self.x
        i = min(max(int(np.searchsorted(x, x_new, side="right")) - 1, 0), len(x) - 2)
        s = x_new - x[i]
        res, z = 0.0, 1.0
        for k in range(4):  # scipy's evaluate_poly1: the sum of c[3 - k]·s^k, powers built up
            res = res + self.c[3 - k, i] * z
            if k < 3:
                z *= s
        return float(res)


@lru_cache(maxsize=512)
def _pchip(beta_deg: tuple, values: tuple) -> Pchip:
    # built once per curve: the quasi-static CWC guesses read the same curves thousands of times, and
    # building the interpolant was three quarters of the main process's work in a CWC table
    return Pchip(beta_deg, values)


def aero_coefficients(vehicle, beta_deg: float) -> dict[str, float]:
    """Scaled coefficients at one yaw angle, read with PCHIP: independent of the model's spline."""
    a = vehicle.model_coefficients()
    beta = tuple(float(b) for b in a.beta_deg)
    return {c: vehicle.aero_scale.get(c, 1.0) * float(_pchip(beta, tuple(float(v) for v in a.curve(c)))(beta_deg))
            for c in a.curves}


def steady_loads(vehicle, env, op, wind_ms: float, dynamic_factor: float = 1.0) -> SteadyLoads:
    b0 = vehicle.wheelset.contact_half_distance_m
    a = vehicle.aerodynamics
    wx = op.speed_ms + wind_ms * math.cos(math.radians(op.wind_angle_deg))
    wy = wind_ms * math.sin(math.radians(op.wind_angle_deg))
    beta = math.degrees(math.atan2(wy, wx))
    q = 0.5 * env.air_density_kg_m3 * (wx * wx + wy * wy) * dynamic_factor
    c = aero_coefficients(vehicle, beta)
    area, d = a.reference_area_m2, a.reference_length_m
    f_y = q * area * c["C_Fy"]
    m_rail = q * area * d * c["C_Mx"]
    m_lee = q * area * d * (c["C_Mx"] + (b0 / d) * c["C_Fz"])
    a2 = 0.5 * vehicle.bogie.centre_spacing_m
    x_cp = d * c["C_Mz"] / c["C_Fy"] if abs(c["C_Fy"]) > 1e-9 else 0.0
    return SteadyLoads(f_y, m_rail, m_lee, min(max(0.5 + x_cp / (2 * a2), 0.0), 1.0))


def quasi_static(vehicle) -> list[Compliance]:
    return []  # a load, not a compliance: see steady_loads
