"""The stage-1 surrogate: GPy fits a GP's hyperparameters on the objective; the posterior is kept in closed form.

GPy (Matérn 5/2, ARD, Gaussian noise) fits the hyperparameters, in a worker
process when the loop has one.  Everything the acquisition search needs —
conditioning on the data, on pending points, prediction and its gradient —
is the posterior written out from those hyperparameters
(``μ = k(x)ᵀα``, ``v = σ² − k(x)ᵀ K⁻¹ k(x)``, ``K = k(X, X) + σₙ² I``),
which a test checks against GPy's ``predict_noiseless``.  Building a GPy
model only to condition it cost more than the whole acquisition search.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import cho_solve

from .threads import single_thread_blas

#: GPy's exact inference adds this to the noise variance on the diagonal (ExactGaussianInference.DEFAULT_JITTER):
#: the posterior here is GPy's, so it does too
GPY_JITTER = 1e-8


def _matern52(a: np.ndarray, b: np.ndarray, variance: float, ell: np.ndarray) -> np.ndarray:
    """k(a_i, b_j) for many points at once: distances through one matrix product, no (m, n, d) tensors.

    In place where it can be: the 2 500 candidates of every proposal made this the largest single cost
    of the acquisition search.
    """
    xs, ts = a / ell, b / ell
    s = xs @ ts.T
    s *= -2.0
    s += (xs * xs).sum(1)[:, None]
    s += (ts * ts).sum(1)[None, :]
    np.maximum(s, 0.0, out=s)
    np.sqrt(s, out=s)
    s *= math.sqrt(5.0)  # √5·r
    e = np.exp(np.negative(s))
    k = s * s
    k *= 1.0 / 3.0  # (√5·r)²/3 = 5r²/3
    k += s
    k += 1.0
    k *= e
    k *= variance
    return k


def _cholesky(k: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor, with GPy's growing jitter when rounding makes ``k`` indefinite."""
    jitter = 0.0
    for _ in range(6):
        try:
            return np.linalg.cholesky(k + jitter * np.eye(len(k)))
        except np.linalg.LinAlgError:
            jitter = 1e-6 * float(np.mean(np.diag(k))) if jitter == 0.0 else 10.0 * jitter
    raise np.linalg.LinAlgError("the GP's covariance is not positive definite, even with jitter")


@dataclass
class Surrogate:
    """The GP posterior on (x, standardised y) with fixed hyperparameters ``params`` (GPy's ``param_array``:
    Matérn variance, one lengthscale per input, noise variance)."""

    x: np.ndarray  # (n, d)
    y: np.ndarray  # (n,), standardised (log) objective
    params: np.ndarray
    y_mean: float
    y_std: float
    failed: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))

    def __post_init__(self):
        self.x = np.asarray(self.x, dtype=float)
        self.y = np.asarray(self.y, dtype=float).ravel()
        self.params = np.asarray(self.params, dtype=float)
        self._var = float(self.params[0])
        self._ell = self.params[1:-1] * np.ones(self.x.shape[1])
        self._factor()

    def _factor(self) -> None:
        noise = float(self.params[-1]) + GPY_JITTER
        k = _matern52(self.x, self.x, self._var, self._ell) + noise * np.eye(len(self.x))
        self._chol = _cholesky(k)
        self._alpha = cho_solve((self._chol, True), self.y)
        self._winv = cho_solve((self._chol, True), np.eye(len(self.x)))

    @property
    def best(self) -> float:
        """The smallest standardised objective in the data."""
        return float(np.min(self.y))

    def condition_on(self, x: np.ndarray, value: float) -> None:
        """Add one observation (a pending point's assumed value): same hyperparameters, new posterior."""
        self.x = np.vstack([self.x, np.asarray(x, dtype=float)[None, :]])
        self.y = np.append(self.y, float(value))
        self._factor()

    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mu, var, _, _ = self.predict_with_gradient(x, gradient=False)
        return mu, np.sqrt(np.maximum(var, 1e-18))

    def predict_with_gradient(self, x: np.ndarray, gradient: bool = True):
        """(μ, variance, dμ/dx, dvariance/dx) of the latent function on the standardised scale."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if gradient and len(x) == 1:
            return self._one_with_gradient(x[0])
        if not gradient:
            k = _matern52(x, self.x, self._var, self._ell)
            return k @ self._alpha, np.maximum(self._var - np.einsum("mn,mn->m", k @ self._winv, k), 1e-18), None, None
        diff = (x[:, None, :] - self.x[None, :, :]) / self._ell  # (m, n, d)
        r = np.sqrt(np.maximum((diff**2).sum(-1), 0.0))
        s5r = math.sqrt(5.0) * r
        e = np.exp(-s5r)
        k = self._var * (1.0 + s5r + 5.0 * r * r / 3.0) * e
        dk = -(5.0 / 3.0) * self._var * ((1.0 + s5r) * e)[:, :, None] * diff / self._ell  # dk/dx
        wk = k @ self._winv
        var = np.maximum(self._var - np.einsum("mn,mn->m", wk, k), 1e-18)
        return k @ self._alpha, var, np.einsum("mnd,n->md", dk, self._alpha), -2.0 * np.einsum("mnd,mn->md", dk, wk)

    def _one_with_gradient(self, x: np.ndarray):
        # one point, as the acquisition's L-BFGS-B asks ~20 000 times per run: 2-D arrays, no einsum over 3-D
        diff = (x - self.x) / self._ell  # (n, d)
        r = np.sqrt(np.maximum(np.einsum("nd,nd->n", diff, diff), 0.0))
        s5r = math.sqrt(5.0) * r
        e = np.exp(-s5r)
        k = self._var * (1.0 + s5r + 5.0 * r * r / 3.0) * e
        dk = (-(5.0 / 3.0) * self._var * (1.0 + s5r) * e)[:, None] * diff / self._ell  # (n, d)
        wk = self._winv @ k  # K⁻¹ is symmetric
        var = max(self._var - float(k @ wk), 1e-18)
        return (np.array([k @ self._alpha]), np.array([var]), (self._alpha @ dk)[None, :],
                (-2.0 * (wk @ dk))[None, :])


def _transform(j: np.ndarray, log: bool) -> np.ndarray:
    return np.log(np.maximum(j, 1e-12)) if log else j


def unique_rows(x: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Indices of the first occurrence of each distinct row."""
    x = np.asarray(x, dtype=float)
    x = x[:, None] if x.ndim == 1 else x
    # all pairwise max-norm distances at once, then the same greedy pass as row by row (O(n) numpy calls)
    close = np.max(np.abs(x[:, None, :] - x[None, :, :]), axis=-1, initial=0.0) <= tol
    kept = np.zeros(len(x), dtype=bool)
    for i in range(len(x)):
        kept[i] = not np.any(close[i, :i] & kept[:i])
    return np.flatnonzero(kept)


