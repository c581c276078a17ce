"""Figures of a line-risk run, from plain arrays: along the line, wind roses, the CWC surface map."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .figures import _save

COLORS = ("tab:red", "tab:blue", "tab:green", "tab:purple")
#: legends beside the panels, never over the curves
LEGEND = {"fontsize": 8, "loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}
#: probabilities per passage below this are drawn at it (they are zero for any practical purpose)
P_FLOOR = 1e-12


def _steps(from_km, to_km, values):
    """x, y of a step curve holding each section's value over its chainage."""
    x = np.column_stack([from_km, to_km]).ravel()
    y = np.repeat(np.asarray(values, float), 2)
    return x, y


def along_line(from_km, to_km, speed_kmh, p_by_vehicle: dict[str, np.ndarray], exposure, barrier, path: Path,
               threshold: tuple[float, str] | None = None, without_barrier: np.ndarray | None = None,
               restricted_kmh: np.ndarray | None = None, floor_kmh: float | None = None, title: str = "") -> Path:
    """Three panels over chainage: speed profile (with restrictions), p per passage (log), exposure and barriers.

    ``p_by_vehicle`` maps a label to the per-section probability per passage
    (the worse direction); zeros are drawn at the bottom of the log axis.
    """
    fig = Figure(figsize=(13, 8.5))
    ax_v, ax_p, ax_e = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [1, 2, 1]})
    ax_v.plot(*_steps(from_km, to_km, speed_kmh), color="k", lw=1.5, label="line speed")
    if restricted_kmh is not None and np.isfinite(restricted_kmh).any():
        ok = np.isfinite(restricted_kmh) & (restricted_kmh > 0)
        for a, b, v in zip(np.asarray(from_km)[ok], np.asarray(to_km)[ok], np.asarray(restricted_kmh)[ok]):
            ax_v.plot([a, b], [v, v], color="tab:orange", lw=3, solid_capstyle="butt")
        ax_v.plot([], [], color="tab:orange", lw=3, label="restricted speed (worse direction)")
    if restricted_kmh is not None and floor_kmh is not None:
        bad = np.asarray(restricted_kmh) == -np.inf
        for a, b in zip(np.asarray(from_km)[bad], np.asarray(to_km)[bad]):
            ax_v.axvspan(a, b, color="tab:red", alpha=0.15)
        if bad.any():
            ax_v.fill_between([], [], color="tab:red", alpha=0.15, label=f"threshold not met even at {floor_kmh:g} km/h")
    ax_v.set_ylabel("speed [km/h]")
    shown = [np.min(speed_kmh)] + ([floor_kmh] if floor_kmh is not None and restricted_kmh is not None else [])
    ax_v.set_ylim(min(shown) - 15.0, np.max(speed_kmh) + 15.0)
    ax_v.legend(**LEGEND)
    ax_v.grid(alpha=0.3)
    positive = np.concatenate([np.asarray(p)[np.asarray(p) > 0] for p in p_by_vehicle.values()] + [np.array([])])
    floor = 10 ** np.floor(np.log10(positive.min())) / 10 if positive.size else 1e-12
    floor = max(floor, min(P_FLOOR, threshold[0] * 1e-5 if threshold else P_FLOOR))  # lower values drawn at it
    for (label, p), color in zip(p_by_vehicle.items(), COLORS):
        ax_p.plot(*_steps(from_km, to_km, np.maximum(p, floor)), color=color, lw=1.4, label=label)
    if without_barrier is not None:
        ax_p.plot(*_steps(from_km, to_km, np.maximum(without_barrier, floor)), color=COLORS[0], lw=1.2, ls=":",
                  label=f"{next(iter(p_by_vehicle))} without the wind barriers")
    if threshold is not None and threshold[1] == "passage":
        ax_p.axhline(threshold[0], color="k", ls="--", lw=1, label=f"threshold {threshold[0]:.3g} per passage")
    ax_p.set_yscale("log")
    ax_p.set_ylabel(f"probability per passage\n(worse direction; < {floor:.0e} drawn at it)")
    ax_p.set_ylim(bottom=floor / 2)
    ax_p.grid(alpha=0.3, which="both")
    ax_p.legend(**LEGEND)
    ax_e.plot(*_steps(from_km, to_km, exposure), color="tab:brown", lw=1.4, label="exposure (gust speed-up)")
    ax_e.plot(*_steps(from_km, to_km, np.asarray(exposure) * np.asarray(barrier)), color="tab:green", lw=1, ls="--",
              label="exposure × barrier")
    for a, b, f in zip(from_km, to_km, barrier):
        if f < 1:
            ax_e.axvspan(a, b, color="tab:green", alpha=0.15)
    ax_e.set_ylabel("exposure [-]")
    ax_e.set_xlabel("chainage [km]")
    ax_e.legend(**LEGEND)
    ax_e.grid(alpha=0.3)
    if title:
        ax_v.set_title(title)
    fig.tight_layout()
    return _save(fig, path)


