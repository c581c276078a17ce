"""FMUs for the import tests: a toy vehicle compiled from toy_fmu.c, and edits of crosswind's own FMU.

crosswind's FMU is built once per machine and code version (the build is 20 s of C compilation): it is kept
under the test cache, keyed by the hash of the sources that shape it.
"""

from __future__ import annotations

import hashlib
import importlib.util
import re
import subprocess
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
OUTPUTS = ("wheel_load_1_n", "wheel_load_2_n", "wheel_load_3_n", "wheel_load_4_n", "wheel_load_5_n",
           "wheel_load_6_n", "wheel_load_7_n", "wheel_load_8_n")
#: (name, causality, unit, start) in value-reference order, as toy_fmu.c numbers them
TOY_VARIABLES = (("wind_speed_ms", "input", "m/s", "0"), ("wind_angle_rad", "input", "rad", "1.5707963"),
                 *((n, "output", "N", None) for n in OUTPUTS), ("op.speed_ms", "parameter", "m/s", "83.3333"),
                 ("op.anc_ms2", "parameter", "m/s2", "0"), ("op.cant_m", "parameter", "m", "0.15"),
                 ("car_body.length_m", "parameter", "m", "20"))
#: the toy's closed-form CWC without filter: A·û² = 0.9 (toy_fmu.c: A_PER_MS2)
TOY_CWC_UNFILTERED_MS = (0.9 / 0.00144) ** 0.5


def fmi_headers() -> Path:
    return Path(importlib.util.find_spec("fmpy").origin).parent / "c-code"


def _toy_xml(fmi_version: str = "2.0") -> str:
    rows = []
    for vr, (name, causality, unit, start) in enumerate(TOY_VARIABLES):
        variability = "tunable" if causality == "parameter" else "continuous"
        initial = ' initial="calculated"' if causality == "output" else ""
        attrs = f' start="{start}"' if start is not None else ""
        rows.append(f'<ScalarVariable name="{name}" valueReference="{vr}" causality="{causality}" '
                    f'variability="{variability}"{initial}><Real unit="{unit}"{attrs}/></ScalarVariable>')
    outputs = "".join(f'<Unknown index="{i + 1}"/>' for i, v in enumerate(TOY_VARIABLES) if v[1] == "output")
    units = "".join(f'<Unit name="{u}"/>' for u in sorted({v[2] for v in TOY_VARIABLES}))
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="{fmi_version}" '
            'modelName="toy" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}" generationTool="crosswind test fixture" '
            'numberOfEventIndicators="0"><CoSimulation modelIdentifier="toy" '
            f'canHandleVariableCommunicationStepSize="true"/><UnitDefinitions>{units}</UnitDefinitions>'
            f'<ModelVariables>{"".join(rows)}</ModelVariables><ModelStructure><Outputs>{outputs}</Outputs>'
            '<InitialUnknowns>' + outputs + '</InitialUnknowns></ModelStructure></fmiModelDescription>\n')


#: the load-input variant: vr 0 takes M_x [kN.m] (the toy unloads as 0.00144·M_x²), 14-17 the other loads
LOAD_INPUTS = (("carbody_M_x", 0, "kN.m"), ("carbody_F_y", 14, "N"), ("carbody_F_z", 15, "N"),
               ("carbody_M_y", 16, "N.m"), ("carbody_M_z", 17, "N.m"))


def toy_loads_xml() -> str:
    xml = _toy_xml().replace('<ScalarVariable name="wind_angle_rad" valueReference="1" causality="input" '
                             'variability="continuous"><Real unit="rad" start="1.5707963"/></ScalarVariable>', "")
    xml = xml.replace('name="wind_speed_ms" valueReference="0" causality="input" variability="continuous"><Real '
                      'unit="m/s"', 'name="carbody_M_x" valueReference="0" causality="input" variability='
                      '"continuous"><Real unit="kN.m"')
    extra = "".join(f'<ScalarVariable name="{n}" valueReference="{vr}" causality="input" variability="continuous">'
                    f'<Real unit="{u}" start="0"/></ScalarVariable>' for n, vr, u in LOAD_INPUTS[1:])
    xml = xml.replace("</ModelVariables>", extra + "</ModelVariables>")
    xml = xml.replace('<Unit name="N"/>', '<Unit name="N"/><Unit name="N.m"/><Unit name="kN.m"/>')
    return re.sub(r'<Unknown index="\d+"/>', "", xml)  # indices moved: the structure is optional to crosswind


def toy_library(folder: Path) -> Path:
    lib = folder / "toy.so"
    if not lib.is_file():
        subprocess.run(["gcc", "-shared", "-fPIC", "-O1", "-Wall", "-Wextra", f"-I{fmi_headers()}",
                        str(HERE / "toy_fmu.c"), "-o", str(lib), "-lm"], check=True, capture_output=True)
    return lib


