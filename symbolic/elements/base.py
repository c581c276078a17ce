"""What an element of the vehicle model is, and the context the elements of one evaluation share.

An element is a module with

* ``NAME`` and ``SITE``: where it attaches — ``"axle-box"`` (once per
  wheelset, between wheelset and bogie), ``"secondary"`` (once per bogie,
  between bogie and car body), ``"car-body"`` (once), ``"bodies"`` (once,
  acting on every body) or ``"wheel-rail"`` (once per wheelset);
* ``PARAMETERS``: every model parameter it reads (reading another one is an
  error when the equations are built);
* ``apply(P, ctx, index)``: adds its forces to the bodies of ``ctx``;
* ``quasi_static(vehicle)``: its counterpart in the three-mass model, a list
  of ``Compliance`` contributions (empty when it has none).

The order of the registry (``elements.ELEMENTS``) is the order forces are
summed on each body.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from .kinematics import Body

#: attachment sites in assembly order, with how many instances each has
SITES = {"axle-box": 4, "secondary": 2, "car-body": 1, "bodies": 1, "wheel-rail": 4}


@dataclass
class Geometry:
    """Longitudinal positions of the bogie centres and wheelsets, and the rolling radius (symbolic)."""

    bogie_x: list
    wheelset_x: list
    rolling_radius: object


@dataclass
class Assembly:
    """Everything the elements of one model evaluation share."""

    bodies: dict[str, Body]
    geometry: Geometry
    aero_loads: list  # F_y, F_z, M_x, M_y, M_z at the aerodynamic reference point
    a_y: object  # frame pseudo-accelerations in track axes
    a_z: object
    load_iterations: int = 0
    legacy: bool = False  # ModelStructure.legacy: the generated code as before issue 18 (benchmark B1 only)
    #: a profile pair's contact (each wheelset's ``Body.contact`` holds its tables), else the linearised one
    profiles: bool = False
    #: outputs one element leaves for a later one (e.g. the primary vertical forces for the wheel loads)
    shared: dict = field(default_factory=dict)
    wheel_loads: list = field(default_factory=list)

    @property
    def car(self) -> Body:
        return self.bodies["car_body"]

    def bogie(self, j: int) -> Body:
        return self.bodies[f"bogie{j + 1}"]

    def wheelset(self, w: int) -> Body:
        return self.bodies[f"wheelset{w + 1}"]


@dataclass(frozen=True)
class Compliance:
    """An element's share of one suspension stage in the quasi-static three-mass model.

    ``stage`` is ``"primary"`` (wheelsets to bogie) or ``"secondary"`` (bogie
    to car body); stiffnesses are per bogie; ``lateral_force_n`` is a
    nonlinear lateral law f(Δy) [N] of the stage (the bump stop).
    """

    stage: str
    lateral_stiffness_n_m: float = 0.0
    roll_stiffness_nm_rad: float = 0.0
    lateral_force_n: Callable[[float], float] | None = None
