"""The stage-2 NLP (CasADi/Ipopt): knot factors minimising Σ (y_k − limit)² with hard y_k ≥ limit.

The y_k are smooth models (CasADi functions ``z -> (mean, variance)``, in
practice the closed-form GPs of ``gp.py``) of the responses over the unit
cube of the knot box, seen through ``z = 2u − 1``.  The hard constraints are
``mean_k − κ·σ_k ≥ limit + margin + tighten_k``: ``κ`` makes them robust to
the model's spread, ``tighten_k`` is raised by the verify loop wherever a
simulated optimum fell short.  The curve constraints are linear in the
factors ``c = lower + u·span``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .knots import LinearConstraints


@dataclass(frozen=True)
class NlpProblem:
    # z -> (mean, variance) of one calibration point each, or of several at once (column vectors)
    models: tuple[ca.Function, ...]
    curves: LinearConstraints  # on the knot factors c
    lower: np.ndarray  # c at u = 0
    span: np.ndarray  # dc/du
    limit: float = 0.9
    margin: float = 0.0
    kappa: float = 0.0
    # numeric second input of every model (``PosteriorLayout.pack``), or None for models of z alone; with
    # it the solver is a function of the model data and ``solve`` can reuse it through ``cache``
    parameters: np.ndarray | None = None

    @property
    def responses(self) -> int:
        """How many modelled responses (hard constraints) the models give together."""
        return sum(int(m.size1_out(0)) for m in self.models)


@dataclass(frozen=True)
class NlpSolution:
    unit: np.ndarray
    predicted: np.ndarray  # model means at the optimum
    spread: np.ndarray  # model standard deviations there
    objective: float  # Σ (mean − limit)²
    status: str  # Ipopt's return status
    iterations: int

    @property
    def success(self) -> bool:
        return self.status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def _expressions(problem: NlpProblem, u, theta=None):
    z = 2 * u - 1
    means, sds = [], []
    for model in problem.models:
        mean, var = model(z) if theta is None else model(z, theta)
        means.append(mean)
        sds.append(ca.sqrt(var + 1e-16))  # the tiny floor keeps d sqrt finite where the variance is 0
    return ca.vertcat(*means), ca.vertcat(*sds)


def binding_curves(problem: NlpProblem) -> LinearConstraints:
    """The curve constraints a point of the unit cube can violate (the others hold everywhere in it)."""
    return problem.curves.binding_in(problem.lower, problem.lower + problem.span)


def build(problem: NlpProblem):
    """(solver, report function) of the NLP in the unit cube; the solver takes p = [tighten offsets; model
    parameters], the report function (u, model parameters) -> (means, standard deviations)."""
    n = len(problem.lower)
    u = ca.SX.sym("u", n)
    tighten = ca.SX.sym("tighten", problem.responses)
    theta = None if problem.parameters is None else ca.SX.sym("theta", len(problem.parameters))
    mean, sd = _expressions(problem, u, theta)
    c = ca.DM(problem.lower) + ca.DM(problem.span) * u
    curves = binding_curves(problem)
    # without κ the variances stay out of the graph: they are the larger part of each posterior
    robust = mean - problem.kappa * sd if problem.kappa else mean
    g = ca.vertcat(robust - tighten, ca.mtimes(ca.DM(curves.matrix), c))
    f = ca.sumsqr(mean - problem.limit)
    # limited-memory (BFGS) Hessian: the exact Hessian of 16 GP posteriors over ~100 points in 44 knot
    # factors is a large SX graph whose construction cost more than the whole solve
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": 500,
            "ipopt.tol": 1e-10, "ipopt.acceptable_tol": 1e-7, "ipopt.hessian_approximation": "limited-memory"}
    p = tighten if theta is None else ca.vertcat(tighten, theta)
    solver = ca.nlpsol("stage2", "ipopt", {"x": u, "p": p, "f": f, "g": g}, opts)
    report = ca.Function("report", [u, theta if theta is not None else ca.SX(0, 1)], [mean, sd])
    return solver, report


def _structure(problem: NlpProblem) -> tuple:
    """What the solver's expressions and its constraint rows depend on, besides the numbers passed at each
    call (the models themselves are checked by identity: the cache keeps them alive)."""
    c = problem.curves
    return (tuple(id(m) for m in problem.models), None if problem.parameters is None else len(problem.parameters),
            problem.kappa, problem.limit, problem.lower.tobytes(), problem.span.tobytes(), c.matrix.tobytes(),
            c.lower.tobytes(), c.upper.tobytes())


def solve(problem: NlpProblem, start_unit, tighten, radius: float = 1.0, cache: dict | None = None) -> NlpSolution:
    """Ipopt from ``start_unit`` within ``radius`` of it (a trust region in the unit cube, cut to the cube).

    ``cache`` (a dict the caller keeps) holds solvers by problem structure: a problem that differs only in
    its model parameters reuses the solver built for the first.
    """
    key = _structure(problem)
    hit = cache.get(key) if cache is not None else None
    if hit is not None and all(a is b for a, b in zip(hit[2], problem.models)):
        solver, report = hit[0], hit[1]
    else:
        solver, report = build(problem)
        if cache is not None:
            cache[key] = (solver, report, problem.models)
    theta = np.zeros(0) if problem.parameters is None else np.asarray(problem.parameters, dtype=float)
    start_unit = np.clip(np.asarray(start_unit, dtype=float), 0.0, 1.0)
    m = problem.responses
    curves = binding_curves(problem)
    lbg = np.concatenate([np.full(m, problem.limit + problem.margin), curves.lower])
    ubg = np.concatenate([np.full(m, np.inf), curves.upper])
    res = solver(x0=start_unit, p=np.concatenate([np.asarray(tighten, dtype=float), theta]),
                 lbx=np.maximum(start_unit - radius, 0.0), ubx=np.minimum(start_unit + radius, 1.0), lbg=lbg, ubg=ubg)
    stats = solver.stats()
    unit = np.clip(np.asarray(res["x"]).ravel(), 0.0, 1.0)
    mean, sd = (np.asarray(v).ravel() for v in report(unit, theta))
    return NlpSolution(unit, mean, sd, float(np.sum((mean - problem.limit) ** 2)), str(stats["return_status"]),
                       int(stats.get("iter_count", 0)))


def objective_gradient(problem: NlpProblem, unit) -> np.ndarray:
    """d(Σ (mean − limit)²)/du at ``unit``: exact, through the models (a test checks it is not silently zero)."""
    u = ca.SX.sym("u", len(problem.lower))
    theta = None if problem.parameters is None else ca.DM(np.asarray(problem.parameters, dtype=float))
    mean, _ = _expressions(problem, u, theta)
    f = ca.sumsqr(mean - problem.limit)
    return np.asarray(ca.Function("grad", [u], [ca.gradient(f, u)])(unit)).ravel()
