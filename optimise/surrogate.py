"""The stage-1 surrogate: a GPy GP on the objective, and its closed-form prediction for the acquisition search."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np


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

    def _kernel(self, x: np.ndarray, gradient: bool = True):
        if not gradient:
            # thousands of candidates at once: distances through one matrix product, no (m, n, d) tensors
            xs, ts = x / self._ell, self._x / self._ell
            r2 = (xs * xs).sum(1)[:, None] + (ts * ts).sum(1)[None, :] - 2.0 * xs @ ts.T
            r = np.sqrt(np.maximum(r2, 0.0))
            s5r = math.sqrt(5.0) * r
            return self._var * (1.0 + s5r + 5.0 * r * r / 3.0) * np.exp(-s5r), None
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
        k, dk = self._kernel(x, gradient)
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


def _model(x: np.ndarray, ys: np.ndarray):
    import GPy

    kernel = GPy.kern.Matern52(x.shape[1], ARD=True, lengthscale=0.3)
    model = GPy.models.GPRegression(x, ys, kernel, noise_var=1e-3)
    model.kern.lengthscale.constrain_bounded(1e-2, 1e2, warning=False)
    model.kern.variance.constrain_bounded(1e-3, 1e2, warning=False)
    model.Gaussian_noise.variance.constrain_bounded(1e-6, 0.5, warning=False)
    return model


def fit_surrogate(x: np.ndarray, j: np.ndarray, settings, rng: np.random.Generator,
                  failed: np.ndarray | None = None, start=None, optimise: bool = True) -> tuple[Surrogate, int]:
    """GPy GP (Matérn 5/2, ARD) on the (standardised, optionally log) objective; (surrogate, duplicates dropped).

    ``start`` (GPy's parameter array of an earlier fit) warm-starts one local
    optimisation instead of random restarts; with ``optimise=False`` the GP
    keeps those hyperparameters and only conditions on the new data — the
    cheap update between refits.
    """
    keep = unique_rows(x)
    dropped = len(x) - len(keep)
    x, y = x[keep], _transform(j[keep], settings.log_objective)
    mean, std = float(np.mean(y)), float(np.std(y))
    std = std if std > 1e-12 else 1.0  # a constant objective: the GP must not divide by zero
    ys = ((y - mean) / std)[:, None]
    model = _model(x, ys)
    with warnings.catch_warnings():
        # restarts from random hyperparameters overflow now and then; robust=True discards those
        warnings.simplefilter("ignore")
        if start is not None:
            model[:] = np.asarray(start, dtype=float)
            if optimise:
                model.optimize(max_iters=settings.warm_iters, messages=False)
        elif optimise:
            np.random.seed(int(rng.integers(2**31 - 1)))  # GPy's restarts draw from numpy's global generator
            model.optimize_restarts(num_restarts=settings.restarts, verbose=False, robust=True, messages=False,
                                    max_iters=300)
    return Surrogate(model, mean, std, np.zeros((0, x.shape[1])) if failed is None else failed), dropped
