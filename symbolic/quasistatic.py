"""Quasi-static three-mass roll balance (vehicle.md §7): an independent check of
the multibody model, the CWC search's first guess and an instant estimate.

Per bogie j, moments about the lee rail:

    ΔQ/Q0|_j = [M_lee,j + Σ m_ij·a_y·h_i + Σ m_ij·(−a_z)·Δy_i] / (b0·Σ m_ij·g) + (1 + a_z/g)

The last term is zero on level track (a_z = −g); in a canted curve it carries
the extra load the frame's vertical acceleration puts on every wheel, which
the windward unloading is measured against (Q0 is the straight-track value).
The lateral shifts Δy_i come from the suspension's lateral and roll
compliance, the bump stop included, under the same loads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .parameters import Environment, OperatingPoint, Vehicle
from .track import frame_accelerations, track_case


@dataclass(frozen=True)
class QuasiStaticResult:
    front: float
    rear: float
    vehicle: float  # whole-vehicle balance, no split

    @property
    def max_dq_q0(self) -> float:
        return max(self.front, self.rear)


def _bump_force(vehicle: Vehicle, deflection_m: float) -> float:
    b = vehicle.bump_stop
    excess = abs(deflection_m) - b.clearance_m
    if excess <= 0:
        return 0.0
    xs, fs = np.asarray(b.deflection_m), np.asarray(b.force_n)
    slope = (fs[-1] - fs[-2]) / (xs[-1] - xs[-2])
    f = np.interp(excess, xs, fs) + max(excess - xs[-1], 0.0) * slope
    return math.copysign(b.scale * f, deflection_m)


def _secondary_lateral_shift(vehicle: Vehicle, force_n: float) -> float:
    """Car–bogie lateral deflection of one bogie's secondary stage (spring + bump stop)."""
    k = vehicle.secondary.lateral_stiffness_per_bogie_n_m

    def residual(y):
        return k * y + _bump_force(vehicle, y) - force_n

    hi = abs(force_n) / k + 1e-6
    return brentq(residual, -hi, hi, xtol=1e-9) if force_n != 0 else 0.0


def aero_coefficients(vehicle: Vehicle, beta_deg: float) -> dict:
    """Scaled coefficients at one yaw angle (PCHIP: independent of the model's spline)."""
    from scipy.interpolate import PchipInterpolator

    a = vehicle.aerodynamics
    return {c: vehicle.aero_scale.get(c, 1.0) * float(PchipInterpolator(a.beta_deg, a.curve(c))(beta_deg))
            for c in a.curves}


def unloading(vehicle: Vehicle, env: Environment, op: OperatingPoint, wind_ms: float,
              dynamic_factor: float = 1.0) -> QuasiStaticResult:
    """Quasi-static ΔQ/Q0 of each bogie and of the whole vehicle under a steady wind."""
    g = env.gravity_ms2
    b0 = vehicle.wheelset.contact_half_distance_m
    curvature, cant = track_case(op.speed_ms, op.anc_ms2, op.cant_m, b0, g)
    a_y, a_z = frame_accelerations(op.speed_ms, curvature, cant, g)

    a = vehicle.aerodynamics
    wx = op.speed_ms + wind_ms * math.cos(math.radians(op.wind_angle_deg))
    wy = wind_ms * math.sin(math.radians(op.wind_angle_deg))
    beta = math.degrees(math.atan2(wy, wx))
    q = 0.5 * env.air_density_kg_m3 * (wx * wx + wy * wy) * dynamic_factor
    c = aero_coefficients(vehicle, beta)
    area, d = a.reference_area_m2, a.reference_length_m
    f_y = q * area * c["C_Fy"]
    m_rail = q * area * d * c["C_Mx"]  # overturning about the track-centre rail-level point
    m_lee = q * area * d * (c["C_Mx"] + (b0 / d) * c["C_Fz"])  # about the lee rail
    a2 = 0.5 * vehicle.bogie.centre_spacing_m
    x_cp = d * c["C_Mz"] / c["C_Fy"] if abs(c["C_Fy"]) > 1e-9 else 0.0
    front_share = min(max(0.5 + x_cp / (2 * a2), 0.0), 1.0)

    cb, bg, ws = vehicle.car_body, vehicle.bogie, vehicle.wheelset
    m_half, h_c, h_b, r0 = 0.5 * cb.mass_kg, cb.cg_height_m, bg.cg_height_m, ws.rolling_radius_m
    sec, pri = vehicle.secondary, vehicle.primary
    h_s = sec.height_m

    def per_bogie(share: float) -> float:
        # secondary: lateral deflection and car-body roll relative to the bogie
        f_sec = share * f_y + m_half * a_y
        dy_sec = _secondary_lateral_shift(vehicle, f_sec)
        m_sec = share * (m_rail - f_y * h_s) + m_half * a_y * (h_c - h_s)
        k_roll2 = sec.vertical_stiffness_per_bogie_n_m * sec.half_spacing_m**2 + sec.anti_roll_stiffness_per_bogie_nm_rad
        phi_sec = m_sec / (k_roll2 - m_half * (-a_z) * (h_c - h_s))
        # primary: lateral deflection and roll of bogie + car half relative to the wheelsets
        f_pri = f_sec + bg.mass_kg * a_y
        dy_pri = f_pri / (4 * pri.lateral_stiffness_per_axle_box_n_m)
        m_pri = share * (m_rail - f_y * r0) + a_y * (m_half * (h_c - r0) + bg.mass_kg * (h_b - r0))
        k_roll1 = pri.vertical_stiffness_per_bogie_n_m * pri.half_spacing_m**2
        phi_pri = m_pri / (k_roll1 - (-a_z) * (m_half * (h_c - r0) + bg.mass_kg * (h_b - r0)))
        shift_car = dy_sec + phi_sec * (h_c - h_s) + dy_pri + phi_pri * (h_c - r0)
        shift_bogie = dy_pri + phi_pri * (h_b - r0)
        masses = (m_half, bg.mass_kg, 2 * ws.mass_kg)
        heights = (h_c, h_b, r0)
        shifts = (shift_car, shift_bogie, 0.0)
        total_mg = sum(masses) * g
        moment = share * m_lee + sum(m * a_y * h for m, h in zip(masses, heights)) + sum(
            m * (-a_z) * s for m, s in zip(masses, shifts))
        return moment / (b0 * total_mg) + (1.0 + a_z / g)

    return QuasiStaticResult(per_bogie(front_share), per_bogie(1.0 - front_share), per_bogie(0.5))


def critical_gust_ms(vehicle: Vehicle, env: Environment, op: OperatingPoint, gust_to_mean: float,
                     dynamic_factor: float = 1.0, upper_ms: float = 120.0) -> float | None:
    """Gust peak at which the quasi-static ΔQ/Q0 (mean wind × dynamic factor) reaches the limit."""
    limit = env.unloading_limit

    def f(peak):
        return unloading(vehicle, env, op, peak / gust_to_mean, dynamic_factor).max_dq_q0 - limit

    if f(0.0) >= 0 or f(upper_ms) <= 0:
        return None
    return brentq(f, 0.0, upper_ms, xtol=1e-3)
