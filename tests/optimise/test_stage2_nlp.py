"""Stage 2's pieces without the vehicle model: the closed-form GP, the knot constraints and the NLP."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest
from crosswind.optimise.stage2 import gp
from crosswind.optimise.stage2.knots import DENSE_GRID_DEG, curve_constraints, knot_space, knotted_vehicle
from crosswind.optimise.stage2.nlp import NlpProblem, objective_gradient, solve
from crosswind.symbolic import splines


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(3)
    z = rng.uniform(-1, 1, (40, 6))
    y = 0.9 + z @ np.array([0.02, -0.01, 0.005, 0.0, 0.03, -0.004]) + 0.003 * np.sin(3 * z[:, 0]) * z[:, 1]
    return z, y, gp.fit(z, y)


def test_casadi_gp_equals_gpy_noiseless_prediction(fitted):
    z, _, fit = fitted
    f = gp.casadi_function(fit.model)
    rng = np.random.default_rng(4)
    query = np.vstack([rng.uniform(-1.2, 1.2, (12, 6)), z[:3]])  # include training points (r = 0)
    mean, var = fit.model.predict_noiseless(query)
    for q, m, v in zip(query, mean[:, 0], var[:, 0]):
        cm, cv = (float(a) for a in f(q))
        assert abs(cm - m) < 1e-8
        assert abs(cv - v) < 1e-8


def test_joint_gp_function_equals_each_model_alone(fitted):
    """The NLP's one function of all models (shared distances) gives every model's own mean and variance."""
    z, y, fit = fitted
    other = gp.fit(z, 0.9 - 0.5 * (y - 0.9) ** 2 * 40 + 0.01 * z[:, 2])
    joint = gp.joint_function([gp.ClosedForm.of(fit.model), gp.ClosedForm.of(other.model)])
    alone = [gp.casadi_function(fit.model), gp.casadi_function(other.model)]
    for q in np.random.default_rng(5).uniform(-1.1, 1.1, (6, 6)):
        means, variances = (np.asarray(v).ravel() for v in joint(q))
        for k, f in enumerate(alone):
            m, v = (float(a) for a in f(q))
            assert abs(means[k] - m) < 1e-12 and abs(variances[k] - v) < 1e-12
    assert abs(means[0] - means[1]) > 1e-3  # two different models, not one twice
    with pytest.raises(ValueError, match="same training inputs"):
        gp.joint_function([gp.ClosedForm.of(fit.model), gp.ClosedForm.of(gp.fit(z[:-1], y[:-1]).model)])


def test_parametric_posteriors_equal_the_fitted_ones_with_padding_and_reuse_one_solver(fitted):
    """The stage's one model function (constants as parameters, unused slots padded) gives the same means
    and variances; a second problem with other numbers reuses the solver."""
    z, y, fit = fitted
    other = gp.fit(z, 0.9 + 0.02 * z[:, 1] - 0.01 * z[:, 3] ** 2)
    forms = [gp.ClosedForm.of(fit.model), gp.ClosedForm.of(other.model)]
    joint = gp.joint_function(forms)
    layout = gp.PosteriorLayout(2, len(z) + 7, z.shape[1])
    theta = layout.pack(forms)
    for q in np.random.default_rng(6).uniform(-1.1, 1.1, (5, 6)):
        for a, b in zip(joint(q), layout.function(q, theta)):
            assert np.allclose(np.asarray(a), np.asarray(b), rtol=1e-12, atol=1e-14)
    with pytest.raises(ValueError, match="cannot hold"):
        gp.PosteriorLayout(2, len(z) - 1, z.shape[1]).pack(forms)
    start = np.full(6, 0.5)
    lo, hi = np.full(6, 0.96), np.full(6, 1.04)
    box = np.vstack([lo, hi])
    from crosswind.optimise.stage2.knots import LinearConstraints
    free = LinearConstraints(np.zeros((0, 6)), np.zeros(0), np.zeros(0), ())
    cache: dict = {}
    problem = NlpProblem((layout.function,), free, box[0], box[1] - box[0], parameters=theta)
    first = solve(problem, start, np.zeros(2), 1.0, cache)
    # other data altogether (one more point, other responses): the cached solver must use the new numbers
    z2 = np.vstack([z, np.full(6, 0.3)])
    refit = [gp.ClosedForm.of(gp.fit(z2, 0.92 - 0.03 * z2[:, k]).model) for k in (0, 4)]
    changed = dataclasses.replace(problem, parameters=layout.pack(refit))
    again = solve(changed, start, np.zeros(2), 1.0, cache)
    fresh = solve(changed, start, np.zeros(2), 1.0)
    assert len(cache) == 1 and first.success and again.success
    assert np.allclose(first.predicted, np.asarray(joint(2 * first.unit - 1)[0]).ravel(), atol=1e-10)
    assert np.allclose(again.unit, fresh.unit, atol=1e-9) and np.allclose(again.predicted, fresh.predicted)
    assert np.max(np.abs(again.unit - first.unit)) > 1e-3  # and the new numbers moved the optimum


def test_only_rows_the_box_can_violate_are_kept():
    """A linear row's extremes over a box are at its corners: the kept rows are exactly those some corner breaks."""
    from itertools import product

    from crosswind.optimise.stage2.knots import LinearConstraints

    rng = np.random.default_rng(8)
    matrix = rng.normal(size=(60, 3)) * (rng.random((60, 3)) < 0.7)
    lower, upper = rng.uniform(-2.0, 0.0, 60), rng.uniform(0.0, 2.0, 60)
    lower[:5] = upper[:5] = 0.1  # equality rows
    rows = LinearConstraints(matrix, lower, upper, tuple(f"r{i}" for i in range(60)))
    lo, hi = np.array([0.2, -0.5, 0.0]), np.array([0.9, 0.4, 1.5])
    values = matrix @ np.array(list(product(*zip(lo, hi)))).T  # (rows, corners)
    breakable = np.any((values < lower[:, None] - 1e-12) | (values > upper[:, None] + 1e-12), axis=1)
    kept = rows.binding_in(lo, hi)
    assert set(kept.labels) == {f"r{i}" for i in np.flatnonzero(breakable)}
    assert 0 < len(kept.labels) < 60 and all(f"r{i}" in kept.labels for i in range(5) if np.any(matrix[i]))
    assert rows.binding_in(hi, lo).labels == kept.labels  # the corners in either order
    empty = LinearConstraints(np.zeros((0, 3)), np.zeros(0), np.zeros(0), ())
    assert empty.binding_in(lo, hi).matrix.shape == (0, 3)


