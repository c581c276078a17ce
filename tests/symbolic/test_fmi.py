"""Importing a vehicle FMU (issue 26): refusals before anything runs, the drive, the failures of a bad FMU.

The toy FMU (tests/fmi/toy_fmu.c, FMI 2.0 Co-Simulation, quasi-static) runs in milliseconds; crosswind's own
FMU (FMI 3.0 Model Exchange) is built once per machine and code version (tests/fmi/toys.py).  Its round trip
(a calibration point's CWC within 0.05 m/s of the native one) is B12's quick mode, which the suite runs.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np
import pytest
from crosswind.scenarios.execution.fmu_sandbox import FmuSandbox
from crosswind.scenarios.inputs import DATA, load_binding
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.cwc_table import CwcJob, PointTask, solve_point
from crosswind.symbolic.fmi import FmuRefused, LoadInputs, load_fmu_vehicle, read_fmu
from crosswind.symbolic.fmi.driver import FmuInstance
from crosswind.symbolic.fmi.gust import simulate_gust
from crosswind.symbolic.fmi.loads import InputFeed, aero_loads
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.simulate import Unrepresentable, sample_times_s
from crosswind.symbolic.status import CwcStatus

from tests.fmi.toys import (
    LOAD_INPUTS,
    OUTPUTS,
    bouncing_ball,
    crosswind_fmu,
    edited,
    renamed_xml,
    toy_fmu,
    toy_loads_xml,
)

pytest.importorskip("fmpy", reason="fmpy is needed to import an FMU")
OP = OperatingPoint.from_kmh(300, 90)
own = DATA / "bindings" / "crosswind.yaml"


@pytest.fixture(scope="module")
def toys(tmp_path_factory):
    return tmp_path_factory.mktemp("toys")


@pytest.fixture(scope="session")
def own_fmu():
    return crosswind_fmu(Path(os.environ["CROSSWIND_CACHE"]))


def _vehicle(path, scenario, binding=None, **kw):
    return load_fmu_vehicle(path, binding, scenario.vehicle, **kw)


def _refusal(path, scenario, binding=None) -> str:
    with pytest.raises(FmuRefused) as caught:
        _vehicle(path, scenario, binding)
    text = str(caught.value)
    assert len(text.splitlines()) == 1
    return text


def test_bad_archives_are_refused_in_one_line(toys, scenario):
    text = toys / "text.fmu"
    text.write_text("not an archive")
    assert "expected an FMU (a zip archive), found a file that is not a zip archive" in _refusal(text, scenario)
    bare = edited(toy_fmu(toys), toys / "bare.fmu", drop=("modelDescription.xml",))
    assert "expected modelDescription.xml at the top of the archive, found none" in _refusal(bare, scenario)
    old = edited(toy_fmu(toys), toys / "fmi1.fmu", lambda x: x.replace('fmiVersion="2.0"', 'fmiVersion="1.0"'))
    assert "expected FMI 2.0 or 3.0, found FMI 1.0" in _refusal(old, scenario)
    nobin = edited(toy_fmu(toys), toys / "nobin.fmu", drop=("binaries/",))
    assert "expected a binary for this platform (binaries/linux64/toy.so), found none" in _refusal(nobin, scenario)


def test_wrong_interfaces_are_refused_naming_the_variable(toys, scenario, tmp_path):
    blind = edited(toy_fmu(toys), toys / "blind.fmu", lambda x: renamed_xml(x, "other_", OUTPUTS))
    assert "wheel-load outputs under crosswind's names" in _refusal(blind, scenario)
    grams = edited(toy_fmu(toys), toys / "grams.fmu", lambda x: x.replace(
        'name="wheel_load_2_n" valueReference="3" causality="output" variability="continuous" initial="calculated">'
        '<Real unit="N"', 'name="wheel_load_2_n" valueReference="3" causality="output" variability="continuous" '
        'initial="calculated"><Real unit="kg"'))
    assert "variable 'wheel_load_2_n' (outputs.bogies[0].windward[0]) in N or kN, found unit 'kg'" in \
        _refusal(grams, scenario)
    binding_file = tmp_path / "binding.yaml"
    binding_file.write_text(own.read_text().replace("wind_speed: wind_speed_ms", "wind_speed: wind_ms"))
    with pytest.raises(FmuRefused, match=r"binding.yaml: inputs.wind_speed: expected a variable of toy-none.fmu, "
                                         r"found 'wind_ms', which it does not have"):
        load_fmu_vehicle(toy_fmu(toys), load_binding(binding_file), scenario.vehicle, str(binding_file))


def _toy_peak(wind, gust_peak_ms: float, h_s: float = 0.01, substeps: int = 1, signal=lambda u: u) -> float:
    """The toy's own arithmetic (toy_fmu.c) on the gust grid: s += (A·x² - s)(1 - exp(-dt/τ)), x = signal(u) at
    each step's midpoint (the wind, or what the FMU is fed from it; ``signal`` takes arrays)."""
    history = wind.history(gust_peak_ms, OP.speed_ms, 20.0)
    t = sample_times_s(history, h_s)
    u = history.wind_ms(t, np.zeros(1))
    dt = h_s / substeps
    mids = (t[:-1, None] + (np.arange(substeps) + 0.5) * dt).ravel()
    x = signal(np.interp(mids, t, u)).reshape(len(t) - 1, substeps)
    s = 0.00144 * float(signal(np.array([history.equilibrium_wind_ms]))[0]) ** 2
    peak, gain = s, 1.0 - math.exp(-dt / 0.1)
    for row in x:
        for mid in row:
            s += (0.00144 * mid * mid - s) * gain
        peak = max(peak, s)
    return peak


