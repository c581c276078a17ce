"""What crosswind feeds an FMU: the wind at the train, or the aerodynamic loads it computes from the gust.

Load inputs follow method.md §1 as the native model does (``symbolic.aero``'s relative wind, the table's C¹
spline, ``conventions.AERO_LOAD_SIGN``), moved from the top of rail to the binding's reference height:
M_x there = M_x + h·F_y (F_x is not an input, so M_y keeps its value).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..conventions import AERO_LOAD_COEFFICIENT, AERO_LOAD_SIGN, AERO_MOMENTS
from ..parameters import Environment, OperatingPoint
from .binding import LOAD_ROLES, LoadInputs
from .vehicle import FmuVehicle


def aero_loads(inputs: LoadInputs, env: Environment, op: OperatingPoint, wind_ms: np.ndarray) -> np.ndarray:
    """The five loads (F_y, F_z, M_x, M_y, M_z) [N, N·m] at the binding's reference point, per wind sample."""
    angle = math.radians(op.wind_angle_deg)
    ax, ay = op.speed_ms + wind_ms * math.cos(angle), wind_ms * math.sin(angle)
    q = 0.5 * env.air_density_kg_m3 * (ax * ax + ay * ay)
    beta_deg = np.degrees(np.arctan2(ay, ax))
    table = inputs.coefficients
    out = {}
    for load in LOAD_ROLES:
        c = table.values_at(AERO_LOAD_COEFFICIENT[load], beta_deg)
        scale = q * inputs.reference_area_m2 * (inputs.reference_length_m if load in AERO_MOMENTS else 1.0)
        out[load] = AERO_LOAD_SIGN[load] * scale * c
    out["M_x"] = out["M_x"] + inputs.height_m * out["F_y"]
    return np.vstack([out[load] for load in LOAD_ROLES])


#: wind speeds the loads are tabulated at, from 0 to just above the top of a run (linear interpolation between:
#: the loads go as the wind squared, so the spacing of top/4000 leaves a relative error below 1e-6)
LOAD_TABLE_POINTS = 4001


class InputFeed:
    """time [s] -> the FMU's input values in its own units, from the wind at the train ``wind_ms(t)`` (a float
    for one time, an array for many).

    Called with one time (``Inputs``: the values, one per input) or, through ``history``, with many at once
    (``InputHistory``: rows of values), which a Co-Simulation run asks for once instead of once per step; both
    give the same numbers (the same arithmetic on the same table).  Wind inputs: the speed and ``angle_rad``,
    times ``scale``; load inputs: ``table`` (rows in the FMU's units) interpolated over ``speeds_ms``."""

    def __init__(self, wind_ms: Callable, scale: np.ndarray,
                 angle_rad: float | None = None, speeds_ms: np.ndarray | None = None,
                 table: np.ndarray | None = None):
        self.wind_ms, self.scale, self.angle_rad = wind_ms, scale, angle_rad
        self.speeds_ms, self.table = speeds_ms, table
        self._rows = None if table is None else list(table)

    def __call__(self, t_s: float) -> np.ndarray:
        # one time: numpy's scalar paths (a Model Exchange FMU asks at every right-hand side, a settling step
        # at every step), the same arithmetic as ``history`` element by element
        wind = self.wind_ms(float(t_s))
        wind = float(wind) if np.ndim(wind) == 0 else float(wind[0])
        if self._rows is None:
            return np.array([wind, self.angle_rad]) * self.scale
        return np.array([np.interp(wind, self.speeds_ms, row) for row in self._rows])

    def history(self, t_s: np.ndarray) -> np.ndarray:
        wind = np.asarray(self.wind_ms(np.asarray(t_s, dtype=float)), dtype=float)
        if self.table is None:
            return np.column_stack([wind, np.full(wind.shape, self.angle_rad)]) * self.scale
        return np.column_stack([np.interp(wind, self.speeds_ms, row) for row in self.table])


def load_inputs(vehicle: FmuVehicle, env: Environment, op: OperatingPoint,
                wind_ms: Callable, top_wind_ms: float = 80.0) -> InputFeed:
    """The FMU's inputs from the wind at the train ``wind_ms(t)`` (t a float or an array).

    Load inputs are read from a table over the wind speed (0 to ``top_wind_ms``): every step of an FMU asks
    for them, and the table turns a spline evaluation per step into one interpolation."""
    b, f = vehicle.binding, vehicle.factors
    names = list(b.inputs.roles().values())
    scale = np.array([1.0 / f[n] for n in names])
    if b.kind == "wind":
        return InputFeed(wind_ms, scale, angle_rad=math.radians(op.wind_angle_deg))
    speeds = np.linspace(0.0, 1.05 * max(top_wind_ms, 1.0), LOAD_TABLE_POINTS)
    return InputFeed(wind_ms, scale, speeds_ms=speeds, table=aero_loads(b.inputs, env, op, speeds) * scale[:, None])
