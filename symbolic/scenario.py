"""A scenario: a complete vehicle with its wind model and assessment settings, ready to simulate."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .parameters import Environment, Vehicle
from .simulate import SimulationSettings, Simulator
from .wind import WindModel

#: what a report names as the file of a scenario's vehicle or wind when it was built in Python
MADE_IN_PYTHON = "(made in Python)"


@dataclass(frozen=True)
class Scenario:
    """A complete vehicle with its wind model and assessment settings.

    ``vehicle_file`` and ``wind_file`` name the files it was read from, for the record of a run (reports
    print them): MADE_IN_PYTHON when it was not read from files.
    """

    vehicle: Vehicle
    wind: WindModel
    env: Environment
    wind_points: int = 1
    vehicle_file: str = MADE_IN_PYTHON
    wind_file: str = MADE_IN_PYTHON

    def provenance(self) -> dict[str, str]:
        """Name -> provenance status summary of every data set used."""
        out = {f"vehicle {self.vehicle.name}": self.vehicle.provenance.summary(),
               f"coefficients {self.vehicle.aerodynamics.name}": self.vehicle.aerodynamics.provenance.summary()}
        pair = self.vehicle.wheel_rail
        if pair is not None:  # the profiles' own records (an embedded or file profile carries one)
            for kind, profile in (("wheel profile", pair.wheel), ("rail profile", pair.rail)):
                out[f"{kind} {profile.name}"] = (profile.provenance.summary() if profile.provenance is not None
                                                 else "not recorded (assumed)")
        out[f"wind model {self.wind.name}"] = self.wind.provenance.summary()
        return out

    @property
    def settings(self) -> SimulationSettings:
        """The simulation settings of this scenario (the default integration)."""
        return SimulationSettings(wind_points=self.wind_points)

    def simulator(self, backend: str = "compiled") -> Simulator:
        return Simulator(self.vehicle, self.env, self.wind, dataclasses.replace(self.settings, backend=backend))
