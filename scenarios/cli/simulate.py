"""``crosswind simulate``: one operating point, one gust — max windward unloading per bogie."""

from __future__ import annotations

import argparse
import sys
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

from crosswind.symbolic.parameters import OperatingPoint

from .. import api
from ..errors import UsageError
from ..inputs import Scenario
from ..outputs.outdir import claimed, command_line
from ..runs.simulate import BACKENDS, MODELS, SimulationRun
from . import flags
from .common import operating_point, print_json, print_provenance, vehicle_file, within
from .root import EXIT_FAILED, EXIT_OK, PROVENANCE_NOTE


def register(p: argparse.ArgumentParser) -> None:
    p.description = ("Simulate the vehicle through the gust at one operating point and assess the windward wheel "
                     "unloading ΔQ/Q0 per bogie (2 Hz filtered maximum). Without --vehicle the embedded baseline "
                     "'hs-baseline' is used. " + PROVENANCE_NOTE)
    flags.vehicle(p, positional=True)
    flags.binding(p)
    flags.wind(p)
    flags.operating_point(p)
    p.add_argument("--gust-peak-ms", dest="gust_peak_ms", type=flags.quantity_text, default=None,
                   help="gust peak wind speed û [m/s], 0-150 (required)")
    flags.alias(p, "--gust-ms", "--gust-peak-ms", "gust_peak_ms", type=flags.quantity_text)
    p.add_argument("--model", **flags.one_of(MODELS), default="mbd",
                   help="mbd: compiled 23-DOF multibody model (default); quasi-static: three-mass roll balance")
    p.add_argument("--backend", **flags.one_of(BACKENDS), default="compiled",
                   help="compiled C (default) or CasADi's virtual machine")
    flags.output(p, None, "folder for the time series (time_series.csv and .png; nothing is written without it)",
                 report=False)
    p.set_defaults(func=run)


@dataclass(frozen=True)
class SimulateRequest:
    scenario: Scenario
    op: OperatingPoint
    gust_peak_ms: float
    model: str
    backend: str
    out: Path | None


def request(args) -> SimulateRequest:
    if args.gust_peak_ms is None:  # not argparse's required: the earlier spelling --gust-ms counts too
        raise UsageError("the following arguments are required: --gust-peak-ms")
    scenario = api.load_scenario(vehicle_file(args), args.wind, binding_file=args.binding)
    op = operating_point(args, scenario.env.default_cant_m)
    within("--gust-peak-ms", args.gust_peak_ms, "gust_peak_ms")
    if args.out is not None and args.model == "quasi-static":
        raise UsageError("--out writes the multibody model's time series; the quasi-static model has none")
    return SimulateRequest(scenario, op, args.gust_peak_ms, args.model, args.backend, args.out)


def run(args) -> int:
    req = request(args)
    with claimed(req.out, command_line()) if req.out else nullcontext():
        result = api.simulate(req.scenario, args.speed_kmh, args.wind_angle_deg, args.anc_ms2, req.gust_peak_ms,
                              args.cant_mm, req.model, req.backend, req.out)
    show(result)
    if args.json:
        print_json(result.to_json())
    return EXIT_OK if result.assessed else EXIT_FAILED


def show(r: SimulationRun) -> None:
    if r.status == "no-equilibrium":
        line = "no equilibrium under the mean wind: the vehicle overturns (assessed as ΔQ/Q0 = 1.0)"
    elif r.status != "ok":
        line = f"simulation {r.status}" + (f": {r.reason}" if r.reason else "")
        print(f"crosswind simulate: {line}", file=sys.stderr)
    else:
        bogie = {1: "front", 2: "rear"}.get(r.bogie, "?")
        at = f" at t = {r.t_max_s:.2f} s" if r.t_max_s is not None else ""
        verdict = "above" if r.max_dq_q0 > r.limit else "below"
        line = f"max ΔQ/Q0 = {r.max_dq_q0:.4f} ({verdict} the limit {r.limit:g}), {bogie} bogie{at}"
    print(f"crosswind simulate — {r.vehicle}, {r.model} model, backend {r.backend}")
    print(f"  point: {r.speed_kmh:g} km/h, wind angle {r.wind_angle_deg:g}°, a_nc {r.anc_ms2:g} m/s², "
          f"gust peak {r.gust_peak_ms:g} m/s (mean wind {r.mean_wind_ms:.2f} m/s)")
    print(f"  {line}")
    if r.vehicle_average_dq_q0 is not None:
        print(f"  vehicle average ΔQ/Q0 = {r.vehicle_average_dq_q0:.4f}")
    print_provenance(r.provenance)
    for kind, path in r.files.items():
        print(f"  wrote {kind}: {path}")
