"""Smooth response models for stage 2: one GPy GP per calibration point, and their posteriors as CasADi SX.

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
from functools import cached_property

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

    def mean_variance(self, z, terms=None):
        """(mean, variance) of the noiseless prediction in the original units, as CasADi expressions.

        ``terms`` are :func:`training_terms` of ``z``, when several models on the same inputs share them.
        """
        return posterior(z, terms if terms is not None else training_terms(self.z_train, z), ca.DM(self.alpha),
                         ca.DM(self.chol_inv), self.bias, self.linear, self.matern_var, self.lengthscale, self.y_mean,
                         self.y_std)


def posterior(z, terms, alpha, chol_inv, bias, linear, matern_var, lengthscale, y_mean, y_std):
    """(mean, variance) of one Bias + Linear + Matérn 5/2 posterior at ``z``; the constants may be numbers or
    CasADi symbols (``PosteriorLayout`` passes them as parameters)."""
    sq_dist, dot_train = terms
    r = ca.sqrt(sq_dist + _R_EPS) / lengthscale
    s5r = math.sqrt(5.0) * r
    k = bias + linear * dot_train + matern_var * (1 + s5r + 5.0 / 3.0 * r * r) * ca.exp(-s5r)
    v = ca.mtimes(chol_inv, k)
    var = ca.fmax(bias + linear * ca.dot(z, z) + matern_var - ca.dot(v, v), 0.0)
    return y_mean + y_std * ca.mtimes(ca.transpose(alpha), k), y_std**2 * var


def training_terms(z_train: np.ndarray, z):
    """(‖z − z_i‖², z_i·z) for every training input z_i: what the kernel needs of z, as CasADi columns."""
    zt = ca.DM(z_train)  # n × d
    diff = zt - ca.mtimes(ca.DM.ones(z_train.shape[0], 1), ca.transpose(z))
    return ca.sum2(diff * diff), ca.mtimes(zt, z)


def casadi_function(model, name: str = "gp") -> ca.Function:
    """``f(z) -> (mean, variance)`` of one fitted GPy model (Bias + Linear + Matérn 5/2)."""
    return joint_function([ClosedForm.of(model)], name)


def joint_function(forms, name: str = "gps") -> ca.Function:
    """``f(z) -> (means, variances)`` of several posteriors (``ClosedForm``) on the same inputs, as one SX function.

    The distances to the training inputs are computed once for all models.
    The stage-2 NLP uses :class:`PosteriorLayout` (the same posteriors with
    their constants as parameters); this function is their reference.
    """
    z_train = forms[0].z_train
    if any(f.z_train.shape != z_train.shape or np.any(f.z_train != z_train) for f in forms):
        raise ValueError("joint_function needs models fitted on the same training inputs")
    z = ca.SX.sym("z", z_train.shape[1])
    terms = training_terms(z_train, z)
    pairs = [f.mean_variance(z, terms) for f in forms]
    return ca.Function(name, [z], [ca.vertcat(*(m for m, _ in pairs)), ca.vertcat(*(v for _, v in pairs))],
                       ["z"], ["mean", "variance"])


@dataclass(frozen=True)
class PosteriorLayout:
    """The posteriors of ``responses`` GPs on at most ``capacity`` shared training inputs, every constant a
    parameter ``theta``: one CasADi function, hence one Ipopt set-up, serves every verify iteration of a stage
    (each iteration adds a training point and refits; building the solver anew cost a second each time).

    Unused training slots are padded with zeros in the weights (α and the inverse Cholesky factor), so they
    add exact zeros: the values equal :func:`joint_function`'s.
    """

    responses: int
    capacity: int
    dim: int

    @property
    def size(self) -> int:
        n = self.capacity
        return n * self.dim + self.responses * (n + n * n + 6)

    @cached_property
    def function(self) -> ca.Function:
        """``f(z, theta) -> (means, variances)``."""
        n, d = self.capacity, self.dim
        z, theta = ca.SX.sym("z", d), ca.SX.sym("theta", self.size)
        z_train = ca.reshape(theta[: n * d], n, d)
        diff = z_train - ca.mtimes(ca.DM.ones(n, 1), ca.transpose(z))
        terms = (ca.sum2(diff * diff), ca.mtimes(z_train, z))
        means, variances, at = [], [], n * d
        for _ in range(self.responses):
            alpha = theta[at: at + n]
            chol_inv = ca.reshape(theta[at + n: at + n + n * n], n, n)
            scalars = tuple(theta[at + n + n * n + i] for i in range(6))  # bias, linear, Matérn variance, ℓ, y mean, y std
            at += n + n * n + 6
            mean, var = posterior(z, terms, alpha, chol_inv, *scalars)
            means.append(mean)
            variances.append(var)
        return ca.Function("gp_posteriors", [z, theta], [ca.vertcat(*means), ca.vertcat(*variances)],
                           ["z", "theta"], ["mean", "variance"])

    def pack(self, forms) -> np.ndarray:
        """``theta`` of posteriors fitted on the same (at most ``capacity``) inputs."""
        n, z_train = self.capacity, forms[0].z_train
        if len(forms) != self.responses or len(z_train) > n or z_train.shape[1] != self.dim:
            raise ValueError(f"PosteriorLayout({self.responses}, {n}, {self.dim}) cannot hold {len(forms)} "
                             f"posteriors on {z_train.shape} inputs")
        padded = np.zeros((n, self.dim))
        padded[: len(z_train)] = z_train
        parts = [padded.ravel(order="F")]  # CasADi reshapes column-major
        for f in forms:
            if f.z_train.shape != z_train.shape or np.any(f.z_train != z_train):
                raise ValueError("PosteriorLayout needs posteriors fitted on the same training inputs")
            alpha, chol_inv = np.zeros(n), np.zeros((n, n))
            alpha[: len(f.alpha)] = f.alpha
            chol_inv[: len(f.alpha), : len(f.alpha)] = f.chol_inv
            parts += [alpha, chol_inv.ravel(order="F"),
                      [f.bias, f.linear, f.matern_var, f.lengthscale, f.y_mean, f.y_std]]
        return np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts])