def _standardised(x: np.ndarray, j: np.ndarray, settings) -> tuple[np.ndarray, np.ndarray, float, float, int]:
    """(unique x, standardised transformed J, mean, std, duplicates dropped)."""
    keep = unique_rows(x)
    x, y = x[keep], _transform(j[keep], settings.log_objective)
    mean, std = float(np.mean(y)), float(np.std(y))
    std = std if std > 1e-12 else 1.0  # a constant objective: the GP must not divide by zero
    return x, (y - mean) / std, mean, std, len(j) - len(keep)


def _gpy_fit(x: np.ndarray, ys: np.ndarray, settings, rng: np.random.Generator, start=None) -> np.ndarray:
    """GPy's maximum-likelihood hyperparameters (``param_array``) on standardised data."""
    import GPy

    kernel = GPy.kern.Matern52(x.shape[1], ARD=True, lengthscale=0.3)
    model = GPy.models.GPRegression(x, ys[:, None], kernel, noise_var=1e-3)
    model.kern.lengthscale.constrain_bounded(1e-2, 1e2, warning=False)
    model.kern.variance.constrain_bounded(1e-3, 1e2, warning=False)
    model.Gaussian_noise.variance.constrain_bounded(1e-6, 0.5, warning=False)
    with warnings.catch_warnings():
        # restarts from random hyperparameters overflow now and then; robust=True discards those
        warnings.simplefilter("ignore")
        if start is not None:
            model[:] = np.asarray(start, dtype=float)
            model.optimize(max_iters=settings.warm_iters, messages=False)
        else:
            np.random.seed(int(rng.integers(2**31 - 1)))  # GPy's restarts draw from numpy's global generator
            model.optimize_restarts(num_restarts=settings.restarts, verbose=False, robust=True, messages=False,
                                    max_iters=300)
    return np.array(model.param_array, dtype=float)


def fit_surrogate(x: np.ndarray, j: np.ndarray, settings, rng: np.random.Generator,
                  failed: np.ndarray | None = None, start=None, optimise: bool = True) -> tuple[Surrogate, int]:
    """The GP on the (standardised, optionally log) objective; (surrogate, duplicates dropped).

    With ``optimise`` GPy fits the hyperparameters (from ``start``, GPy's
    parameter array of an earlier fit, or from the default start with
    random restarts); without, the GP keeps ``start`` and only conditions on
    the data — the cheap update between refits.
    """
    if not optimise and start is None:
        raise ValueError("fit_surrogate: hyperparameters (start) are needed when they are not fitted")
    x, ys, mean, std, dropped = _standardised(np.asarray(x, dtype=float), np.asarray(j, dtype=float), settings)
    params = _gpy_fit(x, ys, settings, rng, start) if optimise else np.asarray(start, dtype=float)
    return Surrogate(x, ys, params, mean, std, np.zeros((0, x.shape[1])) if failed is None else failed), dropped


def fit_hyperparameters(x: np.ndarray, j: np.ndarray, settings, seed: list[int], start=None) -> list[float]:
    """GPy's fitted hyperparameters (``param_array``) of the GP on (x, J): a task for a worker process.

    A deterministic function of its arguments (``seed`` seeds GPy's restarts), so a refit computed in a
    worker, in this process or again after a resume is the same.
    """
    with single_thread_blas():  # beside the simulations on the same cores
        x, ys, _, _, _ = _standardised(np.asarray(x, dtype=float), np.asarray(j, dtype=float), settings)
        return [float(v) for v in _gpy_fit(x, ys, settings, np.random.default_rng(seed), start)]
