"""One gust through an FMU: its own settling under the mean wind, then the gust, assessed as crosswind's own.

ΔQ/Q0, the low-pass filter and the governing maximum are ``symbolic.assessment``'s; the wind history and its
sample grid are the wind model's and ``symbolic.simulate``'s, so an FMU of crosswind's own vehicle lands on
the native result.  Failures inside the FMU (an error status, NaN, no steady state) are a FAILED result with
the reason; crashes and hangs are the sandbox's to catch.
"""

from __future__ import annotations

import math

import numpy as np

from ..assessment import governing, lowpass
from ..parameters import Environment, OperatingPoint
from ..simulate import GustResult, Unrepresentable, check_operating_point, sample_times_s
from ..status import SimulationStatus
from ..wind import WindModel, evaluation_offsets_m
from .binding import WHEELS_PER_OUTPUT
from .driver import FmuInstance
from .loads import load_inputs
from .vehicle import FmuVehicle

#: the radius set on straight track (a_nc = 0) through a curve-radius parameter [m]
STRAIGHT_RADIUS_M = 1e9
_STATIC: dict[tuple, float] = {}  # per process: the static wheel load of each FMU (and binding)


class NotSteady(RuntimeError):
    """The FMU's wheel loads did not settle within the time limit."""


def representable(vehicle: FmuVehicle, op: OperatingPoint) -> None:
    """Unrepresentable, in one line, for a point the FMU cannot be set to (no parameter, another fixed point)."""
    b, fixed = vehicle.binding, vehicle.binding.fixed
    for role, key, value, unit in (("train_speed", "speed_kmh", op.speed_kmh, "km/h"),
                                   ("anc", "anc_ms2", op.anc_ms2, "m/s²")):
        if role in b.parameters or (role == "anc" and "curve_radius" in b.parameters):
            continue
        if key not in fixed or abs(fixed[key] - value) > 1e-6:
            built = f"built for {fixed[key]:g} {unit}" if key in fixed else "its binding states no fixed value"
            raise Unrepresentable(f"{vehicle.info.path.name} cannot be set to {key} {value:g} {unit}: it has no "
                             f"{role} parameter ({built})")


def parameters_si(vehicle: FmuVehicle, op: OperatingPoint, gravity_ms2: float) -> dict[str, float]:
    """The operating point as the FMU's parameters, in its units (straight track: level, no radius)."""
    b, f = vehicle.binding.parameters, vehicle.factors
    b0 = vehicle.contact_half_distance_m
    values = {"train_speed": op.speed_ms, "anc": op.anc_ms2, "cant": op.cant_m if op.anc_ms2 else 0.0,
              "curve_radius": STRAIGHT_RADIUS_M if op.anc_ms2 == 0 else
              op.speed_ms ** 2 / (op.anc_ms2 + gravity_ms2 * op.cant_m / (2.0 * b0))}
    return {name: values[role] / f[name] for role, name in b.items()}


def _outputs(vehicle: FmuVehicle) -> tuple[list[str], list[np.ndarray]]:
    """Every wheel-load output once, and each bogie's windward rows among them."""
    names: list[str] = []
    rows = []
    for bogie in vehicle.binding.bogies:
        for n in (*bogie.windward, *bogie.leeward):
            if n not in names:
                names.append(n)
        rows.append(np.array([names.index(n) for n in bogie.windward]))
    return names, rows


def _inputs(vehicle: FmuVehicle) -> list[str]:
    return list(vehicle.binding.inputs.roles().values())


