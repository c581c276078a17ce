"""`crosswind calibrate --method gradient`: argument contradictions exit 2 in one line; the default run ends
with every calibration CWC in [RCWC - 0.25, RCWC] and writes files the other commands accept."""

from __future__ import annotations

import json

import pytest
from crosswind.scenarios.cli import main
from crosswind.scenarios.inputs import load_vehicle


@pytest.mark.parametrize("argv", [
    ["calibrate"],
    ["calibrate", "--method", "gradient", "--stage", "1"],
    ["calibrate", "--method", "gradient", "--budget", "5"],
    ["calibrate", "--stage", "1", "--variables", "all"],
    ["calibrate", "--stage", "2", "--jacobian", "fd"],
])
def test_contradictions_exit_2_in_one_line(argv, tmp_path, capsys):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("crosswind calibrate: error:")
    assert not (tmp_path / "gradient").exists()


def test_retained_needs_a_screening(tmp_path, capsys):
    assert main(["calibrate", "--method", "gradient", "--variables", "retained", "--out", str(tmp_path)]) == 2
    assert "crosswind screen" in capsys.readouterr().err


def test_default_gradient_calibration(tmp_path, capsys):
    assert main(["calibrate", "--method", "gradient", "--workers", "2", "--no-report", "--out", str(tmp_path),
                 "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in ("vehicle", "run", "wall_s", "simulations", "sensitivity_simulations", "calibration_cwc", "J"):
        assert key in s
    assert s["feasible"] and min(s["y"]) >= 0.9
    margins = [r["margin_ms"] for r in s["calibration_cwc"]]
    assert len(margins) == 16 and all(-0.25 <= m <= 0.0 for m in margins), margins
    vehicle = load_vehicle(s["vehicle"])
    assert vehicle.provenance.status == "illustrative"
    assert "gradient" in (tmp_path / "gradient" / "interoperable-gradient.yaml").read_text()
