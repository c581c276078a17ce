"""The Python API behind the command line: load, simulate, read results."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from crosswind.symbolic.parameters import Environment, Vehicle
from crosswind.symbolic.simulate import SimulationSettings, Simulator
from crosswind.symbolic.wind import WindModel

from .loader import DEFAULT_VEHICLE, DEFAULT_WIND, load_coefficients, load_vehicle, load_wind


@dataclass(frozen=True)
class Scenario:
    """A complete vehicle with its wind model and assessment settings."""

    vehicle: Vehicle
    wind: WindModel
    env: Environment
    wind_points: int = 1
    vehicle_file: str = str(DEFAULT_VEHICLE)
    wind_file: str = str(DEFAULT_WIND)

    def provenance(self) -> dict[str, str]:
        """Name -> provenance status summary of every data set used."""
        return {
            f"vehicle {self.vehicle.name}": self.vehicle.provenance.summary(),
            f"coefficients {self.vehicle.aerodynamics.name}": self.vehicle.aerodynamics.provenance.summary(),
            f"wind model {self.wind.name}": self.wind.provenance.summary(),
        }

    @property
    def settings(self) -> SimulationSettings:
        """The simulation settings of this scenario (the default integration)."""
        return SimulationSettings(wind_points=self.wind_points)

    def simulator(self, backend: str = "compiled") -> Simulator:
        return Simulator(self.vehicle, self.env, self.wind, dataclasses.replace(self.settings, backend=backend))


def load_scenario(vehicle_file: str | Path | None = None, wind_file: str | Path | None = None,
                  coefficients_file: str | Path | None = None) -> Scenario:
    """Vehicle and wind model from files; ``coefficients_file`` replaces the vehicle's own table."""
    vehicle_file = Path(vehicle_file or DEFAULT_VEHICLE)
    wind_file = Path(wind_file or DEFAULT_WIND)
    wind, env, points = load_wind(wind_file)
    vehicle = load_vehicle(vehicle_file)
    if coefficients_file is not None:
        vehicle = dataclasses.replace(vehicle, aerodynamics=load_coefficients(coefficients_file))
    return Scenario(vehicle, wind, env, points, str(vehicle_file), str(wind_file))