def test_a_third_party_fmu_with_an_unrelated_interface_is_refused(toys, scenario, tmp_path):
    """The Modelica Reference FMU BouncingBall (FMI 3.0 ME and CS, built from its sources) reads as an FMU, but
    has no wheel loads; bound anyway, its height in m is no wheel load."""
    ball = bouncing_ball(toys)
    info = read_fmu(ball)
    assert info.fmi_version == "3.0" and set(info.kinds) == {"model-exchange", "co-simulation"}
    assert "wheel-load outputs under crosswind's names" in _refusal(ball, scenario)
    text = own.read_text()
    for k in range(1, 9):
        text = text.replace(f"wheel_load_{k}_n", "h")
    (tmp_path / "ball.yaml").write_text(text)
    with pytest.raises(FmuRefused, match=r"BouncingBall.fmu: expected variable 'h' \(outputs.bogies\[0\]"
                                         r".windward\[0\]\) in N or kN, found unit 'm'"):
        _vehicle(ball, scenario, load_binding(tmp_path / "ball.yaml"))


def test_a_toy_co_simulation_fmu_is_driven_as_its_own_arithmetic_says(toys, scenario):
    """FMI 2.0 Co-Simulation: unfiltered, the assessed peak is the toy's own lagged A·û² on crosswind's gust grid
    (the settling, the alignment of the gust and the midpoint inputs all enter); filtered, the CWC search runs."""
    vehicle = _vehicle(toy_fmu(toys), scenario)
    raw = simulate_gust(vehicle, dataclasses.replace(scenario.env, filter_hz=None), scenario.wind, OP, 25.0)
    assert raw.status == "ok" and raw.max_dq_q0 == pytest.approx(_toy_peak(scenario.wind, 25.0), abs=1e-9)
    job = CwcJob(vehicle, scenario.env, scenario.wind)
    found = solve_point(PointTask(job, GridPoint(0.0, 90.0, 300.0, "C*"), 30.0, 24.0))
    assert found.status == CwcStatus.OK and found.simulations <= 6 and 25.5 < found.cwc_ms < 26.5, found


@pytest.mark.parametrize("fault, words", [("nan", "returned non-finite wheel loads at t = "),
                                          ("error", "fmi2DoStep failed with status 3")])
def test_a_failing_fmu_fails_the_simulation_with_its_reason(toys, scenario, fault, words):
    r = simulate_gust(_vehicle(toy_fmu(toys, fault), scenario), scenario.env, scenario.wind, OP, 25.0)
    assert r.status == "failed" and math.isnan(r.max_dq_q0) and words in r.reason, r.reason


@pytest.mark.parametrize("fault, words", [("segv", "died during the simulation (signal 11, SIGSEGV)"),
                                          ("hang", "no result within the time limit of 1.5 s per simulation")])
def test_a_crashing_or_hanging_fmu_costs_one_simulation_not_the_process(toys, scenario, fault, words):
    vehicle = _vehicle(toy_fmu(toys, fault), scenario, runner=FmuSandbox(time_limit_s=1.5))
    r = vehicle.runner(vehicle, scenario.env, scenario.wind, OP, 25.0, 0.01, 1)
    assert r.status == "failed" and words in r.reason, r.reason
    if fault == "segv":  # the next simulation gets a new process
        good = dataclasses.replace(vehicle, info=_vehicle(toy_fmu(toys), scenario).info)
        assert vehicle.runner(good, scenario.env, scenario.wind, OP, 25.0, 0.01, 1).status == "ok"