class Run:
    """One instance of the FMU, its outputs in N, and the settling."""

    def __init__(self, vehicle: FmuVehicle, env: Environment):
        self.vehicle, self.env = vehicle, env
        self.names, self.windward = _outputs(vehicle)
        self.scale = np.array([vehicle.factors[n] for n in self.names])
        s = vehicle.settle
        self.fmu = FmuInstance(vehicle.info, vehicle.kind, _inputs(vehicle), self.names, s.relative_tolerance,
                               s.cs_substeps)

    def start(self, parameters: dict[str, float], inputs) -> None:
        """Initialised at t = 0; Model Exchange placed at its rest by Newton first (``SettleSettings.newton``)."""
        self.fmu.start(parameters, inputs, self.vehicle.settle.newton if self.vehicle.kind == "model-exchange"
                       else None)

    def backend(self) -> str:
        """``fmu <kind>``, and for Model Exchange how the settling started (Newton's rest or simulation)."""
        start = self.fmu.steady_start
        return f"fmu {self.vehicle.kind}" + ("" if start is None else f", {start.describe()}")

    def loads_n(self) -> np.ndarray:
        return self.fmu.outputs() * self.scale

    def windward_sums(self, q: np.ndarray) -> np.ndarray:
        return np.array([q[r].sum() for r in self.windward])

    def settle(self, h_s: float, reference_n: float, history=None) -> float:
        """Advance until every bogie's windward load holds within the tolerance over the window; the time.

        The first steps up to the earliest time the test can pass (a full window, the ramp done) are one
        ``march`` (with ``history``, the inputs at many times: no Python call per Co-Simulation step), since
        no test before then can stop it; from there the test runs after every step, so the settling stops at
        the same step as a step-by-step loop would."""
        s = self.vehicle.settle
        window = max(int(round(s.window_s / h_s)), 2)
        t0 = self.fmu.time_s
        first = max(window - 1, int(math.ceil((s.ramp_s - t0) / h_s - 1e-9)))
        times, t = [], t0
        while len(times) < first and t < s.time_limit_s:  # the times a step-by-step `t += h` loop reaches
            t += h_s
            times.append(t)
        start_n = self.windward_sums(self.loads_n())
        rows = self.fmu.march(np.array(times), history) * self.scale if times else np.zeros((0, len(self.names)))
        bad = np.flatnonzero(~np.all(np.isfinite(rows), axis=1))
        if bad.size:
            raise FloatingPointError(f"the FMU returned non-finite wheel loads at t = {times[bad[0]]:.2f} s while "
                                     "settling")
        windward_n = [start_n] + [self.windward_sums(r) for r in rows]
        while True:
            recent = np.array(windward_n[-window:])
            if t >= s.ramp_s and len(recent) == window and \
                    np.max(np.ptp(recent, axis=0)) <= s.tolerance * reference_n:
                return t
            if t >= s.time_limit_s:
                break
            t += h_s
            self.fmu.advance(t)
            q = self.loads_n()
            if not np.all(np.isfinite(q)):
                raise FloatingPointError(f"the FMU returned non-finite wheel loads at t = {t:.2f} s while settling")
            windward_n.append(self.windward_sums(q))
        start = "" if self.fmu.steady_start is None else f"; {self.fmu.steady_start.describe()}"
        raise NotSteady(f"the wheel loads were not steady within {s.time_limit_s:g} s of settling "
                        f"(tolerance {s.tolerance:g} of the static windward load over {s.window_s:g} s{start})")

    def close(self) -> None:
        self.fmu.close()


def static_wheel_load_n(vehicle: FmuVehicle, env: Environment, h_s: float) -> float:
    """Q0: the binding's, else the FMU at rest without wind on straight track (once per process)."""
    b = vehicle.binding
    if b.static_wheel_load_n is not None:
        return b.static_wheel_load_n
    key = (vehicle.info.sha256, b, vehicle.kind)
    if key not in _STATIC:
        run = Run(vehicle, env)
        try:
            op = OperatingPoint(float(vehicle.binding.fixed.get("speed_kmh", 300.0)) / 3.6, 90.0)
            still = load_inputs(vehicle, env, op, lambda t: np.zeros_like(np.atleast_1d(t)), 1.0)
            params = {n: v for n, v in parameters_si(vehicle, op, env.gravity_ms2).items()
                      if n != b.parameters.get("train_speed")}
            run.start(params, still)
            q = run.loads_n()
            guess = float(q.sum()) / (len(q) * WHEELS_PER_OUTPUT[b.per])
            run.settle(h_s, guess, still.history)
            q = run.loads_n()
            _STATIC[key] = float(q.sum()) / (len(q) * WHEELS_PER_OUTPUT[b.per])
        finally:
            run.close()
    return _STATIC[key]


def failed(gust_peak_ms: float, mean_ms: float, why: str, backend: str) -> GustResult:
    empty = np.zeros((2, 0))
    return GustResult(math.nan, 0, math.nan, gust_peak_ms, mean_ms, SimulationStatus.FAILED, backend, np.zeros(0),
                      np.zeros(0), empty, empty, np.zeros((8, 0)), reason=why)


