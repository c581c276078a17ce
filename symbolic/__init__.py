"""Physics layer: conventions, parameters, the vehicle's equations as elements, code generation,
simulation, the CWC search and the quasi-static model. Never reads files."""

from .parameters import Environment, OperatingPoint, Vehicle
from .simulate import GustResult, OutOfRange, SimulationSettings, Simulator
from .status import CwcStatus, SimulationStatus
from .structure import Integration, ModelStructure

__all__ = ["CwcStatus", "Environment", "GustResult", "Integration", "ModelStructure", "OperatingPoint", "OutOfRange",
           "SimulationSettings", "SimulationStatus", "Simulator", "Vehicle"]
