"""Optional anti-roll bar between each bogie and the car body: a roll moment k·(φ_car − φ_bogie).

The baseline has none (stiffness 0); the element stays so that a vehicle
with a bar is a data edit.
"""

from __future__ import annotations

from .base import Compliance

NAME = "anti_roll"
SITE = "secondary"
PARAMETERS = ("secondary.anti_roll_stiffness_per_bogie_nm_rad",)


def apply(P, ctx, j: int) -> None:
    bg, car = ctx.bogie(j), ctx.car
    roll = P["secondary.anti_roll_stiffness_per_bogie_nm_rad"] * (car.th[0] - bg.th[0])
    car.moment[0] = car.moment[0] - roll
    bg.moment[0] = bg.moment[0] + roll


def quasi_static(vehicle) -> list[Compliance]:
    return [Compliance("secondary", roll_stiffness_nm_rad=vehicle.secondary.anti_roll_stiffness_per_bogie_nm_rad)]
