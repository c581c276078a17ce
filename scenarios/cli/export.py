"""``crosswind export c|fmu``: the vehicle as a standalone C package (a folder) or an FMI 3.0 FMU (one file)."""

from __future__ import annotations

import argparse
import zipfile
from pathlib import Path

from .. import api
from ..errors import UsageError
from ..outputs.outdir import check_output_dir, claimed, command_line, refuse_held
from ..runs.export import FMU_KINDS, INPUT_KINDS, ExportRun
from . import flags
from .common import operating_point, print_json, vehicle_file, within
from .root import EXIT_OK, PROVENANCE_NOTE, Parser


def register(p: argparse.ArgumentParser) -> None:
    p.description = "Export the vehicle for downstream tools. " + PROVENANCE_NOTE
    kinds = p.add_subparsers(dest="export_kind", required=True, parser_class=Parser)
    c = kinds.add_parser("c", help="self-contained C package: model, assessment, CWC search, Makefile, CMake",
                         description=("Write a C package (generated model sources, the parameter vector with names, "
                                      "units and provenance, the assessment and CWC search in C, Makefile, "
                                      "CMakeLists.txt, an example program and a README) that builds and runs "
                                      "without crosswind, Python or CasADi. Only the Chinese-hat gust is exported."))
    flags.vehicle(c, positional=True)
    flags.wind(c)
    flags.output(c, None, "folder for the package (created)", report=False, required=True)
    c.set_defaults(func=run_c)
    fmu = kinds.add_parser("fmu", help="FMI 3.0 FMU: Model Exchange (CasADi DaeBuilder) or Co-Simulation",
                           description=("Write an FMI 3.0 FMU of the vehicle: every vehicle quantity, the train "
                                        "speed, a_nc and cant as parameters, the wind at the train as inputs, the "
                                        "eight wheel loads, the unfiltered ΔQ/Q0 per bogie and the car-body roll as "
                                        "outputs; it starts at rest at the given operating point and mean wind. "
                                        "Model Exchange (default) goes through CasADi, which marks its FMU export "
                                        "experimental; Co-Simulation carries its own RK4 march (the C package's) "
                                        "and, with --inputs loads, takes the aerodynamic forces and moments on the "
                                        "car body instead of the wind."))
    flags.vehicle(fmu, positional=True)
    flags.wind(fmu)
    flags.operating_point(fmu, required=False)
    fmu.add_argument("--mean-wind-ms", type=flags.quantity_text, default=0.0,
                     help="steady wind [m/s] the start state is in equilibrium with (default 0)")
    fmu.add_argument("--kind", choices=FMU_KINDS, default="model-exchange",
                     help="model-exchange (default: the importer integrates) or co-simulation (fixed-step RK4 "
                          "inside, 10 ms; inputs held over each communication step)")
    fmu.add_argument("--inputs", choices=INPUT_KINDS, default="wind",
                     help="co-simulation: wind (speed and angle at the train; default) or loads (F_y, F_z, M_x, "
                          "M_y, M_z on the car body at top of rail, track centre, middle of the car)")
    flags.output(fmu, None, "the .fmu FILE to write (the one output that is a file, not a folder)", report=False,
                 required=True)
    fmu.set_defaults(func=run_fmu)


def run_c(args) -> int:
    scenario = api.load_scenario(vehicle_file(args), args.wind)
    with claimed(args.out, command_line()) as out:
        result = api.export_c(scenario, out, command_line())
    print(f"crosswind export c — {result.vehicle}: {len(result.files)} files, {result.parameters} parameters, "
          f"in {result.path}")
    print(f"  {result.first_line}")
    out = result.path
    print(f"  build: make -C {out}   run: {out}/example 300 90 0 30   CWC: {out}/example --cwc 300 90 0")
    if args.json:
        print_json(result.to_json())
    return EXIT_OK


def fmu_path(out: Path) -> Path:
    path = Path(out)
    if path.suffix != ".fmu":
        raise UsageError(f"--out must name a .fmu file, found {path}")
    check_output_dir(path.parent if str(path.parent) else Path("."), "the folder of --out")
    if path.is_dir():
        raise UsageError(f"--out {path} is a folder, not a .fmu file")
    if path.is_symlink():
        raise UsageError(f"--out {path} is a symbolic link; name the .fmu file itself")
    refuse_held(path)
    if path.exists() and not _our_fmu(path):
        raise UsageError(f"--out {path} exists and is not an FMU crosswind wrote; choose another file name")
    return path


def _our_fmu(path: Path) -> bool:
    """An FMU crosswind wrote: a zip whose model description carries crosswind's provenance block."""
    try:
        with zipfile.ZipFile(path) as fmu:
            return "crosswind version:" in fmu.read("modelDescription.xml").decode("utf-8", "replace")
    except (OSError, KeyError, zipfile.BadZipFile):
        return False


def run_fmu(args) -> int:
    scenario = api.load_scenario(vehicle_file(args), args.wind)
    operating_point(args, scenario.env.default_cant_m)  # the same limits as every operating point
    within("--mean-wind-ms", args.mean_wind_ms, "mean_wind_ms")
    if args.kind == "model-exchange" and args.inputs != "wind":
        raise UsageError(f"--inputs: expected wind for a model-exchange FMU (loads needs --kind co-simulation), "
                         f"found {args.inputs}")
    path = fmu_path(args.out)
    result = api.export_fmu(scenario, path, args.speed_kmh, args.wind_angle_deg, args.anc_ms2, args.cant_mm,
                            args.mean_wind_ms, args.kind, args.inputs, command_line())
    show_fmu(result, args)
    if args.json:
        print_json(result.to_json())
    return EXIT_OK


def show_fmu(r: ExportRun, args) -> None:
    counts = ", ".join(f"{n} {k}" for k, n in sorted(r.variables.items()))
    kind = "Model Exchange" if r.fmu_kind == "model-exchange" else f"Co-Simulation, {r.inputs} inputs"
    print(f"crosswind export fmu — {r.vehicle}: FMI 3.0 {kind}, {r.path}")
    print(f"  variables: {counts}")
    print(f"  start: at rest at {args.speed_kmh:g} km/h, wind angle {args.wind_angle_deg:g}°, a_nc {args.anc_ms2:g} "
          f"m/s², mean wind {args.mean_wind_ms:g} m/s ({r.equilibrium_method})")
    print(f"  {r.first_line}")
