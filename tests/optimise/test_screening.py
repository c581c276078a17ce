"""Morris screening on the quasi-static model (instant): C_Mx dominates, as in the paper, and the
elementary effects have the signs and size the roll balance gives them."""

from __future__ import annotations

import numpy as np
import pytest
from crosswind.scenarios.execution.executors import SerialExecutor
from crosswind.scenarios.runs.screening import run_screening


@pytest.fixture(scope="module")
def qs_screening(calibration, tmp_path_factory):
    return run_screening(calibration, tmp_path_factory.mktemp("screen"), SerialExecutor(), trajectories=8, seed=4,
                         model="quasi-static")


def test_morris_on_the_quasi_static_model_ranks_c_mx_first(qs_screening):
    run = qs_screening
    ranking = run.result.ranking()
    assert ranking[0] == "C_Mx"
    mu_star = dict(zip(run.result.names, run.result.mu_star))
    assert mu_star["C_Mx"] > 2 * max(v for k, v in mu_star.items() if k != "C_Mx")
    # the retained set: six smallest fixed, and r_v2 forced
    assert len(run.retained) == 24 - 6 - ("r_v2" not in ranking[-6:])
    assert "r_v2" not in run.retained
    out = run.files["retained"].parent
    assert (out / "morris-table.tex").read_text().count(r"\\") == 25


def test_elementary_effects_have_the_physical_signs(qs_screening):
    mu = dict(zip(qs_screening.result.names, qs_screening.result.mu))
    assert mu["C_Mx"] > 0 and mu["C_Fz"] > 0  # more overturning moment or lift: more unloading
    assert mu["M_c"] < 0 and mu["M_b"] < 0  # more weight on the windward wheels: less unloading
    assert mu["h_c"] > 0  # a higher car body leans further on its springs


def test_elementary_effects_are_the_responses_along_each_trajectory(qs_screening):
    """μ* recomputed by hand from the logged samples and responses: the wiring of points, responses and
    variables into SALib is right (a shuffled response or a wrong step would break it)."""
    res = qs_screening.result
    d = len(res.names)
    x, y = res.samples.reshape(-1, d + 1, d), res.responses.reshape(-1, d + 1)
    effects = {n: [] for n in res.names}
    for xt, yt in zip(x, y):
        for step in range(d):
            delta = xt[step + 1] - xt[step]
            i = int(np.flatnonzero(delta)[0])
            effects[res.names[i]].append((yt[step + 1] - yt[step]) / delta[i])
    for n, mu_star in zip(res.names, res.mu_star):
        assert mu_star == pytest.approx(np.mean(np.abs(effects[n])), rel=1e-9, abs=1e-12)


def test_c_mx_dominates_lift_by_the_lee_rail_moment_ratio(qs_screening, calibration):
    """The lee-rail moment is C_Mx + (b0/d)·C_Fz: at the screened yaw angle the C_Mx factor moves it about
    C_Mx/(0.25·C_Fz) ≈ 5 times more than the lift factor, and only C_Mx also leans the body on its springs."""
    mu_star = dict(zip(qs_screening.result.names, qs_screening.result.mu_star))
    ratio = mu_star["C_Mx"] / mu_star["C_Fz"]
    assert 4.0 < ratio < 8.0, ratio
