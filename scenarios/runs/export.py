"""The vehicle outside Python: a standalone C package or an FMI 3.0 FMU (spec exports.md)."""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from crosswind.symbolic.export import ExportInfo, ExportUnsupported, write_c_package
from crosswind.symbolic.export.fmu import build_fmu
from crosswind.symbolic.export.fmu_cs import build_cs_fmu
from crosswind.symbolic.export.fmu_cs_variables import INPUT_KINDS
from crosswind.symbolic.parameters import OperatingPoint

from ..errors import UsageError
from ..inputs import Scenario
from ..outputs.outdir import owns_output

FMU_KINDS = ("model-exchange", "co-simulation")
__all__ = ["FMU_KINDS", "INPUT_KINDS", "ExportRun", "export_c", "export_fmu"]


@dataclass(frozen=True)
class ExportRun:
    """What an export wrote: a C package folder or one FMU file."""

    kind: str  # "c" or "fmu"
    vehicle: str
    path: Path  # the package folder, or the .fmu file
    provenance: dict
    first_line: str  # the provenance line every export opens with
    files: tuple[str, ...] = ()  # C package: the files written
    parameters: int = 0  # C package: the length of the parameter vector
    variables: dict = field(default_factory=dict)  # FMU: variable counts by causality
    start: dict = field(default_factory=dict)  # FMU: the operating point and mean wind it starts at rest in
    equilibrium_method: str = ""
    fmu_kind: str = ""  # FMU: model-exchange | co-simulation
    inputs: str = ""  # FMU: wind | loads

    def to_json(self) -> dict:
        if self.kind == "c":
            return {"kind": "c", "directory": str(self.path), "files": list(self.files),
                    "parameters": self.parameters, "vehicle": self.vehicle, "provenance": self.provenance}
        return {"kind": "fmu", "fmu_kind": self.fmu_kind, "inputs": self.inputs, "path": str(self.path),
                "variables": self.variables, "start": self.start, "vehicle": self.vehicle,
                "provenance": self.provenance}


def export_info(scenario: Scenario, command: str) -> ExportInfo:
    return ExportInfo.of(scenario.vehicle, scenario.wind, command)


@owns_output()
def export_c(scenario: Scenario, out_dir: Path, command: str = "crosswind (Python API)") -> ExportRun:
    """The C package in ``out_dir``: built aside, then each file moved into place (no half-written file)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    info = export_info(scenario, command)
    build = Path(tempfile.mkdtemp(prefix=".crosswind-export-", dir=out_dir))
    try:
        package = write_c_package(scenario.vehicle, scenario.env, scenario.wind, scenario.wind_points, build, info)
        for name in package.files:
            os.replace(build / name, out_dir / name)
    except ExportUnsupported as exc:
        raise UsageError(str(exc)) from None
    finally:
        shutil.rmtree(build, ignore_errors=True)
    return ExportRun("c", scenario.vehicle.name, out_dir, scenario.provenance(), info.first_line(),
                     files=tuple(package.files), parameters=package.n_parameters)


def export_fmu(scenario: Scenario, op: OperatingPoint, mean_wind_ms: float, path: Path,
               command: str = "crosswind (Python API)", kind: str = "model-exchange",
               inputs: str = "wind") -> ExportRun:
    """The FMU at ``path``, starting at rest at ``op`` under the steady ``mean_wind_ms``.

    Model Exchange: the states start at that equilibrium.  Co-Simulation: the FMU solves the equilibrium
    under its inputs at the start time; their start values are that mean wind (or the loads it gives).
    """
    info = export_info(scenario, command)
    try:
        if kind == "co-simulation":
            result = build_cs_fmu(scenario.vehicle, scenario.env, scenario.wind, op, mean_wind_ms, Path(path), info,
                                  inputs)
        else:
            result = build_fmu(scenario.vehicle, scenario.env, scenario.wind, op, mean_wind_ms, Path(path), info)
    except ExportUnsupported as exc:
        raise UsageError(str(exc)) from None
    return ExportRun("fmu", scenario.vehicle.name, Path(path), scenario.provenance(), info.first_line(),
                     variables=dict(result.counts), start=result.point, equilibrium_method=result.equilibrium_method,
                     fmu_kind=kind, inputs=inputs)
