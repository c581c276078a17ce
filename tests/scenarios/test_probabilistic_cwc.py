"""`crosswind cwc` with a turbulent wind: probabilistic CWCs, fragility CSV, resume, executors, the CLI.

Budgets are the smallest the level plan takes (32 realisations per point, two points), so the numbers are
rough; the checks are those a rough run must still pass (columns, consistency between the files, the
deterministic column equal to the Chinese-hat CWC, ratios inside the 0.5-1.5 defect band, byte-equal
resumed files).
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from crosswind.optimise import probabilistic
from crosswind.optimise.fragility import fit_fragility
from crosswind.optimise.probabilistic import FragilityTask, solve_fragility
from crosswind.scenarios import api
from crosswind.scenarios.cli import flags
from crosswind.scenarios.execution.dask_executor import DaskExecutor
from crosswind.scenarios.inputs import (
    DEFAULT_RUN,
    DEFAULT_WIND,
    ProbabilisticSettings,
    load_grid,
    load_run,
    load_scenario,
    load_targets,
)
from crosswind.scenarios.runs import cwc as cwc_run
from crosswind.scenarios.runs.probabilistic_cwc import DEFAULT_TURBULENT_WIND, LOG_NAME, job_of, probabilistic_table
from crosswind.symbolic.grid import Grid

SMALL = ProbabilisticSettings(probabilities=(0.5,), realisations_per_point=32, seed=3, bootstrap_replicates=20)
KEYS = [(0.0, 90.0, 280.0), (1.0, 90.0, 300.0)]


@pytest.fixture(scope="module")
def inputs():
    run = load_run(DEFAULT_RUN)
    grid = load_grid(run.grid)
    small = Grid("two-points", tuple(p for p in grid.points if p.key in KEYS), grid.provenance)
    return load_scenario(wind_file=DEFAULT_TURBULENT_WIND), small, load_targets(run.targets, grid)


@pytest.fixture(scope="module")
def table(inputs, tmp_path_factory):
    scenario, grid, targets = inputs
    out = tmp_path_factory.mktemp("probabilistic")
    return probabilistic_table(scenario, grid, targets, "all", out, report=False, settings=SMALL), out


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_the_table_has_the_probabilistic_columns_and_consistent_files(table):
    run, out = table
    rows = _rows(out / "cwc.csv")
    assert [(float(r["anc_ms2"]), float(r["wind_angle_deg"]), float(r["speed_kmh"])) for r in rows] == KEYS
    for r in rows:
        mean, low, high = (float(r[f"cwc_p50_{k}_ms"]) for k in ("mean", "low", "high"))
        assert low <= mean <= high
        gust = float(r["cwc_p50_gust_equivalent_ms"])
        assert gust == pytest.approx(mean * 1.3, abs=2e-4)  # the wind file's gust factor 1 + A·I_u
        assert 0.5 < float(r["ratio_to_deterministic"]) < 1.5  # outside: a defect (stochastic-wind.md §5)
        assert int(r["realisations"]) == 32 and r["status"] == "ok"
    fragility = _rows(out / "fragility.csv")
    assert len(fragility) == sum(int(r["levels"]) for r in rows)
    for f in fragility:
        assert 0 <= int(f["exceedances"]) <= int(f["realisations"])
        assert float(f["p_exceed_low"]) <= float(f["p_exceed"]) <= float(f["p_exceed_high"])
        assert 0.0 <= float(f["p_exceed_fit"]) <= 1.0
    # the curve object evaluates at any U and agrees with the CSV at the levels
    point = run.points[0]
    level = point.curve.levels[0]
    assert float(point.curve(level.mean_wind_ms)) == pytest.approx(float(fragility[0]["p_exceed_fit"]), rel=1e-5)


def test_the_deterministic_column_is_the_chinese_hat_cwc(table, inputs):
    run, _ = table
    _, grid, targets = inputs
    # the embedded turbulent file shares A, I_u and C with the embedded Chinese hat: its twin gives the same CWC
    plain = cwc_run.cwc_table(load_scenario(), grid, targets, "all")  # the same grid: the same search guesses
    want = {p.key: p.cwc_ms for p in plain.points}
    for p in run.points:
        assert p.cwc_deterministic_ms == pytest.approx(want[p.key], abs=1e-9)


def test_a_killed_run_resumed_on_two_workers_writes_the_same_files(table, inputs, tmp_path):
    run, out = table
    scenario, grid, targets = inputs
    resumed = tmp_path / "resumed"
    resumed.mkdir()
    # the state a kill after the first curve leaves: the log's header and one entry, with their records
    for name in (LOG_NAME, f".{LOG_NAME}.records"):
        lines = (out / name).read_text().splitlines(keepends=True)
        (resumed / name).write_text("".join(lines[:2]))
    (resumed / ".crosswind.lock").write_text((out / ".crosswind.lock").read_text())
    with api.local_workers(2) as workers:
        again = probabilistic_table(scenario, grid, targets, "all", resumed, workers, resume=True, report=False,
                                    settings=SMALL)
    assert again.computed == 1
    for name in ("cwc.csv", "fragility.csv"):
        assert (resumed / name).read_bytes() == (out / name).read_bytes()


def test_a_dask_cluster_gives_the_same_files(table, inputs, tmp_path):
    from distributed import LocalCluster

    run, out = table
    scenario, grid, targets = inputs
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=":0") as cluster:
        executor = DaskExecutor.connect(cluster.scheduler_address)
        try:
            probabilistic_table(scenario, grid, targets, "all", tmp_path, executor, report=False, settings=SMALL)
        finally:
            executor.close()
    for name in ("cwc.csv", "fragility.csv"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes()


def test_a_damaged_curve_is_set_aside_and_computed_again(table, inputs, tmp_path, capsys):
    run, out = table
    scenario, grid, targets = inputs
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    for name in (LOG_NAME, f".{LOG_NAME}.records", ".crosswind.lock"):
        (damaged / name).write_text((out / name).read_text())
    log = damaged / LOG_NAME
    lines = log.read_text().splitlines(keepends=True)
    lines[2] = lines[2].replace('"status": "ok"', '"status": "ok" ')  # an edit the checksum sees
    log.write_text("".join(lines))
    again = probabilistic_table(scenario, grid, targets, "all", damaged, resume=True, report=False, settings=SMALL)
    assert again.computed == 1
    assert "fails its checksum" in capsys.readouterr().err
    assert (damaged / "cwc.csv").read_bytes() == (out / "cwc.csv").read_bytes()


def _tiny_run(tmp_path: Path, probabilistic: dict | None = None) -> Path:
    grid = tmp_path / "grid.yaml"
    grid.write_text(yaml.safe_dump({"name": "tiny", "provenance": {"source": "test", "status": "illustrative"},
                                    "conditions": [{"anc_ms2": 0.0, "wind_angle_deg": 90,
                                                    "marks": {280: "C*", 300: "C*"}}]}))
    run = load_run(DEFAULT_RUN)
    doc = {"name": "tiny-turbulent", "vehicle": str(run.vehicle), "wind": str(DEFAULT_TURBULENT_WIND),
           "grid": str(grid), "targets": str(run.targets), "outputs": {"directory": str(tmp_path / "out")}}
    if probabilistic is not None:
        doc["probabilistic"] = probabilistic
    path = tmp_path / "run.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "crosswind.scenarios.cli", *args], capture_output=True, text=True)


def test_a_run_file_with_a_turbulent_wind_gives_the_probabilistic_table_and_its_report(tmp_path):
    run = _tiny_run(tmp_path, {"realisations_per_point": 32, "bootstrap_replicates": 20, "seed": 1})
    deterministic = ("cwc", str(run), "--wind", str(DEFAULT_WIND), "--no-report", "--workers", "1")
    assert _cli(*deterministic).returncode == 0 and (tmp_path / "out" / "coefficients.png").is_file()
    done = _cli("cwc", str(run), "--workers", "1", "--json")
    assert done.returncode == 0, done.stderr
    # one kind of run into a folder removes what only the other kind writes, saying so
    assert not (tmp_path / "out" / "coefficients.png").exists() and "removed coefficients.png" in done.stderr
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    for key in ("points", "simulations", "realisations_per_point", "csv", "fragility_csv", "report"):
        assert key in summary
    assert summary["points"] == 2 and summary["realisations_per_point"] == 32
    assert summary["simulations"] == sum(int(r["simulations"]) for r in _rows(Path(summary["csv"])))
    assert Path(summary["fragility_csv"]).is_file() and Path(summary["tex"]).is_file()
    tex = Path(summary["tex"]).read_text()
    assert "Fragility curves" in tex and "What drives the difference" in tex
    assert "ratio" in done.stdout and "U_0.5" in done.stdout  # the ratio printed per point
    done = _cli(*deterministic)
    assert done.returncode == 0 and "removed fragility.csv, fragility.png, fragility-curves.jsonl" in done.stderr
    assert not any((tmp_path / "out" / name).exists() for name in cwc_run.PROBABILISTIC_ONLY)
    assert LOG_NAME in cwc_run.PROBABILISTIC_ONLY and "cwc_ms" in _rows(tmp_path / "out" / "cwc.csv")[0]


def test_flags_replace_the_run_files_settings_and_are_refused_with_a_deterministic_wind(tmp_path):
    run = _tiny_run(tmp_path)
    done = _cli("cwc", "--realisations-per-point", "40", "--no-report", "--out", str(tmp_path / "det"))
    assert done.returncode == 2
    assert "--realisations-per-point only apply to a turbulent wind" in done.stderr
    done = _cli("cwc", str(run), "--probability", "1.5")
    assert done.returncode == 2 and "strictly between 0 and 1" in done.stderr


def test_the_run_files_probabilistic_block_is_validated(tmp_path):
    run = _tiny_run(tmp_path, {"probabilities": [0.5, 1.0]})
    done = _cli("cwc", str(run), "--no-report")
    assert done.returncode == 2
    assert "probabilistic.probabilities" in done.stderr and "1.0" in done.stderr


@pytest.mark.parametrize("kill", ["half a line", "a record without its line"])
def test_a_kill_in_mid_write_costs_only_the_point_in_flight_over_two_resumes(table, inputs, tmp_path, capsys, kill):
    run, out = table
    scenario, grid, targets = inputs
    for name in (LOG_NAME, f".{LOG_NAME}.records", ".crosswind.lock"):
        (tmp_path / name).write_text((out / name).read_text())
    log, records = tmp_path / LOG_NAME, tmp_path / f".{LOG_NAME}.records"
    lines = log.read_text().splitlines(keepends=True)
    if kill == "half a line":  # the second curve's line cut in the middle (its record was written first)
        log.write_text("".join(lines[:2]) + lines[2][: len(lines[2]) // 2])
    else:  # the record of the second curve written, the line not
        log.write_text("".join(lines[:2]))
    first = probabilistic_table(scenario, grid, targets, "all", tmp_path, resume=True, report=False, settings=SMALL)
    second = probabilistic_table(scenario, grid, targets, "all", tmp_path, resume=True, report=False, settings=SMALL)
    assert (first.computed, second.computed) == (1, 0)
    assert "fails its checksum" not in capsys.readouterr().err
    assert len(records.read_text().splitlines()) == len(log.read_text().splitlines()) == 3
    assert (tmp_path / "cwc.csv").read_bytes() == (out / "cwc.csv").read_bytes()


def test_a_curve_without_a_crossing_is_no_fit_not_ok(inputs, monkeypatch):
    scenario, grid, targets = inputs
    u = np.repeat([10.0, 10.5], 20)  # levels far below the crossing: the fit reaches no p = 0.5
    curve = fit_fragility(u, np.full(len(u), 0.3) + 0.01 * np.sin(np.arange(len(u))), np.zeros(len(u), bool),
                          0.9, 1.3, (0.5,), replicates=10, meta={"realisations": 40, "simulations": 40})
    monkeypatch.setattr(probabilistic, "point_fragility", lambda *args, **kwargs: curve)
    job = job_of(scenario, SMALL)
    point = solve_fragility(FragilityTask(job, grid.points[0], 32.7, 32.1))
    assert point.status == "no-fit" and "crosses no p = 0.5" in point.reason
    assert point.curve is curve and point.gust_equivalent_ms() is None and point.ratio() is None


def test_too_few_bootstrap_replicates_and_fragility_flags_without_fragility_are_refused(tmp_path):
    run = _tiny_run(tmp_path)
    done = _cli("cwc", str(run), "--bootstrap-replicates", "5")
    assert done.returncode == 2 and "at least 20" in done.stderr
    assert flags.MIN_REPLICATES == probabilistic.MIN_REPLICATES
    done = _cli("risk", "--fragility-nodes", "8", "--out", str(tmp_path / "risk"))
    assert done.returncode == 2 and "--fragility-nodes only apply with --fragility" in done.stderr
    with pytest.raises(ValueError, match="bootstrap_replicates"):
        ProbabilisticSettings(bootstrap_replicates=5)
    with pytest.raises(ValueError, match="probabilities"):
        ProbabilisticSettings(probabilities=(1.5,))
    with pytest.raises(ValueError, match="seed"):
        ProbabilisticSettings(seed=1.5)


def test_a_turbulent_file_with_records_too_short_for_line_risk_is_refused(tmp_path):
    text = DEFAULT_TURBULENT_WIND.read_text().replace("record_s: 30.0", "record_s: 1.0")
    wind = tmp_path / "short.yaml"
    wind.write_text(text)
    done = _cli("cwc", "--wind", str(wind), "--points", "required", "--out", str(tmp_path / "o"))
    assert done.returncode == 2 and "record_s" in done.stderr and "at least 10 s" in done.stderr
