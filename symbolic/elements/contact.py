"""Wheel–rail contact (tread and flange) and the explicit wheel loads (vehicle.md §4–5).

Linear creep with Kalker coefficients scaled by N^(2/3) and smooth
saturation at μN; normal-force lateral components from the contact angle;
a smooth, stiff flange spring beyond the flange clearance.  The wheelset's
height and roll follow the rails, so its vertical and roll balance give the
wheel loads explicitly.

Algebraic loop (vehicle.md §5): the creep saturation and the normal-force
components need the wheel loads, which need the lateral rail forces.  The
loop is broken explicitly: a first estimate of the loads uses the quasi-static
lateral balance of the wheelset (its lateral inertia term dropped), the rail
forces are computed from it, and the output loads use the actual rail forces.
``load_iterations`` adds fixed-point passes; a test checks that one more pass
changes max ΔQ/Q0 by less than 1e-3.
"""

from __future__ import annotations

import casadi as ca

from ..conventions import SIDE_SIGN
from ..smooth import smooth_abs, smooth_positive, smooth_sign, softplus
from .base import Compliance
from .kinematics import add

NAME = "contact"
SITE = "wheel-rail"
PARAMETERS = (
    "op.speed_ms", "op.curvature_1_m", "wheelset.rolling_radius_m", "wheelset.contact_half_distance_m",
    "contact.conicity", "contact.contact_angle_rad", "contact.contact_angle_parameter",
    "contact.friction_coefficient", "contact.flange_clearance_m", "contact.flange_stiffness_n_m",
    "contact.kalker.f11_n", "contact.kalker.f22_n", "contact.kalker.f23_nm", "contact.kalker.f33_nm2",
    "contact.kalker.reference_load_n",
)

#: how the wheel loads are formed, in words for reports (issue 25, item 0 moved every CWC)
WHEEL_LOAD_NOTE = ("wheel loads from each wheelset's vertical and roll balance, the couple of the axle-box forces "
                   "included (releases before it read every CWC 0.08 to 0.12 m/s too high)")

ABS_EPS_M = 1e-4
FLANGE_WIDTH_M = 1e-4
CREEP_EPS_N = 1.0


class LinearGeometry:
    """The linearised contact (vehicle.md §4): radius change ±λ·y, angle δ0 ± ε·y/b0, contact points at ±b0, the
    vehicle's flange clearance."""

    def __init__(self, P, y):
        self.P, self.y = P, y

    def radius_change(self, side: int, sign: float):
        return sign * self.P["contact.conicity"] * self.y

    def angle(self, side: int, sign: float):
        b0 = self.P["wheelset.contact_half_distance_m"]
        return self.P["contact.contact_angle_rad"] + sign * self.P["contact.contact_angle_parameter"] * self.y / b0

    def spin_angle(self, side: int, sign: float):
        return self.P["contact.contact_angle_rad"]

    def flange_clearance(self):
        return self.P["contact.flange_clearance_m"]


class ProfileGeometry:
    """A profile pair's contact (``symbolic.contact_tables``): the tables at y, held beyond the geometric flange
    clearance, where the flange spring takes over from that clearance."""

    def __init__(self, P, tables: dict):
        self.P, self.tables = P, tables

    def radius_change(self, side: int, sign: float):
        return self.tables[f"radius_{'ab'[side]}"]

    def angle(self, side: int, sign: float):
        return self.tables[f"angle_{'ab'[side]}"]

    spin_angle = angle

    def arm(self, side: int, sign: float):
        """The contact point's lateral place relative to the wheelset centre (±b0 at y = 0)."""
        return sign * self.P["wheelset.contact_half_distance_m"] + self.tables[f"arm_{'ab'[side]}"]

    def flange_clearance(self):
        return self.tables["clearance_m"]


