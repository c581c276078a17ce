"""``crosswind export c|fmu``: the vehicle as a standalone C package or an FMI 3.0 FMU (spec exports.md).

Parsers and command bodies in one module, registered by one line in ``cli.build_parser``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from .cli import EXIT_OK, PROVENANCE_NOTE, finite_float, print_json
from .errors import UsageError
from .outputs.outdir import check_output_dir, claimed, command_line


def add_export_parsers(sub) -> None:
    export = sub.add_parser("export", help="the vehicle outside Python: a standalone C package or an FMI 3.0 FMU",
                            description="Export the vehicle for downstream tools. " + PROVENANCE_NOTE)
    kinds = export.add_subparsers(dest="export_kind", required=True, parser_class=type(export))
    c = kinds.add_parser("c", help="self-contained C package: model, assessment, CWC search, Makefile, CMake",
                         description=("Write a C package (generated model sources, the parameter vector with names, "
                                      "units and provenance, the assessment and CWC search in C, Makefile, "
                                      "CMakeLists.txt, an example program and a README) that builds and runs "
                                      "without crosswind, Python or CasADi. Only the Chinese-hat gust is exported."))
    c.add_argument("vehicle", nargs="?", help="vehicle YAML (default: embedded hs-baseline)")
    c.add_argument("--wind", help="wind-model YAML (default: embedded en14067-6-reconstructed)")
    c.add_argument("--out", type=Path, required=True, help="folder for the package (created)")
    c.add_argument("--json", action="store_true", help="last stdout line: one JSON object")
    c.set_defaults(func=export_c)
    fmu = kinds.add_parser("fmu", help="FMI 3.0 Model Exchange FMU (CasADi DaeBuilder)",
                           description=("Write an FMI 3.0 Model Exchange FMU of the vehicle: every vehicle quantity, "
                                        "the train speed, a_nc and cant as tunable parameters, the wind at the train "
                                        "as inputs, the eight wheel loads, the unfiltered ΔQ/Q0 per bogie and the "
                                        "car-body roll as outputs; it starts at rest at the given operating point "
                                        "and mean wind. CasADi marks its FMU export experimental."))
    fmu.add_argument("vehicle", nargs="?", help="vehicle YAML (default: embedded hs-baseline)")
    fmu.add_argument("--wind", help="wind-model YAML (default: embedded en14067-6-reconstructed)")
    fmu.add_argument("--out", type=Path, required=True, help="the .fmu file to write")
    fmu.add_argument("--speed-kmh", type=finite_float, default=300.0, help="train speed [km/h] (default 300)")
    fmu.add_argument("--wind-angle-deg", type=finite_float, default=90.0,
                     help="wind angle to the track [deg] (default 90)")
    fmu.add_argument("--anc-ms2", "--anc", dest="anc_ms2", type=finite_float, default=0.0,
                     help="a_nc [m/s²] (default 0: straight track); curves use the wind file's default cant")
    fmu.add_argument("--mean-wind-ms", type=finite_float, default=0.0,
                     help="steady wind [m/s] the start state is in equilibrium with (default 0)")
    fmu.add_argument("--json", action="store_true", help="last stdout line: one JSON object")
    fmu.set_defaults(func=export_fmu)


def _scenario(args):
    from .inputs import load_scenario

    return load_scenario(args.vehicle, args.wind)


def _info(scenario):
    from crosswind.symbolic.export import ExportInfo

    return ExportInfo.of(scenario.vehicle, scenario.wind, command_line())


def export_c(args) -> int:
    from crosswind.symbolic.export import ExportUnsupported, write_c_package

    scenario = _scenario(args)
    with claimed(args.out, command_line()) as out:
        build = Path(tempfile.mkdtemp(prefix=".crosswind-export-", dir=out))
        try:  # build aside, then move each file into place: a reader never sees a half-written file
            package = write_c_package(scenario.vehicle, scenario.env, scenario.wind, scenario.wind_points, build,
                                      _info(scenario))
            for name in package.files:
                os.replace(build / name, out / name)
        except ExportUnsupported as exc:
            raise UsageError(str(exc)) from None
        finally:
            shutil.rmtree(build, ignore_errors=True)
    info = _info(scenario)
    print(f"crosswind export c — {scenario.vehicle.name}: {len(package.files)} files, "
          f"{package.n_parameters} parameters, in {out}")
    print(f"  {info.first_line()}")
    print(f"  build: make -C {out}   run: {out}/example 300 90 0 30   CWC: {out}/example --cwc 300 90 0")
    if args.json:
        print_json({"kind": "c", "directory": str(out), "files": list(package.files),
                    "parameters": package.n_parameters, "vehicle": scenario.vehicle.name,
                    "provenance": scenario.provenance()})
    return EXIT_OK


def _fmu_point(args, scenario):
    from .commands import operating_point

    args.cant_mm = None
    op = operating_point(args, scenario)
    if not 0.0 <= args.mean_wind_ms <= 150.0:
        raise UsageError(f"--mean-wind-ms must be within 0-150 m/s, found {args.mean_wind_ms:g}")
    return op


def export_fmu(args) -> int:
    from crosswind.symbolic.export import ExportUnsupported
    from crosswind.symbolic.export.fmu import build_fmu

    scenario = _scenario(args)
    op = _fmu_point(args, scenario)
    path = Path(args.out)
    if path.suffix != ".fmu":
        raise UsageError(f"--out must name a .fmu file, found {path}")
    check_output_dir(path.parent if str(path.parent) else Path("."), "the folder of --out")
    if path.is_dir():
        raise UsageError(f"--out {path} is a folder, not a .fmu file")
    try:
        result = build_fmu(scenario.vehicle, scenario.env, scenario.wind, op, args.mean_wind_ms, path,
                           _info(scenario))
    except ExportUnsupported as exc:
        raise UsageError(str(exc)) from None
    counts = ", ".join(f"{n} {k}" for k, n in sorted(result.counts.items()))
    print(f"crosswind export fmu — {scenario.vehicle.name}: FMI 3.0 Model Exchange, {path}")
    print(f"  variables: {counts}")
    print(f"  start: at rest at {args.speed_kmh:g} km/h, wind angle {args.wind_angle_deg:g}°, a_nc {args.anc_ms2:g} "
          f"m/s², mean wind {args.mean_wind_ms:g} m/s ({result.equilibrium_method})")
    print(f"  {_info(scenario).first_line()}")
    if args.json:
        print_json({"kind": "fmu", "path": str(path), "variables": result.counts, "start": result.point,
                    "vehicle": scenario.vehicle.name, "provenance": scenario.provenance()})
    return EXIT_OK
