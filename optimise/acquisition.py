"""Acquisition for stage 1: expected improvement (or LCB) on the surrogate, maximised inside the feasible box."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import minimize
from scipy.special import ndtr

from .surrogate import Surrogate


def acquisition(s: Surrogate, x: np.ndarray, best: float, settings,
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
        # scipy.special directly: scipy.stats' generic distribution machinery cost more than the GP here
        cdf, pdf = ndtr(z), np.exp(-0.5 * z * z) / np.sqrt(2.0 * np.pi)
        value = (best - mu) * cdf + sigma * pdf
        d_mu, d_sigma = -cdf, pdf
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


def maximise_acquisition(s: Surrogate, best: float, settings, feasible: Callable,
                         violation: Callable, rng: np.random.Generator, avoid: np.ndarray,
                         feasible_many: Callable | None = None, violation_many: Callable | None = None,
                         box: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Multi-start L-BFGS-B inside ``box`` (the trust region; default the unit cube); infeasible results are
    discarded.

    ``feasible_many`` / ``violation_many`` (vectorised ``feasible`` / ``violation``) screen many points in one call.
    """
    dim = avoid.shape[1]
    lo, hi = box if box is not None else (np.zeros(dim), np.ones(dim))
    many = violation_many or (lambda xs: np.array([violation(x) for x in xs]))
    # global candidates, and local ones around the best points: in many dimensions random
    # points almost never fall near the incumbent, where the improvement usually is
    n_local = settings.acq_candidates // 4
    order = np.argsort(s.y)[:3]
    centres = s.x[order]
    scales = np.array([0.02, 0.05, 0.15])
    local = centres[rng.integers(len(centres), size=n_local)] + \
        scales[rng.integers(3, size=n_local)][:, None] * rng.standard_normal((n_local, dim))
    cand = np.vstack([lo + (hi - lo) * rng.random((settings.acq_candidates, dim)), np.clip(local, lo, hi)])
    cand = cand[feasible_many(cand) if feasible_many else [feasible(c) for c in cand]]
    if len(cand) == 0 and box is not None:  # no feasible point in the trust region: search the whole cube
        return maximise_acquisition(s, best, settings, feasible, violation, rng, avoid, feasible_many,
                                    violation_many)
    values = acquisition(s, cand, best, settings)
    starts = cand[np.argsort(-values)[: settings.acq_starts]]

    def objective(x):
        value, grad = acquisition(s, x[None, :], best, settings, with_gradient=True)
        f, g = -float(value[0]), -grad[0]
        v = float(many(x[None, :])[0])
        if v > 0:  # a steep penalty outside the frequency band keeps the search inside it
            h = 1e-6
            dv = (many(x[None, :] + h * np.eye(dim)) - v) / h
            f, g = f + 1e3 * v * v, g + 2e3 * v * dv
        return f, g

    results = []
    for x0 in starts:
        r = minimize(objective, x0, jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                     options={"maxiter": settings.acq_iters})
        results.append((r.fun, np.clip(r.x, lo, hi)))
    results += [(-v, c) for v, c in zip(values, cand)]
    for _, x in sorted(results, key=lambda t: t[0]):
        if feasible(x) and (len(avoid) == 0 or np.min(np.max(np.abs(avoid - x), axis=1)) > 1e-6):
            return x
    raise RuntimeError("no feasible, new point found by the acquisition search")
