"""Fixed-step RK4 written as CasADi Functions and unrolled with ``mapaccum``.

CasADi's own ``integrator`` plugins cannot be code-generated, so the step is
explicit.  The wind enters as samples at the macro-step boundaries; the loads
are computed there and interpolated linearly over the macro step (the gust
varies on a scale of tenths of a second, the macro step is a few ms).
A chunk of ``chunk_steps`` macro steps has a fixed size, so one compiled
library serves every run length: long runs call it repeatedly.
"""

from __future__ import annotations

import casadi as ca

from .conventions import AERO_LOADS
from .layout import N_STATES
from .structure import ModelStructure


def rk4_step(structure: ModelStructure, rhs: ca.Function) -> ca.Function:
    """One RK4 step with loads L0 at the step start and L1 at its end."""
    x = ca.MX.sym("x", N_STATES)
    l0 = ca.MX.sym("l0", len(AERO_LOADS))
    l1 = ca.MX.sym("l1", len(AERO_LOADS))
    p = ca.MX.sym("p", rhs.size1_in(2))
    h = structure.dt_s
    lm = 0.5 * (l0 + l1)
    k1 = rhs(x, l0, p)[0]
    k2 = rhs(x + 0.5 * h * k1, lm, p)[0]
    k3 = rhs(x + 0.5 * h * k2, lm, p)[0]
    k4 = rhs(x + h * k3, l1, p)[0]
    x_next = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("cw_rk4", [x, l0, l1, p], [x_next])


def macro_step(structure: ModelStructure, rhs: ca.Function) -> ca.Function:
    """``substeps`` RK4 steps between two load samples; returns the wheel loads at the end."""
    step = rk4_step(structure, rhs)
    x = ca.MX.sym("x", N_STATES)
    la = ca.MX.sym("loads0", len(AERO_LOADS))
    lb = ca.MX.sym("loads1", len(AERO_LOADS))
    p = ca.MX.sym("p", rhs.size1_in(2))
    n = structure.substeps
    xi = x
    for i in range(n):
        xi = step(xi, la + (lb - la) * (i / n), la + (lb - la) * ((i + 1) / n), p)
    wheel = rhs(xi, lb, p)[1]
    return ca.Function("cw_macro", [x, la, lb, p], [xi, wheel])


def chunk(structure: ModelStructure, rhs: ca.Function, aero: ca.Function) -> ca.Function:
    """``chunk_steps`` macro steps: (x0, wind at the n+1 sample times, p) -> (x_end, wheel loads, states).

    The loads of each wind sample are computed once (``map``) and shared by
    the two macro steps that meet there.
    """
    macro = macro_step(structure, rhs)
    n = structure.chunk_steps
    # mapaccum accumulates the first output; the wheel loads ride along as a second output
    acc = macro.mapaccum("cw_accum", n, [0], [0])
    x0 = ca.MX.sym("x0", N_STATES)
    wind = ca.MX.sym("wind_ms", 1, n + 1)
    p = ca.MX.sym("p", rhs.size1_in(2))
    loads = aero.map(n + 1)(wind, ca.repmat(p, 1, n + 1))[0]
    xs, wheel = acc(x0, loads[:, :n], loads[:, 1:], ca.repmat(p, 1, n))
    return ca.Function("cw_chunk", [x0, wind, p], [xs[:, -1], wheel, xs],
                       ["x0", "wind_ms", "p"], ["x_end", "wheel_loads", "states"])


__all__ = ["rk4_step", "macro_step", "chunk"]
