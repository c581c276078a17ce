"""Application layer: YAML scenarios, runs and the command line."""

from .errors import ScenarioError
from .inputs import (
           Scenario,
           load_coefficients,
           load_scenario,
           load_vehicle,
           load_wind,
           quasi_static_point,
           simulate_point,
)

__all__ = ["Scenario", "ScenarioError", "load_scenario", "load_vehicle", "load_wind", "load_coefficients",
           "simulate_point", "quasi_static_point"]
