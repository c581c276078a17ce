"""The FMI 3.0 FMU (spec exports.md §2), checked with FMPy, an importer that is not ours."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.export import ExportInfo
from crosswind.symbolic.export.fmu import build_fmu
from crosswind.symbolic.export.fmu_model import UNLOADING_OUTPUTS, WHEEL_OUTPUTS
from crosswind.symbolic.layout import COORDINATES, parameter_layout, state_layout
from crosswind.symbolic.model import structure_for

fmpy = pytest.importorskip("fmpy", reason="fmpy (a development dependency) is needed to import the FMU")

GUST_MS = 30.0
#: FMPy integrates with CVode (rtol 1e-8) where crosswind uses fixed-step RK4 (converged: 1 ms steps move
#: ΔQ/Q0 by 1e-7) with loads interpolated over each 10 ms sample; FMPy holds each input over one output
#: interval, so the comparison runs at 1 ms intervals (at 10 ms the hold alone costs 3.3e-3). Seen: 4.4e-4
#: over the history of a 30 m/s gust whose raw ΔQ/Q0 peaks at 0.86, 2.5e-5 at the peak.
HISTORY_TOL = 2e-3
OUTPUT_INTERVAL_S = 1e-3


@pytest.fixture(scope="module")
def gust_fmu(tmp_path_factory, scenario):
    op = OperatingPoint.from_kmh(300, 90)
    path = tmp_path_factory.mktemp("fmu") / "vehicle.fmu"
    info = ExportInfo.of(scenario.vehicle, scenario.wind, "pytest export fmu")
    return build_fmu(scenario.vehicle, scenario.env, scenario.wind, op, scenario.wind.mean_wind_ms(GUST_MS), path,
                     info)


def _description(path) -> ET.Element:
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def test_fmpy_finds_no_problem(gust_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(gust_fmu.path)) == []


def test_variables_names_units_and_provenance(gust_fmu, scenario):
    root = _description(gust_fmu.path)
    assert root.get("fmiVersion") == "3.0" and root.find("ModelExchange") is not None
    assert root.get("description").startswith("ASSUMED / ILLUSTRATIVE / RECONSTRUCTED DATA")
    assert "pytest export fmu" in root.get("description") and scenario.wind.name in root.get("description")
    variables = {v.get("name"): v for v in root.find("ModelVariables")}
    n_vehicle = len(parameter_layout(structure_for(scenario.vehicle)).scalar_names()) - 4  # op.* come as below
    assert gust_fmu.counts["parameter"] == n_vehicle + 3 and gust_fmu.counts["state"] == 46
    assert gust_fmu.counts["input"] == 2 and gust_fmu.counts["output"] == 11
    assert variables["car_body.mass_kg"].get("unit") == "kg"
    assert variables["car_body.mass_kg"].get("variability") == "tunable"
    assert variables["aero.C_Fy[3]"].get("causality") == "parameter"
    for name in ("op.speed_ms", "op.anc_ms2", "op.cant_m", "wind_speed_ms", "wind_angle_rad", *WHEEL_OUTPUTS,
                 *UNLOADING_OUTPUTS, "car_body_roll_rad"):
        assert name in variables, name
    assert "UNFILTERED" in variables["dq_q0_bogie_1"].get("description")
    state = variables["car_body.roll"]
    assert state.get("initial") == "exact" and float(state.get("start")) < 0  # at rest, leaning leeward


def test_states_start_at_the_equilibrium_of_the_export_point(gust_fmu, sim, scenario):
    eq = sim.equilibrium(OperatingPoint.from_kmh(300, 90), scenario.wind.mean_wind_ms(GUST_MS))
    variables = {v.get("name"): v for v in _description(gust_fmu.path).find("ModelVariables")}
    starts = np.array([float(variables[v.name].get("start")) for v in state_layout().variables])
    assert np.array_equal(starts, eq.state)


def _simulate(path, t_s, wind_ms, angle_rad, outputs):
    signals = np.array(list(zip(t_s - t_s[0], wind_ms, np.full(len(t_s), angle_rad))),
                       dtype=[("time", float), ("wind_speed_ms", float), ("wind_angle_rad", float)])
    return fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=float(t_s[-1] - t_s[0]), input=signals,
                             output=outputs, output_interval=OUTPUT_INTERVAL_S, relative_tolerance=1e-8)


def test_gust_history_reproduces_python(gust_fmu, sim):
    py = sim.simulate(OperatingPoint.from_kmh(300, 90), GUST_MS)
    res = _simulate(gust_fmu.path, py.t_s, py.wind_ms, math.pi / 2, list(UNLOADING_OUTPUTS))
    t = res["time"] + py.t_s[0]
    worst = max(np.max(np.abs(np.interp(py.t_s, t, res[n]) - py.dq_q0_raw[j]))
                for j, n in enumerate(UNLOADING_OUTPUTS))
    assert worst <= HISTORY_TOL, worst
    assert abs(res[UNLOADING_OUTPUTS[0]].max() - py.dq_q0_raw[0].max()) <= HISTORY_TOL


def test_without_wind_the_wheel_loads_carry_the_weight(tmp_path, scenario):
    from crosswind.scenarios.cli import main

    path = tmp_path / "still.fmu"
    assert main(["export", "fmu", "--out", str(path), "--speed-kmh", "250"]) == 0
    t = np.linspace(0.0, 1.0, 101)
    res = _simulate(path, t, np.zeros(len(t)), math.pi / 2, list(WHEEL_OUTPUTS))
    total = sum(res[n] for n in WHEEL_OUTPUTS)
    weight = scenario.vehicle.total_mass_kg * scenario.env.gravity_ms2
    # the start is at rest to rounding, where the profile pair's tables leave accelerations of ~1e-16 (the
    # linearised contact exactly 0); from there CVODE at relative tolerance 1e-8 lets the loads wander within
    # that tolerance of the weight (1.3e-3 N measured, 2e-9 of it)
    assert np.max(np.abs(total - weight)) <= 1e-8 * weight


def test_a_curve_start_is_at_rest_and_matches_python(tmp_path, scenario, sim):
    """In a canted curve the FMU's own track geometry (from speed, a_nc and cant) holds the Python equilibrium."""
    op = OperatingPoint.from_kmh(250, 90, 0.5, scenario.env.default_cant_m)
    mean = 15.0
    info = ExportInfo.of(scenario.vehicle, scenario.wind, "pytest curve")
    fmu = build_fmu(scenario.vehicle, scenario.env, scenario.wind, op, mean, tmp_path / "curve.fmu", info)
    t = np.linspace(0.0, 0.5, 51)
    res = _simulate(fmu.path, t, np.full(len(t), mean), math.pi / 2, ["car_body_roll_rad", *UNLOADING_OUTPUTS])
    steady, eq = sim.steady_unloading(op, mean)
    roll = eq.q[COORDINATES.index("car_body.roll")]
    # exact at t = 0; the equilibrium's residual accelerations (< 1e-8) let it creep by a few 1e-9 in 0.5 s,
    # where a wrong curvature or cant angle would move ΔQ/Q0 by 1e-2
    assert res[UNLOADING_OUTPUTS[0]][0] == pytest.approx(steady[0], abs=1e-12)
    assert np.max(np.abs(res["car_body_roll_rad"] - roll)) <= 1e-7
    for j, name in enumerate(UNLOADING_OUTPUTS):
        assert np.max(np.abs(res[name] - steady[j])) <= 1e-7
