"""Figures from plain data: the six-panel CWC figure and its required-speed bands, coefficients, convergence."""

from __future__ import annotations

import numpy as np
from crosswind.reports import figures


def _rows(offset=0.0):
    rows = []
    for anc, angle in ((0.0, 90.0), (0.0, 80.0), (0.0, 60.0), (0.0, 40.0), (0.5, 90.0), (1.0, 90.0)):
        for s in (250, 260, 270, 280, 290, 300):
            rows.append({"anc_ms2": anc, "wind_angle_deg": angle, "speed_kmh": float(s),
                         "mark": "C*" if s in (260, 280, 300) else "V", "cwc_ms": 40 - s / 20 + offset,
                         "rcwc_ms": 40 - s / 20})
    return rows


def test_required_bands_cover_consecutive_starred_speeds():
    rows = [{"speed_kmh": s, "mark": m} for s, m in ((160, "V*"), (180, "V*"), (200, "V"), (260, "C*"), (280, "V"))]
    assert figures._required_bands(rows) == [(155.0, 185.0), (255.0, 265.0)]


def test_cwc_panels_draw_six_conditions_and_every_series(tmp_path):
    path = figures.cwc_panels({"nominal": _rows(-0.3), "calibrated": _rows(-0.1)}, tmp_path / "cwc.png", "t")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 20_000


def test_coefficient_and_convergence_figures(tmp_path):
    beta = np.linspace(0, 90, 31)
    curves = {c: np.sin(np.radians(beta)) for c in ("C_Fx", "C_Fy", "C_Fz", "C_Mx", "C_My", "C_Mz")}
    assert figures.coefficient_curves(beta, {"a": curves}, tmp_path / "c.png").exists()
    assert figures.convergence([1.0, None, 0.5, 0.2], tmp_path / "j.png", 2).exists()


def test_an_interval_open_at_one_end_breaks_the_band_and_is_marked_at_its_finite_end(tmp_path):
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    cond = (0.0, 90.0)
    rows = [{"anc_ms2": 0.0, "wind_angle_deg": 90.0, "speed_kmh": s, "low_ms": lo, "high_ms": hi}
            for s, lo, hi in ((250.0, 30.0, 31.0), (260.0, 29.0, 30.0), (270.0, 28.5, float("inf")),
                              (280.0, 28.0, 29.0), (290.0, 27.0, 28.0), (300.0, -float("inf"), 27.5))]
    ax = Figure().subplots()
    assert figures._band(ax, rows, cond, "tab:red") == 2
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(bands) == 2  # 250-260 and 280-290: never drawn through the open interval at 270
    spans = sorted((p.get_paths()[0].vertices[:, 0].min(), p.get_paths()[0].vertices[:, 0].max()) for p in bands)
    assert spans == [(250.0, 260.0), (280.0, 290.0)]
    marks = {(line.get_marker(), float(line.get_xdata()[0]), float(line.get_ydata()[0])) for line in ax.lines}
    assert marks == {("^", 270.0, 28.5), ("v", 300.0, 27.5)}  # the finite end, pointing to the open side
    path = figures.cwc_panels({"p": [dict(r, mark="C*", cwc_ms=29.0, rcwc_ms=28.0) for r in rows]},
                              tmp_path / "open.png", bands={"p": rows})
    assert path.stat().st_size > 10_000


def test_an_open_interval_of_u_p_is_shaded_hatched_to_the_panels_edge_and_named_in_the_legend(tmp_path):
    from crosswind.reports import fragility_figures
    from matplotlib.figure import Figure

    u = np.linspace(10.0, 30.0, 50)
    data = {"mean_wind_ms": u, "p_exceed_fit": 1 / (1 + np.exp(-(u - 20.0))), "level_wind_ms": [15.0, 20.0, 25.0],
            "p_exceed": [0.1, 0.5, 0.9], "p_exceed_low": [0.05, 0.4, 0.8], "p_exceed_high": [0.2, 0.6, 0.95],
            "cwcs": [{"probability": 0.5, "mean_wind_ms": 20.0, "low_ms": 19.0, "high_ms": float("inf"),
                      "gust_equivalent_ms": 30.0}]}
    ax = Figure().subplots()
    fragility_figures._panel(ax, data, "open", log=False)
    span = next(p for p in ax.patches if p.get_hatch() == "//")
    xs = span.get_path().transformed(span.get_patch_transform()).vertices[:, 0]
    assert min(xs) == 19.0 and max(xs) == ax.get_xlim()[1]  # from the finite end to the edge
    assert any("interval open above" in t.get_text() for t in ax.get_legend().get_texts())
    assert fragility_figures.fragility_figure([data], ["open"], tmp_path / "f.png").stat().st_size > 10_000
