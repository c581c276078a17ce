"""Lateral bump stop between each bogie and the car body (vehicle.md §3).

Free clearance, then a progressive force–deflection table scaled by the
bump-stop factor; a smooth |Δy| and softplus make force and stiffness
continuous, and the curve continues with its last slope beyond the table.
"""

from __future__ import annotations

import math

import numpy as np

from ..smooth import smooth_abs, smooth_sign, softplus
from ..splines import hermite_spline, hermite_tangents
from .base import Compliance
from .kinematics import lateral_law_element

NAME = "bump_stop"
SITE = "secondary"
PARAMETERS = ("bump_stop.clearance_m", "bump_stop.height_m", "bump_stop.scale", "bump_stop.deflection_m",
              "bump_stop.force_n")

# transition widths of the smooth force law
ABS_EPS_M = 1e-4
SOFTPLUS_WIDTH_M = 5e-4


def law(P):
    """Force of the lateral bump stop on the bogie for a car–bogie deflection dy."""
    xs = P.vector("bump_stop.deflection_m")
    fs = P.vector("bump_stop.force_n")
    _, slopes = hermite_tangents(xs, fs)

    def force(dy):
        excess = softplus(smooth_abs(dy, ABS_EPS_M) - P["bump_stop.clearance_m"], SOFTPLUS_WIDTH_M)
        beyond = softplus(excess - xs[-1], SOFTPLUS_WIDTH_M)  # continue with the last slope
        f = hermite_spline(excess, xs, fs) + slopes[-1] * beyond
        return P["bump_stop.scale"] * f * smooth_sign(dy, ABS_EPS_M)

    return force


def apply(P, ctx, j: int) -> None:
    force = ctx.shared.get(NAME)
    if force is None:  # one law (and one set of spline slopes) for both bogies
        force = ctx.shared[NAME] = law(P)
    lateral_law_element(ctx.bogie(j), ctx.car, [ctx.geometry.bogie_x[j], 0, P["bump_stop.height_m"]], force)


def quasi_static_force_n(vehicle, deflection_m: float) -> float:
    """The bump stop's force for a steady deflection (linear table interpolation, sharp clearance)."""
    b = vehicle.bump_stop
    excess = abs(deflection_m) - b.clearance_m
    if excess <= 0:
        return 0.0
    xs, fs = np.asarray(b.deflection_m), np.asarray(b.force_n)
    slope = (fs[-1] - fs[-2]) / (xs[-1] - xs[-2])
    f = np.interp(excess, xs, fs) + max(excess - xs[-1], 0.0) * slope
    return math.copysign(b.scale * f, deflection_m)


def quasi_static(vehicle) -> list[Compliance]:
    return [Compliance("secondary", lateral_force_n=lambda dy: quasi_static_force_n(vehicle, dy))]
