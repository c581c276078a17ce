"""`crosswind risk` on a small line: files, cache by content, comparison, report, and bad line files."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from crosswind.optimise.risk import content_key
from crosswind.optimise.risk.surface import surface_axes
from crosswind.scenarios.cli import main
from crosswind.scenarios.execution.executors import SerialExecutor
from crosswind.scenarios.inputs import DATA, DEFAULT_LINE, load_line, load_vehicle
from crosswind.scenarios.outputs.results import read_results, records_path
from crosswind.scenarios.runs.risk import run_risk, surface_job

CLIMATE = {"name": "test-climate", "provenance": {"source": "test", "status": "illustrative"},
           "sectors": [{"from_deg": 30 * i, "frequency": f, "weibull_a_ms": a, "weibull_k": 2.0}
                       for i, (f, a) in enumerate(zip([0.05, 0.05, 0.05, 0.1, 0.05, 0.05, 0.1, 0.1, 0.15, 0.15, 0.1,
                                                       0.05], [4, 4, 4, 5, 4, 4, 5, 6, 7, 7, 6, 5]))]}
# speeds 280-300 only (the restriction floor is 280): 2 speeds x 17 angles x a_nc {0, 0.5} = 68 surface nodes
LINE = {"name": "test-line", "provenance": {"source": "test", "status": "illustrative"},
        "restriction_floor_kmh": 280, "threshold": {"per_passage": 1.0e-7}, "climates": {"windy": CLIMATE},
        "sections": [
            {"from_km": 0.0, "to_km": 2.0, "speed_kmh": 300, "anc_ms2": 0.0, "curve": "straight", "bearing_deg": 0,
             "exposure": 1.3, "climate": "windy", "trains_per_year": 20000},
            {"from_km": 2.0, "to_km": 3.5, "speed_kmh": 280, "anc_ms2": 0.5, "curve": "left", "bearing_deg": 20,
             "exposure": 1.2, "barrier": 0.7, "climate": "windy", "trains_per_year": 20000},
            {"from_km": 3.5, "to_km": 5.0, "speed_kmh": 300, "anc_ms2": 0.0, "curve": "straight", "bearing_deg": 90,
             "exposure": 0.0, "climate": "windy", "trains_per_year": 20000}]}


def _write(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _vehicle(tmp: Path, name: str, mass_kg: float | None = None, file_name: str | None = None) -> Path:
    data = yaml.safe_load((DATA / "vehicles" / "hs-baseline.yaml").read_text())
    data["name"] = name
    data["aerodynamics"] = str(DATA / "coefficients" / "hs-generic-leading-car.yaml")
    if mass_kg is not None:
        data["car_body"]["mass_kg"] = mass_kg
    return _write(tmp / (file_name or f"{name}.yaml"), data)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("risk")
    line = _write(tmp / "line.yaml", LINE)
    return line, tmp / "out", run_risk(line, tmp / "out", executor=SerialExecutor())


def test_csv_has_a_row_per_section_and_direction(small):
    _, _, run = small
    lines = run.csv.read_text().splitlines()
    header = lines[0].split(",")
    for column in ("from_km", "to_km", "direction", "speed_kmh", "anc_ms2", "bearing_deg", "exposure", "barrier",
                   "worst_sector_from_deg", "worst_wind_angle_deg", "worst_cwc_ms", "p_per_passage",
                   "exceedances_per_year", "restricted_speed_kmh"):
        assert column in header
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    assert [(r["from_km"], r["direction"]) for r in rows] == [("0", "up"), ("0", "down"), ("2", "up"),
                                                             ("2", "down"), ("3.5", "up"), ("3.5", "down")]
    p = np.array([float(r["p_per_passage"]) for r in rows])
    assert np.all(p[:4] > 0) and np.all(p[4:] == 0)  # exposure 0: no risk
    assert float(rows[0]["exceedances_per_year"]) == pytest.approx(20000 * p[0], rel=1e-5)
    assert rows[2]["curve"] == "left" and rows[3]["curve"] == "right"  # the down train sees the curve the other way
    assert float(rows[2]["p_per_passage_without_barrier"]) > float(rows[2]["p_per_passage"])
    assert 0 < p[0] < 1e-2


def test_surface_is_written_with_its_key_and_interpolates_to_its_nodes(small):
    _, out, run = small
    (surf,) = run.vehicle.surfaces.values()
    (path,) = run.vehicle.surface_files
    assert path.read_text().startswith("anc_ms2,") and records_path(path).is_file() and run.vehicle.nodes == 68
    nodes = read_results(path)
    assert len(nodes) == 68
    checked = 0
    for (anc, angle, speed), p in nodes.items():
        if p.status == "ok":
            value, assessed = surf.interpolate(speed, angle, anc)
            assert assessed and float(value) == p.cwc_ms
            checked += 1
    assert checked > 30


def test_figures_and_the_report_with_the_provenance_box_first(small):
    _, _, run = small
    for key in ("along_line", "wind_rose_windy", "surface"):
        assert run.figures[key].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    if run.report.pdf is None:
        pytest.skip(f"no PDF: {run.report.reason}")
    assert run.report.pdf.read_bytes()[:4] == b"%PDF"
    if shutil.which("pdftotext"):
        text = subprocess.run(["pdftotext", str(run.report.pdf), "-"], capture_output=True, text=True).stdout
        assert text.index("Data provenance") < text.index("Summary")
        assert "line 'test-line': all values illustrative" in " ".join(text.split()).replace("’", "'")


def test_a_second_run_reuses_the_surface_and_prints_the_json_summary(small, capsys):
    line, out, run = small
    assert main(["risk", str(line), "--out", str(out), "--workers", "1", "--no-report", "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in ("sections", "line_annual_exceedances", "worst", "over_threshold", "csv", "report"):
        assert key in s
    assert s["sections"] == 3 and s["surface_nodes_computed"] == 0
    assert s["line_annual_exceedances"] == pytest.approx(run.vehicle.risk.line_annual_exceedances, rel=1e-12)
    assert s["worst"]["p"] == pytest.approx(float(run.vehicle.risk.p_per_passage.max()))


def test_the_surface_cache_is_keyed_by_content_not_by_name(tmp_path, small):
    from crosswind.scenarios.inputs import load_scenario

    a = load_scenario(_vehicle(tmp_path, "same-name", 54840.0, "a.yaml"))
    b = load_scenario(_vehicle(tmp_path, "same-name", 50000.0, "b.yaml"))
    renamed = load_scenario(_vehicle(tmp_path, "another-name", 54840.0, "c.yaml"))
    key = {k: content_key(surface_job(s), 0.15) for k, s in (("a", a), ("b", b), ("renamed", renamed))}
    assert key["a"] != key["b"]
    assert key["a"] == key["renamed"]
    assert key["a"] != content_key(surface_job(a), 0.10)  # the cant is part of the content


def test_compare_two_vehicles(small, tmp_path, capsys):
    line, out, run = small
    light = _vehicle(tmp_path, "hs-baseline", 50000.0, "light.yaml")  # same name as the baseline, lighter body
    assert main(["risk", str(line), "--vehicle", str(light), "--compare", str(DATA / "vehicles" / "hs-baseline.yaml"),
                 "--out", str(out), "--workers", "1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["surface_nodes_computed"] == 68 and s["compare"]["surface_nodes_computed"] == 0  # baseline reused
    tex = (out / "risk-report.tex").read_text()
    assert "compared with" in tex and "ratio" in tex and "cwc-surface-compare.png" in tex
    assert len(list(out.glob("cwc-surface-*.csv"))) == 2  # one per vehicle content
    assert s["line_annual_exceedances"] > s["compare"]["line_annual_exceedances"]  # the lighter body is weaker
    lines = Path(s["csv"]).read_text().splitlines()
    header = lines[0].split(",")
    rows = [dict(zip(header, r.split(","))) for r in lines[1:]]
    for r in rows[:4]:
        ratio = float(r["p_per_passage_compare"]) / float(r["p_per_passage"])
        assert float(r["p_ratio_compare"]) == pytest.approx(ratio, rel=1e-4) and ratio < 1


def test_the_embedded_example_line_and_its_surface():
    from crosswind.scenarios.inputs import load_scenario

    sc = load_scenario()
    line = load_line(DEFAULT_LINE, sc.wind, sc.env.default_cant_m)
    assert line.provenance.status == "illustrative" and len(line.sections) >= 10
    assert line.sections[-1].to_km - line.sections[0].from_km >= 30
    assert {s.curve for s in line.sections} == {"left", "right", "straight"}
    assert any(s.barrier < 1 for s in line.sections) and len(line.climates) == 1
    ancs = sorted({s.anc_ms2 for s in line.sections if s.anc_ms2 > 0})
    speeds, angles, anc_axis = surface_axes(line.restriction_floor_kmh, max(s.speed_kmh for s in line.sections), ancs)
    assert len(speeds) * len(angles) * len(anc_axis) == 680  # the size the README and the line file state
    assert np.all(np.diff(speeds) <= 20) and angles[0] == 10 and angles[-1] == 170


# ---------------------------------------------------------------- bad files
def _mutated(path: Path, change) -> Path:
    data = json.loads(json.dumps(LINE))
    change(data)
    return _write(path, data)


def _set(i, key, value):
    def change(d):
        d["sections"][i][key] = value
    return change


def _drop(i, key):
    def change(d):
        del d["sections"][i][key]
    return change


def _sector(key, value, index=0):
    def change(d):
        d["climates"]["windy"]["sectors"][index][key] = value
    return change


BAD = [
    (_drop(0, "exposure"), "sections[0].exposure"),
    (_set(0, "exposure", -0.5), "sections[0].exposure"),
    (_set(1, "barrier", 0.0), "sections[1].barrier"),
    (_set(1, "barrier", 1.5), "sections[1].barrier"),
    (_set(0, "speed_kmh", 100), "108 km/h"),
    (_set(1, "from_km", 2.5), "sections[1].from_km"),  # a gap
    (_set(1, "from_km", 1.5), "sections[1].from_km"),  # overlapping
    (_set(0, "to_km", 0.0), "sections[0].to_km"),
    (_set(0, "curve", "sideways"), "sections[0].curve"),
    (_set(0, "anc_ms2", 0.5), "sections[0].anc_ms2"),  # a_nc on straight track
    (_set(0, "climate", "stormy"), "sections[0].climate"),
    (_set(0, "bearing_deg", 360), "sections[0].bearing_deg"),
    (_set(0, "trains_per_year", -1), "sections[0].trains_per_year"),
    (_set(0, "speed", 300), "sections[0].speed"),  # unknown key
    (_sector("frequency", 0.5), "frequencies summing to 1"),
    (_sector("from_deg", 15, 1), "sectors[1].from_deg"),
    (_sector("weibull_a_ms", 0), "sectors[0].weibull_a_ms"),
    (lambda d: d["climates"]["windy"]["sectors"].pop(), "12 sectors"),
    (lambda d: d.pop("sections"), "sections"),
    (lambda d: d.update(threshold={"per_passage": -1}), "threshold.per_passage"),
    (lambda d: d.update(restriction_floor_kmh=50), "restriction_floor_kmh"),
    (lambda d: d.pop("provenance"), "provenance"),
]


@pytest.mark.parametrize("change, words", BAD, ids=[w for _, w in BAD])
def test_a_bad_line_file_exits_2_with_one_line(tmp_path, capsys, change, words):
    path = _mutated(tmp_path / "bad-line.yaml", change)
    assert main(["risk", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "bad-line.yaml" in err and words in err, err


@pytest.mark.parametrize("args, words", [
    (["--threshold", "abc"], "--threshold"), (["--threshold", "2"], "--threshold"),
    (["--threshold", "1e-3/decade"], "--threshold"), (["no-such-line.yaml"], "no such file"),
    (["--vehicle", "no-such-vehicle.yaml"], "no-such-vehicle.yaml")])
def test_bad_arguments_exit_2_with_one_line(tmp_path, capsys, args, words):
    with pytest.raises(SystemExit) as exc:
        code = main(["risk", *args, "--out", str(tmp_path / "out"), "--workers", "1"])
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_yaml_syntax_error_in_a_line_file(tmp_path, capsys):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nsections: [\n")
    assert main(["risk", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "broken.yaml" in err


def test_vehicle_file_loads_as_a_complete_vehicle(tmp_path):
    assert load_vehicle(_vehicle(tmp_path, "x")).car_body.mass_kg == 54840.0


def test_the_surface_on_a_dask_cluster_equals_the_serial_one(small, tmp_path, capsys):
    from distributed import LocalCluster

    line, _, run = small
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=":0") as cluster:
        assert main(["risk", str(line), "--out", str(tmp_path / "dask"), "--dask", cluster.scheduler_address,
                     "--no-report", "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["surface_nodes_computed"] == 68
    (serial,) = run.vehicle.surface_files
    def values(path):
        return {k: (p.cwc_ms, p.status, p.simulations) for k, p in read_results(path).items()}

    assert values(tmp_path / "dask" / serial.name) == values(serial)
    assert s["line_annual_exceedances"] == run.vehicle.risk.line_annual_exceedances
