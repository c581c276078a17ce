"""Fragility curves from plain data (``FragilityCurve.plot_data()`` dicts): fit, empirical fractions, U_p."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .figures import _save

#: lower right: a fragility curve rises to the right, so that corner stays empty on either axis
LEGEND = {"fontsize": 7, "loc": "lower right"}
#: probabilities below this are drawn at it on the log axis
P_FLOOR = 1e-4


def _interval_span(ax, low_ms: float, high_ms: float) -> str:
    """Shade U_p's interval; an end left open (bootstrap replicates without a crossing) is shaded hatched to the
    panel's edge, never left out.  The words the legend adds for it."""
    if not (math.isfinite(low_ms) or math.isfinite(high_ms)):
        return ", interval unbounded"
    left, right = ax.get_xlim()
    opened = not (math.isfinite(low_ms) and math.isfinite(high_ms))
    ax.axvspan(low_ms if math.isfinite(low_ms) else left, high_ms if math.isfinite(high_ms) else right,
               color="tab:red", alpha=0.12, hatch="//" if opened else None)
    ax.set_xlim(left, right)
    return "" if not opened else ", interval open " + ("above" if math.isfinite(low_ms) else "below")


def _panel(ax, data: dict, title: str, log: bool) -> None:
    u, fit = np.asarray(data["mean_wind_ms"]), np.asarray(data["p_exceed_fit"])
    verdict = "fit accepted" if data.get("gof_accepted", True) else "fit REJECTED"
    ax.plot(u, np.maximum(fit, P_FLOOR) if log else fit, color="tab:blue", lw=1.5,
            label=f"Gumbel fit ({verdict}, KS p = {data.get('gof_p_value', math.nan):.2f})")
    level, p = np.asarray(data["level_wind_ms"]), np.asarray(data["p_exceed"])
    lo, hi = np.asarray(data["p_exceed_low"]), np.asarray(data["p_exceed_high"])
    shown = np.maximum(p, P_FLOOR) if log else p
    err = np.vstack([shown - (np.maximum(lo, P_FLOOR) if log else lo), (np.maximum(hi, P_FLOOR) if log else hi) - shown])
    ax.errorbar(level, shown, yerr=np.maximum(err, 0.0), fmt="s", ms=4, color="k", capsize=2, lw=0.8,
                label="empirical fraction (95 % Wilson)")
    for c in data.get("cwcs", []):
        if math.isfinite(c["mean_wind_ms"]):
            ax.axvline(c["mean_wind_ms"], color="tab:red", lw=0.8, ls="--")
            ax.plot([], [], color="tab:red", ls="--",
                    label=f"U_{c['probability']:g} = {c['mean_wind_ms']:.2f} m/s "
                          f"(gust {c['gust_equivalent_ms']:.2f} m/s){_interval_span(ax, c['low_ms'], c['high_ms'])}")
    if log:
        ax.set_yscale("log")
        ax.set_ylim(P_FLOOR, 1.5)
    else:
        ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("mean wind U [m/s]")
    ax.set_ylabel("P(max ΔQ/Q0 > limit)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(**LEGEND)


def fragility_figure(curves: Sequence[dict], titles: Sequence[str], path: Path, columns: int = 4,
                     log: bool = False) -> Path:
    """One panel per curve (e.g. the 16 calibration points); ``log`` draws P on a log axis (line-risk tails)."""
    n = len(curves)
    cols = max(1, min(columns, n))
    rows = int(math.ceil(n / cols))
    fig = Figure(figsize=(4.2 * cols, 3.4 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for ax, data, title in zip(axes, curves, titles):
        _panel(ax, data, title, log)
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    return _save(fig, path)
