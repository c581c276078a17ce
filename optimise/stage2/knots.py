"""The stage-2 decision variables: factor knots on the stage-1 coefficient curves, and their linear constraints.

Every coefficient curve the model sees is the Hermite spline through the
refined table ``v_i = b(β_i) · f(β_i)`` (``b`` the original curve, ``f`` the
factor spline through the knots, see ``Vehicle.model_coefficients``), times the
stage-1 scale ``s``.  Both splines are linear in their values, so the final
curve and its slope at any yaw angle are linear in the knot factors:
``g(β) = s · H(β) · diag(b) · B · c``.  The cumulative-change bound (±40 %
against the original curve) and the topology rules (the sign and the slope
sign of the original curve kept at every angle of a dense grid) are therefore
linear constraints ``lower ≤ A·c ≤ upper`` — exact, not sampled
approximations of a nonlinear rule.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from crosswind.symbolic import splines
from crosswind.symbolic.parameters import AeroKnots, Vehicle, refined_grid

from ..space import DesignSpace, DesignVariable

#: the coefficients stage 2 reshapes (C_Fx and C_My stay at their stage-1 scale)
KNOTTED = ("C_Fy", "C_Fz", "C_Mx", "C_Mz")
#: knots every 2.5° from 10° to 30°, one factor below (7.5°) and one above (32.5°)
DEFAULT_KNOTS_DEG = tuple(7.5 + 2.5 * i for i in range(11))
#: the angles at which bounds and topology are enforced
DENSE_GRID_DEG = tuple(np.round(np.arange(0.0, 90.0 + 1e-9, 0.5), 6))


@dataclass(frozen=True)
class LinearConstraints:
    """``lower ≤ matrix @ c ≤ upper`` on the knot factors, with one label per row (for reports and tests)."""

    matrix: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    labels: tuple[str, ...]

    def violation(self, c) -> float:
        """Largest violation at ``c`` (0 when all hold)."""
        a = self.matrix @ np.asarray(c, dtype=float)
        return float(max(0.0, np.max(self.lower - a, initial=0.0), np.max(a - self.upper, initial=0.0)))

    def binding_in(self, lower_c, upper_c, tol: float = 1e-12) -> LinearConstraints:
        """Only the rows some point of the box ``lower_c ≤ c ≤ upper_c`` can violate: the others are implied.

        Exact (interval bounds of each row over the box).  Within the ±4 % knot box most of the dense grid's
        rows cannot be reached, and every row left out makes the NLP cheaper to build and to solve.
        """
        a, b = np.asarray(lower_c, dtype=float), np.asarray(upper_c, dtype=float)
        lo, hi = np.minimum(a, b), np.maximum(a, b)  # whichever way round the corners come
        pos, neg = np.maximum(self.matrix, 0.0), np.minimum(self.matrix, 0.0)
        row_min, row_max = pos @ lo + neg @ hi, pos @ hi + neg @ lo
        keep = (row_min < self.lower - tol) | (row_max > self.upper + tol)
        return LinearConstraints(self.matrix[keep], self.lower[keep], self.upper[keep],
                                 tuple(label for label, k in zip(self.labels, keep) if k))

    def stack(self, other: LinearConstraints) -> LinearConstraints:
        return LinearConstraints(np.vstack([self.matrix, other.matrix]), np.concatenate([self.lower, other.lower]),
                                 np.concatenate([self.upper, other.upper]), self.labels + other.labels)


def knotted_vehicle(stage1: Vehicle, knots_deg=DEFAULT_KNOTS_DEG, coefficients=KNOTTED) -> Vehicle:
    """The stage-1 vehicle with identity knot factors: stage 2's starting point."""
    return dataclasses.replace(stage1, aero_knots=AeroKnots.identity(knots_deg, coefficients))


def knot_space(start: Vehicle, half_width: float, max_change: float = 0.40,
               reference_scale: Mapping[str, float] | None = None) -> DesignSpace:
    """The knot factors as design variables, in a box of ``±half_width`` around 1 (the trust region of the GPs),
    cut to the factors any cumulative change within ``±max_change`` allows at the knot itself.

    ``reference_scale``: the whole-curve scales of the curves the change is measured from (the baseline's
    ``aero_scale``, as stage 1's bounds are; None: the coefficient table itself).  A baseline scaled by 1.1
    whose stage-1 scale ended at 1.54 may still have knot factors up to 1: measured from the table instead,
    the box would be empty.
    """
    knots = start.aero_knots
    variables = []
    for coef in knots.factors:
        s, r = float(start.aero_scale.get(coef, 1.0)), float((reference_scale or {}).get(coef, 1.0))
        for i, beta in enumerate(knots.beta_deg):
            lo = max(1.0 - half_width, (1.0 - max_change) * r / s)
            hi = min(1.0 + half_width, (1.0 + max_change) * r / s)
            variables.append(DesignVariable(f"{coef}@{beta:g}", f"aero_knots.{coef}[{i}]", 1.0, lo, hi,
                                            f"±{half_width * 100:g} % box, ±{max_change * 100:g} % cumulative"))
    return DesignSpace(start, tuple(variables), tuple(v.name for v in variables), (0.0, np.inf))


