"""Morris one-at-a-time screening with SALib (calibration.md §2), in three steps like SALib's own:

``sample`` (trajectories in the unit cube; only trajectories whose every point
satisfies the frequency band are kept, so no simulation is spent on an
infeasible vehicle) → ``evaluate`` (the simulations, one log line per
trajectory the moment it is complete, resumable) → ``analyze`` (μ*, μ, σ).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from crosswind.symbolic.grid import GridPoint
from SALib.analyze import morris as morris_analyze
from SALib.sample import morris as morris_sample

from .evaluation import Evaluator
from .log import EvaluationLog
from .results import Trajectory, floats
from .space import DesignSpace


@dataclass(frozen=True)
class ScreeningSpec:
    """A screening's settings: the condition screened at its target gust, the Morris design, and which variables
    the later stages leave at nominal (the ``fix_smallest`` of lowest μ* and those in ``force_fix``)."""

    point: GridPoint
    trajectories: int = 10
    levels: int = 4
    seed: int = 1
    fix_smallest: int = 6
    force_fix: tuple[str, ...] = ()


@dataclass(frozen=True)
class ScreeningResult:
    names: tuple[str, ...]
    mu_star: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray
    mu_star_conf: np.ndarray
    samples: np.ndarray  # unit-cube points evaluated
    responses: np.ndarray
    statuses: tuple[str, ...]
    trajectories: int
    seed: int
    levels: int = 4

    def ranking(self) -> list[str]:
        """Names by decreasing μ*."""
        return [self.names[i] for i in np.argsort(-self.mu_star, kind="stable")]

    def retained(self, fix_smallest: int, force_fix=()) -> list[str]:
        order = self.ranking()
        fixed = set(order[len(order) - fix_smallest:]) if fix_smallest > 0 else set()
        fixed |= set(force_fix)
        return [n for n in order if n not in fixed]

    @property
    def no_equilibrium(self) -> int:
        return sum(s == "no-equilibrium" for s in self.statuses)

    def rows(self) -> list[dict]:
        index = {n: i for i, n in enumerate(self.names)}
        return [{"rank": r + 1, "name": n, "mu_star": float(self.mu_star[index[n]]), "mu": float(self.mu[index[n]]),
                 "sigma": float(self.sigma[index[n]]), "mu_star_conf": float(self.mu_star_conf[index[n]])}
                for r, n in enumerate(self.ranking())]


def _problem(space: DesignSpace) -> dict:
    return {"num_vars": space.dim, "names": list(space.active), "bounds": [[0.0, 1.0]] * space.dim}


def sample(space: DesignSpace, trajectories: int, levels: int, seed: int) -> np.ndarray:
    """``trajectories`` Morris trajectories (stacked, (r·(d+1), d)) with every point feasible."""
    d = space.dim
    kept: list[np.ndarray] = []
    for attempt in range(20):
        x = morris_sample.sample(_problem(space), N=4 * trajectories, num_levels=levels, seed=seed + 7919 * attempt)
        for t in x.reshape(-1, d + 1, d):
            if all(space.feasible(p) for p in t):
                kept.append(t)
                if len(kept) == trajectories:
                    return np.vstack(kept)
    raise RuntimeError(f"only {len(kept)} of {trajectories} feasible Morris trajectories found")


def _matches(entry: dict, trajectories: np.ndarray) -> bool:
    """A logged trajectory that is this run's trajectory ``index``, with a response at every point."""
    i = entry.get("index")
    if not isinstance(i, int) or not 0 <= i < len(trajectories):
        return False
    x, y, st = entry.get("x_unit"), entry.get("y"), entry.get("statuses")
    n = trajectories.shape[1]
    try:
        same = np.shape(x) == trajectories[i].shape and np.allclose(np.asarray(x, dtype=float), trajectories[i])
        complete = (isinstance(y, list) and len(y) == n and all(isinstance(v, (int, float)) for v in y)
                    and isinstance(st, list) and len(st) == n and all(isinstance(s, str) for s in st))
    except (TypeError, ValueError):
        return False
    return bool(same and complete)


def evaluate(evaluator: Evaluator, x: np.ndarray, log: EvaluationLog, resume: bool = False,
             progress: Callable[[int, int], None] | None = None) -> tuple[np.ndarray, list[str]]:
    """Responses at every sampled point; a log line per trajectory as soon as it is complete."""
    d = evaluator.space.dim
    trajectories = x.reshape(-1, d + 1, d)
    entries = {e["index"]: Trajectory.from_json(e) for e in (log.read() if resume else []) if _matches(e, trajectories)}
    log.reset(sorted(entries.values(), key=lambda e: e.index))
    todo = [t for t in range(len(trajectories)) if t not in entries]
    points = [p for t in todo for p in trajectories[t]]
    y_of, st_of, left = {}, {}, {t: d + 1 for t in todo}
    if progress:
        progress(len(entries), len(trajectories))
    for i, ev in evaluator.evaluate_as_completed(points):
        t = todo[i // (d + 1)]
        y_of[i], st_of[i] = float(ev.y[0]), ev.statuses[0]
        left[t] -= 1
        if left[t] == 0:
            rows = range(todo.index(t) * (d + 1), (todo.index(t) + 1) * (d + 1))
            entries[t] = Trajectory(t, tuple(floats(p) for p in trajectories[t]), tuple(y_of[r] for r in rows),
                                    tuple(st_of[r] for r in rows))
            log.append(entries[t])
            if progress:
                progress(len(entries), len(trajectories))
    y = np.concatenate([entries[t].y for t in range(len(trajectories))])
    statuses = [s for t in range(len(trajectories)) for s in entries[t].statuses]
    return y, statuses


def analyze(space: DesignSpace, x: np.ndarray, y: np.ndarray, statuses, levels: int, seed: int) -> ScreeningResult:
    y = np.asarray(y, dtype=float)
    if not np.all(np.isfinite(y)):
        bad = int(np.sum(~np.isfinite(y)))
        raise RuntimeError(f"{bad} screening simulations failed numerically; elementary effects need every point")
    si = morris_analyze.analyze(_problem(space), x, y, num_levels=levels, num_resamples=200, seed=seed,
                                print_to_console=False)
    return ScreeningResult(tuple(space.active), np.asarray(si["mu_star"]), np.asarray(si["mu"]),
                           np.asarray(si["sigma"]), np.asarray(si["mu_star_conf"]), x, y, tuple(statuses),
                           len(x) // (space.dim + 1), seed, levels)


def morris(space: DesignSpace, evaluator: Evaluator, log: EvaluationLog, trajectories: int = 10, levels: int = 4,
           seed: int = 1, resume: bool = False, progress=None) -> ScreeningResult:
    """The three steps in a row."""
    x = sample(space, trajectories, levels, seed)
    y, statuses = evaluate(evaluator, x, log, resume, progress)
    return analyze(space, x, y, statuses, levels, seed)
