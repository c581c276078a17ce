"""Critical gust peak at one operating point: the root of max ΔQ/Q0(û) = limit (method.md §4).

A safeguarded secant iteration that becomes Illinois regula falsi once the
root is bracketed.  "No equilibrium" under the mean wind counts as beyond the
limit (value 1.0); when no root can be bracketed the result says which side
failed instead of returning a number.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from .status import CwcStatus


@dataclass(frozen=True)
class CriticalGust:
    cwc_ms: float | None
    status: CwcStatus
    simulations: int
    bogie: int = 0
    history: tuple[tuple[float, float], ...] = field(default=(), repr=False)  # (gust peak, max ΔQ/Q0) per simulation


def _search_step(history: list[tuple[float, float]], u: float, fu: float, limit: float, tol_ms: float) -> float:
    """The next step before the root is bracketed: secant on the last two points, else a power-law step."""
    if len(history) >= 2 and history[-1][1] != history[-2][1] and not math.isnan(history[-2][1]):
        (u1, y1), (u2, y2) = history[-2], history[-1]
        # 10 % long: land just past the root so the next bracket is tight
        step = 1.1 * (limit - y2) * (u2 - u1) / (y2 - y1)
    else:
        y = fu + limit
        step = u * ((limit / y) ** 0.7 - 1.0) if y > 0 else u  # ΔQ/Q0 grows like û^1.4 near the limit
    step = math.copysign(min(max(abs(step), tol_ms), 0.3 * max(u, 5.0)), step if step else (1 if fu < 0 else -1))
    if fu < 0 and step < 0 or fu >= 0 and step > 0:  # monotone response: move towards the limit
        step = -step
    return step


def critical_gust(response: Callable[[float], tuple[float, int]], limit: float, guess_ms: float,
                  tol_ms: float = 0.05, top_ms: float = 80.0, max_simulations: int = 25) -> CriticalGust:
    """``response(û) -> (max ΔQ/Q0, governing bogie)``; NaN means a failed simulation."""
    history: list[tuple[float, float]] = []
    bogies: dict[float, int] = {}

    def f(u):
        y, bogie = response(u)
        history.append((u, y))
        bogies[u] = bogie
        return y - limit

    def done(cwc, status=CwcStatus.OK):
        bogie = bogies.get(min(bogies, key=lambda u: abs(u - cwc)), 0) if cwc is not None and bogies else 0
        return CriticalGust(cwc, status, len(history), bogie, tuple(history))

    lo = hi = None  # (u, f) with f < 0 and f >= 0
    u = min(max(guess_ms, tol_ms), top_ms)
    prev = None
    while len(history) < max_simulations:
        fu = f(u)
        if math.isnan(fu):
            return done(None, CwcStatus.FAILED)
        if fu < 0:
            lo = (u, fu) if lo is None or u > lo[0] else lo
        else:
            hi = (u, fu) if hi is None or u < hi[0] else hi
        if lo is not None and hi is not None:
            if hi[0] - lo[0] <= tol_ms:
                return done(lo[0] - lo[1] * (hi[0] - lo[0]) / (hi[1] - lo[1]))
            # Illinois: halve the value of an end point that is retained twice
            a, b = lo, hi
            if prev is not None and prev == "lo" and fu < 0:
                b = (hi[0], 0.5 * hi[1])
                hi = b
            elif prev is not None and prev == "hi" and fu >= 0:
                a = (lo[0], 0.5 * lo[1])
                lo = a
            prev = "lo" if fu < 0 else "hi"
            nxt = a[0] - a[1] * (b[0] - a[0]) / (b[1] - a[1])
            nxt = min(max(nxt, a[0] + 0.1 * tol_ms), b[0] - 0.1 * tol_ms)
            if abs(nxt - u) < 0.5 * tol_ms:
                return done(nxt)
            u = nxt
            continue
        u_next = u + _search_step(history, u, fu, limit, tol_ms)
        if u_next >= top_ms:
            if u >= top_ms:
                return done(None, CwcStatus.BELOW_AT_TOP)
            u_next = top_ms
        if u_next <= 0.0:
            if u <= 0.0:
                return done(None, CwcStatus.EXCEEDS_WITHOUT_WIND)
            u_next = 0.0
        u = u_next
    return done(None, CwcStatus.FAILED)