def test_points_an_fmu_cannot_be_set_to_are_refused(toys, scenario, tmp_path):
    binding_file = tmp_path / "fixed.yaml"
    text = own.read_text().split("parameters:")[0] + "fixed:\n  speed_kmh: 300\n  anc_ms2: 0\n"
    binding_file.write_text(text)
    vehicle = _vehicle(toy_fmu(toys), scenario, load_binding(binding_file))
    job = CwcJob(vehicle, scenario.env, scenario.wind)
    refused = solve_point(PointTask(job, GridPoint(0.5, 90.0, 250.0, "C*"), 30.0, 24.0))
    assert refused.status == CwcStatus.REFUSED and refused.simulations == 0
    assert refused.reason == "toy-none.fmu cannot be set to speed_kmh 250 km/h: it has no train_speed parameter " \
                             "(built for 300 km/h)"
    with pytest.raises(Unrepresentable, match="anc_ms2 0.5"):
        simulate_gust(vehicle, scenario.env, scenario.wind, OperatingPoint.from_kmh(300, 90, 0.5), 25.0)


def test_a_binding_that_renames_every_variable_drives_the_same_fmu(own_fmu, scenario, tmp_path):
    names = ("wind_speed_ms", "wind_angle_rad", *OUTPUTS, "op.speed_ms", "op.anc_ms2", "op.cant_m")
    renamed = edited(own_fmu, tmp_path / "renamed.fmu", lambda x: renamed_xml(x, "veh_", names))
    text = own.read_text()
    for n in names:
        text = text.replace(f" {n}", f" veh_{n.replace('.', '_')}").replace(f"[{n}", f"[veh_{n}")
    (tmp_path / "renamed.yaml").write_text(text.replace("name: crosswind", "name: renamed"))
    binding = load_binding(tmp_path / "renamed.yaml")
    assert not set(names) & {v for v, _ in binding.roles().values()}
    length = {"car_body_length_m": 20.48}
    vehicle = _vehicle(renamed, scenario, dataclasses.replace(binding, **length))
    op = OperatingPoint.from_kmh(250, 90, 0.5, scenario.env.default_cant_m)
    a = simulate_gust(vehicle, scenario.env, scenario.wind, op, 28.0)
    b = simulate_gust(_vehicle(own_fmu, scenario), scenario.env, scenario.wind, op, 28.0)
    assert a.status == "ok" and a.max_dq_q0 == b.max_dq_q0


def test_load_inputs_are_the_native_models_loads(scenario, sim, tmp_path):
    """crosswind's loads for an FMU with load inputs: the native model's own aerodynamic loads (same spline,
    same signs) at the top of rail, moved up to the binding's reference height."""
    table = scenario.vehicle.final_coefficients()
    op = OperatingPoint.from_kmh(250, 60)
    wind = np.array([0.0, 15.0, 30.0])
    native = np.hstack([np.asarray(sim.model.calls["aero"](w, sim.parameters(op))[0]) for w in wind])
    ours = aero_loads(LoadInputs("a", "b", "c", "d", "e", table), scenario.env, op, wind)
    assert np.allclose(ours, native, rtol=1e-12, atol=1e-6)
    raised = aero_loads(LoadInputs("a", "b", "c", "d", "e", table, height_m=2.0), scenario.env, op, wind)
    assert np.allclose(raised[2], ours[2] + 2.0 * ours[0]) and np.array_equal(raised[[0, 1, 3, 4]], ours[[0, 1, 3, 4]])


def test_a_load_input_fmu_is_fed_crosswinds_loads_in_its_units(toys, scenario, tmp_path):
    fmu = toy_fmu(toys, xml=toy_loads_xml(), name="toy-loads.fmu")
    text = (DATA / "bindings" / "loads-example.yaml").read_text()
    for name, _, _ in LOAD_INPUTS:
        text = text.replace(f"carbody_{'moment' if name[-3] == 'M' else 'force'}_{name[-1].lower()}", name)
    text = text.replace("per: bogie", "per: wheelset").replace("../coefficients/", str(DATA / "coefficients") + "/")
    text = text.split("  bogies:")[0] + "  bogies:\n" + "".join(
        f"    - windward: [{OUTPUTS[j + 1]}, {OUTPUTS[j + 3]}]\n      leeward: [{OUTPUTS[j]}, {OUTPUTS[j + 2]}]\n"
        for j in (0, 4)) + "fixed: {speed_kmh: 300, anc_ms2: 0}\ncar_body_length_m: 20\n"
    (tmp_path / "loads.yaml").write_text(text)
    binding = load_binding(tmp_path / "loads.yaml")
    vehicle = _vehicle(fmu, scenario, binding)
    env = dataclasses.replace(scenario.env, filter_hz=None)
    r = simulate_gust(vehicle, env, scenario.wind, OP, 25.0)
    moment_knm = lambda u: aero_loads(binding.inputs, env, OP, u)[2] / 1000.0  # noqa: E731
    assert r.status == "ok", r.reason
    # crosswind tabulates the loads over the wind speed (relative error below 1e-6)
    assert r.max_dq_q0 == pytest.approx(_toy_peak(scenario.wind, 25.0, signal=moment_knm), rel=1e-5)


