"""The evaluation interface: design points -> the responses y_k at the calibration points.

One response is max ΔQ/Q0 at one calibration point with the vehicle driven by
that point's target gust (no root search).  Optimisers see the model only
through ``Evaluator.evaluate``; the simulations of a batch go to the executor
one task per (design point, calibration point), so both cores stay busy even
for a single design point.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from crosswind.symbolic import quasistatic
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.parameters import Environment, Vehicle
from crosswind.symbolic.simulate import SimulationSettings, cached_simulator
from crosswind.symbolic.wind import ChineseHatGust

from .space import DesignSpace

#: a simulation without equilibrium under the mean wind: total unloading (calibration.md §2)
NO_EQUILIBRIUM_VALUE = 1.0


@dataclass(frozen=True)
class ResponsePoint:
    point: GridPoint
    gust_ms: float  # the target gust that drives this point


@dataclass(frozen=True)
class SimulationTask:
    index: tuple  # (design point, response point)
    vehicle: Vehicle
    env: Environment
    wind: ChineseHatGust
    settings: SimulationSettings
    point: GridPoint
    gust_ms: float
    model: str  # mbd | quasi-static


def run_task(task: SimulationTask) -> tuple[tuple, float, str]:
    """(index, response, status) of one simulation; runs in a worker."""
    op = task.point.operating_point(task.env.default_cant_m)
    try:
        if task.model == "quasi-static":
            return task.index, quasistatic.unloading(task.vehicle, task.env, op, task.gust_ms).max_dq_q0, "ok"
        result = cached_simulator(task.vehicle, task.env, task.wind, task.settings).simulate(op, task.gust_ms)
    except (ArithmeticError, ValueError, RuntimeError) as exc:  # a blow-up is a result of this x, not a crash
        return task.index, float("nan"), f"failed: {type(exc).__name__}"
    if result.status == "no-equilibrium":
        return task.index, NO_EQUILIBRIUM_VALUE, "no-equilibrium"
    if result.status != "ok" or not np.isfinite(result.max_dq_q0):
        return task.index, float("nan"), "failed"
    return task.index, float(result.max_dq_q0), "ok"


@dataclass(frozen=True)
class Evaluation:
    y: np.ndarray
    statuses: tuple
    wall_s: float

    @property
    def status(self) -> str:
        if any(s.startswith("failed") for s in self.statuses):
            return "failed"
        return "ok"


class Evaluator:
    def __init__(self, space: DesignSpace, env: Environment, wind: ChineseHatGust, points: list[ResponsePoint],
                 executor, settings: SimulationSettings | None = None, model: str = "mbd"):
        self.space, self.env, self.wind, self.points = space, env, wind, list(points)
        self.executor, self.settings, self.model = executor, settings or SimulationSettings(), model
        self.simulations = 0

    def evaluate(self, units: list) -> list[Evaluation]:
        """Responses at each unit-cube point (all simulations of the batch in parallel)."""
        t0 = time.perf_counter()
        vehicles = [self.space.vehicle(u) for u in units]
        tasks = [SimulationTask((i, k), v, self.env, self.wind, self.settings, rp.point, rp.gust_ms, self.model)
                 for i, v in enumerate(vehicles) for k, rp in enumerate(self.points)]
        y = np.full((len(units), len(self.points)), np.nan)
        status = [["failed"] * len(self.points) for _ in units]
        for (i, k), value, st in self.executor.imap_unordered(run_task, tasks):
            y[i, k], status[i][k] = value, st
        self.simulations += len(tasks)
        wall = (time.perf_counter() - t0) / max(len(units), 1)
        return [Evaluation(y[i], tuple(status[i]), wall) for i in range(len(units))]
