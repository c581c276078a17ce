"""Morris screening on the quasi-static model (instant): C_Mx dominates, as in the paper."""

from __future__ import annotations

from crosswind.scenarios.calibrate_run import run_screening
from crosswind.scenarios.executors import SerialExecutor


def test_morris_on_the_quasi_static_model_ranks_c_mx_first(calibration, tmp_path):
    run = run_screening(calibration, tmp_path, SerialExecutor(), trajectories=8, seed=4, model="quasi-static")
    ranking = run.result.ranking()
    assert ranking[0] == "C_Mx"
    mu_star = dict(zip(run.result.names, run.result.mu_star))
    assert mu_star["C_Mx"] > 2 * max(v for k, v in mu_star.items() if k != "C_Mx")
    # drag is balanced by traction at rail level: it cannot move the wheel loads
    assert mu_star["C_Fx"] == 0.0
    # the retained set: six smallest fixed, and r_v2 forced
    assert len(run.retained) == 24 - 6 - ("r_v2" not in ranking[-6:])
    assert "r_v2" not in run.retained
    assert (tmp_path / "retained.yaml").exists() and (tmp_path / "morris-table.tex").read_text().count(r"\\") == 25
