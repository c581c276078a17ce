"""Physics layer: conventions, parameters, the symbolic vehicle, code generation,
simulation, the CWC search and the quasi-static model. Never reads files."""

from .parameters import Environment, OperatingPoint, Vehicle
from .simulate import GustResult, OutOfRange, SimulationSettings, Simulator

__all__ = ["Environment", "OperatingPoint", "Vehicle", "GustResult", "OutOfRange", "SimulationSettings", "Simulator"]