def curve_map(start: Vehicle, coefficient: str, beta_deg, derivative: bool = False) -> np.ndarray:
    """Matrix M with final curve (or its slope) at ``beta_deg`` = M @ (this coefficient's knot factors)."""
    aero, knots = start.aerodynamics, start.aero_knots
    grid = refined_grid(aero.beta_deg, knots.beta_deg)
    b = aero.values_at(coefficient, grid)  # original curve on the model's table grid
    h = splines.basis(beta_deg, grid, derivative=derivative)  # the model's spline through that table
    f = knots.basis(grid)  # factor at each table angle from the knot factors
    return float(start.aero_scale.get(coefficient, 1.0)) * h @ (b[:, None] * f)


def curve_constraints(start: Vehicle, max_change: float = 0.40, beta_deg=DENSE_GRID_DEG,
                      slope_floor: float = 1e-3, knot_step: float | None = None,
                      reference_scale: Mapping[str, float] | None = None) -> LinearConstraints:
    """Cumulative change within ``±max_change`` of the original curve (the table times ``reference_scale``, as
    in knot_space) and its topology kept, at every angle.

    Topology: where the original curve is non-zero the ratio bound keeps its
    sign; where its slope is clearly non-zero (above ``slope_floor`` of its
    largest slope) the final slope keeps that sign, so no new extremum can
    appear there.  Near the original's own flat points (an extremum, the
    plateau at 90°) the slope is left free: it is the ratio bound that holds
    the curve there.
    """
    beta = np.asarray(beta_deg, dtype=float)
    blocks, n_total = [], sum(len(f) for f in start.aero_knots.factors.values())
    offset = 0
    for coef, factors in start.aero_knots.factors.items():
        n = len(factors)
        base = start.aerodynamics.values_at(coef, beta) * float((reference_scale or {}).get(coef, 1.0))
        slope = splines.evaluate(beta, start.aerodynamics.beta_deg, start.aerodynamics.curves[coef], derivative=True)
        value_map, slope_map = curve_map(start, coef, beta), curve_map(start, coef, beta, derivative=True)
        rows, lo, hi, labels = [], [], [], []
        scale_b = np.max(np.abs(base))
        for j, bj in enumerate(base):
            if abs(bj) > 1e-9 * scale_b:
                sign = np.sign(bj)
                rows.append(sign * value_map[j])
                lo.append((1 - max_change) * abs(bj))
                hi.append((1 + max_change) * abs(bj))
                labels.append(f"{coef} change at {beta[j]:g} deg")
        floor = slope_floor * np.max(np.abs(slope))
        for j, dj in enumerate(slope):
            if abs(dj) > floor:
                rows.append(np.sign(dj) * slope_map[j])
                lo.append(0.0)
                hi.append(np.inf)
                labels.append(f"{coef} slope sign at {beta[j]:g} deg")
        full = np.zeros((len(rows), n_total))
        full[:, offset:offset + n] = np.asarray(rows)
        blocks.append(LinearConstraints(full, np.asarray(lo), np.asarray(hi), tuple(labels)))
        offset += n
    out = blocks[0]
    for b in blocks[1:]:
        out = out.stack(b)
    if knot_step is not None:
        out = out.stack(_step_rows(start, knot_step))
    return _drop_empty(out)


def _step_rows(start: Vehicle, knot_step: float) -> LinearConstraints:
    """|c_{i+1} − c_i| ≤ knot_step between neighbouring knots of each curve.

    The objective sees only the yaw angles the calibration points excite;
    without a bound on neighbouring factors the NLP is free to zig-zag the
    knots it cannot see between the box limits (found: alternating 0.96 /
    1.04), which bends the curves and moves validation points far from the
    RCWC.  A bound on the step keeps the refinement a smooth reshaping.
    """
    n_total = sum(len(f) for f in start.aero_knots.factors.values())
    rows, labels, offset = [], [], 0
    for coef, factors in start.aero_knots.factors.items():
        for i in range(len(factors) - 1):
            row = np.zeros(n_total)
            row[offset + i], row[offset + i + 1] = -1.0, 1.0
            rows.append(row)
            labels.append(f"{coef} knot step {start.aero_knots.beta_deg[i]:g}-{start.aero_knots.beta_deg[i + 1]:g} deg")
        offset += len(factors)
    m = len(rows)
    return LinearConstraints(np.asarray(rows).reshape(m, n_total), np.full(m, -knot_step), np.full(m, knot_step),
                             tuple(labels))


def _drop_empty(lc: LinearConstraints) -> LinearConstraints:
    """Rows that do not depend on the knots (angles the factors cannot reach) are dropped: they hold anyway."""
    keep = np.any(np.abs(lc.matrix) > 1e-14, axis=1)
    return LinearConstraints(lc.matrix[keep], lc.lower[keep], lc.upper[keep],
                             tuple(label for label, k in zip(lc.labels, keep) if k))


def factors_of(space: DesignSpace, unit) -> np.ndarray:
    """The knot factors (in the order of the space's variables) at a unit-cube point."""
    return space.to_physical(unit)
