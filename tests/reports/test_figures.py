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
