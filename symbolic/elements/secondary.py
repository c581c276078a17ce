"""Secondary suspension: two air springs, two longitudinal yaw dampers and a lateral damper per bogie.

Between each bogie (A) and the car body (B).  Air springs at half-spacing b2
and height h_s carry a quarter of the car body each (their preload); the
yaw dampers act longitudinally at half-spacing b_yd; per-bogie values are
split evenly over each bogie's elements.
"""

from __future__ import annotations

from ..conventions import SIDE_SIGN
from .base import Compliance
from .kinematics import linear_element

NAME = "secondary"
SITE = "secondary"
PARAMETERS = (
    "secondary.vertical_stiffness_per_bogie_n_m", "secondary.vertical_damping_per_bogie_ns_m",
    "secondary.lateral_stiffness_per_bogie_n_m", "secondary.lateral_damping_per_bogie_ns_m",
    "secondary.longitudinal_stiffness_per_spring_n_m", "secondary.half_spacing_m", "secondary.height_m",
    "secondary.lateral_damper_height_m", "secondary.yaw_damping_per_bogie_ns_m",
    "secondary.yaw_damper_half_spacing_m", "secondary.yaw_damper_height_m",
    "car_body.mass_kg", "env.gravity_ms2",
)


def apply(P, ctx, j: int) -> None:
    bg, car = ctx.bogie(j), ctx.car
    x = ctx.geometry.bogie_x[j]
    m_c, g = P["car_body.mass_kg"], P["env.gravity_ms2"]
    for sign in SIDE_SIGN:
        linear_element(bg, car, [x, sign * P["secondary.half_spacing_m"], P["secondary.height_m"]],
                       [P["secondary.longitudinal_stiffness_per_spring_n_m"],
                        P["secondary.lateral_stiffness_per_bogie_n_m"] / 2,
                        P["secondary.vertical_stiffness_per_bogie_n_m"] / 2],
                       [0, 0, P["secondary.vertical_damping_per_bogie_ns_m"] / 2], [0, 0, -m_c * g / 4])
        linear_element(bg, car, [x, sign * P["secondary.yaw_damper_half_spacing_m"], P["secondary.yaw_damper_height_m"]],
                       [0, 0, 0], [P["secondary.yaw_damping_per_bogie_ns_m"] / 2, 0, 0], [0, 0, 0])
    linear_element(bg, car, [x, 0, P["secondary.lateral_damper_height_m"]],
                   [0, 0, 0], [0, P["secondary.lateral_damping_per_bogie_ns_m"], 0], [0, 0, 0])


def quasi_static(vehicle) -> list[Compliance]:
    s = vehicle.secondary
    return [Compliance("secondary", lateral_stiffness_n_m=s.lateral_stiffness_per_bogie_n_m,
                       roll_stiffness_nm_rad=s.vertical_stiffness_per_bogie_n_m * s.half_spacing_m**2)]
