"""Stage 1: exploratory Bayesian calibration of the retained variables (calibration.md §3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bayesopt import BOResult, BOSettings, run
from .evaluation import Evaluator
from .log import EvaluationLog
from .objective import stage1_objective
from .results import BOEntry
from .space import DesignSpace


@dataclass(frozen=True)
class Stage1Settings:
    bo: BOSettings = BOSettings()
    lam: float = 1.0
    theta: float = 10.0
    limit: float = 0.9


@dataclass(frozen=True)
class Stage1Result:
    space: DesignSpace
    bo: BOResult
    settings: Stage1Settings

    @property
    def best(self) -> BOEntry:
        best = self.bo.best
        if best is None:
            raise RuntimeError("stage 1 produced no successful evaluation")
        return best

    @property
    def best_unit(self) -> np.ndarray:
        return np.asarray(self.best.x_unit)

    @property
    def best_values(self) -> dict[str, float]:
        return self.space.named_values(self.best_unit)

    def best_vehicle(self):
        return self.space.vehicle(self.best_unit)


class _Stage1Batch:
    """A batch of design points in flight, seen by the BO loop as (position, J, extra fields) when done."""

    def __init__(self, space: DesignSpace, evaluator: Evaluator, settings: Stage1Settings, points):
        self.space, self.settings, self.points = space, settings, list(points)
        self.pending = evaluator.submit_units(self.points)

    def ready(self, wait: bool):
        out = []
        for k, ev in self.pending.ready(wait):
            u, s = self.points[k], self.settings
            j = stage1_objective(ev.y, s.limit, s.lam, s.theta)
            out.append((k, j if ev.status == "ok" else float("nan"), {
                "y": [None if not np.isfinite(v) else float(v) for v in ev.y], "statuses": list(ev.statuses),
                "x": self.space.named_values(u), "frequency_hz": self.space.frequency_hz(u), "wall_s": ev.wall_s}))
        return out


def calibrate(space: DesignSpace, evaluator: Evaluator, settings: Stage1Settings, log: EvaluationLog,
              resume: bool = False, progress=None) -> Stage1Result:
    # the baseline opens the initial design: it is feasible and usually not far off
    result = run(lambda points: _Stage1Batch(space, evaluator, settings, points), space.dim, settings.bo, log,
                 space.feasible, space.violation, resume, progress, first_point=space.nominal_unit(),
                 feasible_many=space.feasible_many, violation_many=space.violation_many,
                 executor=evaluator.executor)
    return Stage1Result(space, result, settings)
