"""An adaptive reference solution: scipy's BDF on the same CasADi right-hand side.

This is what a user would write without the compiled fixed-step path; it
serves verification test 7 and benchmark B1's ``scipy`` variant.  The wind
loads are sampled and interpolated exactly as in the fixed-step integrator.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .assessment import governing, lowpass, unloading
from .equilibrium import solve_equilibrium
from .layout import N_DOF
from .parameters import OperatingPoint
from .simulate import Simulator


def reference_max_unloading(sim: Simulator, op: OperatingPoint, gust_peak_ms: float,
                            rtol: float = 1e-6) -> tuple[float, int]:
    """(max filtered ΔQ/Q0, number of right-hand-side evaluations); the absolute tolerances scale with ``rtol``."""
    p = sim.parameters(op)
    fns = sim.model.functions
    history = sim.history(op, gust_peak_ms)
    eq = solve_equilibrium(sim.model, p, history.equilibrium_wind_ms, sim.q0_n)
    h = sim.model.structure.macro_dt_s
    t = sim.time_grid_s(history)  # the same samples as the fixed-step run
    n = len(t) - 1
    wind = history.wind_ms(t, sim.offsets_m)
    loads = np.asarray(fns["aero"](wind[None, :], p)[0])  # 5 × (n+1)

    def load_at(time):
        k = min(max(int((time - t[0]) / h), 0), n - 1)
        w = (time - t[0]) / h - k
        return loads[:, k] * (1 - w) + loads[:, k + 1] * w

    calls = [0]

    def f(time, x):
        calls[0] += 1
        return np.asarray(fns["rhs"](x, load_at(time), p)[0]).ravel()

    def jac(time, x):
        return np.asarray(fns["rhs_jac"](x, load_at(time), p))

    # atol scaled to the states: displacements ~1e-2 m, rates ~1e-1 m/s
    atol = np.concatenate([np.full(N_DOF, 1e-8), np.full(N_DOF, 1e-6)]) * (rtol / 1e-6)
    sol = solve_ivp(f, (t[0], t[-1]), eq.state, method="BDF", t_eval=t, rtol=rtol, atol=atol, jac=jac)
    wheel = np.column_stack([np.asarray(fns["rhs"](sol.y[:, k], load_at(tk), p)[1]).ravel()
                             for k, tk in enumerate(sol.t)])
    dq = lowpass(unloading(wheel, sim.q0_n), 1.0 / h, sim.env.filter_hz, sim.env.filter_order)
    peak, _, _ = governing(dq, sol.t)
    return peak, calls[0]
