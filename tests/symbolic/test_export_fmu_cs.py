"""The FMI 3.0 Co-Simulation FMU (issue 26 item 4), with wind or load inputs, checked with FMPy (not our importer)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.assessment import governing, lowpass, unloading
from crosswind.symbolic.export import ExportInfo
from crosswind.symbolic.export.fmu_cs import build_cs_fmu
from crosswind.symbolic.export.fmu_cs_variables import LOAD_INPUTS
from crosswind.symbolic.export.fmu_model import INPUTS, ROLL_OUTPUT, UNLOADING_OUTPUTS, WHEEL_OUTPUTS
from crosswind.symbolic.load_history import aero_loads_n, gust_load_history

fmpy = pytest.importorskip("fmpy", reason="fmpy (a development dependency) is needed to import the FMU")

GUST_MS = 30.0
POINT = OperatingPoint.from_kmh(300, 90)
DT_S = 0.01
#: The FMU marches crosswind's RK4 at 10 ms, but FMI 3.0 Co-Simulation hands an input over once per communication
#: step, so the FMU holds it over the step where the native march interpolates the loads linearly. The hold acts as
#: a half-step delay: at the gust's cusp the raw ΔQ/Q0 histories differ by up to 2.8e-3 (seen), the filtered
#: maximum the assessment takes by 1.9e-5 (seen; about 3e-4 m/s of CWC).
MAX_TOL = 1e-4
HISTORY_TOL = 5e-3


@pytest.fixture(scope="module")
def cs_fmus(tmp_path_factory, scenario):
    """Both input kinds at the gust's mean wind: the wind one through the command line, the loads one directly."""
    from crosswind.scenarios.cli import main

    folder = tmp_path_factory.mktemp("fmu-cs")
    mean = scenario.wind.mean_wind_ms(GUST_MS)
    assert main(["export", "fmu", "--kind", "co-simulation", "--out", str(folder / "wind.fmu"),
                 "--mean-wind-ms", repr(mean)]) == 0
    info = ExportInfo.of(scenario.vehicle, scenario.wind, "pytest export fmu --kind co-simulation --inputs loads")
    build_cs_fmu(scenario.vehicle, scenario.env, scenario.wind, POINT, mean, folder / "loads.fmu", info, "loads")
    return {"wind": folder / "wind.fmu", "loads": folder / "loads.fmu"}


def _variables(path) -> tuple[ET.Element, dict[str, ET.Element]]:
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return root, {v.get("name"): v for v in root.find("ModelVariables")}


def test_fmpy_finds_no_problem_in_either(cs_fmus):
    from fmpy.model_description import read_build_description
    from fmpy.validation import validate_fmu

    for path in cs_fmus.values():
        assert validate_fmu(str(path)) == [], path
        # the sources to rebuild it elsewhere (the binary is for this platform only), listed to the FMI 3 schema
        (build,) = read_build_description(str(path), validate=True)
        with zipfile.ZipFile(path) as z:
            assert {f"sources/{n}" for n in build.sourceFileSets[0].sourceFiles} <= set(z.namelist())


def test_interface_names_causalities_and_the_load_frame(cs_fmus):
    for kind, path in cs_fmus.items():
        root, variables = _variables(path)
        assert root.get("fmiVersion") == "3.0" and root.find("CoSimulation") is not None
        assert root.find("ModelExchange") is None
        inputs = [n for n, _, _ in (INPUTS if kind == "wind" else LOAD_INPUTS)]
        assert [n for n, v in variables.items() if v.get("causality") == "input"] == inputs
        outputs = [n for n, v in variables.items() if v.get("causality") == "output"]
        assert outputs == [*WHEEL_OUTPUTS, *UNLOADING_OUTPUTS, ROLL_OUTPUT]
        for name in ("op.speed_ms", "op.anc_ms2", "op.cant_m", "car_body.mass_kg"):
            assert variables[name].get("causality") == "parameter", name
        assert "windward" in variables["wheel_load_2_n"].get("description")
        assert ("aero.C_Fy[3]" in variables) == (kind == "wind")  # a load-input FMU computes no aerodynamics
    root, variables = _variables(cs_fmus["loads"])
    assert "top of rail, track centre, middle of the car" in root.get("description")
    assert variables["aero_moment_x_nm"].get("unit") == "N.m" and variables["aero_force_y_n"].get("unit") == "N"


def _drive(path, t_s, columns: dict[str, np.ndarray]):
    names = list(columns)
    signals = np.array(list(zip(t_s, *columns.values())), dtype=[("time", float)] + [(n, float) for n in names])
    return fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=float(t_s[-1]), input=signals, step_size=DT_S,
                             output_interval=DT_S, output=[*WHEEL_OUTPUTS, *UNLOADING_OUTPUTS])


def _compare(result, py, q0_n, env):
    """The FMU's first sample is its start (at rest under the mean); sample k + 1 is the native sample k."""
    wheel = np.vstack([result[n][1:] for n in WHEEL_OUTPUTS])
    raw = unloading(wheel, q0_n)
    peak, _, _ = governing(lowpass(raw, 1.0 / DT_S, env.filter_hz, env.filter_order), py.t_s)
    # the same equilibrium at the start: both are Newton solutions (accelerations below 1e-8), which the
    # profile pair's tables leave 5e-12 apart in ΔQ/Q0 (the linearised contact 1e-16)
    assert np.max(np.abs(raw[:, 0] - py.dq_q0_raw[:, 0])) <= 1e-10
    assert np.max(np.abs(raw - py.dq_q0_raw)) <= HISTORY_TOL
    assert abs(peak - py.max_dq_q0) <= MAX_TOL, (peak, py.max_dq_q0)