def test_gp_derivatives_are_finite_at_a_training_point(fitted):
    z, _, fit = fitted
    f = gp.casadi_function(fit.model)
    s = ca.SX.sym("z", 6)
    mean, var = f(s)
    jac = ca.Function("j", [s], [ca.jacobian(ca.vertcat(mean, var), s)])(z[0])
    assert np.all(np.isfinite(np.asarray(jac)))


@pytest.fixture(scope="module")
def start(scenario):
    return knotted_vehicle(scenario.vehicle)


def _problem(start, models, half_width=0.08):
    space = knot_space(start, half_width)
    lo, hi = space.to_physical(np.zeros(space.dim)), space.to_physical(np.ones(space.dim))
    return space, NlpProblem(tuple(models), curve_constraints(start), lo, hi - lo)


def test_nlp_gradient_with_respect_to_the_knots_matches_finite_differences(start):
    # a GP fitted on responses of the knot factors: the NLP must see its slope (not a silent zero)
    space = knot_space(start, 0.08)
    rng = np.random.default_rng(6)
    u = rng.random((3 * space.dim, space.dim))
    w = rng.normal(size=space.dim) * 0.01
    y = 0.9 + (2 * u - 1) @ w + 0.002 * np.cos(4 * u[:, 0])
    fit = gp.fit(2 * u - 1, y)
    _, problem = _problem(start, [gp.casadi_function(fit.model)])
    at = rng.random(space.dim)
    grad = objective_gradient(problem, at)
    assert np.linalg.norm(grad) > 1e-4

    def f(x):
        return float(np.sum((fit.model.predict_noiseless(2 * x[None, :] - 1)[0] - 0.9) ** 2))

    h = 1e-6
    fd = np.array([(f(at + h * e) - f(at - h * e)) / (2 * h) for e in np.eye(space.dim)])
    assert np.allclose(grad, fd, rtol=1e-4, atol=1e-9)


def _linear_model(space, coefficient_knot: str, offset: float, slope: float) -> ca.Function:
    """y = offset + slope·(c − 1) of one knot factor, as a z -> (mean, variance) function."""
    j = space.active.index(coefficient_knot)
    var = space.active_variables[j]
    z = ca.SX.sym("z", space.dim)
    c = var.lower + (z[j] + 1) / 2 * var.span
    return ca.Function("lin", [z], [offset + slope * (c - 1.0), ca.SX(0)])