def rail_forces(P, y, yd, psi, psid, loads, legacy: bool = False, geometry=None):
    """Lateral rail force on a wheelset, its yaw moment, for wheel loads (N_a, N_b)."""
    geometry = geometry or LinearGeometry(P, y)
    v = P["op.speed_ms"]
    r0 = P["wheelset.rolling_radius_m"]
    b0 = P["wheelset.contact_half_distance_m"]
    mu = P["contact.friction_coefficient"]
    n_ref = P["contact.kalker.reference_load_n"]
    curv = P["op.curvature_1_m"]
    total_y = 0
    total_mz = 0
    for side, sign in enumerate(SIDE_SIGN):
        n = smooth_positive(loads[side], 0.01 * n_ref)
        scale = (n / n_ref) ** (2.0 / 3.0)  # Hertz: a·b ∝ N^(2/3)
        f11 = P["contact.kalker.f11_n"] * scale
        f22 = P["contact.kalker.f22_n"] * scale
        # scale ** 1.5 is n / n_ref: a second pow per wheel was a third of the march's time (legacy: B1's before)
        f23 = P["contact.kalker.f23_nm"] * (scale ** 1.5 if legacy else n / n_ref)
        f33 = P["contact.kalker.f33_nm2"] * scale ** 2
        xi_x = -(geometry.radius_change(side, sign) / r0 + sign * b0 * psid / v) + sign * b0 * curv
        xi_y = yd / v - psi
        xi_sp = psid / v - sign * geometry.spin_angle(side, sign) / r0
        fx = -f11 * xi_x
        fy = -f22 * xi_y - f23 * xi_sp
        mz = f23 * xi_y - f33 * xi_sp
        resultant = ca.sqrt(fx * fx + fy * fy + CREEP_EPS_N**2)
        limit = mu * n
        if legacy:
            sat = limit * ca.tanh(resultant / limit) / resultant
        else:  # tanh(z) for z > 0 through one exp: libm's tanh (via expm1) was half the arithmetic's time
            decay = ca.exp(-2.0 * resultant / limit)
            sat = limit * ((1.0 - decay) / (1.0 + decay)) / resultant
        fx, fy, mz = sat * fx, sat * fy, sat * mz
        # normal force: contact angle grows on the wheel the wheelset moves towards
        total_y = total_y - sign * loads[side] * ca.tan(geometry.angle(side, sign)) + fy
        total_mz = total_mz - sign * b0 * fx + mz
    excess = softplus(smooth_abs(y, ABS_EPS_M) - geometry.flange_clearance(), FLANGE_WIDTH_M)
    total_y = total_y - P["contact.flange_stiffness_n_m"] * excess * smooth_sign(y, ABS_EPS_M)
    return total_y, total_mz


def wheel_loads(P, rail_y, vertical_n, roll_moment_nm, geometry=None):
    """Explicit loads (Q_a, Q_b) of one wheelset from its vertical and roll balance (vehicle.md §5).

    ``vertical_n`` and ``roll_moment_nm`` are the vertical force and the roll
    moment about the wheelset's CG of everything but the rails (the axle-box
    forces at their common points of action, gravity).  Taking the moment the
    elements actually applied, rather than the axle-box forces at the fixed
    arm d_p (vehicle.md §5 as first written), keeps the couple Δ×f/2 of
    ``kinematics.apply_pair``: dropping it left the whole vehicle's moment
    balance about the lee rail short by ~0.9 kN·m at a 23 m/s wind and read
    every ΔQ/Q0 about 0.003 low (issue 25, item 0).
    """
    b0 = P["wheelset.contact_half_distance_m"]
    total = -vertical_n
    if isinstance(geometry, ProfileGeometry):
        # contact points at e_a, e_b, at rail level r0 + rise below the raised CG:
        # Q_a + Q_b = T and e_a·Q_a + e_b·Q_b + (r0 + rise)·ΣY + M = 0
        e_a, e_b = geometry.arm(0, 1.0), geometry.arm(1, -1.0)
        moment = -roll_moment_nm - (P["wheelset.rolling_radius_m"] + geometry.tables["rise"]) * rail_y
        return [(moment - e_b * total) / (e_a - e_b), (e_a * total - moment) / (e_a - e_b)]
    # rail forces act at rail level, r0 below the CG: b0·(Q_a − Q_b) + r0·ΣY + M = 0
    diff = (-roll_moment_nm - P["wheelset.rolling_radius_m"] * rail_y) / b0
    return [0.5 * (total + diff), 0.5 * (total - diff)]


def apply(P, ctx, w: int) -> None:
    ws = ctx.wheelset(w)
    # every element but the contact has acted on the wheelset (elements.ELEMENTS' order)
    vertical_n, roll_moment_nm = ws.force[2], ws.moment[0]
    # first estimate: the rails balance the other lateral forces (the wheelset's lateral inertia dropped)
    y = ws.u[1]
    geometry = ProfileGeometry(P, ws.contact) if ctx.profiles else LinearGeometry(P, y)
    estimate = wheel_loads(P, -ws.force[1], vertical_n, roll_moment_nm, geometry)
    for _ in range(ctx.load_iterations + 1):
        rail_y, rail_mz = rail_forces(P, y, ws.ud[1], ws.th[2], ws.thd[2], estimate, ctx.legacy, geometry)
        loads_q = wheel_loads(P, rail_y, vertical_n, roll_moment_nm, geometry)
        estimate = loads_q
    ws.force = add(ws.force, [0, rail_y, 0])
    ws.moment = add(ws.moment, [0, 0, rail_mz])
    ctx.wheel_loads += loads_q


def quasi_static(vehicle) -> list[Compliance]:
    return []  # the rails are rigid; the wheel loads are the balance itself