@pytest.fixture(scope="module")
def gust(sim):
    """The native run and its loads; the FMUs get one leading sample at the mean wind (they start at rest under
    their inputs at the start time, as the native run starts at rest under the mean wind)."""
    py = sim.simulate(POINT, GUST_MS)
    loads = gust_load_history(sim, POINT, GUST_MS)
    t = np.concatenate([[0.0], py.t_s - py.t_s[0] + DT_S])
    return py, loads, t


def test_wind_inputs_reproduce_the_native_gust(cs_fmus, gust, sim, scenario):
    py, _, t = gust
    wind = np.concatenate([[py.mean_wind_ms], py.wind_ms])
    result = _drive(cs_fmus["wind"], t, {"wind_speed_ms": wind, "wind_angle_rad": np.full(len(t), math.pi / 2)})
    assert len(result) == len(py.t_s) + 1
    _compare(result, py, sim.q0_n, scenario.env)


def test_load_inputs_driven_by_the_load_history_reproduce_the_native_gust(cs_fmus, gust, sim, scenario):
    py, history, t = gust
    assert np.array_equal(history.t_s, py.t_s) and np.array_equal(history.wind_ms, py.wind_ms)
    columns = {n: np.concatenate([[history.start_loads[i]], history.loads[i]])
               for i, (n, _, _) in enumerate(LOAD_INPUTS)}
    _compare(_drive(cs_fmus["loads"], t, columns), py, sim.q0_n, scenario.env)


def test_the_load_history_is_the_models_own_aerodynamics(sim, scenario):
    wind = np.array([0.0, 12.0, 23.0, 31.0])
    p = sim.parameters(POINT)
    native = np.hstack([np.asarray(sim.model.calls["aero"](w, p)[0]).reshape(5, 1) for w in wind])
    ours = aero_loads_n(scenario.vehicle.model_coefficients(), scenario.env, POINT, wind, scenario.vehicle.aero_scale)
    assert np.allclose(ours, native, rtol=1e-13, atol=1e-9)


def test_an_importer_sets_the_speed_and_the_fmu_starts_at_rest_there(cs_fmus, scenario):
    """Without wind at 250 km/h (the export point is 300): the wheel loads carry the weight from the first step."""
    t = np.linspace(0.0, 0.5, 51)
    result = fmpy.simulate_fmu(str(cs_fmus["wind"]), start_time=0.0, stop_time=0.5, step_size=DT_S,
                               output_interval=DT_S, output=list(WHEEL_OUTPUTS),
                               start_values={"op.speed_ms": 250 / 3.6, "wind_speed_ms": 0.0},
                               input=np.array(list(zip(t, np.zeros(len(t)), np.full(len(t), math.pi / 2))),
                                              dtype=[("time", float), ("wind_speed_ms", float),
                                                     ("wind_angle_rad", float)]))
    total = sum(result[n] for n in WHEEL_OUTPUTS)
    weight = scenario.vehicle.total_mass_kg * scenario.env.gravity_ms2
    assert np.max(np.abs(total - weight)) <= 1e-9 * weight


def test_a_speed_below_the_model_fails_to_initialise(cs_fmus):
    with pytest.raises(Exception, match="fmi3ExitInitializationMode failed"):
        fmpy.simulate_fmu(str(cs_fmus["loads"]), start_time=0.0, stop_time=0.1, step_size=DT_S,
                          start_values={"op.speed_ms": 10.0})


def test_in_a_canted_curve_the_start_is_the_native_equilibrium(cs_fmus, sim, scenario):
    """a_nc and cant set by the importer: the FMU's own start (C package's Newton) is crosswind's equilibrium."""
    op = OperatingPoint.from_kmh(250, 90, 0.5, scenario.env.default_cant_m)
    steady, _ = sim.steady_unloading(op, 15.0)
    start = {"op.speed_ms": op.speed_ms, "op.anc_ms2": op.anc_ms2, "op.cant_m": op.cant_m, "wind_speed_ms": 15.0}
    result = fmpy.simulate_fmu(str(cs_fmus["wind"]), start_time=0.0, stop_time=0.2, step_size=DT_S,
                               output_interval=DT_S, output=list(UNLOADING_OUTPUTS), start_values=start)
    for j, name in enumerate(UNLOADING_OUTPUTS):
        assert np.max(np.abs(result[name] - steady[j])) <= 1e-7  # at rest: exact at t = 0, creeps by < 1e-9


def test_overturning_under_the_start_loads_is_a_result_not_a_failure(cs_fmus, sim, scenario):
    """36 m/s at 300 km/h has no equilibrium natively (ΔQ/Q0 = 1, a result): the FMU starts with a warning, its
    outputs at rest in the same balance with the windward wheels unloaded."""
    loads = aero_loads_n(scenario.vehicle.model_coefficients(), scenario.env, POINT, [36.0],
                         scenario.vehicle.aero_scale)[:, 0]
    steady, eq = sim.steady_unloading(POINT, 36.0)
    assert str(eq.status) == "no-equilibrium"
    start = {n: float(loads[i]) for i, (n, _, _) in enumerate(LOAD_INPUTS)}
    result = fmpy.simulate_fmu(str(cs_fmus["loads"]), start_time=0.0, stop_time=0.1, step_size=DT_S,
                               output=list(UNLOADING_OUTPUTS), start_values=start, logger=lambda *a: None)
    assert result[UNLOADING_OUTPUTS[0]][0] >= 1.0
    for j, name in enumerate(UNLOADING_OUTPUTS):
        assert result[name][0] == pytest.approx(steady[j], abs=1e-9)