def wind_rose(frequency, weibull_a_ms, path: Path, title: str = "") -> Path:
    """Sector frequency as bar length (wind *from* that direction), coloured by the Weibull scale A."""
    from matplotlib import cm
    from matplotlib.colors import Normalize

    fig = Figure(figsize=(5.5, 5.5))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    theta = np.radians(np.arange(12) * 30.0)
    a = np.asarray(weibull_a_ms, float)
    norm = Normalize(vmin=a.min() * 0.95, vmax=a.max() * 1.05)
    ax.bar(theta, frequency, width=np.radians(28), color=cm.viridis(norm(a)), edgecolor="k", lw=0.5)
    top = float(np.max(frequency)) if len(frequency) else 1.0
    for t, f, value in zip(theta, frequency, a):
        ax.text(t, f + 0.08 * top, f"{value:.1f}", ha="center", va="center", fontsize=7)
    ax.set_rlabel_position(105)
    ax.tick_params(axis="y", labelsize=7, colors="0.4")
    ax.set_ylim(0, 1.18 * top)
    sm = cm.ScalarMappable(norm=norm, cmap="viridis")
    fig.colorbar(sm, ax=ax, shrink=0.7, pad=0.1, label="Weibull scale A [m/s] (labels)")
    ax.set_title(title or "wind rose", fontsize=10)
    return _save(fig, path)


