"""Frame pseudo-forces: gravity and the centrifugal effect of the curve, in track axes, on every body.

Each body of mass m feels m·(a_y, a_z) with a_y = a_nc and a_z the canted
track's vertical acceleration (vehicle.md §1, ``track.frame_accelerations``).
"""

from __future__ import annotations

from .base import Compliance
from .bodies import mass
from .kinematics import add

NAME = "frame"
SITE = "bodies"
PARAMETERS = ("car_body.mass_kg", "bogie.mass_kg", "wheelset.mass_kg")


def apply(P, ctx, index: int = 0) -> None:
    for name, body in ctx.bodies.items():
        m = mass(P, name)
        body.force = add(body.force, [0, m * ctx.a_y, m * ctx.a_z])


def quasi_static(vehicle) -> list[Compliance]:
    return []  # the three-mass model applies a_y and a_z itself
