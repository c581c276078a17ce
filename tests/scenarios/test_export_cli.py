"""``crosswind export c|fmu`` on the command line: the embedded vehicle, a calibrated one, and one-line errors."""

from __future__ import annotations

import dataclasses
import json
import subprocess

import pytest
from crosswind.scenarios import api
from crosswind.scenarios.cli import main
from crosswind.scenarios.inputs import load_vehicle
from crosswind.scenarios.runs.stage1 import write_calibrated
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.parameters import Provenance
from crosswind.symbolic.simulate import Simulator
from crosswind.symbolic.wind.base import WindModel


def test_export_c_embedded_vehicle(tmp_path, capsys):
    out = tmp_path / "pkg"
    assert main(["export", "c", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["vehicle"] == "hs-baseline" and summary["parameters"] > 100
    for name in summary["files"]:
        assert (out / name).is_file()
    assert not [p for p in out.iterdir() if p.name.startswith(".crosswind-export-")]  # the build folder is gone


def test_export_c_of_a_calibrated_vehicle_builds_and_agrees(tmp_path, calibration, scenario):
    """A vehicle as `calibrate` writes it (scaled coefficients, factors on record) exports and runs."""
    vehicle = dataclasses.replace(calibration.scenario.vehicle, name="interoperable-test",
                                  aero_scale={**calibration.scenario.vehicle.aero_scale, "C_Mx": 1.07})
    files = write_calibrated(calibration, vehicle, tmp_path, "stage 1", "pytest", {"C_Mx": 1.07})
    out = tmp_path / "pkg"
    assert main(["export", "c", "--vehicle", str(files["vehicle"]), "--out", str(out)]) == 0
    assert "interoperable-test" in (out / "README.md").read_text()
    make = subprocess.run(["make", "-j2", "example"], cwd=out, capture_output=True, text=True, timeout=600)
    assert make.returncode == 0 and "warning" not in make.stderr.lower(), make.stderr
    ex = subprocess.run(["./example", "300", "90", "0", "28"], cwd=out, capture_output=True, text=True)
    value = float(ex.stdout.split()[0].split("=")[1])
    py = Simulator(load_vehicle(files["vehicle"]), scenario.env, scenario.wind).simulate(
        OperatingPoint.from_kmh(300, 90), 28.0)
    assert abs(value - py.max_dq_q0) <= 1e-9
    fmu = tmp_path / "interoperable.fmu"
    assert main(["export", "fmu", "--vehicle", str(files["vehicle"]), "--out", str(fmu), "--mean-wind-ms", "20"]) == 0
    validation = pytest.importorskip("fmpy.validation", reason="fmpy (a development dependency) validates the FMU")
    assert validation.validate_fmu(str(fmu)) == []


def test_export_fmu_refuses_a_path_that_is_not_an_fmu(tmp_path, capsys):
    assert main(["export", "fmu", "--out", str(tmp_path / "vehicle.zip")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ".fmu" in err


def test_export_fmu_checks_the_operating_point(tmp_path, capsys):
    assert main(["export", "fmu", "--out", str(tmp_path / "v.fmu"), "--speed-kmh", "50"]) == 2
    assert "--speed-kmh: expected a speed within 108-600 km/h (the model's range" in capsys.readouterr().err


class _OtherWind(WindModel):
    key = "other"
    name = "other"
    provenance = Provenance("test", "assumed")

    def gust_factor(self):
        return 1.3

    def history(self, gust_peak_ms, speed_ms, car_length_m, seed=None):
        raise NotImplementedError

    def describe(self):
        return "another wind model"

    def constants(self):
        return {}


@pytest.mark.parametrize("kind", ["c", "fmu"])
def test_another_wind_model_is_a_one_line_error(kind, tmp_path, capsys, monkeypatch, scenario):
    monkeypatch.setattr(api, "load_scenario", lambda *a, **k: dataclasses.replace(scenario, wind=_OtherWind()))
    out = tmp_path / ("pkg" if kind == "c" else "v.fmu")
    assert main(["export", kind, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "wind model 'other' has no C export" in err


def test_export_fmu_refuses_load_inputs_without_co_simulation(tmp_path, capsys):
    assert main(["export", "fmu", "--inputs", "loads", "--out", str(tmp_path / "v.fmu")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--inputs" in err and "co-simulation" in err
    assert not (tmp_path / "v.fmu").exists()
