"""Probabilistic CWCs of many grid points: one fragility curve per point, as tasks for an executor.

Each point starts from its deterministic CWC û (the Chinese-hat twin of the
turbulent wind: the same A, I_u and C) and spends its realisation budget on
mean-wind levels around û / gust factor (``fragility.adaptive_levels``).  A
realisation's randomness is keyed by (base seed, point, level, index) only,
so a point gives the same curve in any worker, in any order, resumed or not.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import Executor
from dataclasses import dataclass

from crosswind.symbolic.batch import Completions
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.parameters import Environment, Vehicle
from crosswind.symbolic.quantities import QUANTITIES, Invalid
from crosswind.symbolic.simulate import BeyondTable, SimulationSettings, cached_simulator
from crosswind.symbolic.wind.turbulent import TurbulentWind

from .fragility import FitError, FragilityCurve, LevelPlan, point_fragility
from .results import column_tag

#: fewest bootstrap replicates a 95 % percentile interval is taken from (fewer can miss its own estimate)
MIN_REPLICATES = 20
#: fewest and most records per point (two whole levels of 16 at least)
REALISATIONS = (32, 100_000)
#: fewest and most bootstrap replicates (0: no intervals; between 1 and MIN_REPLICATES refused)
REPLICATES = (0, 100_000)
#: status of a point with a fragility curve; the others say why it has none
OK = "ok"
NO_DETERMINISTIC = "no-deterministic-cwc"
BEYOND_TABLE = "beyond-table"
NO_FIT = "no-fit"


def _whole(name: str, value, low: int, high: int | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        raise Invalid(name, f"a whole number >= {low}" + ("" if high is None else f" and <= {high}"), value)


@dataclass(frozen=True)
class ProbabilisticSettings:
    """How a probabilistic CWC spends its realisations (used when the run's wind is turbulent)."""

    probabilities: tuple[float, ...] = (0.5,)
    realisations_per_point: int = 160
    seed: int = 0
    bootstrap_replicates: int = 200

    def __post_init__(self):
        """Each probability once (in the order given) and with its own CSV columns (cwc_p50_…)."""
        q, ps = QUANTITIES["probabilistic.probability"], self.probabilities
        if not isinstance(ps, (tuple, list)) or not ps or not all(
                isinstance(p, (int, float)) and not isinstance(p, bool) and q.problem(p) is None for p in ps):
            raise Invalid("probabilities", "a non-empty list of probabilities strictly between 0 and 1 "
                          "(1e-6 to 0.999999)", ps)
        ps = tuple(float(p) for p in dict.fromkeys(ps))
        if len({column_tag(p) for p in ps}) < len(ps):
            raise Invalid("probabilities", "probabilities that differ in their first 6 significant digits (each "
                          "has its own CSV columns)", list(ps))
        object.__setattr__(self, "probabilities", ps)
        _whole("realisations_per_point", self.realisations_per_point, *REALISATIONS)
        _whole("seed", self.seed, 0)
        _whole("bootstrap_replicates", self.bootstrap_replicates, *REPLICATES)
        if 0 < self.bootstrap_replicates < MIN_REPLICATES:
            raise Invalid("bootstrap_replicates", f"0 (no intervals) or at least {MIN_REPLICATES} (a percentile "
                          "interval needs them)", self.bootstrap_replicates)


@dataclass(frozen=True)
class ProbabilisticJob:
    """What every point of one probabilistic table shares (picklable, sent to workers)."""

    vehicle: Vehicle
    env: Environment
    wind: TurbulentWind
    settings: SimulationSettings = SimulationSettings()
    probabilities: tuple[float, ...] = (0.5,)
    plan: LevelPlan = LevelPlan()
    base_seed: int = 0
    bootstrap_replicates: int = 200


@dataclass(frozen=True)
class FragilityTask:
    job: ProbabilisticJob
    point: GridPoint
    rcwc_ms: float | None
    cwc_deterministic_ms: float | None
    deterministic_status: str = OK


@dataclass(frozen=True)
class ProbabilisticPoint:
    """The probabilistic CWC of one grid point: its fragility curve, or why it has none."""

    anc_ms2: float
    wind_angle_deg: float
    speed_kmh: float
    mark: str
    rcwc_ms: float | None
    cwc_deterministic_ms: float | None
    curve: FragilityCurve | None
    status: str
    reason: str = ""
    wall_s: float = 0.0

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.anc_ms2, self.wind_angle_deg, self.speed_kmh)

    @property
    def realisations(self) -> int:
        return 0 if self.curve is None else int(self.curve.meta.get("realisations", 0))

    @property
    def simulations(self) -> int:
        """Records integrated (censored realisations need none)."""
        return 0 if self.curve is None else int(self.curve.meta.get("simulations", 0))

    def gust_equivalent_ms(self, p: float = 0.5) -> float | None:
        if self.curve is None:
            return None
        value = self.curve.cwc(p).gust_equivalent_ms
        return value if math.isfinite(value) else None

    def ratio(self, p: float = 0.5) -> float | None:
        """p's gust-equivalent CWC over the deterministic CWC (stochastic-wind.md §5: about 0.85-1.15)."""
        g = self.gust_equivalent_ms(p)
        return None if g is None or not self.cwc_deterministic_ms else g / self.cwc_deterministic_ms

    def to_json(self) -> dict:
        return {"anc_ms2": self.anc_ms2, "wind_angle_deg": self.wind_angle_deg, "speed_kmh": self.speed_kmh,
                "mark": self.mark, "rcwc_ms": self.rcwc_ms, "cwc_deterministic_ms": self.cwc_deterministic_ms,
                "curve": None if self.curve is None else self.curve.to_json(), "status": self.status,
                "reason": self.reason, "wall_s": self.wall_s}

    @classmethod
    def from_json(cls, d: dict) -> ProbabilisticPoint:
        curve = None if d["curve"] is None else FragilityCurve.from_json(d["curve"])
        return cls(float(d["anc_ms2"]), float(d["wind_angle_deg"]), float(d["speed_kmh"]), str(d["mark"]),
                   d["rcwc_ms"], d["cwc_deterministic_ms"], curve, str(d["status"]), str(d["reason"]),
                   float(d["wall_s"]))


