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
from functools import lru_cache

import numpy as np

from .assessment import unloading
from .layout import N_DOF, dof_inertia
from .status import SimulationStatus

TOL_ACC = 1e-8  # residual accelerations [m/s², rad/s²]


@dataclass(frozen=True, eq=False)
class Equilibrium:
    q: np.ndarray
    wheel_loads_n: np.ndarray
    status: SimulationStatus
    method: str
    iterations: int

    @property
    def state(self) -> np.ndarray:
        return np.concatenate([self.q, np.zeros(N_DOF)])


@lru_cache(maxsize=64)
def _weights(structure, p_bytes: bytes) -> np.ndarray:
    # unpacking the parameter vector by name costs a third of a warm Newton solve: once per vector
    return np.asarray(dof_inertia(structure, np.frombuffer(p_bytes)), dtype=float)


def force_weights(model, p: np.ndarray) -> np.ndarray:
    """The line search's weights (mass or inertia of each coordinate) of parameter vector ``p``."""
    return _weights(model.structure, np.ascontiguousarray(p, dtype=float).tobytes())


def newton_static(statics, q, loads, p, max_iter=40, weights=None):
    """Damped Newton on the static accelerations; (q, converged, iterations).

    The line search measures residual *forces* (accelerations times the
    coordinate's mass or inertia, ``weights``): accelerations alone mix a
    light wheelset's yaw with the car body's sway and make the search
    backtrack needlessly.
    """
    w = np.ones(len(q)) if weights is None else np.asarray(weights)
    acc, jac, _ = (np.asarray(o) for o in statics(q, loads, p))
    acc = acc.ravel()
    for it in range(max_iter):
        res = np.max(np.abs(acc))
        if not np.isfinite(res):
            return q, False, it
        if res < TOL_ACC:
            return q, True, it
        try:
            dq = np.linalg.solve(jac, -acc)
        except np.linalg.LinAlgError:
            return q, False, it
        norm0 = np.linalg.norm(w * acc)
        step = 1.0
        for _ in range(12):  # backtracking; an accepted trial's Jacobian serves the next step
            trial = q + step * dq
            acc_t, jac_t, _ = (np.asarray(o) for o in statics(trial, loads, p))
            acc_t = acc_t.ravel()
            if np.all(np.isfinite(acc_t)) and np.linalg.norm(w * acc_t) < (1 - 1e-4 * step) * norm0:
                break
            step *= 0.5
        q, acc, jac = trial, acc_t, jac_t
    return q, bool(np.max(np.abs(acc)) < TOL_ACC), max_iter


def _pseudo_transient(model, q, wind_ms, p, seconds=20.0):
    """Integrate at constant wind from q; returns the final positions."""
    fn = model.calls["chunk"]
    n = model.structure.chunk_steps
    x = np.concatenate([q, np.zeros(N_DOF)])
    u = np.full((1, n + 1), wind_ms)
    for _ in range(int(np.ceil(seconds / (n * model.structure.macro_dt_s)))):
        x = np.asarray(fn(x, u, p)[0]).ravel()
        if not np.all(np.isfinite(x)):
            return None
        if np.max(np.abs(x[N_DOF:])) < 1e-6:
            break
    return x[:N_DOF]


def warm_equilibrium(model, p: np.ndarray, wind_ms: float, static_wheel_load_n: float,
                     q_start: np.ndarray) -> Equilibrium | None:
    """Newton straight from a nearby equilibrium (a neighbouring gust of the same point, the CWC search's
    next question); None unless it converges to an assessable equilibrium (then the full strategy runs).

    Newton converges quadratically: its last step leaves a residual far below ``TOL_ACC``, so the root
    agrees with the cold start's to round-off (the tests compare max ΔQ/Q0 of both).
    """
    statics, aero = model.calls["statics"], model.calls["aero"]
    loads = np.asarray(aero(wind_ms, p)[0]).ravel()
    q, ok, it = newton_static(statics, np.asarray(q_start, dtype=float), loads, p,
                              weights=force_weights(model, p))
    if not ok:
        return None
    wheel = np.asarray(statics(q, loads, p)[2]).ravel()
    if not np.all(np.isfinite(wheel)) or np.max(unloading(wheel[:, None], static_wheel_load_n)) >= 1.0:
        return None  # overturning or a failure is decided by the full strategy, as from a cold start
    return Equilibrium(q, wheel, SimulationStatus.OK, "newton (warm)", it)


def solve_equilibrium(model, p: np.ndarray, wind_ms: float, static_wheel_load_n: float,
                      q_start: np.ndarray | None = None, wind_start_ms: float = 0.0) -> Equilibrium:
    statics = model.calls["statics"]
    aero = model.calls["aero"]
    weights = force_weights(model, p)

    def newton(q, loads):
        return newton_static(statics, q, loads, p, weights=weights)

    q = np.zeros(N_DOF) if q_start is None else np.asarray(q_start, dtype=float)
    # straight to the target wind first (cheap when warm-started); continuation
    # in wind speed, halving the step where Newton fails, only when that fails
    q_direct, ok, total_iter = newton(q, np.asarray(aero(wind_ms, p)[0]).ravel())
    if ok:
        q, w = q_direct, wind_ms
    else:
        w = wind_start_ms
    step = max(wind_ms - w, 0.0) / 3.0
    ok = True
    while ok and w < wind_ms:
        w_next = min(wind_ms, w + step)
        q_try, ok_try, it = newton(q, np.asarray(aero(w_next, p)[0]).ravel())
        total_iter += it
        if ok_try:
            q, w = q_try, w_next
            step *= 1.5
        elif step > 0.02 * max(wind_ms, 1.0):
            step *= 0.4
        else:
            ok = False
    loads = np.asarray(aero(wind_ms, p)[0]).ravel()
    method = "newton"
    if not ok or wind_ms == 0.0:
        q_n, ok, it = newton(q, loads)
        total_iter += it
        q = q_n
    if not ok:
        method = "pseudo-transient"
        q_pt = _pseudo_transient(model, q, wind_ms, p)
        if q_pt is not None:
            q, ok, it = newton(q_pt, loads)
            total_iter += it
    wheel = np.asarray(statics(q, loads, p)[2]).ravel()
    if not ok or not np.all(np.isfinite(wheel)):
        return Equilibrium(q, wheel, SimulationStatus.FAILED, method, total_iter)
    if np.max(unloading(wheel[:, None], static_wheel_load_n)) >= 1.0:
        return Equilibrium(q, wheel, SimulationStatus.NO_EQUILIBRIUM, method, total_iter)
    return Equilibrium(q, wheel, SimulationStatus.OK, method, total_iter)

