"""Stage 1: exploratory Bayesian calibration of the retained variables (calibration.md §3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bayesopt import BOResult, BOSettings, run
from .evaluation import Evaluator
from .log import EvaluationLog
from .objective import stage1_objective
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
    def best(self) -> dict:
        best = self.bo.best
        if best is None:
            raise RuntimeError("stage 1 produced no successful evaluation")
        return best

    @property
    def best_unit(self) -> np.ndarray:
        return np.asarray(self.best["x_unit"])

    @property
    def best_values(self) -> dict[str, float]:
        return self.space.named_values(self.best_unit)

    def best_vehicle(self):
        return self.space.vehicle(self.best_unit)


def calibrate(space: DesignSpace, evaluator: Evaluator, settings: Stage1Settings, log: EvaluationLog,
              resume: bool = False, progress=None) -> Stage1Result:
    def objective(points):
        out = []
        for u, ev in zip(points, evaluator.evaluate(points)):
            j = stage1_objective(ev.y, settings.limit, settings.lam, settings.theta)
            out.append((j if ev.status == "ok" else float("nan"), {
                "y": [None if not np.isfinite(v) else float(v) for v in ev.y], "statuses": list(ev.statuses),
                "x": space.named_values(u), "frequency_hz": space.frequency_hz(u), "wall_s": ev.wall_s}))
        return out

    # the baseline opens the initial design: it is feasible and usually not far off
    result = run(objective, space.dim, settings.bo, log, space.feasible, space.violation,
                 resume, progress, first_point=space.nominal_unit())
    return Stage1Result(space, result, settings)
