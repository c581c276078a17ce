"""``crosswind export c``: the self-contained C package of one vehicle (spec exports.md §1).

The model sources come from the compile cache's own generation step; the
assessment is hand-written C (``c_template/``) that replicates the Python
path; the constants and the parameter table are generated beside them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..codegen import SOURCE_STEM, generate_sources
from ..cwc_table import CwcJob
from ..layout import parameter_layout
from ..model import FUNCTIONS, parameter_values, structure_for, symbolic_functions
from ..parameters import MIN_SPEED_MS, Environment, OperatingPoint, Vehicle
from ..wind import WIND_MODELS, WindModel
from .c_config import c_comment, c_string, config_header, parameter_statuses
from .c_parameters import parameters_source
from .c_readme import readme
from .provenance import ExportInfo, ExportUnsupported

#: hand-written files copied as they are; the header is filled in
HAND_WRITTEN = ("cw_internal.h", "cw_model.c", "cw_equilibrium.c", "cw_gust.c", "cw_filter.c", "cw_cwc.c",
                "cw_quasistatic.c", "example.c", "Makefile", "CMakeLists.txt")
HEADER = "crosswind_vehicle.h"
#: generated files may silence unused-parameter warnings (CasADi's signatures carry work arrays they do not use)
GENERATED_PRAGMA = '#pragma GCC diagnostic ignored "-Wunused-parameter"\n'
_DEFAULTS = {f.name: f.default for f in dataclasses.fields(CwcJob) if f.default is not dataclasses.MISSING}


@dataclass(frozen=True)
class CPackage:
    directory: Path
    files: tuple[str, ...]
    n_parameters: int
    vehicle: str


def template(name: str) -> str:
    return (resources.files("crosswind.symbolic.export") / "c_template" / name).read_text()


def check_exportable(wind: WindModel) -> None:
    if wind.c_export is None:
        exportable = ", ".join(k for k, m in WIND_MODELS.items() if m.c_export)
        raise ExportUnsupported(f"wind model '{wind.key or type(wind).__name__}' has no C export "
                                f"(exported: {exportable})")


def default_parameter_vector(vehicle: Vehicle, env: Environment) -> np.ndarray:
    """The vehicle's parameter vector; the op.* entries hold a placeholder point (the API sets them)."""
    layout = parameter_layout(structure_for(vehicle))
    return layout.pack(parameter_values(vehicle, env, OperatingPoint(MIN_SPEED_MS, 90.0, 0.0, env.default_cant_m)))


def _fill(text: str, values: dict[str, object]) -> str:
    for key, value in values.items():
        text = text.replace(f"@{key}@", str(value))
    return text


def driver_texts(vehicle: Vehicle, env: Environment, wind: WindModel, wind_points: int, info: ExportInfo,
                 p: np.ndarray) -> dict[str, str]:
    """The hand-written driver and its generated constants, header and parameter table (C package and FMU)."""
    structure = structure_for(vehicle)
    values = {"FIRST_LINE": c_comment(info.first_line()), "VEHICLE_NAME": c_comment(vehicle.name),
              "CROSSWIND_VERSION": c_comment(info.crosswind_version), "VEHICLE_NAME_STRING": c_string(vehicle.name),
              "CROSSWIND_VERSION_STRING": c_string(info.crosswind_version), "N_PARAMETERS": len(p),
              "UNLOADING_LIMIT": repr(float(env.unloading_limit)), "DEFAULT_CANT_M": repr(float(env.default_cant_m)),
              "TOLERANCE_MS": repr(float(_DEFAULTS["tolerance_ms"]))}
    written = {HEADER: _fill(template(HEADER), values),
               "crosswind_config.h": config_header(structure, env, wind, wind_points, _DEFAULTS["bracket_top_ms"]),
               "parameters.c": parameters_source(structure, env, p, parameter_statuses(vehicle, wind), wind_points,
                                                 info)}
    return written | {name: template(name) for name in HAND_WRITTEN}


def write_c_package(vehicle: Vehicle, env: Environment, wind: WindModel, wind_points: int, directory: Path,
                    info: ExportInfo) -> CPackage:
    """Write the C package of ``vehicle`` into ``directory`` (created; existing files are replaced)."""
    check_exportable(wind)
    directory = Path(directory)
    functions = symbolic_functions(structure_for(vehicle))
    sources = generate_sources([functions[k] for k in FUNCTIONS], directory, SOURCE_STEM)
    model_c = sources[0]
    model_c.write_text(GENERATED_PRAGMA + model_c.read_text())
    p = default_parameter_vector(vehicle, env)
    written = driver_texts(vehicle, env, wind, wind_points, info, p) | {"README.md": readme(vehicle, env, wind, info,
                                                                                           len(p))}
    for name, text in written.items():
        (directory / name).write_text(text)
    files = tuple(sorted([s.name for s in sources] + list(written)))
    return CPackage(directory, files, len(p), vehicle.name)
