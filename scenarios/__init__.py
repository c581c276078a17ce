"""Application layer: YAML scenarios, runs and the command line."""

from .api import Scenario, load_scenario, quasi_static_point, simulate_point
from .errors import ScenarioError
from .loader import load_coefficients, load_vehicle, load_wind

__all__ = ["Scenario", "ScenarioError", "load_scenario", "load_vehicle", "load_wind", "load_coefficients",
           "simulate_point", "quasi_static_point"]
