"""What every export carries: the vehicle, the crosswind version, the data marks and the command."""

from __future__ import annotations

from dataclasses import dataclass

from ..parameters import Vehicle
from ..wind import WindModel


class ExportUnsupported(ValueError):
    """Something the export cannot carry (a wind model without a C implementation)."""


@dataclass(frozen=True)
class DataMark:
    kind: str  # vehicle | coefficients | wind model
    name: str
    status: str  # the provenance summary: published / assumed / illustrative / reconstructed (+ field marks)
    source: str


def data_marks(vehicle: Vehicle, wind: WindModel) -> tuple[DataMark, ...]:
    """The provenance of every input an export is built from."""
    aero = vehicle.aerodynamics
    return (DataMark("vehicle", vehicle.name, vehicle.provenance.summary(), vehicle.provenance.source),
            DataMark("coefficients", aero.name, aero.provenance.summary(), aero.provenance.source),
            DataMark("wind model", wind.name, wind.provenance.summary(), wind.provenance.source))


def crosswind_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("crosswind")
    except PackageNotFoundError:
        return "unknown (not installed)"


@dataclass(frozen=True)
class ExportInfo:
    vehicle_name: str
    crosswind_version: str
    marks: tuple[DataMark, ...]
    command: str

    @classmethod
    def of(cls, vehicle: Vehicle, wind: WindModel, command: str) -> ExportInfo:
        return cls(vehicle.name, crosswind_version(), data_marks(vehicle, wind), command)

    def first_line(self) -> str:
        """Says so first when any input is not published data (spec exports.md §3)."""
        flagged = sorted({word for m in self.marks for word in ("illustrative", "assumed", "reconstructed")
                          if word in m.status})
        if not flagged:
            return f"Vehicle '{self.vehicle_name}': published data."
        return (f"{' / '.join(w.upper() for w in flagged)} DATA: vehicle '{self.vehicle_name}' is built from data "
                "marked " + ", ".join(flagged) + " - not values checked against EN 14067-6 or the TSI.")

    def lines(self) -> list[str]:
        """The provenance block, one fact per line (for READMEs, C comments and the FMU description)."""
        out = [self.first_line(), f"vehicle: {self.vehicle_name}", f"crosswind version: {self.crosswind_version}"]
        out += [f"data: {m.kind} '{m.name}': {m.status} ({' '.join(m.source.split())})" for m in self.marks]
        out.append(f"produced by: {self.command}")
        return out