def surface_map(speeds_kmh, angles_deg, ancs_ms2, cwc_ms, status, path: Path, title: str = "",
                bracket_top_ms: float | None = None) -> Path:
    """One map per a_nc over speed × β_w: the CWC in colour, nodes not assessed crossed out."""
    n = len(ancs_ms2)
    ncols = n if n <= 3 else 2 if n == 4 else 3
    nrows = -(-n // ncols)
    fig = Figure(figsize=(4.8 * ncols + 1.4, 4.2 * nrows + 0.6))
    all_axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax in all_axes[n:]:
        ax.set_visible(False)
    axes = all_axes[:n]
    finite = np.asarray(cwc_ms)[np.isfinite(cwc_ms)]
    vmin, vmax = (finite.min(), finite.max()) if finite.size else (0.0, 1.0)
    mesh = None
    for ax, k in zip(axes, range(n)):
        z = np.ma.masked_invalid(np.asarray(cwc_ms[k], float))
        if len(speeds_kmh) > 1:
            mesh = ax.pcolormesh(angles_deg, speeds_kmh, z, shading="nearest", cmap="viridis_r", vmin=vmin, vmax=vmax)
            if z.count() > 3 and np.ptp(z.compressed()) > 0:
                ax.contour(angles_deg, speeds_kmh, z, levels=8, colors="w", linewidths=0.6)
        else:
            mesh = ax.scatter(angles_deg, np.full(len(angles_deg), speeds_kmh[0]), c=z, cmap="viridis_r", vmin=vmin,
                              vmax=vmax, s=80)
        bad = np.argwhere(np.isnan(np.asarray(cwc_ms[k], float)))
        if len(bad):
            ax.plot(np.asarray(angles_deg)[bad[:, 1]], np.asarray(speeds_kmh)[bad[:, 0]], "kx", ms=6)
        if bracket_top_ms is not None:
            top = np.argwhere(np.asarray(status[k]) == "below the limit at the bracket top")
            if len(top):
                ax.plot(np.asarray(angles_deg)[top[:, 1]], np.asarray(speeds_kmh)[top[:, 0]], "w^", ms=4)
        ax.set_title(f"a_nc = {ancs_ms2[k]:g} m/s²" + (" (straight track)" if ancs_ms2[k] == 0 else ""), fontsize=9)
        ax.set_xlabel("wind angle β_w [deg]")
        ax.set_ylabel("train speed [km/h]")
    if mesh is not None:
        label = "CWC (gust peak) [m/s]" + (f"; triangles: above {bracket_top_ms:g} (bracket top)"
                                           if bracket_top_ms else "")
        fig.colorbar(mesh, ax=list(all_axes), shrink=0.9, label=label)
    fig.suptitle((title + "\n" if title else "") + "crosses: not assessed (the yaw angle passes the coefficient "
                 "table's end)", fontsize=10)
    return _save(fig, path)


def both_risks(from_km, to_km, p_gust: np.ndarray, p_fragility: np.ndarray, path: Path, title: str = "",
               factor: float = 10.0) -> Path:
    """Two panels over chainage: p per passage both ways (worse direction, log) and their ratio per direction.

    ``p_gust``, ``p_fragility``: (direction, section); the ratio panel shades
    the band within ``factor`` of 1 (outside it the report lists the section).
    """
    fig = Figure(figsize=(13, 7.0))
    ax_p, ax_r = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    worst_g, worst_f = np.max(p_gust, axis=0), np.max(p_fragility, axis=0)
    positive = np.concatenate([worst_g[worst_g > 0], worst_f[worst_f > 0], [1.0]])
    floor = max(10 ** np.floor(np.log10(positive.min())) / 10, P_FLOOR)
    ax_p.plot(*_steps(from_km, to_km, np.maximum(worst_g, floor)), color="k", lw=1.4,
              label="gust factor (Chinese-hat twin, step at û/G)")
    ax_p.plot(*_steps(from_km, to_km, np.maximum(worst_f, floor)), color="tab:red", lw=1.4,
              label="fragility curves over the Weibull climate")
    ax_p.set_yscale("log")
    ax_p.set_ylim(bottom=floor / 2)
    ax_p.set_ylabel(f"probability per passage\n(worse direction; < {floor:.0e} drawn at it)")
    ax_p.grid(alpha=0.3, which="both")
    ax_p.legend(**LEGEND)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(p_gust > 0, p_fragility / p_gust, np.nan)
    for d, (label, color) in enumerate((("up", "tab:blue"), ("down", "tab:orange"))):
        ax_r.plot(*_steps(from_km, to_km, ratio[d]), color=color, lw=1.3, label=f"{label}: fragility / gust factor")
    ax_r.axhspan(1 / factor, factor, color="0.85", alpha=0.5, label=f"within a factor {factor:g}")
    ax_r.axhline(1.0, color="k", lw=0.8)
    ax_r.set_yscale("log")
    ax_r.set_ylabel("ratio of the two")
    ax_r.set_xlabel("chainage [km]")
    ax_r.grid(alpha=0.3, which="both")
    ax_r.legend(**LEGEND)
    if title:
        ax_p.set_title(title)
    fig.tight_layout()
    return _save(fig, path)


def risk_run_figures(line, s, main, second, threshold, out: Path, fragility=None) -> dict:
    """The figures of a risk run: along the line, a wind rose per climate, each CWC surface as a map; with a
    fragility result, both risks along the line."""
    series = {main.name: main.risk.p_per_passage.max(axis=0)}
    if second is not None:
        series[second.name] = second.risk.p_per_passage.max(axis=0)
    without = None if main.without_barrier is None else np.where(
        s.barrier < 1, main.without_barrier.p_per_passage.max(axis=0), np.nan)  # drawn where a barrier stands
    restricted = None
    if main.restricted_kmh is not None:
        r = np.where(np.isnan(main.restricted_kmh), np.inf, main.restricted_kmh).min(axis=0)
        restricted = np.where(np.isinf(r) & (r > 0), np.nan, r)
    figs = {"along_line": along_line(
        s.from_km, s.to_km, s.speed_kmh, series, s.exposure, s.barrier, out / "risk-along-line.png",
        threshold=None if threshold is None else (threshold.value, threshold.per), without_barrier=without,
        restricted_kmh=restricted, floor_kmh=line.restriction_floor_kmh, title=f"{line.name} ({line.provenance.status})")}
    if fragility is not None:
        figs["fragility_along_line"] = both_risks(
            s.from_km, s.to_km, main.risk.p_per_passage, fragility.risk.p_per_passage, out / "risk-fragility.png",
            f"{line.name}: two risk figures ({fragility.wind.name}; {fragility.with_curves} nodes with full curves)")
    for name, c in line.climates.items():
        figs[f"wind_rose_{name}"] = wind_rose(c.frequency, c.weibull_a_ms, out / f"wind-rose-{name}.png",
                                                           f"wind climate '{c.name}' ({c.provenance.status})")
    for tag, v in (("", main), ("_compare", second)):
        if v is None:
            continue
        for k, (cant, surf) in enumerate(v.surfaces.items()):
            suffix = tag + (f"_{k + 1}" if len(v.surfaces) > 1 else "")
            figs[f"surface{suffix}"] = surface_map(
                surf.speeds_kmh, surf.angles_deg, surf.ancs_ms2, surf.cwc_ms, surf.status,
                out / f"cwc-surface{suffix.replace('_', '-')}.png",
                f"CWC surface of '{v.name}' (cant {cant * 1000:g} mm in curves)", surf.bracket_top_ms)
    return figs
