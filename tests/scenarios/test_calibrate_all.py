"""`calibrate --stage all` end to end with tiny budgets: the summary, the files, the validation, and a rerun."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import yaml
from crosswind.scenarios.cli import main
from crosswind.scenarios.inputs import DEFAULT_CALIBRATION, load_vehicle


def _json(capsys) -> dict:
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    data = yaml.safe_load(DEFAULT_CALIBRATION.read_text())
    data["run"] = str(DEFAULT_CALIBRATION.parent.parent / "runs" / "cwc-baseline.yaml")
    data["screening"].update({"trajectories": 2})
    data["stage1"].update({"budget": 6, "initial_points": 4})
    # knots on table angles: the compiled model of the table is reused
    data["stage2"].update({"coefficients": ["C_Mx"], "knots_deg": [15, 20, 25], "iterations": 2, "half_width": 0.06})
    path = tmp_path_factory.mktemp("cal") / "tiny.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_stage_all_writes_a_vehicle_a_report_and_a_validation(tiny, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["calibrate", "--stage", "all", str(tiny), "--out", str(out), "--workers", "2", "--json"])
    s = _json(capsys)
    assert code == (0 if s["compliant"] else 1)
    assert set(s["stages"]) == {"screening", "stage1", "stage2", "validation"}
    for st in s["stages"].values():
        assert st["wall_s"] > 0 and st["simulations"] > 0 and 0 <= st["main_process_share"] <= 1.5
        assert not st["skipped"]
    rows = s["calibration_cwc"]
    assert len(rows) == 16
    for r in rows:
        assert set(r) >= {"anc_ms2", "wind_angle_deg", "speed_kmh", "cwc_ms", "rcwc_ms", "margin_ms"}
        assert r["margin_ms"] == pytest.approx(r["cwc_ms"] - r["rcwc_ms"], abs=1e-6)
    assert s["max_violation_ms"] == pytest.approx(max([0.0] + [r["margin_ms"] for r in rows]), abs=1e-9)
    assert s["report"] is not None, s["report_reason"]
    for label in ("nominal", "stage 1", "stage 2"):
        v = s["validation"][label]
        assert len(v["per_condition"]) == 6
        assert len(Path(v["csv"]).read_text().splitlines()) == 1 + 77  # plain CSV: header, 77 points
    # the final vehicle: complete, factors on record, and `cwc` reproduces the calibration CWCs from its run file
    vehicle = load_vehicle(s["vehicle"])
    assert set(vehicle.calibration_factors) >= {"aero_scale", "aero_knots", "stage1"}
    assert main(["cwc", s["run"], "--points", "calibration", "--workers", "2", "--no-report", "--out",
                 str(tmp_path / "check"), "--json"]) in (0, 1)
    check = _json(capsys)
    found = {(r["anc_ms2"], r["wind_angle_deg"], r["speed_kmh"]): r["cwc_ms"] for r in rows}
    table = Path(check["results"]).read_text().splitlines()  # plain CSV
    for r in csv.DictReader(table):
        key = (float(r["anc_ms2"]), float(r["wind_angle_deg"]), float(r["speed_kmh"]))
        assert float(r["cwc_unrounded_ms"]) == pytest.approx(found[key], abs=1e-6)

    # a second run finds every stage complete for the same inputs: nothing is simulated again
    assert main(["calibrate", "--stage", "all", str(tiny), "--out", str(out), "--workers", "2", "--json",
                 "--no-report"]) == code
    again = _json(capsys)
    assert all(st["skipped"] and st["simulations"] == 0 for st in again["stages"].values()), again["stages"]
    assert again["calibration_cwc"] == rows


def test_stage2_without_stage1_says_so(tmp_path, capsys):
    assert main(["calibrate", "--stage", "2", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "stage 1" in err and "summary.json" in err