def solve_fragility(task: FragilityTask) -> ProbabilisticPoint:
    """The fragility curve of one grid point (runs in a worker)."""
    t0 = time.perf_counter()
    p, job = task.point, task.job

    def without(status: str, reason: str) -> ProbabilisticPoint:
        return ProbabilisticPoint(p.anc_ms2, p.wind_angle_deg, p.speed_kmh, p.mark, task.rcwc_ms,
                                  task.cwc_deterministic_ms, None, status, reason, time.perf_counter() - t0)

    if task.cwc_deterministic_ms is None:  # no start for the levels: the deterministic search found no CWC
        return without(NO_DETERMINISTIC, f"the deterministic CWC search gave '{task.deterministic_status}'")
    sim = cached_simulator(job.vehicle, job.env, job.wind, job.settings)
    op = p.operating_point(job.env.default_cant_m)
    try:
        curve = point_fragility(sim, job.wind, op, task.cwc_deterministic_ms, job.base_seed, job.probabilities,
                                job.plan, job.bootstrap_replicates)
    except BeyondTable as exc:
        return without(BEYOND_TABLE, str(exc))
    except FitError as exc:  # one level only, or every record censored
        return without(NO_FIT, str(exc))
    curve.meta["mark"] = p.mark
    missing = [c.probability for c in curve.cwcs if not math.isfinite(c.mean_wind_ms)]
    status, reason = OK, ""
    if not curve.increasing():  # few levels, or too few realisations at them: not a fragility curve
        status, reason = NO_FIT, ("the fitted P(U) does not rise with the mean wind over the levels simulated; "
                                  "more realisations per point give a curve that does")
    elif missing:  # the levels never bracketed p (the budget ran out first): the curve stays, without that U_p
        levels = ", ".join(f"{lv.mean_wind_ms:.2f}" for lv in curve.levels)
        status, reason = NO_FIT, (f"the fit crosses no p = {', '.join(f'{q:g}' for q in missing)} near the levels "
                                  f"simulated ({levels} m/s); more realisations per point bracket it")
    return ProbabilisticPoint(p.anc_ms2, p.wind_angle_deg, p.speed_kmh, p.mark, task.rcwc_ms,
                              task.cwc_deterministic_ms, curve, status, reason, time.perf_counter() - t0)


def probabilistic_points(tasks: Iterable[FragilityTask], executor: Executor,
                         known: dict[tuple, ProbabilisticPoint] | None = None) -> Iterator[ProbabilisticPoint]:
    """Fragility curves of the tasks' points not in ``known``, through ``executor.submit``, as they finish."""
    known = known or {}
    pending = Completions()
    for task in tasks:
        if task.point.key not in known:
            pending.add(executor.submit(solve_fragility, task))
    while pending:
        for fut in pending.take(wait=True):
            yield fut.result()


def plan_for(realisations_per_point: int, low_tail_p: float | None = None) -> LevelPlan:
    """The level plan of a budget: 16-realisation pilots, batches of 16 per 160 of budget.

    Batches grow with the budget so that it is spent on about ten levels near the crossing: with batches
    of 16 a large budget would need ever more levels (none is simulated twice), further and further from
    it, where a fit linear in U no longer holds (1 600 realisations spread over 7-43 m/s did).
    """
    return LevelPlan(budget=int(realisations_per_point), batch=16 * max(1, int(realisations_per_point) // 160),
                     low_tail_p=low_tail_p)
