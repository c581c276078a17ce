"""An FMU vehicle behind the interface the CWC search and ``simulate`` use (``simulate``, ``warm_starts``)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from ..parameters import Environment, OperatingPoint
from ..simulate import GustResult, SimulationSettings
from ..wind import WindModel
from .gust import representable, simulate_gust
from .vehicle import FmuVehicle


class FmuSimulator:
    """Simulates an FMU vehicle at given points, each simulation through the vehicle's runner (its sandbox)."""

    def __init__(self, vehicle: FmuVehicle, env: Environment, wind: WindModel,
                 settings: SimulationSettings | None = None):
        self.vehicle, self.env, self.wind = vehicle, env, wind
        self.settings = settings or SimulationSettings()

    def simulate(self, op: OperatingPoint, gust_peak_ms: float) -> GustResult:
        """Settle, gust, assessment; a point the FMU cannot be set to raises Unrepresentable (before any run)."""
        representable(self.vehicle, op)
        args = (self.env, self.wind, op, gust_peak_ms, self.settings.integration.macro_dt_s,
                self.settings.wind_points)
        runner = self.vehicle.runner
        return simulate_gust(self.vehicle, *args) if runner is None else runner(self.vehicle, *args)

    @contextmanager
    def warm_starts(self) -> Iterator[FmuSimulator]:
        """Nothing to warm: every simulation is the FMU's own settling from its start."""
        yield self
