"""Morris one-at-a-time screening with SALib (calibration.md §2).

Trajectories are drawn in the unit cube of the design space; only
trajectories whose every point satisfies the frequency band are kept, so no
simulation is spent on an infeasible vehicle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from SALib.analyze import morris as morris_analyze
from SALib.sample import morris as morris_sample

from .space import DesignSpace


@dataclass(frozen=True)
class ScreeningResult:
    names: tuple
    mu_star: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray
    mu_star_conf: np.ndarray
    samples: np.ndarray  # unit-cube points evaluated
    responses: np.ndarray
    statuses: tuple
    trajectories: int
    seed: int

    def ranking(self) -> list[str]:
        """Names by decreasing μ*."""
        return [self.names[i] for i in np.argsort(-self.mu_star, kind="stable")]

    def retained(self, fix_smallest: int, force_fix=()) -> list[str]:
        order = self.ranking()
        fixed = set(order[len(order) - fix_smallest:]) if fix_smallest > 0 else set()
        fixed |= set(force_fix)
        return [n for n in order if n not in fixed]

    def rows(self) -> list[dict]:
        index = {n: i for i, n in enumerate(self.names)}
        return [{"rank": r + 1, "name": n, "mu_star": float(self.mu_star[index[n]]), "mu": float(self.mu[index[n]]),
                 "sigma": float(self.sigma[index[n]]), "mu_star_conf": float(self.mu_star_conf[index[n]])}
                for r, n in enumerate(self.ranking())]


def feasible_trajectories(space: DesignSpace, trajectories: int, levels: int, seed: int) -> np.ndarray:
    """``trajectories`` Morris trajectories (stacked, (r·(d+1), d)) with every point feasible."""
    problem = {"num_vars": space.dim, "names": list(space.active), "bounds": [[0.0, 1.0]] * space.dim}
    d = space.dim
    kept: list[np.ndarray] = []
    for attempt in range(20):
        x = morris_sample.sample(problem, N=4 * trajectories, num_levels=levels, seed=seed + 7919 * attempt)
        for t in x.reshape(-1, d + 1, d):
            if all(space.feasible(p) for p in t):
                kept.append(t)
                if len(kept) == trajectories:
                    return np.vstack(kept)
    raise RuntimeError(f"only {len(kept)} of {trajectories} feasible Morris trajectories found")


def morris(space: DesignSpace, evaluate, trajectories: int = 10, levels: int = 4, seed: int = 1) -> ScreeningResult:
    """``evaluate(points) -> (responses, statuses)`` on the unit-cube points."""
    x = feasible_trajectories(space, trajectories, levels, seed)
    y, statuses = evaluate(x)
    y = np.asarray(y, dtype=float)
    if not np.all(np.isfinite(y)):
        bad = int(np.sum(~np.isfinite(y)))
        raise RuntimeError(f"{bad} screening simulations failed numerically; elementary effects need every point")
    problem = {"num_vars": space.dim, "names": list(space.active), "bounds": [[0.0, 1.0]] * space.dim}
    si = morris_analyze.analyze(problem, x, y, num_levels=levels, num_resamples=200, seed=seed,
                                print_to_console=False)
    return ScreeningResult(tuple(space.active), np.asarray(si["mu_star"]), np.asarray(si["mu"]),
                           np.asarray(si["sigma"]), np.asarray(si["mu_star_conf"]), x, y, tuple(statuses),
                           trajectories, seed)
