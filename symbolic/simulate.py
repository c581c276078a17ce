"""One operating point, one gust: equilibrium start, compiled integration, assessment."""

from __future__ import annotations

import hashlib
import math
import pickle
import threading
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field

import numpy as np

from .assessment import governing, lowpass, unloading
from .conventions import COEFFICIENTS
from .ensemble import N_WHEELS, BatchAssessment, BatchMarch, assess, lane_march
from .equilibrium import Equilibrium, solve_equilibrium, warm_equilibrium
from .layout import N_STATES
from .model import VehicleModel, get_model, structure_for
from .parameters import MIN_SPEED_KMH, MIN_SPEED_MS, Environment, OperatingPoint, Vehicle
from .quantities import Invalid
from .status import NO_EQUILIBRIUM_DQ_Q0, SimulationStatus
from .structure import Integration
from .wind import WindHistory, WindModel, default_wind_model, evaluation_offsets_m


class OutOfRange(ValueError):
    """An operating point outside what the model or its data cover."""


class Unrepresentable(OutOfRange):
    """A point a vehicle model cannot be set to (an FMU without the speed or curve parameter): refused."""


class BeyondTable(OutOfRange):
    """The relative wind's yaw angle passes the end of the coefficient table (the point is not assessed)."""


@dataclass(frozen=True)
class SimulationSettings:
    integration: Integration = Integration()
    wind_points: int = 1  # points along the car the wind is averaged over
    backend: str = "compiled"  # compiled | vm
    #: True: the path as it was before issue 18 (legacy generated code, DM calls, cold equilibria) -
    #: kept callable only for benchmark B1's "before" variant
    legacy: bool = False


@dataclass(frozen=True, eq=False)
class GustResult:
    """The assessed response of one simulation. Arrays are per output sample."""

    max_dq_q0: float
    bogie: int
    t_max_s: float
    gust_peak_ms: float
    mean_wind_ms: float
    status: SimulationStatus
    backend: str
    t_s: np.ndarray = field(repr=False)
    wind_ms: np.ndarray = field(repr=False)
    dq_q0: np.ndarray = field(repr=False)  # filtered, rows: front, rear bogie
    dq_q0_raw: np.ndarray = field(repr=False)
    wheel_loads_n: np.ndarray = field(repr=False)
    states: np.ndarray | None = field(default=None, repr=False)
    reason: str = ""  # why a simulation has no result (status FAILED), in words

    def summary(self) -> dict:
        keep = ("max_dq_q0", "bogie", "t_max_s", "gust_peak_ms", "mean_wind_ms", "status", "backend", "reason")
        return {k: (str(v) if k == "status" else v) for k, v in asdict(self).items() if k in keep}


def sample_times_s(history: WindHistory, h_s: float, duration_s: float | None = None) -> np.ndarray:
    """Samples every ``h_s`` from just before t = 0 with one exactly on the history's alignment time
    (``Simulator.time_grid_s``; an FMU's run uses the same grid)."""
    duration = duration_s or history.duration_s
    t_align = history.align_time_s or 0.0
    t0 = t_align - math.ceil(t_align / h_s - 1e-9) * h_s
    return t0 + np.arange(int(math.ceil((duration - t0) / h_s)) + 1) * h_s


def check_operating_point(op: OperatingPoint) -> None:
    for name, value in (("speed", op.speed_ms), ("wind angle", op.wind_angle_deg), ("a_nc", op.anc_ms2)):
        if not math.isfinite(value):
            raise OutOfRange(f"{name} must be a finite number, got {value}")
    if op.speed_ms < MIN_SPEED_MS:
        raise OutOfRange(f"speed {op.speed_kmh:.1f} km/h is below the model's range "
                         f"(>= {MIN_SPEED_KMH:.0f} km/h: the creep model needs running speed)")
    if not 0.0 <= op.wind_angle_deg <= 180.0:
        raise OutOfRange(f"wind angle {op.wind_angle_deg:g} deg is outside 0-180 deg")