def simulate_gust(vehicle: FmuVehicle, env: Environment, wind: WindModel, op: OperatingPoint,
                  gust_peak_ms: float, h_s: float = 0.01, wind_points: int = 1) -> GustResult:
    """Settle under the mean wind, then the gust (the native grid, shifted to after the settling)."""
    check_operating_point(op)
    representable(vehicle, op)
    length = vehicle.car_body_length_m
    history = wind.history(gust_peak_ms, op.speed_ms, length)
    mean, backend = history.equilibrium_wind_ms, f"fmu {vehicle.kind}"
    t = sample_times_s(history, h_s)
    gust = history.wind_ms(t, evaluation_offsets_m(length, wind_points))
    try:
        q0 = static_wheel_load_n(vehicle, env, h_s)
        return _run(vehicle, env, op, t, gust, mean, q0, h_s, gust_peak_ms, backend)
    except Exception as exc:  # noqa: BLE001 - whatever the FMU did, this simulation failed; say what
        return failed(gust_peak_ms, mean, f"{type(exc).__name__}: {exc}".replace("\n", " ")[:300], backend)


def _run(vehicle, env, op, t, gust, mean, q0, h_s, gust_peak_ms, backend) -> GustResult:
    ramp = vehicle.settle.ramp_s
    state = {"t_gust": math.inf}

    def wind_ms(tau):  # the ramp and hold, then the gust from the settled time on
        if isinstance(tau, float):  # one time (every settling step): the same arithmetic on Python floats
            into = tau - state["t_gust"] + t[0]
            if into >= t[0]:
                return float(np.interp(into, t, gust, left=mean))
            return mean * min(max(tau / ramp, 0.0), 1.0) if ramp > 0 else mean
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        held = mean * np.clip(tau / ramp, 0.0, 1.0) if ramp > 0 else np.full(tau.shape, mean)
        into = tau - state["t_gust"] + t[0]
        return np.where(into >= t[0], np.interp(into, t, gust, left=mean), held)

    run = Run(vehicle, env)
    try:
        feed = load_inputs(vehicle, env, op, wind_ms, float(max(np.max(gust), mean)))
        run.start(parameters_si(vehicle, op, env.gravity_ms2), feed)
        state["t_gust"] = run.settle(h_s, q0, feed.history)
        n_wheels = np.array([len(r) * WHEELS_PER_OUTPUT[vehicle.binding.per] for r in run.windward])
        first = run.loads_n()
        # the gust's whole input history at once (Co-Simulation: no Python call per step)
        rest = run.fmu.march(state["t_gust"] + (t[1:] - t[0]), feed.history) * run.scale
    finally:
        run.close()
    q = np.vstack([first, rest]).T
    raw = 1.0 - np.vstack([q[r].sum(axis=0) for r in run.windward]) / (n_wheels[:, None] * q0)
    if not np.all(np.isfinite(raw)):
        at = t[np.flatnonzero(~np.all(np.isfinite(raw), axis=0))[0]]
        return failed(gust_peak_ms, mean, f"the FMU returned non-finite wheel loads at t = {at:.2f} s of the "
                                          "gust", backend)
    filtered = lowpass(raw, 1.0 / h_s, env.filter_hz, env.filter_order)
    peak, bogie, t_max = governing(filtered, t)
    return GustResult(peak, bogie, t_max, gust_peak_ms, mean, SimulationStatus.OK, run.backend(), t, gust, filtered,
                      raw, _crosswind_rows(vehicle, run.names, q))


def _crosswind_rows(vehicle: FmuVehicle, names: list[str], q: np.ndarray) -> np.ndarray:
    """The eight wheel loads in crosswind's order (1a, 1b, ... 4b) where the binding gives them per wheel."""
    out = np.full((8, q.shape[1]), np.nan)
    if vehicle.binding.per == "wheelset" and all(len(b.windward) == 2 == len(b.leeward)
                                                 for b in vehicle.binding.bogies):
        k = 0
        for bogie in vehicle.binding.bogies:
            for lee, wind in zip(bogie.leeward, bogie.windward):
                out[k], out[k + 1] = q[names.index(lee)], q[names.index(wind)]
                k += 2
    return out
