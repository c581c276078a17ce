"""Every benchmark's --quick mode runs (issue 27, item 5): the same code path as ``make bench`` with tiny grids,
budgets and repetitions, so that no benchmark can break unseen.  Timings are not asserted (a shared machine);
what each benchmark guarantees by construction is."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"

#: benchmark -> (extra flags beside --quick, keys its last line (JSON) must hold)
QUICK = {
    "b1_simulation": ([], {"benchmark", "median_ms", "ratios", "max_dq_q0", "agreement"}),
    "b2_cwc_table": ([], {"benchmark", "points", "wall_s_median", "wall_s_median_workers_1", "same_cwcs"}),
    "b3_calibration": ([], {"benchmark", "stages", "stage1_best_J", "stage2_objective", "cwc_minus_rcwc_ms"}),
    "b4_export": ([], {"name", "points", "cwc", "max_abs_diff_dq_q0"}),
    "b5_line_risk": ([], {"benchmark", "surface_nodes", "surface_cold_s_median", "generated_eval_ms_median"}),
    "b6_gradient": ([], {"benchmark", "lines", "ratios", "within_band"}),
    "b7_batch": ([], {"benchmark", "histories", "wall_s_median"}),
    "b8_reference_check": ([], {"benchmark", "variants", "draws", "bounded_fraction", "worst_ratio"}),
    "b9_probabilistic_cwc": (["--split"], {"benchmark", "simulations", "widest_half_width_ms", "rows", "split"}),
    "b10_fragility_risk": ([], {"benchmark", "cold_s", "warm_s", "resumed_csv_equal", "nodes_with_curves"}),
    "b11_adversary": ([], {"benchmark", "wall_s", "outcome", "rounds"}),
    "b12_fmu": ([], {"benchmark", "points", "fmus", "max_abs_diff_ms", "within_target", "fmu_s_per_sim", "gust"}),
    "b13_contact": ([], {"benchmark", "points", "change_ms", "table_wall_ms_per_simulation", "why"}),
}


def test_every_benchmark_has_a_quick_mode_here_and_a_line_in_make_bench():
    scripts = {p.stem for p in BENCHMARKS.glob("b*_*.py")}
    assert scripts == set(QUICK)
    makefile = (BENCHMARKS.parent / "Makefile").read_text()
    assert all(f"benchmarks/{name}.py" in makefile for name in scripts)


@pytest.mark.parametrize("name", list(QUICK))
def test_the_quick_mode_runs_and_ends_with_its_json_line(name, tmp_path):
    flags, keys = QUICK[name]
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(BENCHMARKS / f"{name}.py"), "--quick", *flags], capture_output=True,
                          text=True, timeout=600, cwd=tmp_path, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.strip().splitlines()
    assert len(lines) >= 2  # its table, then the JSON line
    summary = json.loads(lines[-1])
    assert keys <= set(summary), keys - set(summary)
    if name == "b2_cwc_table":  # one worker and two give the same CWCs bit for bit (each point is a pure function)
        assert summary["same_cwcs"] is True
    if name == "b12_fmu":  # crosswind's own FMU: the native CWC within 0.05 m/s
        assert summary["within_target"] is True
    if name == "b10_fragility_risk":  # the rerun reads every node back: the same risk.csv
        assert summary["resumed_csv_equal"] is True
    if name == "b13_contact":  # the S1002 / 60E1 pair shifts the contact points and unloads more: lower CWCs
        assert summary["change_ms"]["max"] < 0.0
        (point,) = summary["why"].values()
        assert point["profile pair"] < point["linearised contact"]
    if name == "b11_adversary":  # one whole robust round: the whole-table reference, a search that stays compliant
        (round0,) = summary["rounds"][:1]
        assert round0["min_margin_ms"] <= round0["max_margin_ms"] <= 0.0  # at or below every RCWC
        assert summary["outcome"] in ("bounded", "cap") and (summary["outcome"] == "bounded") == (
            round0["worst_ratio"] <= 1.0)
        for a in round0["adversaries"]:
            assert a["final_ratio"] >= a["start_ratio"] and a["min_required_margin_ms"] >= 0.015