def toy_fmu(folder: Path, fault: str = "none", xml: str | None = None, name: str | None = None) -> Path:
    """The toy vehicle as an FMI 2.0 CS FMU misbehaving as ``fault`` says (none, nan, segv, hang, error)."""
    path = folder / (name or f"toy-{fault}.fmu")
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", xml or _toy_xml())
        z.write(toy_library(folder), "binaries/linux64/toy.so")
        z.writestr("resources/fault.txt", fault + "\n")
    return path


def bouncing_ball(folder: Path) -> Path:
    """The Modelica Reference FMU BouncingBall (FMI 3.0, ME and CS), built from its sources (reference_fmus/)."""
    src = HERE / "reference_fmus"
    path = folder / "BouncingBall.fmu"
    if not path.is_file():
        lib = folder / "BouncingBall.so"
        subprocess.run(["gcc", "-shared", "-fPIC", "-O1", "-DFMI_VERSION=3", "-DDISABLE_PREFIX", f"-I{src}", f"-I{src / 'BouncingBall'}",
                        f"-I{fmi_headers()}", str(src / "fmi3Functions.c"), str(src / "cosimulation.c"),
                        str(src / "BouncingBall" / "model.c"), "-o", str(lib), "-lm"], check=True, capture_output=True)
        with zipfile.ZipFile(path, "w") as z:
            z.write(src / "BouncingBall" / "FMI3.xml", "modelDescription.xml")
            z.write(lib, "binaries/x86_64-linux/BouncingBall.so")
    return path


BASELINE = ROOT / "scenarios" / "data" / "vehicles" / "hs-baseline.yaml"
#: the baseline's twin with the linearised contact (stable once disturbed: it settles by simulation too)
LINEAR_TWIN = ROOT / "scenarios" / "data" / "vehicles" / "hs-baseline-linear.yaml"
#: the vehicle of crosswind's own Model Exchange FMU in the tests: the baseline.  Its FMU starts at the export's
#: rest and is placed at each point's rest by the importer's Newton start (symbolic.fmi.steady); settled by
#: simulation alone, the profile pair keeps hunting at 300 km/h once kicked, as the native march does from a ramp
ME_VEHICLE = BASELINE


def _crosswind_key(*parts: str) -> str:
    h = hashlib.sha256("/".join(parts).encode())
    shaping = [p for p in (ROOT / "symbolic").rglob("*.[ch]*") if "fmi" not in p.relative_to(ROOT).parts]
    for path in sorted([*shaping, *(ROOT / "scenarios" / "data" / "vehicles").glob("*.yaml"),
                        *(ROOT / "scenarios" / "data" / "coefficients").glob("*.yaml")]):
        h.update(path.read_bytes())
    import casadi

    h.update(casadi.__version__.encode())
    return h.hexdigest()[:20]


def crosswind_fmu(cache: Path, kind: str = "model-exchange", inputs: str = "wind", vehicle: Path | None = None) -> Path:
    """crosswind's own FMU (export defaults) of ``vehicle`` (default: Model Exchange of ME_VEHICLE, Co-Simulation
    of the baseline), built once per vehicle, kind, inputs and code version."""
    vehicle = vehicle or (ME_VEHICLE if kind == "model-exchange" else BASELINE)
    path = cache / "test-fmu" / _crosswind_key(kind, inputs, vehicle.stem) / f"{kind}-{inputs}.fmu"
    if not path.is_file():
        from crosswind.scenarios.cli import main

        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name("building.fmu")
        extra = [] if kind == "model-exchange" else ["--kind", kind, "--inputs", inputs]
        assert main(["export", "fmu", "--vehicle", str(vehicle), "--out", str(tmp), *extra]) == 0
        tmp.replace(path)
    return path


def edited(source: Path, target: Path, edit=lambda xml: xml, drop=()) -> Path:
    """``source`` with its modelDescription.xml passed through ``edit`` and the members under ``drop`` left out."""
    with zipfile.ZipFile(source) as z_in, zipfile.ZipFile(target, "w") as z_out:
        for item in z_in.infolist():
            if any(item.filename.startswith(d) for d in drop):
                continue
            data = z_in.read(item)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            z_out.writestr(item, data)
    return target


def renamed_xml(xml: str, prefix: str, names) -> str:
    """Every variable of ``names`` renamed ``prefix + name`` (value references unchanged: the binary agrees)."""
    for n in names:
        xml = re.sub(f'name="{re.escape(n)}"', f'name="{prefix}{n.replace(".", "_")}"', xml)
    return xml


__all__ = ["BASELINE", "LINEAR_TWIN", "LOAD_INPUTS", "ME_VEHICLE", "OUTPUTS", "bouncing_ball", "TOY_CWC_UNFILTERED_MS", "crosswind_fmu", "edited", "renamed_xml", "toy_fmu", "toy_loads_xml"]
