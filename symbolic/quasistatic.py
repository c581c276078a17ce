"""Quasi-static three-mass roll balance (vehicle.md §7): an independent check of
the multibody model, the CWC search's first guess and an instant estimate.

Per bogie j, moments about the lee rail:

    ΔQ/Q0|_j = [M_lee,j + Σ m_ij·a_y·h_i + Σ m_ij·(−a_z)·Δy_i] / (b0·Σ m_ij·g) + (1 + a_z/g)

The last term is zero on level track (a_z = −g); in a canted curve it carries
the extra load the frame's vertical acceleration puts on every wheel, which
the windward unloading is measured against (Q0 is the straight-track value).
The lateral shifts Δy_i come from the suspension's lateral and roll
compliance under the same loads; each force element contributes its own
(``Compliance``, the counterpart beside its dynamic equations), the bump
stop included.

It supports only the linearised contact: the wheel loads act at ±b0 whatever the vehicle's profile pair
(with S1002 / 60E1 the contact points move and the multibody model unloads a few per cent more).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .elements import ELEMENTS
from .elements.aero_load import aero_coefficients, steady_loads
from .elements.bodies import masses_and_heights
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


@dataclass(frozen=True)
class Stage:
    """One suspension stage of a bogie, summed over its elements' quasi-static counterparts."""

    lateral_stiffness_n_m: float
    roll_stiffness_nm_rad: float
    laws: tuple  # nonlinear lateral laws f(Δy) [N]

    def lateral_shift_m(self, force_n: float) -> float:
        """Lateral deflection under ``force_n``: closed form when linear, else the root of the force balance."""
        k = self.lateral_stiffness_n_m
        if not self.laws:
            return force_n / k
        if force_n == 0:
            return 0.0

        def residual(y):
            return k * y + sum(law(y) for law in self.laws) - force_n

        hi = abs(force_n) / k + 1e-6
        return brentq(residual, -hi, hi, xtol=1e-9)


def brentq(f, xa: float, xb: float, xtol: float = 2e-12, rtol: float = 8.881784197001252e-16,
           maxiter: int = 100) -> float:
    """Brent's root finder, step for step as scipy.optimize.brentq (its C loop, written out).

    Importing scipy.optimize for this one function was a fifth of every worker process's start.
    """
    xpre, xcur = float(xa), float(xb)
    xblk = fblk = spre = scur = 0.0
    fpre, fcur = f(xpre), f(xcur)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):  # good short step
                spre, scur = scur, stry
            else:  # bisect
                spre = scur = sbis
        else:  # bisect
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = f(xcur)
    return xcur


def stages(vehicle: Vehicle) -> dict[str, Stage]:
    """The primary and secondary stage of one bogie, from every element's counterpart (registry order)."""
    parts = [c for element in ELEMENTS for c in element.quasi_static(vehicle)]
    out = {}
    for name in ("primary", "secondary"):
        mine = [c for c in parts if c.stage == name]
        lateral = roll = 0.0
        for c in mine:
            lateral += c.lateral_stiffness_n_m
            roll += c.roll_stiffness_nm_rad
        out[name] = Stage(lateral, roll, tuple(c.lateral_force_n for c in mine if c.lateral_force_n is not None))
    return out


def unloading(vehicle: Vehicle, env: Environment, op: OperatingPoint, wind_ms: float,
              dynamic_factor: float = 1.0) -> QuasiStaticResult:
    """Quasi-static ΔQ/Q0 of each bogie and of the whole vehicle under a steady wind."""
    g = env.gravity_ms2
    b0 = vehicle.wheelset.contact_half_distance_m
    curvature, cant = track_case(op.speed_ms, op.anc_ms2, op.cant_m, b0, g)
    a_y, a_z = frame_accelerations(op.speed_ms, curvature, cant, g)
    aero = steady_loads(vehicle, env, op, wind_ms, dynamic_factor)
    f_y, m_rail = aero.lateral_force_n, aero.rail_moment_nm
    (m_half, m_b, m_ws), (h_c, h_b, r0) = masses_and_heights(vehicle)
    h_s = vehicle.secondary.height_m
    st = stages(vehicle)
    sec, pri = st["secondary"], st["primary"]

    def per_bogie(share: float) -> float:
        # secondary: lateral deflection and car-body roll relative to the bogie
        f_sec = share * f_y + m_half * a_y
        dy_sec = sec.lateral_shift_m(f_sec)
        m_sec = share * (m_rail - f_y * h_s) + m_half * a_y * (h_c - h_s)
        phi_sec = m_sec / (sec.roll_stiffness_nm_rad - m_half * (-a_z) * (h_c - h_s))
        # primary: lateral deflection and roll of bogie + car half relative to the wheelsets
        f_pri = f_sec + m_b * a_y
        dy_pri = pri.lateral_shift_m(f_pri)
        m_pri = share * (m_rail - f_y * r0) + a_y * (m_half * (h_c - r0) + m_b * (h_b - r0))
        phi_pri = m_pri / (pri.roll_stiffness_nm_rad - (-a_z) * (m_half * (h_c - r0) + m_b * (h_b - r0)))
        shift_car = dy_sec + phi_sec * (h_c - h_s) + dy_pri + phi_pri * (h_c - r0)
        shift_bogie = dy_pri + phi_pri * (h_b - r0)
        masses = (m_half, m_b, m_ws)
        heights = (h_c, h_b, r0)
        shifts = (shift_car, shift_bogie, 0.0)
        total_mg = sum(masses) * g
        moment = share * aero.lee_rail_moment_nm + sum(m * a_y * h for m, h in zip(masses, heights)) + sum(
            m * (-a_z) * s for m, s in zip(masses, shifts))
        return moment / (b0 * total_mg) + (1.0 + a_z / g)

    share = aero.front_share
    return QuasiStaticResult(per_bogie(share), per_bogie(1.0 - share), per_bogie(0.5))


def critical_gust_ms(vehicle: Vehicle, env: Environment, op: OperatingPoint, gust_to_mean: float,
                     dynamic_factor: float = 1.0, upper_ms: float = 120.0) -> float | None:
    """Gust peak at which the quasi-static ΔQ/Q0 (mean wind × dynamic factor) reaches the limit."""
    limit = env.unloading_limit

    def f(peak):
        return unloading(vehicle, env, op, peak / gust_to_mean, dynamic_factor).max_dq_q0 - limit

    if f(0.0) >= 0 or f(upper_ms) <= 0:
        return None
    return brentq(f, 0.0, upper_ms, xtol=1e-3)


__all__ = ["QuasiStaticResult", "aero_coefficients", "critical_gust_ms", "stages", "steady_loads", "unloading"]
