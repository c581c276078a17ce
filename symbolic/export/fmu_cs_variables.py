"""The Co-Simulation FMU's variables: names, causalities, units and value references (issue 26 item 4).

One place for the interface, read by the model description and by the C
configuration header, so the two cannot disagree.  The names are the Model
Exchange FMU's where the quantity is the same (``fmu_model``).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..layout import COORDINATES, WHEEL_LOADS
from .fmu_model import INPUTS as WIND_INPUTS
from .fmu_model import OPERATING_POINT, ROLL_OUTPUT, UNLOADING_OUTPUTS, WHEEL_OUTPUTS

INPUT_KINDS = ("wind", "loads")
#: where the loads act and in which axes (stated in the model description and the README)
LOAD_FRAME = ("at the aerodynamic reference point: top of rail, track centre, middle of the car; in the "
              "track-following frame: x forward, y leeward (the side the wind blows towards), z up, normal to "
              "the canted track plane; moments about those axes, right-handed")
LOAD_INPUTS = (("aero_force_y_n", "N", "lateral aerodynamic force F_y on the car body, positive leeward (+y)"),
               ("aero_force_z_n", "N", "vertical aerodynamic force F_z on the car body, positive up (lift, +z)"),
               ("aero_moment_x_nm", "N.m", "roll moment M_x, positive about +x (a leeward overturning moment "
                                           "is negative)"),
               ("aero_moment_y_nm", "N.m", "pitch moment M_y, positive about +y (nose up is negative)"),
               ("aero_moment_z_nm", "N.m", "yaw moment M_z, positive about +z (nose leeward is positive)"))

VR_TIME = 0
VR_OPERATING_POINT = 1  # speed, a_nc, cant: 1, 2, 3
VR_INPUT = 10
VR_WHEEL = 20
VR_UNLOADING = VR_WHEEL + len(WHEEL_OUTPUTS)
VR_ROLL = VR_UNLOADING + len(UNLOADING_OUTPUTS)
VR_PARAMETER = 1000  # + index in the model's parameter vector
ROLL_STATE = COORDINATES.index("car_body.roll")


@dataclass(frozen=True)
class Variable:
    name: str
    value_reference: int
    causality: str  # parameter | input | output | independent
    unit: str
    description: str
    start: float | None = None
    variability: str = "continuous"


def inputs_of(kind: str) -> tuple[tuple[str, str, str], ...]:
    return WIND_INPUTS if kind == "wind" else LOAD_INPUTS


def wheel_description(k: int) -> str:
    wheelset, side = WHEEL_LOADS[k].split(".Q_")
    where = "leeward (a, +y)" if side == "a" else "windward (b, -y)"
    return f"vertical wheel load Q of {wheelset}, {where} wheel (wheelsets 1-2 front bogie, 3-4 rear)"


def interface(kind: str, point: dict[str, float], input_start: list[float]) -> list[Variable]:
    """Time, operating point, inputs and outputs (the vehicle's own parameters come beside them)."""
    out = [Variable("time", VR_TIME, "independent", "s", "simulation time")]
    out += [Variable(n, VR_OPERATING_POINT + i, "parameter", u, d, float(point[n]), "fixed")
            for i, (n, u, d) in enumerate(OPERATING_POINT)]
    out += [Variable(n, VR_INPUT + i, "input", u, d, float(s))
            for i, ((n, u, d), s) in enumerate(zip(inputs_of(kind), input_start, strict=True))]
    out += [Variable(n, VR_WHEEL + k, "output", "N", wheel_description(k)) for k, n in enumerate(WHEEL_OUTPUTS)]
    out += [Variable(n, VR_UNLOADING + j, "output", "1",
                     f"windward wheel unloading dQ/Q0 of bogie {j + 1} ({'front' if j == 0 else 'rear'}), "
                     "UNFILTERED: the assessment filters it (2 Hz zero-phase) before taking the maximum")
            for j, n in enumerate(UNLOADING_OUTPUTS)]
    out.append(Variable(ROLL_OUTPUT, VR_ROLL, "output", "rad", "car-body roll angle (leeward lean is negative)"))
    return out


def config_defines(kind: str) -> list[tuple[str, object]]:
    """The value references and sizes for ``fmu_cs_config.h``."""
    return [("CW_FMU_LOAD_INPUTS", int(kind == "loads")), ("CW_FMU_N_INPUTS", len(inputs_of(kind))),
            ("CW_FMU_VR_TIME", VR_TIME), ("CW_FMU_VR_SPEED", VR_OPERATING_POINT),
            ("CW_FMU_VR_ANC", VR_OPERATING_POINT + 1), ("CW_FMU_VR_CANT", VR_OPERATING_POINT + 2),
            ("CW_FMU_VR_INPUT", VR_INPUT), ("CW_FMU_VR_WHEEL", VR_WHEEL), ("CW_FMU_VR_DQ", VR_UNLOADING),
            ("CW_FMU_VR_ROLL", VR_ROLL), ("CW_FMU_VR_PARAMETER", VR_PARAMETER), ("CW_FMU_ROLL_STATE", ROLL_STATE)]
