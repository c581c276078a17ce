"""CWCs of many grid points: per-point tasks for an executor, with good first guesses."""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from . import quasistatic
from .cwc import critical_gust
from .grid import GridPoint, TargetSet
from .parameters import Environment, Vehicle
from .simulate import SimulationSettings, cached_simulator
from .wind import ChineseHatGust


@dataclass(frozen=True)
class CwcJob:
    """What every point of one CWC table shares (picklable, sent to workers)."""

    vehicle: Vehicle
    env: Environment
    wind: ChineseHatGust
    settings: SimulationSettings = SimulationSettings()
    tolerance_ms: float = 0.05
    bracket_top_ms: float = 80.0


@dataclass(frozen=True)
class PointTask:
    job: CwcJob
    point: GridPoint
    target_ms: float
    guess_ms: float


@dataclass(frozen=True)
class CwcPoint:
    """One row of the results file."""

    anc: float
    wind_angle_deg: float
    speed_kmh: float
    mark: str
    cwc_ms: float | None
    rcwc_ms: float
    margin_ms: float | None
    simulations: int
    bogie: int
    status: str
    wall_s: float = 0.0

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.anc, self.wind_angle_deg, self.speed_kmh)


COLUMNS = ("anc", "wind_angle_deg", "speed_kmh", "mark", "cwc_ms", "rcwc_ms", "margin_ms", "simulations", "bogie",
           "status", "wall_s")

def quasi_static_guess_ms(job: CwcJob, point: GridPoint) -> float:
    """Critical gust of the quasi-static model with the gust peak as a steady wind."""
    op = point.operating_point(job.env.default_cant_m)
    guess = quasistatic.critical_gust_ms(job.vehicle, job.env, op, gust_to_mean=1.0, upper_ms=job.bracket_top_ms)
    return guess if guess is not None else 0.5 * job.bracket_top_ms


def solve_point(task: PointTask) -> CwcPoint:
    """The CWC of one grid point (runs in a worker)."""
    t0 = time.perf_counter()
    job = task.job
    sim = cached_simulator(job.vehicle, job.env, job.wind, job.settings)
    op = task.point.operating_point(task.job.env.default_cant_m)

    def response(u):
        r = sim.simulate(op, u)
        return r.max_dq_q0, r.bogie

    result = critical_gust(response, task.job.env.unloading_limit, task.guess_ms, task.job.tolerance_ms,
                           task.job.bracket_top_ms)
    p = task.point
    margin = None if result.cwc_ms is None else result.cwc_ms - task.target_ms
    return CwcPoint(p.anc_ms2, p.wind_angle_deg, p.speed_kmh, p.mark, result.cwc_ms, task.target_ms, margin,
                    result.simulations, result.bogie, result.status, time.perf_counter() - t0)


def _anchor(points: list[GridPoint]) -> GridPoint:
    return min(points, key=lambda p: abs(p.speed_kmh - 300.0))


def cwc_points(job: CwcJob, points: Iterable[GridPoint], targets: TargetSet, executor,
               known: dict | None = None) -> Iterator[CwcPoint]:
    """CWCs of ``points`` through ``executor.imap_unordered``, yielded as they finish.

    Guesses: each condition's anchor point (nearest 300 km/h) starts from the
    quasi-static estimate; the other points start from their own quasi-static
    estimate scaled by the anchor's MBD/quasi-static ratio.  ``known`` holds
    results already on disk (resume): they serve as anchors and are not rerun.
    """
    known = dict(known or {})
    todo = [p for p in points if p.key not in known]
    by_condition: dict[tuple, list[GridPoint]] = {}
    for p in points:
        by_condition.setdefault(p.condition, []).append(p)
    qs = {p.key: quasi_static_guess_ms(job, p) for p in points}
    ratio: dict[tuple, float] = {}
    for cond, pts in by_condition.items():
        done = [known[p.key] for p in pts if p.key in known and known[p.key].cwc_ms is not None]
        if done:
            ratio[cond] = done[0].cwc_ms / qs[done[0].key]
    anchors = [p for cond, pts in by_condition.items() if cond not in ratio
               for p in [_anchor(pts)] if p.key not in known]
    first = [PointTask(job, p, targets.target(p), qs[p.key]) for p in anchors]
    for res in executor.imap_unordered(solve_point, first):
        if res.cwc_ms is not None:
            ratio[(res.anc, res.wind_angle_deg)] = res.cwc_ms / qs[res.key]
        yield res
    anchor_keys = {p.key for p in anchors}
    rest = [PointTask(job, p, targets.target(p), qs[p.key] * ratio.get(p.condition, 1.0))
            for p in todo if p.key not in anchor_keys]
    yield from executor.imap_unordered(solve_point, rest)
