"""Bayesian optimisation on the unit cube with GPy (calibration.md §3).

Built for long, interruptible runs:

* the append-only log (JSON lines, one evaluation each, written the moment it
  finishes) is the source of truth: ``resume`` rebuilds the state from it and
  loses at most the evaluations in flight;
* the schedule is fixed: an initial feasible Latin hypercube, then batches of
  ``batch`` points.  Batch b is a deterministic function of the seed and the
  evaluations of batches before b (its own generator ``default_rng([seed, b])``
  also seeds GPy's restarts), so a resumed run proposes exactly what an
  uninterrupted one would;
* failed evaluations (NaN objective) are logged, left out of the GP, and their
  neighbourhood is discouraged in the acquisition;
* duplicates are dropped before fitting (and counted), so the GP never sees a
  degenerate design silently.

The GP models log J: J is positive and spans orders of magnitude, and its
logarithm is far smoother near the optimum, where the search matters.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import norm

from .log import EvaluationLog


@dataclass(frozen=True)
class BOSettings:
    budget: int = 150
    initial_points: int | None = None  # None: 2·d + 1
    batch: int = 1
    seed: int = 7
    acquisition: str = "ei"  # ei | lcb
    lcb_kappa: float = 2.0
    log_objective: bool = True
    restarts: int = 3
    acq_starts: int = 8
    acq_candidates: int = 2000
    failure_radius: float = 0.05  # unit-cube radius discouraged around a failed point

    def n_initial(self, dim: int) -> int:
        return self.initial_points or 2 * dim + 1

    def batches(self, dim: int) -> list[tuple[int, int]]:
        """(start, size) of every batch of the schedule."""
        n0 = min(self.n_initial(dim), self.budget)
        out, start = [(0, n0)], n0
        while start < self.budget:
            size = min(self.batch, self.budget - start)
            out.append((start, size))
            start += size
        return out


@dataclass
class BOResult:
    entries: list[dict]
    dropped_duplicates: int = 0
    wall_s: float = 0.0

    @property
    def ok(self) -> list[dict]:
        return [e for e in self.entries if e["status"] == "ok" and e["J"] is not None]

    @property
    def failed(self) -> int:
        return sum(e["status"] != "ok" for e in self.entries)

    @property
    def best(self) -> dict | None:
        ok = self.ok
        return min(ok, key=lambda e: e["J"]) if ok else None

    def best_so_far(self) -> list[float]:
        best, out = math.inf, []
        for e in self.entries:
            if e["status"] == "ok" and e["J"] is not None:
                best = min(best, e["J"])
            out.append(best)
        return out


# ---------------------------------------------------------------- the surrogate
@dataclass
class Surrogate:
    """A fitted GPy GP, evaluated in closed form (Matérn 5/2, ARD) for speed.

    GPy fits the hyperparameters; prediction and its gradient use the
    posterior's Woodbury terms directly (``μ = k(x)ᵀα``, ``v = σ² − k(x)ᵀ W k(x)``),
    which is what the acquisition search calls thousands of times.
    """

    model: object
    y_mean: float
    y_std: float
    failed: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))

    def __post_init__(self):
        self.refresh()

    def refresh(self) -> None:
        """Re-read the posterior (after fitting or after set_XY)."""
        kern = self.model.kern
        self._x = np.asarray(self.model.X)
        self._ell = np.asarray(kern.lengthscale, dtype=float) * np.ones(self._x.shape[1])
        self._var = float(np.asarray(kern.variance).ravel()[0])
        self._alpha = np.asarray(self.model.posterior.woodbury_vector).ravel()
        self._winv = np.asarray(self.model.posterior.woodbury_inv)[:, :, 0] \
            if np.ndim(self.model.posterior.woodbury_inv) == 3 else np.asarray(self.model.posterior.woodbury_inv)

    def _kernel(self, x: np.ndarray):
        diff = (x[:, None, :] - self._x[None, :, :]) / self._ell  # (m, n, d)
        r = np.sqrt(np.maximum((diff**2).sum(-1), 0.0))
        s5r = math.sqrt(5.0) * r
        e = np.exp(-s5r)
        k = self._var * (1.0 + s5r + 5.0 * r * r / 3.0) * e
        dk = -(5.0 / 3.0) * self._var * ((1.0 + s5r) * e)[:, :, None] * diff / self._ell  # dk/dx
        return k, dk

    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mu, var, _, _ = self.predict_with_gradient(x, gradient=False)
        return mu, np.sqrt(np.maximum(var, 1e-18))

    def predict_with_gradient(self, x: np.ndarray, gradient: bool = True):
        """(μ, variance, dμ/dx, dvariance/dx) of the latent function on the standardised scale."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        k, dk = self._kernel(x)
        wk = k @ self._winv
        mu = k @ self._alpha
        var = np.maximum(self._var - np.einsum("mn,mn->m", wk, k), 1e-18)
        if not gradient:
            return mu, var, None, None
        dmu = np.einsum("mnd,n->md", dk, self._alpha)
        dvar = -2.0 * np.einsum("mnd,mn->md", dk, wk)
        return mu, var, dmu, dvar