@pytest.mark.parametrize("kind", ["model-exchange", "co-simulation"])
def test_the_driver_runs_a_third_party_fmi3_fmu_through_its_events(toys, kind):
    """BouncingBall from 1 m (g = 9.81, e = 0.7): free fall until it bounces at 0.4515 s; after the bounce
    (a state event in Model Exchange) it rises again (FMI 3.0 ME and CS paths of the driver)."""
    info = read_fmu(bouncing_ball(toys))
    run = FmuInstance(info, kind, [], ["h", "v"], 1e-8, 10)
    run.start({}, lambda t: np.zeros(0))
    try:
        run.advance(0.3)
        h, v = run.outputs()
        # its Co-Simulation integrates with forward Euler at 1 ms: 1.5e-3 m off at 0.3 s
        assert h == pytest.approx(1.0 - 9.81 * 0.3 ** 2 / 2, abs=3e-3) and v == pytest.approx(-9.81 * 0.3, abs=1e-3)
        run.advance(0.6)
        h, v = run.outputs()
        assert 0.0 < h < 0.6 and v > 0.0, (h, v)
    finally:
        run.close()


def _instance(path, substeps: int) -> FmuInstance:
    """The toy (FMI 2.0, a wind input) or BouncingBall (FMI 3.0, no inputs) as a Co-Simulation instance."""
    toy = path.name.startswith("toy")
    run = FmuInstance(read_fmu(path), "co-simulation", ["wind_speed_ms"] if toy else [],
                      list(OUTPUTS) if toy else ["h", "v"], 1e-6, substeps)
    run.start({}, lambda t: np.array([20.0 + 5.0 * math.sin(3.0 * t)]) if toy else np.zeros(0))
    return run


@pytest.mark.parametrize("fmu, substeps", [("toy", 1), ("toy", 3), ("ball", 10)])
def test_march_takes_the_steps_advance_takes(toys, fmu, substeps):
    """The whole input history at once (straight to the FMU's C functions) or one advance at a time (a Python
    call per step): the same communication steps, midpoint inputs and outputs, to the bit (FMI 2.0 and 3.0)."""
    path = toy_fmu(toys) if fmu == "toy" else bouncing_ball(toys)
    ends = 0.01 * np.arange(1, 201)
    one = _instance(path, substeps)
    try:
        stepwise = []
        for t in ends:
            one.advance(float(t))
            stepwise.append(one.outputs())
    finally:
        one.close()
    other = _instance(path, substeps)
    try:
        marched = other.march(ends, lambda t: (20.0 + 5.0 * np.sin(3.0 * t))[:, None] if fmu == "toy" else
                              np.zeros((len(t), 0)))
    finally:
        other.close()
    assert marched.shape == (200, len(stepwise[0])) and np.array_equal(marched, np.array(stepwise))
    if fmu == "ball":  # it bounced (at 0.45 s) within the 2 s
        assert np.any(np.diff(np.sign(marched[:, 1])) > 0)


def test_the_library_is_kept_for_the_next_instance_unless_one_failed(toys):
    """Loaded once per process: the next instance instantiates on the same library; an instance open at the same
    time gets its own; after an error status the library is unloaded and the next one loads it anew."""
    good, bad = toy_fmu(toys), toy_fmu(toys, "error")
    first = _instance(good, 1)
    second = _instance(good, 1)
    assert second.fmu is not first.fmu
    kept = first.fmu
    first.close()
    second.close()
    again = _instance(good, 1)
    assert again.fmu in (kept, second.fmu)
    again.close()
    failing = _instance(bad, 1)
    loaded = failing.fmu
    with pytest.raises(Exception, match="fmi2DoStep failed with status 3"):
        failing.march(0.01 * np.arange(1, 601), lambda t: np.full((len(t), 1), 20.0))
    assert failing.faulted
    failing.close()
    fresh = _instance(bad, 1)
    assert fresh.fmu is not loaded
    fresh.close()


def test_the_feed_gives_the_same_inputs_one_time_or_many(scenario):
    """A Co-Simulation run asks for the gust's inputs at once, a settling step for one: the same numbers."""
    speeds = np.linspace(0.0, 42.0, 4001)
    table = aero_loads(LoadInputs("a", "b", "c", "d", "e", scenario.vehicle.final_coefficients()), scenario.env,
                       OP, speeds)
    wind = lambda t: 20.0 + 7.0 * np.sin(np.asarray(t))  # noqa: E731
    t = np.linspace(0.0, 3.0, 301)
    for feed in (InputFeed(wind, np.array([1.0, 0.5]), angle_rad=1.2),
                 InputFeed(wind, np.ones(5), speeds_ms=speeds, table=table)):
        assert np.array_equal(feed.history(t), np.array([feed(float(x)) for x in t]))
