"""The input layer: every file kind crosswind reads, validated into the physics and method layers' objects.

Everything outside this package imports input handling from here only.
"""

from crosswind.symbolic.quantities import OPERATING_LIMITS, check_operating_value, operating_problem

from ..errors import ScenarioError
from .calibration import DEFAULT_CALIBRATION, CalibrationSpec, ScreeningSpec, load_calibration
from .fields import check_keys, number, whole_number
from .kinds import SCHEMA_KINDS, schema_text
from .line_files import DEFAULT_LINE, load_climate, load_line
from .loader import DATA, DEFAULT_VEHICLE, DEFAULT_WIND, load_coefficients, load_vehicle, load_wind
from .runfile import DEFAULT_RUN, ProbabilisticSettings, RunSpec, load_run
from .scenario import Scenario, load_scenario
from .screening_result import read_screening
from .tables import load_grid, load_targets
from .yamlio import read_yaml

__all__ = ["DATA", "DEFAULT_CALIBRATION", "DEFAULT_LINE", "DEFAULT_RUN", "DEFAULT_VEHICLE", "DEFAULT_WIND",
           "OPERATING_LIMITS", "SCHEMA_KINDS", "CalibrationSpec", "ProbabilisticSettings", "RunSpec", "Scenario", "ScenarioError",
           "ScreeningSpec", "check_keys", "check_operating_value", "load_calibration", "load_climate",
           "load_coefficients", "load_grid", "load_line", "load_run", "load_scenario", "load_targets", "load_vehicle",
           "load_wind", "number", "operating_problem", "read_screening", "read_yaml",
           "schema_text", "whole_number"]