def _transform(j: np.ndarray, log: bool) -> np.ndarray:
    return np.log(np.maximum(j, 1e-12)) if log else j


def unique_rows(x: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Indices of the first occurrence of each distinct row."""
    keep: list[int] = []
    for i, row in enumerate(x):
        if all(np.max(np.abs(row - x[k])) > tol for k in keep):
            keep.append(i)
    return np.array(keep, dtype=int)


def fit_surrogate(x: np.ndarray, j: np.ndarray, settings: BOSettings, rng: np.random.Generator,
                  failed: np.ndarray | None = None) -> tuple[Surrogate, int]:
    """GPy GP (Matérn 5/2, ARD) on the (standardised, optionally log) objective; (surrogate, duplicates dropped)."""
    import GPy

    keep = unique_rows(x)
    dropped = len(x) - len(keep)
    x, y = x[keep], _transform(j[keep], settings.log_objective)
    mean, std = float(np.mean(y)), float(np.std(y))
    std = std if std > 1e-12 else 1.0  # a constant objective: the GP must not divide by zero
    ys = ((y - mean) / std)[:, None]
    kernel = GPy.kern.Matern52(x.shape[1], ARD=True, lengthscale=0.3)
    model = GPy.models.GPRegression(x, ys, kernel, noise_var=1e-3)
    model.kern.lengthscale.constrain_bounded(1e-2, 1e2, warning=False)
    model.kern.variance.constrain_bounded(1e-3, 1e2, warning=False)
    model.Gaussian_noise.variance.constrain_bounded(1e-6, 0.5, warning=False)
    np.random.seed(int(rng.integers(2**31 - 1)))  # GPy's restarts draw from numpy's global generator
    with warnings.catch_warnings():
        # restarts from random hyperparameters overflow now and then; robust=True discards those
        warnings.simplefilter("ignore")
        model.optimize_restarts(num_restarts=settings.restarts, verbose=False, robust=True, messages=False,
                                max_iters=300)
    return Surrogate(model, mean, std, np.zeros((0, x.shape[1])) if failed is None else failed), dropped


# ---------------------------------------------------------------- acquisition
def acquisition(s: Surrogate, x: np.ndarray, best: float, settings: BOSettings,
                with_gradient: bool = False):
    """Larger is better: EI on the standardised objective, or minus LCB; damped near failed points.

    With ``with_gradient`` also returns d(acquisition)/dx from GPy's predictive gradients.
    """
    x = np.atleast_2d(x)
    mu, var, dmu_dx, dvar_dx = s.predict_with_gradient(x, with_gradient)
    sigma = np.sqrt(var)
    if settings.acquisition == "lcb":
        value = -(mu - settings.lcb_kappa * sigma)
        d_mu, d_sigma = -np.ones_like(mu), settings.lcb_kappa * np.ones_like(mu)
    else:
        z = (best - mu) / sigma
        value = (best - mu) * norm.cdf(z) + sigma * norm.pdf(z)
        d_mu, d_sigma = -norm.cdf(z), norm.pdf(z)
    grad = None
    if with_gradient:
        grad = d_mu[:, None] * dmu_dx + d_sigma[:, None] * dvar_dx / (2.0 * sigma[:, None])
    if len(s.failed):
        r2 = settings.failure_radius**2
        diff = x[:, None, :] - s.failed[None, :, :]
        e = np.exp(-(diff**2).sum(-1) / (2 * r2))
        keep = np.maximum(1.0 - e, 1e-300)
        factor = np.prod(keep, axis=1)
        d_factor = factor[:, None] * np.einsum("nf,nfd->nd", e / keep, diff) / r2 if with_gradient else None
        if settings.acquisition == "ei":
            if with_gradient:
                grad = grad * factor[:, None] + value[:, None] * d_factor
            value = value * factor
        else:
            if with_gradient:
                grad = grad + 10.0 * d_factor
            value = value - 10.0 * (1.0 - factor)
    return (value, grad) if with_gradient else value


def maximise_acquisition(s: Surrogate, best: float, settings: BOSettings, feasible: Callable,
                         violation: Callable, rng: np.random.Generator, avoid: np.ndarray) -> np.ndarray:
    """Multi-start L-BFGS-B inside the box; infeasible results are discarded."""
    dim = avoid.shape[1]
    # global candidates, and local ones around the best points: in many dimensions random
    # points almost never fall near the incumbent, where the improvement usually is
    n_local = settings.acq_candidates // 4
    order = np.argsort(np.asarray(s.model.Y).ravel())[:3]
    centres = np.asarray(s.model.X)[order]
    scales = np.array([0.02, 0.05, 0.15])
    local = centres[rng.integers(len(centres), size=n_local)] + \
        scales[rng.integers(3, size=n_local)][:, None] * rng.standard_normal((n_local, dim))
    cand = np.vstack([rng.random((settings.acq_candidates, dim)), np.clip(local, 0.0, 1.0)])
    cand = cand[[feasible(c) for c in cand]]
    values = acquisition(s, cand, best, settings)
    starts = cand[np.argsort(-values)[: settings.acq_starts]]

    def objective(x):
        value, grad = acquisition(s, x[None, :], best, settings, with_gradient=True)
        f, g = -float(value[0]), -grad[0]
        v = violation(x)
        if v > 0:  # a steep penalty outside the frequency band keeps the search inside it
            h = 1e-6
            dv = np.array([(violation(x + h * e) - v) / h for e in np.eye(dim)])
            f, g = f + 1e3 * v * v, g + 2e3 * v * dv
        return f, g

    results = []
    for x0 in starts:
        r = minimize(objective, x0, jac=True, method="L-BFGS-B", bounds=[(0.0, 1.0)] * dim,
                     options={"maxiter": 60})
        results.append((r.fun, np.clip(r.x, 0.0, 1.0)))
    results += [(-v, c) for v, c in zip(values, cand)]
    for _, x in sorted(results, key=lambda t: t[0]):
        if feasible(x) and (len(avoid) == 0 or np.min(np.max(np.abs(avoid - x), axis=1)) > 1e-6):
            return x
    raise RuntimeError("no feasible, new point found by the acquisition search")


def propose_batch(entries: list[dict], size: int, dim: int, settings: BOSettings, rng: np.random.Generator,
                  feasible: Callable, violation: Callable) -> tuple[list[np.ndarray], int]:
    """Next ``size`` points from the evaluations so far (constant liar for size > 1)."""
    ok = [e for e in entries if e["status"] == "ok" and e["J"] is not None]
    failed = np.array([e["x_unit"] for e in entries if e["status"] != "ok"]).reshape(-1, dim)
    x = np.array([e["x_unit"] for e in ok])
    j = np.array([e["J"] for e in ok])
    all_x = np.array([e["x_unit"] for e in entries]).reshape(-1, dim)
    if len(ok) < 2:  # nothing to model yet: more space filling
        from scipy.stats import qmc

        pts = [p for p in qmc.LatinHypercube(d=dim, rng=rng).random(50 * size) if feasible(p)]
        return pts[:size], 0
    surrogate, dropped = fit_surrogate(x, j, settings, rng, failed)
    best = float(np.min(surrogate.model.Y))
    out: list[np.ndarray] = []
    for _ in range(size):
        new = maximise_acquisition(surrogate, best, settings, feasible, violation, rng,
                                   np.vstack([all_x, *out]) if out else all_x)
        out.append(new)
        if len(out) < size:  # constant liar: pretend the new point returned the best value so far
            model = surrogate.model
            model.set_XY(np.vstack([model.X, new]), np.vstack([model.Y, [[best]]]))
            surrogate.refresh()
    return out, dropped


# ---------------------------------------------------------------- the loop
def run(objective: Callable[[list[np.ndarray]], list[tuple[float, dict]]], dim: int, settings: BOSettings,
        log: EvaluationLog, feasible: Callable, violation: Callable = lambda x: 0.0, resume: bool = False,
        progress: Callable[[int, int], None] | None = None, first_point: np.ndarray | None = None) -> BOResult:
    """Minimise ``objective`` (a batch function: points -> [(J or NaN, extra fields)]) over the unit cube.

    ``first_point`` (a known, feasible point such as the baseline) opens the initial design.
    """
    t0 = time.perf_counter()
    entries = log.read() if resume else []
    log.reset(entries)  # also drops a half-written line
    done = {e["index"] for e in entries}
    dropped = 0
    for b, (start, size) in enumerate(settings.batches(dim)):
        indices = list(range(start, start + size))
        if all(i in done for i in indices):
            continue
        rng = np.random.default_rng([settings.seed, b])
        history = [e for e in entries if e["index"] < start]
        if b == 0:
            from scipy.stats import qmc

            pts = [np.asarray(first_point, dtype=float)] if first_point is not None and feasible(first_point) else []
            while len(pts) < size:
                pts += [p for p in qmc.LatinHypercube(d=dim, rng=rng).random(2 * size) if feasible(p)]
            points, source = pts[:size], "initial"
        else:
            points, d = propose_batch(history, size, dim, settings, rng, feasible, violation)
            dropped += d
            source = settings.acquisition
        todo = [(i, p) for i, p in zip(indices, points) if i not in done]
        results = objective([p for _, p in todo])
        for (i, p), (j, extra) in zip(todo, results):
            entry = {"index": i, "batch": b, "source": source, "x_unit": [float(v) for v in p],
                     "J": None if not np.isfinite(j) else float(j), "status": "ok" if np.isfinite(j) else "failed",
                     **extra}
            log.append(entry)
            entries.append(entry)
            done.add(i)
        entries.sort(key=lambda e: e["index"])
        if progress:
            progress(len(entries), settings.budget)
    return BOResult(entries, dropped, time.perf_counter() - t0)
