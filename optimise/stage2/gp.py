"""Smooth response models for stage 2: one GPy GP per calibration point, and its posterior as CasADi SX.

The kernel is ``Bias + Linear + Matérn 5/2`` on inputs centred at the
stage-1 point (``z = 2u − 1`` of the unit cube of the knot box): near the
stage-1 vehicle the responses are close to linear in the knot factors (a
change of a few per cent in a coefficient curve), so the linear part carries
the trend and the Matérn part the curvature, with five hyperparameters
however many knots there are — fitted in a fraction of a second on ~100
points where an ARD kernel in 44 dimensions would need far more data.

The CasADi form is the posterior written out from the fitted model (kernel
hyperparameters, training inputs, ``woodbury_vector`` for the mean, the
inverse of ``woodbury_chol`` for the variance, and GPy's output
standardisation), so Ipopt gets exact derivatives and the expressions can be
code-generated.  A ``casadi.Callback`` around GPy would have neither.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.linalg import solve_triangular

# r = sqrt(r² + ε): at a training point r = 0 and d sqrt/dr² is infinite; the tiny ε keeps the
# derivative finite (0 · large = 0) and changes no value above 1e-15
_R_EPS = 1e-30


@dataclass(frozen=True)
class GPFit:
    """The fitted GPy model of one calibration point, and its hyperparameters (for warm starts and the log)."""

    model: object
    hyper: tuple[float, ...]  # GPy's param_array: bias, linear, Matérn variance, lengthscale, noise


def _new_model(z: np.ndarray, y: np.ndarray):
    import GPy

    dim = z.shape[1]
    kernel = GPy.kern.Bias(dim) + GPy.kern.Linear(dim) + GPy.kern.Matern52(dim, lengthscale=1.0)
    model = GPy.models.GPRegression(z, y[:, None], kernel, normalizer=True)
    # the simulations are deterministic: the noise only regularises (and keeps the Cholesky factor healthy)
    model.Gaussian_noise.variance.constrain_bounded(1e-8, 1e-2, warning=False)
    model.kern.Mat52.lengthscale.constrain_bounded(0.05, 100.0, warning=False)
    model.kern.Mat52.variance.constrain_bounded(1e-6, 1e2, warning=False)
    model.kern.linear.variances.constrain_bounded(1e-8, 1e2, warning=False)
    model.kern.bias.variance.constrain_bounded(1e-6, 1e2, warning=False)
    return model


def initial_hyper(dim: int) -> tuple[float, ...]:
    """A start that suits standardised, nearly linear responses: most variance in the linear part."""
    return (0.5, 1.0 / dim, 0.05, 2.0, 1e-4)


def fit(z: np.ndarray, y: np.ndarray, start: tuple[float, ...] | None = None, max_iters: int = 200) -> GPFit:
    """GPy fit of one response: one local optimisation of the marginal likelihood from ``start``.

    ``start`` is the previous fit's hyperparameters (a warm start) or None for
    :func:`initial_hyper`.  No random restarts: the fit is a deterministic
    function of (data, start), so a resumed run refits exactly what an
    uninterrupted one did, and the kernel has few hyperparameters whose
    scales are known after standardisation.
    """
    z = np.asarray(z, dtype=float)
    model = _new_model(z, np.asarray(y, dtype=float))
    model[:] = np.asarray(start if start is not None else initial_hyper(z.shape[1]), dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # GPy warns when a bounded parameter starts on its bound
        model.optimize(max_iters=max_iters, messages=False)
    return GPFit(model, tuple(float(v) for v in model.param_array))


def rebuild(z: np.ndarray, y: np.ndarray, hyper) -> object:
    """The GPy model of ``fit`` with known hyperparameters (no optimisation): what a worker fitted."""
    model = _new_model(np.asarray(z, dtype=float), np.asarray(y, dtype=float))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model[:] = np.asarray(hyper, dtype=float)
    return model


@dataclass(frozen=True)
class ClosedForm:
    """The posterior of one GPy model in closed form: constants for ``mean_variance``."""

    z_train: np.ndarray
    alpha: np.ndarray
    chol_inv: np.ndarray
    bias: float
    linear: float
    matern_var: float
    lengthscale: float
    y_mean: float
    y_std: float

    @classmethod
    def of(cls, model) -> ClosedForm:
        kern = model.kern
        chol = np.asarray(model.posterior.woodbury_chol)
        norm = model.normalizer
        return cls(np.asarray(model.X, dtype=float), np.asarray(model.posterior.woodbury_vector).ravel(),
                   solve_triangular(chol, np.eye(len(chol)), lower=True),
                   float(kern.bias.variance[0]), float(kern.linear.variances[0]), float(kern.Mat52.variance[0]),
                   float(kern.Mat52.lengthscale[0]),
                   float(np.ravel(norm.mean)[0]) if norm is not None else 0.0,
                   float(np.ravel(norm.std)[0]) if norm is not None else 1.0)

    def kernel_column(self, z):
        """k(z, Z_train) as a CasADi column (z: SX/MX/DM column of the input dimension)."""
        zt = ca.DM(self.z_train)  # n × d
        n = self.z_train.shape[0]
        ones = ca.DM.ones(n, 1)
        diff = zt - ca.mtimes(ones, ca.transpose(z))
        r = ca.sqrt(ca.sum2(diff * diff) + _R_EPS) / self.lengthscale
        s5r = math.sqrt(5.0) * r
        matern = self.matern_var * (1 + s5r + 5.0 / 3.0 * r * r) * ca.exp(-s5r)
        return self.bias + self.linear * ca.mtimes(zt, z) + matern

    def mean_variance(self, z):
        """(mean, variance) of the noiseless prediction in the original units, as CasADi expressions."""
        k = self.kernel_column(z)
        mu = ca.mtimes(ca.DM(self.alpha).T, k)
        v = ca.mtimes(ca.DM(self.chol_inv), k)
        kzz = self.bias + self.linear * ca.dot(z, z) + self.matern_var
        var = ca.fmax(kzz - ca.dot(v, v), 0.0)
        return self.y_mean + self.y_std * mu, self.y_std**2 * var


def casadi_function(model, name: str = "gp") -> ca.Function:
    """``f(z) -> (mean, variance)`` of one fitted GPy model (Bias + Linear + Matérn 5/2)."""
    form = ClosedForm.of(model)
    z = ca.SX.sym("z", form.z_train.shape[1])
    mu, var = form.mean_variance(z)
    return ca.Function(name, [z], [mu, var], ["z"], ["mean", "variance"])
