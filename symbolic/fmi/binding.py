"""Which FMU variable fills which of crosswind's roles (issue 26 item 1), and in which units.

Inputs are either the wind at the train (the FMU computes its own aerodynamics) or the five aerodynamic
loads on the car body (crosswind computes them from a coefficient table and the gust).  Outputs are the
vertical wheel loads of each bogie's windward and leeward wheels, per wheelset (one wheel each) or per
bogie (each output the sum of the bogie's wheels on that side).  Parameters are optional: an FMU without
a train-speed or curve parameter represents only the point it was built for, and other points are refused.
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass, field

from ..parameters import AeroCoefficients

#: units an FMU variable of each role may carry: unit -> factor to crosswind's SI value (value_SI = f·value)
UNITS: dict[str, dict[str, float]] = {
    "speed": {"m/s": 1.0, "km/h": 1.0 / 3.6},
    "angle": {"rad": 1.0, "deg": 0.017453292519943295},
    "force": {"N": 1.0, "kN": 1000.0},
    "moment": {"N.m": 1.0, "N*m": 1.0, "Nm": 1.0, "kN.m": 1000.0},
    "acceleration": {"m/s2": 1.0, "m/s^2": 1.0, "m/s²": 1.0},
    "length": {"m": 1.0, "mm": 1e-3},
}
WIND_ROLES = {"wind_speed": "speed", "wind_angle": "angle"}
LOAD_ROLES = {"F_y": "force", "F_z": "force", "M_x": "moment", "M_y": "moment", "M_z": "moment"}
PARAMETER_ROLES = {"train_speed": "speed", "anc": "acceleration", "curve_radius": "length", "cant": "length"}
WHEELS_PER_OUTPUT = {"wheelset": 1, "bogie": 2}


@dataclass(frozen=True)
class WindInputs:
    """The wind at the train: speed [the speed unit] and angle to the track (pi/2 perpendicular)."""

    wind_speed: str
    wind_angle: str

    def roles(self) -> dict[str, str]:
        return {"wind_speed": self.wind_speed, "wind_angle": self.wind_angle}


@dataclass(frozen=True)
class LoadInputs:
    """The aerodynamic loads on the car body at a reference point ``height_m`` above the top of rail, on the
    track centre line, mid car body, in crosswind's axes (x forward, y leeward, z up)."""

    F_y: str
    F_z: str
    M_x: str
    M_y: str
    M_z: str
    coefficients: AeroCoefficients
    reference_area_m2: float = 10.0
    reference_length_m: float = 3.0
    height_m: float = 0.0

    def roles(self) -> dict[str, str]:
        return {r: getattr(self, r) for r in LOAD_ROLES}


@dataclass(frozen=True)
class BogieLoads:
    """One bogie's vertical wheel-load outputs: windward and leeward, front to rear."""

    windward: tuple[str, ...]
    leeward: tuple[str, ...]


@dataclass(frozen=True)
class Binding:
    name: str
    inputs: WindInputs | LoadInputs
    bogies: tuple[BogieLoads, ...]
    per: str = "wheelset"  # wheelset | bogie (an output's wheels: WHEELS_PER_OUTPUT)
    parameters: dict[str, str] = field(default_factory=dict)  # role (PARAMETER_ROLES) -> variable
    car_body_length_m: float | None = None  # None: the FMU's parameter car_body.length_m (the gust needs it)
    static_wheel_load_n: float | None = None  # None: from the FMU at rest without wind on straight track
    #: the operating point an FMU without the matching parameter was built for (speed_kmh, anc_ms2)
    fixed: dict[str, float] = field(default_factory=dict)
    #: half the distance between the wheels' contact points, which turns cant into an angle and a_nc into a curve
    #: radius [m]; None: standard gauge's (the guess vehicle's, 0.75 m)
    contact_half_distance_m: float | None = None

    @property
    def kind(self) -> str:
        return "wind" if isinstance(self.inputs, WindInputs) else "loads"

    def roles(self) -> dict[str, tuple[str, str]]:
        """role -> (variable, quantity kind) of every variable the binding names."""
        out = {}  # the wheel loads first: an FMU without them is no vehicle, whatever else it has
        for j, bogie in enumerate(self.bogies):
            for side in ("windward", "leeward"):
                for k, name in enumerate(getattr(bogie, side)):
                    out[f"outputs.bogies[{j}].{side}[{k}]"] = (name, "force")
        kinds = WIND_ROLES if self.kind == "wind" else LOAD_ROLES
        for role, name in self.inputs.roles().items():
            out[f"inputs.{role}"] = (name, kinds[role])
        for role, name in self.parameters.items():
            out[f"parameters.{role}"] = (name, PARAMETER_ROLES[role])
        return out

    def __hash__(self) -> int:  # mappings inside (parameters, a coefficient table): hash what they hold
        return hash(pickle.dumps(self))


#: crosswind's own FMU (``crosswind export fmu``): an FMU using these names needs no binding file
CROSSWIND_BINDING = Binding(
    "crosswind", WindInputs("wind_speed_ms", "wind_angle_rad"),
    (BogieLoads(("wheel_load_2_n", "wheel_load_4_n"), ("wheel_load_1_n", "wheel_load_3_n")),
     BogieLoads(("wheel_load_6_n", "wheel_load_8_n"), ("wheel_load_5_n", "wheel_load_7_n"))),
    parameters={"train_speed": "op.speed_ms", "anc": "op.anc_ms2", "cant": "op.cant_m"})
