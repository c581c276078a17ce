"""The input layer: every file kind crosswind reads, validated into the physics and method layers' objects.

Everything outside this package imports input handling from here only.
"""

from ..errors import ScenarioError
from .calibration import DEFAULT_CALIBRATION, CalibrationSpec, ScreeningSpec, load_calibration
from .fields import check_keys, number, whole_number
from .line_files import DEFAULT_LINE, load_line
from .loader import DATA, DEFAULT_VEHICLE, DEFAULT_WIND, load_coefficients, load_vehicle, load_wind
from .runfile import DEFAULT_RUN, RunSpec, load_run
from .scenario import Scenario, load_scenario, quasi_static_point, simulate_point
from .screening_result import read_screening
from .tables import load_grid, load_targets
from .yamlio import read_yaml

__all__ = ["DATA", "DEFAULT_CALIBRATION", "DEFAULT_LINE", "DEFAULT_RUN", "DEFAULT_VEHICLE", "DEFAULT_WIND",
           "CalibrationSpec", "RunSpec", "Scenario", "ScenarioError", "ScreeningSpec", "check_keys",
           "load_calibration", "load_coefficients", "load_grid", "load_line", "load_run", "load_scenario",
           "load_targets", "load_vehicle", "load_wind", "number", "quasi_static_point", "read_screening", "read_yaml",
           "simulate_point", "whole_number"]
