"""`crosswind risk --fragility` on a tiny line with a small budget: both figures, csv columns, resume, JSON."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import shutil

import pytest
from crosswind.optimise.log import EvaluationLog
from crosswind.scenarios.cli import main
from crosswind.scenarios.inputs import DATA
from crosswind.scenarios.runs.risk_outputs import FRAGILITY_COLUMNS

from .test_risk_cli import LINE, _write

#: 4 nodes (a_nc 0 and 0.5 × 280 and 300 km/h × 90°), 32 records each: a few seconds
SMALL = ["--fragility", "--fragility-nodes", "4", "--realisations-per-node", "32", "--workers", "1"]


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    """One run with the report; (line file, output folder, what it printed)."""
    tmp = tmp_path_factory.mktemp("risk-fragility")
    line = _write(tmp / "line.yaml", LINE)
    out = tmp / "out"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["risk", str(line), "--out", str(out), *SMALL, "--json"]) == 0
    return line, out, printed.getvalue()


def test_risk_fragility_prints_both_figures_and_writes_the_columns(first):
    _, out, text = first
    s = json.loads(text.strip().splitlines()[-1])
    assert "p gust factor" in text and "p fragility" in text
    rows = _rows(s["csv"])
    assert len(rows) == 6 and all(c in rows[0] for c in FRAGILITY_COLUMNS)
    assert "p_per_passage" in rows[0] and "restricted_speed_kmh" in rows[0]  # today's columns kept
    for r in rows:  # one console line per section-direction with both numbers
        km = f"{float(r['from_km']):>6g}-{float(r['to_km']):<6g} {r['direction']:<5}"
        assert km in text
    f = s["fragility"]
    assert f["nodes_with_curves"] == 4 and f["nodes_computed"] == 4 and f["simulations"] > 0
    assert f["line_annual_exceedances"] > 0 and s["line_annual_exceedances"] > 0
    p_gust, p_frag = (float(rows[0][k]) for k in ("p_per_passage", "p_per_passage_fragility"))
    assert 0.01 < p_frag / p_gust < 100  # same constants, same vehicle: the same order of magnitude here
    exposed_zero = [r for r in rows if float(r["exposure"]) == 0]
    assert exposed_zero and all(float(r["p_per_passage_fragility"]) == 0 for r in exposed_zero)
    assert (out / "risk-fragility.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tex = (out / "risk-report.tex").read_text()
    assert "Risk from fragility curves" in tex and "APPROXIMATION" in tex and "Reduced nodes" in tex


def test_a_killed_run_resumed_gives_the_same_csv(first, tmp_path, capsys):
    line, out, _ = first
    copy = tmp_path / "resumed"
    shutil.copytree(out, copy)
    (log_path,) = copy.glob("fragility-nodes-*.jsonl")
    log = EvaluationLog(log_path, EvaluationLog(log_path).stored_key())
    entries = log.read()
    assert len(entries) == 4
    log.reset(entries[:1])  # killed after the first node ...
    with log_path.open("a") as fh:
        fh.write('{"index": 1, "node": {"cant_m"')  # ... while writing the second
    (copy / "risk.csv").unlink()
    assert main(["risk", str(line), "--out", str(copy), *SMALL, "--no-report", "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["fragility"]["nodes_computed"] == 3 and s["surface_nodes_computed"] == 0
    assert (copy / "risk.csv").read_text() == (out / "risk.csv").read_text()
    assert len(EvaluationLog(log_path, log.key).read()) == 4  # the log verified whole again


def test_a_wind_that_is_not_turbulent_is_refused_in_one_line(first, tmp_path, capsys):
    line, _, _ = first
    wind = DATA / "wind" / "en14067-6-reconstructed.yaml"
    assert main(["risk", str(line), "--out", str(tmp_path / "o"), *SMALL, "--wind", str(wind)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "turbulent" in err, err


def test_the_node_curves_on_a_dask_cluster_give_the_same_csv(first, tmp_path, capsys):
    from distributed import LocalCluster

    line, out, _ = first
    dask_out = tmp_path / "dask"
    dask_out.mkdir()
    for surface in out.glob("cwc-surface-*.csv"):  # the surface is the gust-factor part (tested on Dask already)
        shutil.copy2(surface, dask_out / surface.name)
        shutil.copy2(surface.with_name(f".{surface.name}.records"), dask_out / f".{surface.name}.records")
    (dask_out / ".crosswind.lock").write_text((out / ".crosswind.lock").read_text())
    small = [a for a in SMALL if a not in ("--workers", "1")]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=":0") as cluster:
        assert main(["risk", str(line), "--out", str(dask_out), *small, "--dask", cluster.scheduler_address,
                     "--no-report", "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["fragility"]["nodes_computed"] == 4
    assert (dask_out / "risk.csv").read_text() == (out / "risk.csv").read_text()
