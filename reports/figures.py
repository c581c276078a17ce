"""Figures drawn from plain data (no knowledge of scenarios or optimisers)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    return path


def gust_response(t_s: np.ndarray, wind_ms: np.ndarray, dq_q0: np.ndarray, limit: float, path: Path,
                  title: str = "", dq_q0_raw: np.ndarray | None = None) -> Path:
    """Wind seen by the car above, ΔQ/Q0 of each bogie below, with the limit line."""
    fig = Figure(figsize=(8, 6))
    ax_w, ax_q = fig.subplots(2, 1, sharex=True)
    ax_w.plot(t_s, wind_ms, color="tab:blue")
    ax_w.set_ylabel("wind seen by the car [m/s]")
    ax_w.grid(alpha=0.3)
    if title:
        ax_w.set_title(title)
    for j, (name, color) in enumerate((("front bogie", "tab:red"), ("rear bogie", "tab:green"))):
        if dq_q0_raw is not None:
            ax_q.plot(t_s, dq_q0_raw[j], color=color, alpha=0.25, lw=0.8)
        ax_q.plot(t_s, dq_q0[j], color=color, label=f"{name} (filtered)")
    ax_q.axhline(limit, color="k", ls="--", lw=1, label=f"limit {limit:g}")
    ax_q.set_xlabel("time [s]")
    ax_q.set_ylabel("windward unloading ΔQ/Q0 [-]")
    ax_q.grid(alpha=0.3)
    ax_q.legend(loc="lower right", fontsize=8)
    return _save(fig, path)
