"""A Model Exchange FMU placed at its own rest: Newton on its continuous states, f(x, u, p) = 0, through FMI calls.

Why: settling by simulation is start-dependent where a stable rest lives beside a limit cycle.  The profile-pair
baseline hunts at high speed once kicked: its FMU, started at the rest of its export point (another speed, a_nc
or mean wind than the point asked for), is kicked onto the cycle by the difference and never settles, where the
native model (which starts at its equilibrium) does not hunt at all.  Newton from the FMU's start states goes to
the rest without a transient; the settling check then runs from there as before (``gust.Run.settle``), so the
rest is still the FMU's own: Newton only places it, the FMU's own dynamics must keep it there for the window.

Any Model Exchange FMU, FMI 2.0 or 3.0: only the states, their derivatives and their nominals are used
(``States``), the Jacobian by forward differences (steps scaled by the nominals), damped by the natural
monotonicity test (Deuflhard, *Newton Methods for Nonlinear Problems*, 2004, §3.3: the simplified Newton
correction from the trial must be shorter; affine invariant, so states and derivatives of any units need no
weights, where a residual norm would mix a wheelset's yaw with the car body's sway).  Where Newton does not converge (an integrator's constant derivative, a
singular Jacobian, no decrease) the states are put back and the caller settles by simulation from the FMU's
own start, saying why (``SteadyStart.reason``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

#: forward-difference step relative to max(|x|, nominal): √ε, the step that balances truncation and round-off
FD_RELATIVE_STEP = math.sqrt(np.finfo(float).eps)


@dataclass(frozen=True)
class NewtonSettings:
    """Newton's stopping rule, in units of each state's nominal value.

    Converged: a full step (no damping) after which the next (simplified) Newton correction is below
    ``step_tolerance`` of every nominal, i.e. the states are that close to the root.  On crosswind's FMU (nominals
    1: m, rad, m/s, rad/s) 1e-10 m of position moves a wheel load by well under 1 N, far inside the settling
    tolerance (1e-4 of Q0, about 6 N).  ``max_condition``: a scaled Jacobian more ill-conditioned than this is
    taken as singular (no isolated rest: e.g. a free integrator, a rigid-body position without stiffness).
    """

    step_tolerance: float = 1e-10
    max_iterations: int = 40
    max_condition: float = 1e12
    min_damping: float = 1.0 / 1024


@dataclass(frozen=True)
class SteadyStart:
    """How the FMU's settling started: ``method`` "newton" (placed at its rest) or "simulation" (from its own
    start states; ``reason`` says why Newton was not used)."""

    method: str
    iterations: int
    residual: float  # max |dx/dt| / nominal at the states the simulation starts from [1/s]
    reason: str = ""

    def describe(self) -> str:
        if self.method == "newton":
            return f"Newton rest ({self.iterations} iterations)"
        return f"settled by simulation ({self.reason})"


class States(Protocol):
    """An FMU's continuous states in continuous-time mode, as numpy arrays."""

    def get(self) -> np.ndarray: ...

    def set(self, x: np.ndarray) -> None: ...

    def derivatives(self) -> np.ndarray: ...

    def nominals(self) -> np.ndarray: ...


class _Failed(Exception):
    """Newton gave up: the message says why."""


def newton_rest(states: States, settings: NewtonSettings = NewtonSettings()) -> SteadyStart:
    """Newton from the current states to f = 0; the FMU left at the root, or at its start states if it failed."""
    x0 = states.get()
    nominal = np.abs(states.nominals())
    nominal = np.where(np.isfinite(nominal) & (nominal > 0), nominal, 1.0)
    try:
        x, iterations = _solve(states, x0, nominal, settings)
    except _Failed as why:
        states.set(x0)
        return SteadyStart("simulation", 0, _residual(states, nominal), f"Newton failed: {why}")
    states.set(x)
    return SteadyStart("newton", iterations, _residual(states, nominal))


def _residual(states: States, nominal: np.ndarray) -> float:
    f = states.derivatives()
    return float(np.max(np.abs(f) / nominal)) if f.size else 0.0


def _f(states: States, x: np.ndarray) -> np.ndarray:
    states.set(x)
    return states.derivatives()


def _jacobian(states: States, x: np.ndarray, f: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """Forward differences, column by column; the step away from zero, sized by the state's magnitude."""
    jac = np.empty((len(x), len(x)))
    for i in range(len(x)):
        h = FD_RELATIVE_STEP * max(abs(x[i]), nominal[i]) * (1.0 if x[i] >= 0 else -1.0)
        xi = x.copy()
        xi[i] += h
        jac[:, i] = (_f(states, xi) - f) / (xi[i] - x[i])  # the step as represented, not as asked
    if not np.all(np.isfinite(jac)):
        raise _Failed("non-finite derivatives near the start states")
    return jac


def _scaled_solver(jac: np.ndarray, nominal: np.ndarray, max_condition: float):
    """x ↦ J⁻¹ x in nominal units (J scaled as D⁻¹ J D, D the nominals: its eigenvalues, the FMU's rates, kept)."""
    scaled = jac * nominal[None, :] / nominal[:, None]
    condition = np.linalg.cond(scaled)
    if not condition <= max_condition:  # also inf / NaN
        raise _Failed(f"singular Jacobian (condition number {condition:.1e}): no isolated rest")
    inverse = np.linalg.inv(scaled)
    return lambda f: -(inverse @ (f / nominal))  # the Newton correction, in nominals


def _solve(states: States, x: np.ndarray, nominal: np.ndarray, s: NewtonSettings) -> tuple[np.ndarray, int]:
    f = _f(states, x)
    if not np.all(np.isfinite(f)):
        raise _Failed("non-finite derivatives at the start states")
    if f.size == 0:
        return x, 0
    for it in range(1, s.max_iterations + 1):
        correction = _scaled_solver(_jacobian(states, x, f, nominal), nominal, s.max_condition)
        dx = correction(f)
        step = _norm(dx)
        if step <= s.step_tolerance:  # at the root already (e.g. the FMU's start is this point's rest)
            return x + dx * nominal, it
        damping = 1.0
        while True:  # natural monotonicity: the simplified correction from the trial must be shorter
            trial = x + damping * dx * nominal
            f_trial = _f(states, trial)
            if np.all(np.isfinite(f_trial)):
                next_step = _norm(correction(f_trial))
                if next_step <= (1.0 - damping / 4.0) * step:
                    break
            damping *= 0.5
            if damping < s.min_damping:
                raise _Failed(f"no decrease along the Newton step (iteration {it}, scaled step {step:.1e})")
        x, f = trial, f_trial
        if damping == 1.0 and next_step <= s.step_tolerance:
            return x, it
    raise _Failed(f"not converged in {s.max_iterations} iterations (scaled step {step:.1e})")


def _norm(v: np.ndarray) -> float:
    return float(np.max(np.abs(v)))


__all__ = ["FD_RELATIVE_STEP", "NewtonSettings", "SteadyStart", "States", "newton_rest"]
