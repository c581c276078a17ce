"""Equilibrium of the vehicle under a constant wind (vehicle.md §6).

Damped Newton on the 23 positions with continuation in wind speed from the
previous solution; where Newton still fails, a pseudo-transient run (the
vehicle integrated at constant wind until its motion dies out) followed by a
Newton polish.  A converged equilibrium whose windward wheels carry no load
means the vehicle overturns under that wind: a result ("no-equilibrium",
beyond the limit), kept distinct from a numerical failure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assessment import unloading
from .vehicle import N_DOF, N_STATES

TOL_ACC = 1e-8  # residual accelerations [m/s², rad/s²]


@dataclass(frozen=True, eq=False)
class Equilibrium:
    q: np.ndarray
    wheel_loads_n: np.ndarray
    status: str  # ok | no-equilibrium | failed
    method: str
    iterations: int

    @property
    def state(self) -> np.ndarray:
        return np.concatenate([self.q, np.zeros(N_DOF)])


def newton_static(statics, q, loads, p, max_iter=40):
    for it in range(max_iter):
        acc, jac, _ = (np.asarray(o) for o in statics(q, loads, p))
        acc = acc.ravel()
        res = np.max(np.abs(acc))
        if not np.isfinite(res):
            return q, False, it
        if res < TOL_ACC:
            return q, True, it
        try:
            dq = np.linalg.solve(jac, -acc)
        except np.linalg.LinAlgError:
            return q, False, it
        step = 1.0
        for _ in range(12):  # backtracking on the residual norm
            trial = q + step * dq
            acc_t = np.asarray(statics(trial, loads, p)[0]).ravel()
            if np.all(np.isfinite(acc_t)) and np.linalg.norm(acc_t) < (1 - 1e-4 * step) * np.linalg.norm(acc):
                break
            step *= 0.5
        q = trial
    acc = np.asarray(statics(q, loads, p)[0]).ravel()
    return q, bool(np.max(np.abs(acc)) < TOL_ACC), max_iter


def _pseudo_transient(model, q, wind_ms, p, seconds=20.0):
    """Integrate at constant wind from q; returns the final positions."""
    fn = model.functions["chunk"]
    n = model.structure.chunk_steps
    x = np.concatenate([q, np.zeros(N_DOF)])
    u = np.full((1, n), wind_ms)
    for _ in range(int(np.ceil(seconds / (n * model.structure.macro_dt_s)))):
        x = np.asarray(fn(x, u, u, p)[0]).ravel()
        if not np.all(np.isfinite(x)):
            return None
        if np.max(np.abs(x[N_DOF:])) < 1e-6:
            break
    return x[:N_DOF]


def solve_equilibrium(model, p: np.ndarray, wind_ms: float, static_wheel_load_n: float,
                      q_start: np.ndarray | None = None, wind_start_ms: float = 0.0) -> Equilibrium:
    statics = model.functions["statics"]
    aero = model.functions["aero"]
    q = np.zeros(N_DOF) if q_start is None else np.asarray(q_start, dtype=float)
    total_iter = 0
    # continuation in wind speed; halve the step where Newton fails
    w, step = wind_start_ms, max(wind_ms - wind_start_ms, 0.0) / 3.0
    ok = True
    while ok and w < wind_ms:
        w_next = min(wind_ms, w + step)
        q_try, ok_try, it = newton_static(statics, q, np.asarray(aero(w_next, p)[0]).ravel(), p)
        total_iter += it
        if ok_try:
            q, w = q_try, w_next
            step *= 1.5
        elif step > 0.02 * max(wind_ms, 1.0):
            step *= 0.4
        else:
            ok = False
    loads = np.asarray(aero(wind_ms, p)[0]).ravel()
    method = "newton-continuation"
    if not ok or wind_ms == 0.0:
        q_n, ok, it = newton_static(statics, q, loads, p)
        total_iter += it
        q = q_n
    if not ok:
        method = "pseudo-transient"
        q_pt = _pseudo_transient(model, q, wind_ms, p)
        if q_pt is not None:
            q, ok, it = newton_static(statics, q_pt, loads, p)
            total_iter += it
    wheel = np.asarray(statics(q, loads, p)[2]).ravel()
    if not ok or not np.all(np.isfinite(wheel)):
        return Equilibrium(q, wheel, "failed", method, total_iter)
    if np.max(unloading(wheel[:, None], static_wheel_load_n)) >= 1.0:
        return Equilibrium(q, wheel, "no-equilibrium", method, total_iter)
    return Equilibrium(q, wheel, "ok", method, total_iter)


__all__ = ["Equilibrium", "solve_equilibrium", "N_STATES"]