class Simulator:
    """Simulates one vehicle at given operating points (the model is built once)."""

    def __init__(self, vehicle: Vehicle, env: Environment, wind: WindModel | None = None,
                 settings: SimulationSettings = SimulationSettings(), model: VehicleModel | None = None):
        for name, expected, found in env.problems(settings.integration.macro_dt_s):
            raise Invalid(name, expected, found)  # else a cutoff the samples cannot carry gives garbage numbers
        self.vehicle, self.env = vehicle, env
        self.wind = wind or default_wind_model()
        self.settings = settings
        self.model = model or get_model(structure_for(vehicle, settings.integration, settings.legacy),
                                        settings.backend)
        self.q0_n = vehicle.static_wheel_load_n
        self.offsets_m = evaluation_offsets_m(vehicle.car_body.length_m, settings.wind_points)
        self._parameters: dict[OperatingPoint, np.ndarray] = {}
        self._warm = threading.local()  # per thread: the last equilibrium of each point inside warm_starts()

    # ------------------------------------------------------------------
    def parameters(self, op: OperatingPoint) -> np.ndarray:
        p = self._parameters.get(op)
        if p is None:  # packing walks the dataclasses: do it once per point
            p = self._parameters[op] = self.model.parameter_vector(self.vehicle, self.env, op)
            p.flags.writeable = False
        return p

    def coefficient_curves(self, beta_deg: np.ndarray) -> dict[str, np.ndarray]:
        """The model's own (scaled, smoothed) coefficient curves at ``beta_deg``."""
        p = self.parameters(OperatingPoint(MIN_SPEED_MS, 90.0))
        values = np.asarray(self.model.functions["coefficients"](np.asarray(beta_deg, dtype=float)[None, :], p))
        return {c: values[i] for i, c in enumerate(COEFFICIENTS)}

    def _check_table(self, gust_peak_ms: float, mean_wind_ms: float, p) -> None:
        aero = self.model.calls["aero"]
        beta_max = max(float(np.asarray(aero(w, p)[1]).ravel()[0]) for w in (gust_peak_ms, mean_wind_ms))
        table = self.vehicle.model_coefficients()
        top = table.beta_deg[-1]
        if beta_max > top + 1e-9:
            raise BeyondTable(f"yaw angle {beta_max:.1f} deg exceeds the coefficient table "
                             f"'{table.name}' (up to {top:g} deg)")

    def equilibrium(self, op: OperatingPoint, wind_ms: float) -> Equilibrium:
        check_operating_point(op)
        return solve_equilibrium(self.model, self.parameters(op), wind_ms, self.q0_n)

    def steady_unloading(self, op: OperatingPoint, wind_ms: float) -> tuple[np.ndarray, Equilibrium]:
        """ΔQ/Q0 per bogie (front, rear) and vehicle average, at the equilibrium under a steady wind."""
        eq = self.equilibrium(op, wind_ms)
        per_bogie = unloading(eq.wheel_loads_n[:, None], self.q0_n).ravel()
        return np.array([per_bogie[0], per_bogie[1], per_bogie.mean()]), eq

    def history(self, op: OperatingPoint, gust_peak_ms: float, seed: int | None = None) -> WindHistory:
        return self.wind.history(gust_peak_ms, op.speed_ms, self.vehicle.car_body.length_m, seed)

    def simulate(self, op: OperatingPoint, gust_peak_ms: float, keep_states: bool = False,
                 duration_s: float | None = None, seed: int | None = None) -> GustResult:
        """Equilibrium under the starting wind, then the gust; ``duration_s`` overrides the wind's run length."""
        check_operating_point(op)
        if not (math.isfinite(gust_peak_ms) and gust_peak_ms >= 0):
            raise OutOfRange(f"gust peak must be a finite non-negative speed, got {gust_peak_ms}")
        p = self.parameters(op)
        history = self.history(op, gust_peak_ms, seed)
        mean = history.equilibrium_wind_ms
        self._check_table(gust_peak_ms, mean, p)
        eq = self._start_equilibrium(op, p, mean)
        backend = self.model.backend
        if eq.status != SimulationStatus.OK:
            empty = np.zeros((2, 0))
            value = NO_EQUILIBRIUM_DQ_Q0 if eq.status == SimulationStatus.NO_EQUILIBRIUM else math.nan
            why = "" if eq.status == SimulationStatus.NO_EQUILIBRIUM else (
                f"no static equilibrium found under the starting wind {mean:.2f} m/s ({eq.method}, "
                f"{eq.iterations} iterations): check the vehicle's stiffnesses and geometry")
            return GustResult(value, 0, math.nan, gust_peak_ms, mean, eq.status, backend, np.zeros(0), np.zeros(0),
                              empty, empty, np.zeros((8, 0)), reason=why)
        h = self.model.structure.macro_dt_s
        t = self.time_grid_s(history, duration_s)
        wind = history.wind_ms(t, self.offsets_m)
        wheel, states = self.integrate(p, eq.state, wind, eq.wheel_loads_n, keep_states)
        t, wind = t[: wheel.shape[1]], wind[: wheel.shape[1]]
        raw = unloading(wheel, self.q0_n)
        if not np.all(np.isfinite(raw)):
            bad = np.flatnonzero(~np.all(np.isfinite(raw), axis=0))
            at = t[bad[0]] if bad.size else t[-1]
            why = (f"the integration blew up at t = {at:.2f} s (non-finite wheel loads): the vehicle is unstable or "
                   f"too stiff for the {h * 1000:g} ms step; check its masses, stiffnesses and dampings")
            return GustResult(math.nan, 0, math.nan, gust_peak_ms, mean, SimulationStatus.FAILED, backend, t, wind,
                              raw, raw, wheel, reason=why)
        filtered = lowpass(raw, 1.0 / h, self.env.filter_hz, self.env.filter_order)
        peak, bogie, t_max = governing(filtered, t)
        return GustResult(peak, bogie, t_max, gust_peak_ms, mean, SimulationStatus.OK, backend, t, wind, filtered,
                          raw, wheel, states)

    @contextmanager
    def warm_starts(self) -> Iterator[Simulator]:
        """Inside the block, each equilibrium starts from the last one of its operating point.

        A CWC search asks two to four neighbouring gusts of one point: Newton from the previous
        equilibrium takes one or two iterations instead of eight.  The memory lives only as long as
        the block, so a result depends on the block's own sequence of questions, never on what the
        process simulated before (a resumed or parallel table equals a serial one bit for bit).
        """
        previous = getattr(self._warm, "last", None)
        self._warm.last = {}
        try:
            yield self
        finally:
            self._warm.last = previous

    def _start_equilibrium(self, op: OperatingPoint, p: np.ndarray, mean_wind_ms: float) -> Equilibrium:
        """The equilibrium under the starting wind: warm (inside ``warm_starts``) when that converges."""
        memory = getattr(self._warm, "last", None)
        last = None if memory is None or self.settings.legacy else memory.get(op)
        eq = None if last is None else warm_equilibrium(self.model, p, mean_wind_ms, self.q0_n, last)
        if eq is None:
            eq = solve_equilibrium(self.model, p, mean_wind_ms, self.q0_n)
        if memory is not None and eq.status == SimulationStatus.OK:
            memory[op] = eq.q
        return eq

    def march_batch(self, op: OperatingPoint, wind_ms: np.ndarray, x0: np.ndarray) -> BatchMarch:
        """K histories through the batched compiled march (one call; the same scheme as ``integrate``).

        ``wind_ms`` (K, n + 1): each history's wind on the macro-step grid; ``x0`` (K, 46) start
        states, or one (46,) state for all (e.g. ``self.equilibrium(op, mean).state``).
        """
        check_operating_point(op)
        if self.model.structure.contact is not None:
            return self._march_one_by_one(self.parameters(op), x0, wind_ms)
        return lane_march(self.model)(self.parameters(op), x0, wind_ms)

    def _march_one_by_one(self, p: np.ndarray, x0: np.ndarray, wind_ms: np.ndarray) -> BatchMarch:
        """``march_batch`` for a profile pair: the lane writer has no form for the tables' interpolant calls,
        so the histories march one after another through the single compiled march (the same scheme)."""
        wind = np.atleast_2d(np.asarray(wind_ms, dtype=float))
        k, n1 = wind.shape
        starts = np.broadcast_to(np.asarray(x0, dtype=float), (k, N_STATES))
        wheel = np.full((k, N_WHEELS, n1), np.nan)
        x_end = np.full((k, N_STATES), np.nan)
        aero, rhs = self.model.calls["aero"], self.model.calls["rhs"]
        for i in range(k):
            q0 = np.asarray(rhs(starts[i], np.asarray(aero(wind[i, 0], p)[0]).ravel(), p)[1]).ravel()
            loads, states = self.integrate(p, starts[i], wind[i], q0, keep_states=True)
            wheel[i, :, :loads.shape[1]] = loads
            x_end[i] = states[:, -1] if loads.shape[1] == n1 else np.nan
        finite = np.all(np.isfinite(wheel), axis=(1, 2)) & np.all(np.isfinite(x_end), axis=1)
        return BatchMarch(wheel, x_end, finite)

    def assess_batch(self, op: OperatingPoint, wind_ms: np.ndarray, x0: np.ndarray) -> BatchAssessment:
        """``march_batch`` with the assessment (ΔQ/Q0, filter, maximum) of every history."""
        march = self.march_batch(op, wind_ms, x0)
        return assess(march, self.q0_n, 1.0 / self.model.structure.macro_dt_s, self.env.filter_hz,
                      self.env.filter_order)

    def time_grid_s(self, history: WindHistory, duration_s: float | None = None) -> np.ndarray:
        """Sample times of a run: a sample falls exactly on the history's alignment time (the gust peak).

        The gust is a cusp; a grid that straddles it would shave up to one
        step's worth off the peak forcing (~0.06 m/s at 10 ms and 300 km/h,
        as much as the CWC tolerance).  The grid therefore starts up to one
        step before t = 0, still at the starting wind.
        """
        return sample_times_s(history, self.model.structure.macro_dt_s, duration_s)

    def integrate(self, p: np.ndarray, x0: np.ndarray, wind_ms: np.ndarray, wheel_loads0_n: np.ndarray,
                  keep_states: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
        """Integrate from x0 through wind samples at the macro-step boundaries.

        Returns the wheel loads at every sample (8 × len(wind_ms)) and, when
        asked, the states; stops early (shorter arrays) if the state blows up.
        """
        n_chunk = self.model.structure.chunk_steps
        n_steps = len(wind_ms) - 1
        n_calls = int(math.ceil(n_steps / n_chunk))
        padded = np.concatenate([wind_ms, np.full(n_calls * n_chunk + 1 - len(wind_ms), wind_ms[-1])])
        chunk = self.model.calls["chunk"]
        x = np.asarray(x0, dtype=float)
        loads = [np.asarray(wheel_loads0_n, dtype=float)[:, None]]
        states = [x[:, None]]
        for c in range(n_calls):
            sl = slice(c * n_chunk, (c + 1) * n_chunk)
            x_end, q_hist, x_hist = chunk(x, padded[sl.start:sl.stop + 1][None, :], p)
            x = np.asarray(x_end).ravel()
            loads.append(np.asarray(q_hist))
            if keep_states:
                states.append(np.asarray(x_hist))
            if not np.all(np.isfinite(x)):
                break
        wheel = np.hstack(loads)[:, : n_steps + 1]
        return wheel, (np.hstack(states)[:, : n_steps + 1] if keep_states else None)


_SIMULATORS: OrderedDict[str, Simulator] = OrderedDict()
_MAX_CACHED = 64


def cached_simulator(vehicle: Vehicle, env: Environment, wind: WindModel,
                     settings: SimulationSettings = SimulationSettings()) -> Simulator:
    """One simulator per (vehicle, env, wind, settings) and process, least recently used dropped.

    Workers receive plain parameter objects; building a Simulator is cheap (the
    compiled model is shared per structure), but reusing it keeps the packed
    parameter vectors and the library handle.
    """
    key = hashlib.sha256(pickle.dumps((vehicle, env, wind, settings))).hexdigest()
    sim = _SIMULATORS.get(key)
    if sim is None:
        sim = _SIMULATORS[key] = Simulator(vehicle, env, wind, settings)
        while len(_SIMULATORS) > _MAX_CACHED:
            _SIMULATORS.popitem(last=False)
    else:
        _SIMULATORS.move_to_end(key)
    return sim
