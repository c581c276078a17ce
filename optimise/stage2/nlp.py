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
    models: tuple[ca.Function, ...]  # one per calibration point: z -> (mean, variance)
    curves: LinearConstraints  # on the knot factors c
    lower: np.ndarray  # c at u = 0
    span: np.ndarray  # dc/du
    limit: float = 0.9
    margin: float = 0.0
    kappa: float = 0.0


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


def _expressions(problem: NlpProblem, u):
    z = 2 * u - 1
    means, sds = [], []
    for model in problem.models:
        mean, var = model(z)
        means.append(mean)
        sds.append(ca.sqrt(var + 1e-16))  # the tiny floor keeps d sqrt finite where the variance is 0
    return ca.vertcat(*means), ca.vertcat(*sds)


def build(problem: NlpProblem):
    """(solver, bound function) of the NLP in the unit cube; the solver takes p = tighten offsets."""
    n = len(problem.lower)
    u = ca.SX.sym("u", n)
    tighten = ca.SX.sym("tighten", len(problem.models))
    mean, sd = _expressions(problem, u)
    c = ca.DM(problem.lower) + ca.DM(problem.span) * u
    g = ca.vertcat(mean - problem.kappa * sd - tighten, ca.mtimes(ca.DM(problem.curves.matrix), c))
    f = ca.sumsqr(mean - problem.limit)
    # limited-memory (BFGS) Hessian: the exact Hessian of 16 GP posteriors over ~100 points in 44 knot
    # factors is a large SX graph whose construction cost more than the whole solve
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": 500,
            "ipopt.tol": 1e-10, "ipopt.acceptable_tol": 1e-7, "ipopt.hessian_approximation": "limited-memory"}
    solver = ca.nlpsol("stage2", "ipopt", {"x": u, "p": tighten, "f": f, "g": g}, opts)
    report = ca.Function("report", [u], [mean, sd])
    return solver, report


def solve(problem: NlpProblem, start_unit, tighten, radius: float = 1.0) -> NlpSolution:
    """Ipopt from ``start_unit`` within ``radius`` of it (a trust region in the unit cube, cut to the cube)."""
    solver, report = build(problem)
    start_unit = np.clip(np.asarray(start_unit, dtype=float), 0.0, 1.0)
    m = len(problem.models)
    lbg = np.concatenate([np.full(m, problem.limit + problem.margin), problem.curves.lower])
    ubg = np.concatenate([np.full(m, np.inf), problem.curves.upper])
    res = solver(x0=start_unit, p=np.asarray(tighten, dtype=float), lbx=np.maximum(start_unit - radius, 0.0),
                 ubx=np.minimum(start_unit + radius, 1.0), lbg=lbg, ubg=ubg)
    stats = solver.stats()
    unit = np.clip(np.asarray(res["x"]).ravel(), 0.0, 1.0)
    mean, sd = (np.asarray(v).ravel() for v in report(unit))
    return NlpSolution(unit, mean, sd, float(np.sum((mean - problem.limit) ** 2)), str(stats["return_status"]),
                       int(stats.get("iter_count", 0)))


def objective_gradient(problem: NlpProblem, unit) -> np.ndarray:
    """d(Σ (mean − limit)²)/du at ``unit``: exact, through the models (a test checks it is not silently zero)."""
    u = ca.SX.sym("u", len(problem.lower))
    mean, _ = _expressions(problem, u)
    f = ca.sumsqr(mean - problem.limit)
    return np.asarray(ca.Function("grad", [u], [ca.gradient(f, u)])(unit)).ravel()
