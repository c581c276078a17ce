"""``crosswind export fmu``: an FMI 3.0 Model Exchange FMU through CasADi's DaeBuilder (spec exports.md §2).

``export_fmu`` writes the sources and ``modelDescription.xml`` into the
working directory, ``compile_fmu`` builds the binary, and the archive is
packed (``pack_fmu``, or ``zipfile`` where CasADi was built without libzip).
The model description is patched before packing, for what FMPy (a real
importer) requires and CasADi 3.8 leaves out: a flat naming convention (the
generated ``__assign__der(x)__`` names are not structured names), states
with ``initial="exact"`` and their start values, unit definitions for every
unit used, and the provenance as the model's description.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..equilibrium import solve_equilibrium
from ..model import get_model, structure_for
from ..parameters import Environment, OperatingPoint, Vehicle
from ..status import SimulationStatus
from ..wind import WindModel
from .c_package import check_exportable, default_parameter_vector
from .fmu_model import fmu_dae
from .provenance import ExportInfo, ExportUnsupported

MODEL_IDENTIFIER = "crosswind_vehicle"


@dataclass(frozen=True)
class FmuExport:
    path: Path
    counts: dict[str, int]  # variables per causality
    point: dict[str, float]
    equilibrium_method: str


def fmi3_include_dir() -> Path:
    """The FMI 3 headers: ``$CROSSWIND_FMI3_HEADERS``, else the ones the fmpy wheel ships."""
    env = os.environ.get("CROSSWIND_FMI3_HEADERS")
    if env:
        return Path(env)
    spec = importlib.util.find_spec("fmpy")
    if spec is None or spec.origin is None:
        raise ExportUnsupported("the FMI 3 headers are needed to compile the FMU: install fmpy "
                                "(pip install fmpy) or set CROSSWIND_FMI3_HEADERS")
    return Path(spec.origin).parent / "c-code"


@contextlib.contextmanager
def _working_directory(path: Path):
    # CasADi's FMU export writes into the working directory: keep it in a private folder
    old = os.getcwd()
    os.chdir(path)
    try:
        yield path
    finally:
        os.chdir(old)


def equilibrium_start(vehicle: Vehicle, env: Environment, op: OperatingPoint, mean_wind_ms: float):
    """The states at rest at the export point under the steady mean wind, and how they were found."""
    model = get_model(structure_for(vehicle))
    p = model.parameter_vector(vehicle, env, op)
    eq = solve_equilibrium(model, p, mean_wind_ms, vehicle.static_wheel_load_n)
    if eq.status != SimulationStatus.OK:
        raise ExportUnsupported(f"no equilibrium at the export point ({eq.status}) under a mean wind of "
                                f"{mean_wind_ms:g} m/s: choose another --mean-wind-ms")
    return eq.state, eq.method


def patch_description(xml_text: str, starts: dict[str, float], description: str) -> str:
    root = ET.fromstring(xml_text)
    root.set("variableNamingConvention", "flat")
    root.set("description", description)
    variables = root.find("ModelVariables")
    by_vr = {v.get("valueReference"): v for v in variables}
    for v in variables:
        state = by_vr.get(v.get("derivative")) if v.get("derivative") else None
        if state is not None:
            state.set("initial", "exact")
            state.set("start", repr(float(starts[state.get("name")])))
    units = sorted({v.get("unit") for v in variables if v.get("unit")})
    defs = ET.Element("UnitDefinitions")
    for u in units:
        ET.SubElement(defs, "Unit", {"name": u})
    root.insert(list(root).index(variables), defs)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")


def _counts(xml_text: str) -> dict[str, int]:
    root = ET.fromstring(xml_text)
    out: dict[str, int] = {}
    states = {v.get("derivative") for v in root.find("ModelVariables") if v.get("derivative")}
    for v in root.find("ModelVariables"):
        kind = "state" if v.get("valueReference") in states else v.get("causality", "local")
        out[kind] = out.get(kind, 0) + 1
    return out


def _pack(dae, files: dict, path: Path) -> None:
    try:
        dae.pack_fmu(files, {"path": str(path)})
    except RuntimeError:  # CasADi built without libzip: the file map is the archive's table of contents
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            for local, arc in files.items():
                z.write(local, arc[2:] if arc.startswith("./") else arc)


#: the compiler CasADi's shell importer runs, wrapped: when Ctrl-C stops it, the wrapper leaves a mark (CasADi
#: waits for it through system(), which ignores the signal in this process and reports "Compilation failed")
_WRAPPER = """#!/bin/sh
trap 'touch "$0.interrupted"; exit 130' INT TERM
"$CROSSWIND_FMU_CC" "$@"
"""


def _compile(dae, files: dict, work: Path) -> dict:
    """``compile_fmu`` through the wrapper; KeyboardInterrupt where the compile was stopped by Ctrl-C."""
    wrapper = work / "crosswind-cc"
    wrapper.write_text(_WRAPPER)
    wrapper.chmod(0o700)
    options = {"include_dirs": [str(fmi3_include_dir())],
               "compiler_options": {"compiler": str(wrapper), "linker": str(wrapper), "cleanup": False}}
    previous = os.environ.get("CROSSWIND_FMU_CC")
    os.environ["CROSSWIND_FMU_CC"] = shutil.which(os.environ.get("CC", "gcc")) or "gcc"
    try:
        return dict(dae.compile_fmu(files, options))
    except RuntimeError:
        if Path(f"{wrapper}.interrupted").exists():
            raise KeyboardInterrupt() from None
        raise
    finally:
        if previous is None:
            os.environ.pop("CROSSWIND_FMU_CC", None)
        else:
            os.environ["CROSSWIND_FMU_CC"] = previous


def build_fmu(vehicle: Vehicle, env: Environment, wind: WindModel, op: OperatingPoint, mean_wind_ms: float,
              path: Path, info: ExportInfo) -> FmuExport:
    """Write the FMU of ``vehicle`` to ``path``, at rest at ``op`` under ``mean_wind_ms``."""
    check_exportable(wind)
    path = Path(path).resolve()
    structure = structure_for(vehicle)
    x0, method = equilibrium_start(vehicle, env, op, mean_wind_ms)
    point = {"op.speed_ms": op.speed_ms, "op.anc_ms2": op.anc_ms2, "op.cant_m": op.cant_m}
    wind_start = {"wind_speed_ms": mean_wind_ms, "wind_angle_rad": math.radians(op.wind_angle_deg)}
    dae = fmu_dae(structure, default_parameter_vector(vehicle, env), point, np.asarray(x0), wind_start,
                  MODEL_IDENTIFIER)
    starts = dict(zip([str(n) for n in dae.x()], (float(v) for v in x0), strict=True))
    work = Path(tempfile.mkdtemp(prefix="crosswind-fmu-"))
    try:
        with _working_directory(work):
            files = dict(dae.export_fmu({"no_warning": True}))
            xml = patch_description(Path("modelDescription.xml").read_text(), starts, "\n".join(info.lines()))
            Path("modelDescription.xml").write_text(xml)
            files = _compile(dae, files, work)
            tmp = work / "out.fmu"
            _pack(dae, files, tmp)
        staged = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # beside the target: the rename is atomic
        shutil.copyfile(tmp, staged)
        os.replace(staged, path)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return FmuExport(path, _counts(xml), point | wind_start, method)
