"""CWCs of many grid points: per-point tasks for an executor, with good first guesses."""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from concurrent.futures import Executor
from dataclasses import dataclass

from . import quasistatic
from .batch import Completions
from .cwc import critical_gust
from .fmi.simulator import FmuSimulator
from .fmi.vehicle import FmuVehicle
from .grid import GridPoint, TargetSet
from .parameters import Environment, Vehicle
from .simulate import BeyondTable, SimulationSettings, Unrepresentable, cached_simulator
from .status import CwcStatus
from .wind import WindModel

#: speed [km/h] near which each condition's anchor point lies (it starts from the quasi-static estimate)
ANCHOR_SPEED_KMH = 300.0


@dataclass(frozen=True)
class CwcJob:
    """What every point of one CWC table shares (picklable, sent to workers)."""

    vehicle: Vehicle
    env: Environment
    wind: WindModel
    settings: SimulationSettings = SimulationSettings()
    tolerance_ms: float = 0.05
    bracket_top_ms: float = 80.0


@dataclass(frozen=True)
class PointTask:
    job: CwcJob
    point: GridPoint
    rcwc_ms: float
    guess_ms: float  # the first guess; with ``guess_scale`` the worker computes it
    # guess = quasi-static estimate × guess_scale, worked out in the worker (it is most of the main
    # process's work in a table otherwise); the same numbers as computing it here
    guess_scale: float | None = None


@dataclass(frozen=True)
class CwcPoint:
    """The CWC at one grid point (one row of a results file)."""

    anc_ms2: float
    wind_angle_deg: float
    speed_kmh: float
    mark: str
    cwc_ms: float | None
    rcwc_ms: float
    margin_ms: float | None
    simulations: int
    bogie: int
    status: CwcStatus
    wall_s: float = 0.0
    reason: str = ""  # why a point has no CWC (a failed simulation, a refused point), in words

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.anc_ms2, self.wind_angle_deg, self.speed_kmh)

    @property
    def condition(self) -> tuple[float, float]:
        return (self.anc_ms2, self.wind_angle_deg)


def quasi_static_guess_ms(job: CwcJob, point: GridPoint) -> float:
    """Critical gust of the quasi-static model with the gust peak as a steady wind."""
    op = point.operating_point(job.env.default_cant_m)
    vehicle = job.vehicle.guess_vehicle if isinstance(job.vehicle, FmuVehicle) else job.vehicle
    guess = quasistatic.critical_gust_ms(vehicle, job.env, op, gust_to_mean=1.0, upper_ms=job.bracket_top_ms)
    return guess if guess is not None else 0.5 * job.bracket_top_ms


def solve_point(task: PointTask) -> CwcPoint:
    """The CWC of one grid point (runs in a worker)."""
    t0 = time.perf_counter()
    job = task.job
    sim = simulator_for(job)
    op = task.point.operating_point(job.env.default_cant_m)
    reasons = []

    def response(u):
        r = sim.simulate(op, u)
        if r.reason:
            reasons.append(r.reason)
        return r.max_dq_q0, r.bogie

    p = task.point
    guess = task.guess_ms if task.guess_scale is None else quasi_static_guess_ms(job, p) * task.guess_scale
    try:
        with sim.warm_starts():  # the search's neighbouring gusts start from each other's equilibria
            result = critical_gust(response, job.env.unloading_limit, guess, job.tolerance_ms, job.bracket_top_ms)
    except (BeyondTable, Unrepresentable) as exc:  # the table ends before the gust does; an FMU's fixed point
        status = CwcStatus.BEYOND_TABLE if isinstance(exc, BeyondTable) else CwcStatus.REFUSED
        return CwcPoint(p.anc_ms2, p.wind_angle_deg, p.speed_kmh, p.mark, None, task.rcwc_ms, None, 0, 0,
                        status, time.perf_counter() - t0, str(exc) if status == CwcStatus.REFUSED else "")
    margin = None if result.cwc_ms is None else result.cwc_ms - task.rcwc_ms
    why = reasons[-1] if result.status == CwcStatus.FAILED and reasons else ""
    return CwcPoint(p.anc_ms2, p.wind_angle_deg, p.speed_kmh, p.mark, result.cwc_ms, task.rcwc_ms, margin,
                    result.simulations, result.bogie, result.status, time.perf_counter() - t0, why)


def simulator_for(job: CwcJob):
    """The job's simulator: the compiled model's (cached per process), or an FMU's."""
    if isinstance(job.vehicle, FmuVehicle):
        return FmuSimulator(job.vehicle, job.env, job.wind, job.settings)
    return cached_simulator(job.vehicle, job.env, job.wind, job.settings)


def anchor(points: list[GridPoint]) -> GridPoint:
    """A condition's anchor: its point nearest ANCHOR_SPEED_KMH."""
    return min(points, key=lambda p: abs(p.speed_kmh - ANCHOR_SPEED_KMH))


def cwc_points(job: CwcJob, points: Iterable[GridPoint], targets: TargetSet, executor: Executor,
               known: dict[tuple, CwcPoint] | None = None) -> Iterator[CwcPoint]:
    """CWCs of ``points`` not in ``known``, through ``executor.submit``, yielded as they finish.

    Guesses: each condition's anchor point starts from the quasi-static
    estimate; the other points start from their own quasi-static estimate
    scaled by the anchor's MBD/quasi-static ratio.  ``known`` holds results
    already on disk (resume): a known anchor gives its ratio, so every point
    gets the guess an uninterrupted run gives it, and the resumed table equals
    an uninterrupted one.
    """
    known = dict(known or {})
    points = list(points)
    qs_of: dict[tuple, float] = {}

    def qs(p: GridPoint) -> float:  # the anchors' estimates (the other points' are worked out in the workers)
        if p.key not in qs_of:
            qs_of[p.key] = quasi_static_guess_ms(job, p)
        return qs_of[p.key]

    by_condition: dict[tuple, list[GridPoint]] = {}
    for p in points:
        by_condition.setdefault(p.condition, []).append(p)
    pending = Completions()

    def submit(p: GridPoint, guess: float, scale: float | None = None) -> None:
        pending.add(executor.submit(solve_point, PointTask(job, p, targets.target(p), guess, scale)))

    def release(rest: list[GridPoint], anchor_point: GridPoint, anchor_cwc: float | None) -> None:
        ratio = 1.0 if anchor_cwc is None else anchor_cwc / qs(anchor_point)
        for p in rest:
            submit(p, float("nan"), ratio)  # the worker multiplies its quasi-static estimate by the ratio

    waiting: dict[tuple, tuple[GridPoint, list[GridPoint]]] = {}
    for cond, pts in by_condition.items():
        a = anchor(pts)
        rest = [p for p in pts if p.key not in known and p.key != a.key]
        if a.key in known:
            release(rest, a, known[a.key].cwc_ms)
        else:
            submit(a, qs(a))
            waiting[cond] = (a, rest)
    while pending:
        for fut in pending.take(wait=True):
            res = fut.result()
            entry = waiting.get(res.condition)
            if entry is not None and entry[0].key == res.key:  # an anchor: its condition's other points can start
                del waiting[res.condition]
                release(entry[1], entry[0], res.cwc_ms)
            yield res


__all__ = ["ANCHOR_SPEED_KMH", "CwcJob", "CwcPoint", "CwcStatus", "PointTask", "anchor", "cwc_points",
           "quasi_static_guess_ms", "solve_point"]
