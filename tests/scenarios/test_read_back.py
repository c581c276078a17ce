"""Nothing read back is trusted blindly: results files carry checksums beside them; a file that fails is set
aside in one line and computed again, never used and never a dead end (issue 17 item 3)."""

from __future__ import annotations

import csv
import json

import pytest
import yaml
from crosswind.scenarios.cli import main
from crosswind.scenarios.outputs.results import read_results, records_path

from .test_risk_cli import LINE


def _table(path):
    rows = list(csv.DictReader(path.read_text().splitlines()))
    return {(r["anc_ms2"], r["wind_angle_deg"], r["speed_kmh"]): r["cwc_unrounded_ms"] for r in rows}


def _edit_cwc(path, row: int, value: str) -> None:
    lines = path.read_text().splitlines(keepends=True)
    cells = lines[row].split(",")
    cells[4] = cells[-1] = value  # cwc_ms and cwc_unrounded_ms, as a hand edit would
    lines[row] = ",".join(cells) + ("" if cells[-1].endswith("\n") else "\n")
    path.write_text("".join(lines))


CWC = ["cwc", "--points", "calibration", "--workers", "1", "--no-report", "--json"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "cwc"
    assert main([*CWC, "--out", str(out)]) == 0
    return _table(out / "cwc.csv")


@pytest.mark.parametrize("value", ["45.0", "nan"])
def test_an_edited_results_file_is_set_aside_and_recomputed_on_resume(value, reference, tmp_path, capsys):
    out = tmp_path / "cwc"
    assert main([*CWC, "--out", str(out)]) == 0
    assert (out / "cwc.csv").read_text().startswith("anc_ms2,")  # plain CSV, the key lives beside it
    _edit_cwc(out / "cwc.csv", 3, value)
    capsys.readouterr()
    assert main([*CWC, "--out", str(out), "--resume"]) == 0
    captured = capsys.readouterr()
    notes = [line for line in captured.err.splitlines() if "set aside" in line]
    assert len(notes) == 1 and "checksum" in notes[0], captured.err
    assert json.loads(captured.out.strip().splitlines()[-1])["computed"] == 16  # nothing of it was used
    assert _table(out / "cwc.csv") == reference
    assert len(list(out.glob("cwc.csv.damaged-*"))) == 1


def test_a_damaged_risk_surface_is_recomputed_not_trusted_and_not_a_dead_end(tmp_path, capsys):
    line = tmp_path / "line.yaml"
    line.write_text(yaml.safe_dump(LINE, sort_keys=False))
    out = tmp_path / "risk"
    risk = ["risk", str(line), "--out", str(out), "--workers", "1", "--no-report", "--json"]
    assert main(risk) == 0
    first = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (surface,) = out.glob("cwc-surface-*.csv")
    nodes = read_results(surface)
    lines = surface.read_text().splitlines(keepends=True)
    lines[1:] = [row.replace(f"{p.cwc_ms!r}", "5.0") for row, p in zip(lines[1:], nodes.values())]
    surface.write_text("".join(lines))  # every CWC at 5 m/s: a probability near one if it were used
    assert main(risk) == 0  # no --resume asked: the surface is reused by default, so it is verified by default
    captured = capsys.readouterr()
    again = json.loads(captured.out.strip().splitlines()[-1])
    assert "set aside" in captured.err
    assert again["worst"]["p"] == pytest.approx(first["worst"]["p"], rel=1e-9)
    assert again["surface_nodes_computed"] == again["surface_nodes"]
    records_path(surface).write_text("not json\n")  # damaged records: the same, never "run without --resume"
    assert main(risk) == 0
    assert "set aside" in capsys.readouterr().err


def test_a_stage_summary_edited_or_damaged_is_set_aside_never_an_internal_error(tmp_path, capsys):
    from crosswind.scenarios.outputs.verified import digest_path, read_json, write_json

    path = write_json(tmp_path / "summary.json", {"x": {"M_c": 54840.0}, "best_J": 1e-4})
    assert read_json(path) == {"x": {"M_c": 54840.0}, "best_J": 1e-4} and digest_path(path).is_file()
    path.write_text(path.read_text().replace("54840.0", "1e300"))  # a hand edit
    assert read_json(path) is None
    assert "set aside" in capsys.readouterr().err and not path.exists()
    path.write_text('{"x": {"M_c": NaN}}')  # a file with no checksum beside it (an earlier version, or a copy)
    assert read_json(path) is None and not path.exists()


def test_stage_2_refuses_a_stage_1_summary_it_cannot_trust_in_one_line(tmp_path, capsys):
    out = tmp_path / "cal"
    (out / "stage1").mkdir(parents=True)
    (out / "stage1" / ".crosswind.lock").write_text("")
    (out / "stage1" / "summary.json").write_text('{"x": {"M_c": NaN, "h_c": 1e300}}')
    assert main(["calibrate", "--stage", "2", "--out", str(out), "--workers", "1", "--iterations", "1"]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert any("set aside" in line for line in err) and "checksum" in err[-1] and "--stage 1" in err[-1]


def test_a_forged_row_with_a_recomputed_checksum_is_still_refused(reference, tmp_path, capsys):
    import hashlib

    out = tmp_path / "cwc"
    assert main([*CWC, "--out", str(out)]) == 0
    lines = (out / "cwc.csv").read_text().splitlines()
    cells = lines[2].split(",")
    cells[4] = cells[-1] = "1e300"  # a CWC no search reaches, its checksum recomputed as a forger would
    lines[2] = ",".join(cells)
    (out / "cwc.csv").write_text("\n".join(lines) + "\n")
    records = records_path(out / "cwc.csv").read_text().splitlines()
    records[2] = hashlib.sha256(lines[2].encode()).hexdigest()
    records_path(out / "cwc.csv").write_text("\n".join(records) + "\n")
    capsys.readouterr()
    assert main([*CWC, "--out", str(out), "--resume"]) == 0
    assert "not a valid result" in capsys.readouterr().err
    assert _table(out / "cwc.csv") == reference


def test_a_results_path_that_is_a_folder_is_set_aside_not_a_dead_end(reference, tmp_path, capsys):
    out = tmp_path / "cwc"
    (out / "cwc.csv").mkdir(parents=True)
    (out / ".crosswind.lock").write_text("")
    assert main([*CWC, "--out", str(out)]) == 0
    assert "set aside" in capsys.readouterr().err and _table(out / "cwc.csv") == reference
    assert not list(out.glob(".cwc.csv.*.tmp"))
