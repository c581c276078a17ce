"""The aerodynamic loads on the car body as a time history, for vehicles that take loads rather than wind.

A load-input vehicle (crosswind's own Co-Simulation FMU with ``--inputs
loads``, or a multibody tool's FMU) gets the five loads ``AERO_LOADS`` —
F_y, F_z [N], M_x, M_y, M_z [N·m] — at the aerodynamic reference point (top
of rail, track centre, middle of the car) in the track-following frame of
``conventions`` (x forward, y leeward, z up, normal to the canted track
plane).  They are computed here from the coefficient table and the wind,
with the same expressions the native model evaluates (``aero.aero_loads``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .aero import aero_loads
from .conventions import AERO_LOADS, COEFFICIENTS
from .parameters import AeroCoefficients, Environment, OperatingPoint


class _Numbers:
    """The parameter view ``aero_loads`` reads, over plain numbers (the loads need no vehicle)."""

    def __init__(self, values: dict):
        self.values = values

    def __getitem__(self, name: str):
        return self.values[name]

    def vector(self, name: str) -> list:
        return list(self.values[name])


def load_function(coefficients: AeroCoefficients, env: Environment, op: OperatingPoint,
                  aero_scale: Mapping[str, float] | None = None) -> ca.Function:
    """wind speed at the train [m/s] -> the five loads, at one operating point (speed and wind angle)."""
    scale = aero_scale or {}
    values = {"op.speed_ms": op.speed_ms, "op.wind_angle_rad": math.radians(op.wind_angle_deg),
              "env.air_density_kg_m3": env.air_density_kg_m3,
              "aero.reference_area_m2": coefficients.reference_area_m2,
              "aero.reference_length_m": coefficients.reference_length_m,
              "aero.beta_deg": [float(b) for b in coefficients.beta_deg]}
    for c in COEFFICIENTS:
        values[f"aero.{c}"] = [float(v) for v in coefficients.curves[c]]
        values[f"aero_scale.{c}"] = float(scale.get(c, 1.0))
    wind = ca.SX.sym("wind_ms")
    loads, _ = aero_loads(wind, _Numbers(values))
    return ca.Function("cw_load_history", [wind], [loads], ["wind_ms"], ["loads"])


def aero_loads_n(coefficients: AeroCoefficients, env: Environment, op: OperatingPoint, wind_ms,
                 aero_scale: Mapping[str, float] | None = None) -> np.ndarray:
    """The loads (rows ``AERO_LOADS``; N and N·m) under each wind speed of ``wind_ms`` [m/s]: shape (5, n)."""
    wind = np.atleast_1d(np.asarray(wind_ms, dtype=float))
    f = load_function(coefficients, env, op, aero_scale)
    return np.asarray(f.map(len(wind))(wind[None, :]), dtype=float).reshape(len(AERO_LOADS), len(wind))


@dataclass(frozen=True, eq=False)
class LoadHistory:
    """A gust as loads: the native run's sample times, the wind there and the loads it gives."""

    t_s: np.ndarray = field(repr=False)  # (n,) the native simulation's grid (a sample on the gust peak)
    wind_ms: np.ndarray = field(repr=False)  # (n,) wind at the train, averaged along the car
    loads: np.ndarray = field(repr=False)  # (5, n), rows AERO_LOADS, N and N·m
    start_loads: np.ndarray = field(repr=False)  # (5,) under the steady wind the run starts in equilibrium with
    names: tuple[str, ...] = AERO_LOADS

    def column(self, name: str) -> np.ndarray:
        return self.loads[self.names.index(name)]


def gust_load_history(sim, op: OperatingPoint, gust_peak_ms: float, seed: int | None = None,
                      duration_s: float | None = None) -> LoadHistory:
    """The loads of the gust ``sim.simulate(op, gust_peak_ms)`` runs through, on its time grid.

    ``sim`` is a ``symbolic.simulate.Simulator``: its vehicle's coefficient table and scale factors, its
    environment, wind model and evaluation points along the car.
    """
    history = sim.history(op, gust_peak_ms, seed)
    t = sim.time_grid_s(history, duration_s)
    wind = history.wind_ms(t, sim.offsets_m)
    vehicle = sim.vehicle
    f = load_function(vehicle.model_coefficients(), sim.env, op, vehicle.aero_scale)
    loads = np.asarray(f.map(len(wind))(wind[None, :]), dtype=float)
    start = np.asarray(f(history.equilibrium_wind_ms), dtype=float).ravel()
    return LoadHistory(t, wind, loads, start)
