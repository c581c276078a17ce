"""The contact geometry of a profile pair as smooth tables for the equations of motion (issue 25, item 3).

``contact_geometry`` solves the rigid-profile problem; the model needs, as smooth functions of the wheelset's
lateral displacement y [m] (positive leeward, towards side a, which is the geometry's left side):

- per side, the change of the rolling radius from its value at y = 0 (it replaces ``±λ·y``),
- per side, the contact angle (it replaces ``δ0 ± ε·y/b0``),
- per side, the lateral shift of the contact point from its place at y = 0 (the arm of the wheel load),
- the wheelset's roll and rise that the profiles impose.

Two choices make a rigid geometry usable in a time-domain model with a 10 ms RK4 step:

1. **Regularised jumps.** A rigid profile pair's contact point jumps (across the tread near y = 0 for S1002 on
   60E1, and from tread to flange root): Δr and the angle are discontinuous, and the slope of Δr at the jump
   is a local conicity without bound.  A real contact patch is elastic and some 8-10 mm wide under 80 kN, and
   its forces average the geometry over that width; the tables are the rigid functions averaged with a
   Gaussian of ``SMOOTHING_MM`` (standard deviation), a narrow stand-in for that average.  Measured on the
   baseline: with 0.3 mm the 0.6 mm jump of Δr at the centre reads as a conicity near 0.75 and the vehicle
   hunts (an 8.5 Hz mode growing) at 250 km/h without wind; with 1.5 mm the conicity at small amplitude is
   0.21 (the rigid pair's EN 15302 equivalent conicity: 0.37 at 1 mm amplitude, 0.18 at 3 mm) and every
   equilibrium is stable up to 360 km/h, the table's top speed (the mode goes unstable near 390 km/h).
2. **The flange is the vehicle's flange spring.** Beyond flange contact (where the flanging wheel's angle passes
   ``FLANGE_ANGLE_DEG``) the rigid solution climbs the flange; its lateral stiffness there (N·d tanδ/dy, over
   200 MN/m) is far above what a 10 ms step can carry.  The rigid values stop at that displacement, the
   *geometric* flange clearance, and are held beyond it (smoothed across, so that they level off), and the
   vehicle's flange spring (``flange_stiffness_n_m``) acts from the geometric clearance on: flange climb
   itself is outside the model, as it was before.

The tables are data of the model's structure (one compiled library per profile pair and set-up, like the
table sizes), evaluated in the generated C by CasADi's B-spline interpolant (cubic, through the samples).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.ndimage import gaussian_filter1d

from .contact_geometry import WheelsetOnTrack, contact_geometry
from .profiles import Profile

#: the rigid geometry is solved on this grid [mm], the tables sampled on SAMPLE_MM
SOLVE_STEP_MM = 0.05
SAMPLE_MM = 0.1
#: standard deviation of the Gaussian that spreads the rigid geometry's jumps [mm]
SMOOTHING_MM = 1.5
#: flange contact: the flanging wheel's contact angle passes this
FLANGE_ANGLE_DEG = 30.0
#: the rigid geometry is solved out to this far [mm] (flange contact of common pairs is 5-8 mm)
SEARCH_MM = 12.0
#: the tables are held at their values at the flange clearance this far beyond it [mm] (4 standard
#: deviations of the smoothing: they level off before they end)
HOLD_MM = 4 * SMOOTHING_MM

TABLES = ("radius_a", "radius_b", "angle_a", "angle_b", "arm_a", "arm_b", "roll", "rise")


@dataclass(frozen=True)
class WheelRail:
    """A vehicle's profile pair: the wheel and rail profiles, where each was read from, and the set-up."""

    wheel: Profile
    rail: Profile
    setup: WheelsetOnTrack = WheelsetOnTrack()
    wheel_source: str = field(default="", compare=False)
    rail_source: str = field(default="", compare=False)

    @property
    def label(self) -> str:
        return f"{self.wheel.name or 'wheel'} / {self.rail.name or 'rail'}"


@dataclass(frozen=True)
class ContactTables:
    """The smooth tables on a regular grid ``y_m`` (symmetric about 0), in SI units: radius changes and
    arm shifts [m], angles and roll [rad], rise [m]; ``clearance_m`` is the geometric flange clearance."""

    label: str
    y_m: tuple[float, ...] = field(repr=False)
    values: tuple[tuple[float, ...], ...] = field(repr=False)  # one row per name in TABLES
    clearance_m: float = 0.0
    angle_at_centre_rad: float = 0.0
    digest: str = ""

    def table(self, name: str) -> np.ndarray:
        return np.asarray(self.values[TABLES.index(name)])

    def function(self) -> ca.Function:
        """One cubic B-spline interpolant of every table at once (one knot search per wheelset and call: eight
        separate interpolants cost the march about twice its time); outputs in TABLES order."""
        values = np.column_stack([self.table(n) for n in TABLES]).ravel()  # the output index runs fastest
        return ca.interpolant(f"cw_contact_{self.digest}", "bspline", [list(self.y_m)], values.tolist())

    def evaluate(self, function: ca.Function, y_m, yd_ms) -> dict:
        """Every table at a wheelset's displacement ``y_m`` (held beyond the clearance), and the rates of its
        imposed roll and rise (``roll_rate``, ``rise_rate``) at lateral velocity ``yd_ms``, and the clearance."""
        end = self.y_m[-1]  # the tables level off before it: holding them beyond is smooth
        held = ca.fmin(ca.fmax(y_m, -end), end)
        row = function(held)
        out = {n: row[i] for i, n in enumerate(TABLES)}
        slope = ca.jacobian(ca.vertcat(out["roll"], out["rise"]), y_m)
        out["roll_rate"], out["rise_rate"] = slope[0] * yd_ms, slope[1] * yd_ms
        out["clearance_m"] = self.clearance_m
        return out

    def describe(self) -> str:
        return (f"profile pair {self.label}: rigid contact geometry, jumps spread by a {SMOOTHING_MM:g} mm Gaussian, "
                f"flange spring from the geometric clearance {self.clearance_m * 1e3:.2f} mm")