def test_nlp_reaches_the_known_optimum_and_keeps_bounds_and_topology(start):
    """Two responses: one reachable exactly (y = 0.9), one held off by the −40 % bound (known optimum)."""
    space = knot_space(start, 0.45)
    # needs C_Mx at 20° raised by 20 %: its neighbours must follow or the curve stops rising
    reach = _linear_model(space, "C_Mx@20", 0.8, 0.5)
    # wants C_Fy above 32.5° at 0.5, but −40 % is the floor: optimum at 0.6, y = 1.0 − 0.2·0.4 = 0.92
    floor = _linear_model(space, "C_Fy@32.5", 1.0, 0.2)
    lo, hi = space.to_physical(np.zeros(space.dim)), space.to_physical(np.ones(space.dim))
    problem = NlpProblem((reach, floor), curve_constraints(start), lo, hi - lo)
    sol = solve(problem, np.full(space.dim, 0.5), np.zeros(2))
    assert sol.success, sol.status
    assert sol.predicted[0] == pytest.approx(0.9, abs=2e-5)  # weakly active: Ipopt stays ~√μ inside
    assert sol.predicted[1] == pytest.approx(0.92, abs=1e-4)  # the bound: 0.9 if it were ignored
    assert sol.objective == pytest.approx(0.02**2, rel=1e-2)
    c = space.to_physical(sol.unit)
    assert problem.curves.violation(c) < 1e-7
    # check the curves themselves, independently of the constraint matrices: bounds and slope signs
    vehicle = space.vehicle(sol.unit)
    final, base = vehicle.final_coefficients(), start.aerodynamics
    beta = np.asarray(DENSE_GRID_DEG)
    for coef in ("C_Fy", "C_Mx"):
        g, b = final.values_at(coef, beta), base.values_at(coef, beta)
        inside = b > 1e-9
        assert np.all(g[inside] >= 0.6 * b[inside] - 1e-6) and np.all(g[inside] <= 1.4 * b[inside] + 1e-6)
        dg = splines.evaluate(beta, final.beta_deg, final.curves[coef], derivative=True)
        db = splines.evaluate(beta, base.beta_deg, base.curves[coef], derivative=True)
        clear = np.abs(db) > 1e-3 * np.max(np.abs(db))
        assert np.all(np.sign(dg[clear]) * np.sign(db[clear]) >= -1e-9)


def test_nlp_tightening_moves_the_optimum_to_the_safe_side(start):
    space = knot_space(start, 0.45)
    reach = _linear_model(space, "C_Mx@20", 0.8, 0.5)
    lo, hi = space.to_physical(np.zeros(space.dim)), space.to_physical(np.ones(space.dim))
    problem = dataclasses.replace(NlpProblem((reach,), curve_constraints(start), lo, hi - lo), margin=0.001)
    sol = solve(problem, np.full(space.dim, 0.5), np.array([0.01]))
    assert sol.predicted[0] == pytest.approx(0.911, abs=2e-5)


def test_knot_steps_are_bounded_so_factors_cannot_zig_zag(start):
    space = knot_space(start, 0.04)
    lc = curve_constraints(start, knot_step=0.01)
    zigzag = np.array([1.04 if i % 2 else 0.96 for i in range(space.dim)])
    assert lc.violation(zigzag) >= 0.07 - 1e-9  # steps of 0.08 against 0.01
    smooth = np.ones(space.dim)
    smooth[space.active.index("C_Mx@20")] = 1.009
    assert lc.violation(smooth) == 0.0
    assert any("knot step" in label for label in lc.labels)


def test_curve_constraints_hold_at_identity_and_catch_a_new_extremum(start):
    space = knot_space(start, 0.45)
    lc = curve_constraints(start)
    assert lc.violation(np.ones(space.dim)) == 0.0
    bumped = np.ones(space.dim)
    bumped[space.active.index("C_Mx@20")] = 1.3  # a local bump: C_Mx would fall after 20°
    assert lc.violation(bumped) > 0.0
    assert any("C_Mx slope" in label for label, row in zip(lc.labels, lc.matrix @ bumped - lc.lower) if row < 0)


def test_a_scaled_baseline_measures_the_cumulative_change_from_its_own_curves(start):
    # a baseline with C_Fy scaled by 1.1 whose stage-1 scale ended near the top of its ±40 % (1.1 × 1.35):
    # measured from the table, the knot box would be empty (factors of at most 1.4 / 1.485 = 0.94, at least 0.96)
    baseline = {**start.aero_scale, "C_Fy": 1.1}
    stage1 = dataclasses.replace(start, aero_scale={**start.aero_scale, "C_Fy": 1.1 * 1.35})
    space = knot_space(stage1, 0.04, 0.40, baseline)
    fy = [v for v in space.variables if v.name.startswith("C_Fy@")]
    assert fy and all(v.lower == pytest.approx(0.96) and v.upper == pytest.approx(1.4 / 1.35) for v in fy)
    lc = curve_constraints(stage1, 0.40, reference_scale=baseline)
    assert lc.violation(np.ones(space.dim)) < 1e-9  # the stage-1 curves themselves are within the range
    assert curve_constraints(stage1, 0.40).violation(np.ones(space.dim)) > 0.05  # the table's range is not theirs
    same = knot_space(start, 0.04, 0.40, {c: 1.0 for c in start.aero_scale})  # a unit baseline: as without
    assert [(v.lower, v.upper) for v in same.variables] == [(v.lower, v.upper) for v in knot_space(start, 0.04).variables]
