"""`crosswind calibrate --method gradient`: argument contradictions exit 2 in one line; the default run ends
with every calibration CWC in [RCWC - 0.25, RCWC] and writes files the other commands accept."""

from __future__ import annotations

import json

import pytest
from crosswind.optimise.gradient import GradientSettings
from crosswind.scenarios.cli import main
from crosswind.scenarios.errors import UsageError
from crosswind.scenarios.execution.executors import SerialExecutor
from crosswind.scenarios.inputs import load_vehicle
from crosswind.scenarios.outputs.results import ResumeMismatch
from crosswind.scenarios.runs.gradient import constrained_points, run_gradient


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


def test_constrained_sets_are_the_marked_table_points(calibration):
    assert constrained_points(calibration, "calibration") == list(calibration.calibration_points)
    required = constrained_points(calibration, "required")
    assert required and all(rp.point.mark.endswith("*") for rp in required)
    assert len(constrained_points(calibration, "all")) == len(calibration.grid.points) == 77
    assert all(rp.gust_peak_ms == calibration.targets.target(rp.point) for rp in required)
    with pytest.raises(UsageError):
        constrained_points(calibration, "some")


def test_gradient_constrained_at_the_required_points(calibration, tmp_path):
    """One SLSQP iteration over the required points: the objective and constraints are theirs, the summary and
    the run file say so, the 77-point table is computed, and a log of another set is never resumed."""
    settings = GradientSettings(max_iterations=1)
    run = run_gradient(calibration, tmp_path, SerialExecutor(), report=False, settings=settings,
                       constrain="required")
    s = run.to_json()
    required = constrained_points(calibration, "required")
    assert s["constrain"] == "required" and s["constrained_points"] == len(required) == len(s["y"])
    assert s["J"] == pytest.approx(sum((y - 0.9) ** 2 for y in s["y"]), rel=1e-12)
    assert s["table"]["points"] == 77 and len(run.table.rows()) == 77
    assert "--constrain required" in (tmp_path / "cwc-interoperable-gradient.yaml").read_text().splitlines()[0]
    assert "required points" in load_vehicle(s["vehicle"]).provenance.source
    with pytest.raises(ResumeMismatch):  # the default set's inputs key differs: no mixing of logs
        run_gradient(calibration, tmp_path, SerialExecutor(), report=False, settings=settings, resume=True)
