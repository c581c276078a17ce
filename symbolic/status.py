"""Outcomes of a simulation and of a CWC search, as enums whose values are what files show."""

from __future__ import annotations

from enum import Enum


class _Text(str, Enum):
    """A str enum that prints (and formats) as its value: files and messages stay as they were."""

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


class SimulationStatus(_Text):
    OK = "ok"
    #: the vehicle overturns under the mean wind: beyond the limit, a result (valued NO_EQUILIBRIUM_DQ_Q0)
    NO_EQUILIBRIUM = "no-equilibrium"
    #: a numerical failure (non-finite output, integrator blow-up): not a result
    FAILED = "failed"


class CwcStatus(_Text):
    OK = "ok"
    EXCEEDS_WITHOUT_WIND = "exceeds the limit without wind"
    BELOW_AT_TOP = "below the limit at the bracket top"
    FAILED = "simulation failed"
    #: the relative wind's yaw angle passes the end of the coefficient table (line-risk surfaces)
    BEYOND_TABLE = "beyond the coefficient table"
    #: a point the vehicle cannot be set to (an FMU without the speed or curve parameter): never computed
    REFUSED = "refused"


#: ΔQ/Q0 assigned to a point without equilibrium under the mean wind: total unloading (calibration.md §2)
NO_EQUILIBRIUM_DQ_Q0 = 1.0
