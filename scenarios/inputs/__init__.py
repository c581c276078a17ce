"""The input layer: every file kind crosswind reads, validated into the physics and method layers' objects.

Everything outside this package imports input handling from here only.
"""

from ..errors import ScenarioError
from .binding import load_binding
from .calibration import DEFAULT_CALIBRATION, CalibrationSpec, ScreeningSpec, load_calibration
from .fmu_vehicle import is_fmu, load_scenario
from .kinds import SCHEMA_KINDS, schema_text
from .line_files import DEFAULT_LINE, load_climate, load_line
from .profiles import DEFAULT_RAIL, DEFAULT_WHEEL, load_profile
from .retained import read_screening
from .runfile import DEFAULT_RUN, ProbabilisticSettings, RunSpec, load_grid, load_run, load_targets
from .scenario import (
           DATA,
           DEFAULT_VEHICLE,
           DEFAULT_WIND,
           Scenario,
           load_coefficients,
           load_vehicle,
           load_wind,
)
from .yamlio import read_yaml

__all__ = ["DATA", "DEFAULT_CALIBRATION", "DEFAULT_LINE", "DEFAULT_RAIL", "DEFAULT_RUN", "DEFAULT_VEHICLE",
           "DEFAULT_WHEEL", "DEFAULT_WIND",
           "SCHEMA_KINDS", "CalibrationSpec", "ProbabilisticSettings", "RunSpec", "Scenario", "ScenarioError",
           "ScreeningSpec", "is_fmu", "load_binding", "load_calibration", "load_climate", "load_coefficients", "load_grid", "load_line",
           "load_profile",
           "load_run", "load_scenario", "load_targets", "load_vehicle", "load_wind", "read_screening", "read_yaml",
           "schema_text"]