def flange_clearance_mm(y_mm: np.ndarray, angle_left_rad: np.ndarray) -> float:
    """The least y > 0 at which the left (flanging) wheel's contact angle passes FLANGE_ANGLE_DEG."""
    limit = math.radians(FLANGE_ANGLE_DEG)
    beyond = np.flatnonzero((y_mm > 0) & (angle_left_rad >= limit))
    if beyond.size == 0:
        return float(y_mm[-1])
    i = beyond[0]
    y0, y1, a0, a1 = y_mm[i - 1], y_mm[i], angle_left_rad[i - 1], angle_left_rad[i]
    return float(y0 + (limit - a0) * (y1 - y0) / (a1 - a0))


def _held_and_smoothed(y_mm: np.ndarray, raw: dict) -> tuple[np.ndarray, list[np.ndarray]]:
    """The tables in SI units on ``y_mm`` extended by HOLD_MM each side: the rigid values within the clearance,
    held at their edge values beyond it, then smoothed together.  Smoothing across the hold (not stopping at
    the clearance) makes the tables level off smoothly: a table that ends with a slope puts a kink into the
    lateral stiffness, which RK4 at 10 ms reads as an error of some 4e-4 in max ΔQ/Q0."""
    pad = int(round(HOLD_MM / SOLVE_STEP_MM))
    steps = np.arange(1, pad + 1) * SOLVE_STEP_MM
    y_held = np.concatenate([y_mm[0] - steps[::-1], y_mm, y_mm[-1] + steps])
    sigma = SMOOTHING_MM / SOLVE_STEP_MM
    rows = []
    for name in TABLES:
        smooth = gaussian_filter1d(np.pad(raw[name], pad, mode="edge"), sigma, mode="nearest")
        if not name.startswith("angle"):  # changes from the centre of the smoothed geometry, where the model
            smooth = smooth - np.interp(0.0, y_held, smooth)  # has its nominal radius, arms and height
        rows.append(smooth * (1.0 if name.startswith(("angle", "roll")) else 1e-3))  # mm -> m
    return y_held, rows


def contact_tables(pair: WheelRail) -> ContactTables:
    """The smooth tables of one profile pair (a few seconds: callers cache them, see ``symbolic.model``)."""
    n = int(round(SEARCH_MM / SOLVE_STEP_MM))
    y = np.round(np.arange(-n, n + 1) * SOLVE_STEP_MM, 10)
    g = contact_geometry(pair.wheel, pair.rail, pair.setup, y)
    clearance = flange_clearance_mm(y, g.left.contact_angle_rad)
    centre = n  # index of y = 0
    offsets = g.rail_offsets_mm
    raw = {}
    for name, side, sign, offset in (("a", g.left, 1.0, offsets[0]), ("b", g.right, -1.0, offsets[1])):
        raw[f"radius_{name}"] = side.rolling_radius_mm - side.rolling_radius_mm[centre]
        raw[f"angle_{name}"] = side.contact_angle_rad
        # the contact point's lateral place relative to the wheelset centre, in the track frame
        place = sign * (offset + side.rail_y_mm) - y
        raw[f"arm_{name}"] = place - place[centre]
    raw["roll"], raw["rise"] = g.roll_rad, g.rise_mm
    keep = np.abs(y) <= clearance + 1e-9
    y_held, rows = _held_and_smoothed(y[keep], {k: np.asarray(v, float)[keep] for k, v in raw.items()})
    reach = math.floor((clearance + HOLD_MM) / SAMPLE_MM)
    grid = np.arange(-reach, reach + 1) * SAMPLE_MM
    rows = [tuple(float(v) for v in np.interp(grid, y_held, row)) for row in rows]
    y_m = tuple(float(v) * 1e-3 for v in grid)
    digest = hashlib.sha256(repr((y_m, rows)).encode()).hexdigest()[:16]
    centre_angle = float(np.interp(0.0, np.asarray(y_m), rows[TABLES.index("angle_a")]))
    return ContactTables(pair.label, y_m, tuple(rows), clearance * 1e-3, centre_angle, digest)
