"""A vehicle delivered as an FMU (issue 26): its binding, its model description, driving it through the gust.

An FMU is foreign native code: this package loads and drives it, and only ever in the process it is called in;
the application layer decides which process that is (``scenarios.execution.fmu_sandbox``: never the one that
holds the results).
"""

from .binding import CROSSWIND_BINDING, Binding, BogieLoads, LoadInputs, WindInputs
from .description import FmuInfo, FmuRefused, read_fmu
from .scenario import FmuScenario
from .simulator import FmuSimulator
from .vehicle import FmuVehicle, SettleSettings, load_fmu_vehicle

__all__ = ["CROSSWIND_BINDING", "Binding", "BogieLoads", "FmuInfo", "FmuRefused", "FmuScenario", "FmuSimulator", "FmuVehicle", "LoadInputs",
           "SettleSettings", "WindInputs", "load_fmu_vehicle", "read_fmu"]
