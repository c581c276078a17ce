"""The reference check on a short line of three straight sections (a 34-node surface per vehicle) with two compliant
variants: files, the per-section-direction comparison, the variants' written run files checked by `crosswind cwc`
semantics, a resumed run that recomputes nothing, and the 'bounded' rules on synthetic probabilities."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from crosswind.optimise.adversary import AdversarySettings
from crosswind.optimise.fleet import FleetBound
from crosswind.reports.reference_check import ratio_text
from crosswind.scenarios.execution.executors import LocalExecutor
from crosswind.scenarios.inputs import DATA, DEFAULT_VEHICLE, load_calibration, load_run, load_scenario, load_vehicle
from crosswind.scenarios.runs.adversary import ADVERSARY_COLUMNS
from crosswind.scenarios.runs.cwc import run_cwc
from crosswind.scenarios.runs.gradient import run_gradient
from crosswind.scenarios.runs.reference_check import CSV_COLUMNS, compare, run_reference_check

SECTIONS = [(0.0, 2.0, 300, 20, 1.0), (2.0, 3.0, 300, 100, 1.4), (3.0, 5.0, 280, 160, 1.1)]


def short_line(path: Path) -> Path:
    climate = (DATA / "climates" / "example-westerly.yaml").resolve()
    rows = "\n".join(f"  - {{from_km: {a}, to_km: {b}, speed_kmh: {v}, anc_ms2: 0.0, curve: straight, bearing_deg: "
                     f"{h}, exposure: {e}, climate: westerly, trains_per_year: 20000}}" for a, b, v, h, e in SECTIONS)
    path.write_text("name: test-short-line\nprovenance: {source: written for a test, status: illustrative}\n"
                    f"restriction_floor_kmh: 280\nclimates:\n  westerly: {climate}\nsections:\n{rows}\n")
    return path


@pytest.fixture(scope="module")
def executor():
    ex = LocalExecutor(2)
    yield ex
    ex.close()


@pytest.fixture(scope="module")
def checked(tmp_path_factory, executor):
    tmp = tmp_path_factory.mktemp("reference-check")
    line = short_line(tmp / "line.yaml")
    run = run_reference_check(line, tmp / "out", DEFAULT_VEHICLE, 2, executor, adversaries=0)
    return run, line, tmp


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_files_and_summary(checked):
    run, _, tmp = checked
    s = run.to_json()
    json.dumps(s)  # serialisable as it is
    for key in ("variants", "compliant_variants", "bounded_fraction", "worst_ratio", "worst_section", "unassessed",
                "csv", "variants_dir", "report"):
        assert key in s
    assert s["variants"] == 2 and s["compliant_variants"] == 2
    rows = read_rows(Path(s["csv"]))
    assert tuple(rows[0]) == CSV_COLUMNS and len(rows) == 2 * len(SECTIONS)
    vdir = Path(s["variants_dir"])
    for k in (1, 2):
        vehicle = load_vehicle(vdir / f"variant-{k:02d}.yaml")  # a complete vehicle file
        assert vehicle.name == f"variant-{k:02d}"
        assert load_run(vdir / f"cwc-variant-{k:02d}.yaml").vehicle == (vdir / f"variant-{k:02d}.yaml").resolve()
    assert (tmp / "out" / "reference-check-ratio.png").is_file()
    assert (tmp / "out" / "reference-check-weaker.png").is_file()
    assert s["report"] is None or Path(s["report"]).is_file()


def test_rows_follow_the_rules(checked):
    run, _, _ = checked
    rows = read_rows(run.csv)
    variant_p = np.array([v.risk.p_per_passage for v in run.variant_risks])  # (variant, direction, section)
    counts = {"yes": 0, "no": 0, "not assessed": 0}
    for r in rows:
        i = [a for a, *_ in SECTIONS].index(float(r["from_km"]))
        d = ("up", "down").index(r["direction"])
        ref, top = float(r["reference_p_per_passage"]), float(r["max_variant_p_per_passage"])
        assert ref == pytest.approx(run.reference.risk.p_per_passage[d, i], rel=1e-8)
        assert top == pytest.approx(variant_p[:, d, i].max(), rel=1e-8)
        if top > 0:
            assert r["worst_variant"] == f"variant-{int(np.argmax(variant_p[:, d, i])) + 1:02d}"
        if ref > 0:
            assert float(r["ratio"]) == pytest.approx(top / ref, rel=1e-8)
        if int(r["unassessed_sectors"]) > 0:
            assert r["bounded"] == "not assessed"
        else:
            assert r["bounded"] == ("yes" if top <= ref else "no")
        counts[r["bounded"]] += 1
    s = run.to_json()
    assert s["unassessed"] == counts["not assessed"]
    assessed = counts["yes"] + counts["no"]
    assert s["bounded_fraction"] == (None if assessed == 0 else pytest.approx(counts["yes"] / assessed))


def test_written_variants_are_compliant_by_crosswind_cwc(checked, executor):
    """`crosswind cwc RUN --points required` on two written run files: every required CWC at or above its RCWC."""
    run, _, tmp = checked
    for k in (1, 2):
        spec = load_run(run.variants_dir / f"cwc-variant-{k:02d}.yaml")
        result = run_cwc(spec, tmp / f"cwc-{k}", "required", executor, report=False)
        assert len(result.points) == 17
        for p in result.points:
            assert p.status == "ok" and p.cwc_ms is not None, p
            assert p.cwc_ms >= p.rcwc_ms, p  # the draw aimed at RCWC + 0.02: the margin covers the root search


def test_a_variant_as_reference_and_a_resumed_run(checked, executor):
    """With variant 1 as the reference the other variant decides: the ratio is at least 1 wherever the reference has
    any risk (variant 1 is among the variants); resumed in the same folder nothing is simulated again."""
    run, line, tmp = checked
    ref_file = run.variants_dir / "variant-01.yaml"
    again = run_reference_check(line, tmp / "out", ref_file, 2, executor, resume=True, report=False, adversaries=0)
    assert [d.unit for d in again.variant_set.draws] == [d.unit for d in run.variant_set.draws]
    assert again.reference.computed == 0 and all(v.computed == 0 for v in again.variant_risks)
    c = again.comparison
    has_risk = c.reference_p > 0
    assert np.all(c.ratio[has_risk] >= 1.0)
    other = again.variant_risks[1].risk.p_per_passage
    np.testing.assert_array_equal(c.bounded, c.assessed & (other <= c.reference_p))
    weaker_other = sum(len(w.by_variant[1]) for w in again.weaker)
    weaker_self = sum(len(w.by_variant[0]) for w in again.weaker)
    assert weaker_self == 0  # a vehicle is never weaker than itself
    ref_cwc = next(iter(again.reference.surfaces.values())).cwc_ms
    other_cwc = next(iter(again.variant_risks[1].surfaces.values())).cwc_ms
    assert weaker_other == int(np.sum(np.nan_to_num(ref_cwc - other_cwc, nan=0.0) > 0))
    rows = read_rows(again.weaker_csv)
    assert len(rows) == weaker_other and all(r["variant"] == "variant-02" for r in rows)
    for r in rows:
        assert float(r["shortfall_ms"]) == pytest.approx(float(r["reference_cwc_ms"]) - float(r["variant_cwc_ms"]))
        assert float(r["shortfall_ms"]) > 0
    summary = {w["variant"]: w for w in again.to_json()["weaker"]}
    assert summary["variant-01"]["nodes"] == 0 and summary["variant-02"]["nodes"] == weaker_other


def _risk(p, gaps=None):
    p = np.asarray(p, float)
    return SimpleNamespace(risk=SimpleNamespace(p_per_passage=p, unassessed_sectors=np.zeros(p.shape, int)
                                                if gaps is None else np.asarray(gaps)))


def test_bounded_rules_on_synthetic_probabilities():
    ref = _risk([[1e-7, 0.0, 0.0, 2e-7]], [[0, 0, 0, 3]])
    variants = [_risk([[5e-8, 0.0, 1e-9, 9e-7]]), _risk([[1.0000001e-7, 0.0, 0.0, 0.0]])]
    c = compare(ref, variants)
    # slightly above the reference is not bounded (no tolerance), zero against zero is, zero against a risk is not,
    # and a section-direction not assessed is counted apart whatever its numbers
    np.testing.assert_array_equal(c.bounded, [[False, True, False, False]])
    np.testing.assert_array_equal(c.assessed, [[True, True, True, False]])
    assert c.ratio[0, 0] == pytest.approx(1.0000001) and np.isnan(c.ratio[0, 1]) and c.ratio[0, 2] == np.inf
    np.testing.assert_array_equal(c.worst_variant, [[1, -1, 0, 0]])
    assert c.bounded_fraction == pytest.approx(1 / 3)
    assert c.worst() == (0, 2)  # the infinite ratio, not the unassessed row's 4.5
    assert ratio_text(1.0000001) != "1" and float(ratio_text(1.0000001)) > 1.0
    assert ratio_text(0.99999996) != "1" and float(ratio_text(0.99999996)) < 1.0


def test_the_command_line_resumes_the_check_and_its_variants_pass_crosswind_cwc(checked, capsys):
    import shutil

    from crosswind.scenarios.cli import main

    run, line, tmp = checked
    out = tmp / "cli"
    shutil.copytree(tmp / "out", out)
    (out / ".crosswind.lock").write_text("")  # as if the command had written it
    argv = ["reference-check", str(line), "--reference", str(DEFAULT_VEHICLE), "--variants", "2", "--out", str(out),
            "--workers", "2", "--no-report", "--resume", "--json", "--adversary", "0"]
    assert main(argv) == 0
    printed = capsys.readouterr().out.strip().splitlines()
    summary = json.loads(printed[-1])
    assert summary["compliant_variants"] == 2 and summary["bounded_fraction"] == run.to_json()["bounded_fraction"]
    assert any("reference bounds every variant" in line for line in printed)
    for k in (1, 2):  # the written run files, checked by the command a user would run
        run_file = out / "variants" / f"cwc-variant-{k:02d}.yaml"
        cwc_out = tmp / f"cwc-{k}"
        assert main(["cwc", str(run_file), "--points", "required", "--out", str(cwc_out), "--workers", "2",
                     "--no-report"]) == 0
        margins = [float(r["margin_ms"]) for r in read_rows(cwc_out / "cwc.csv")]
        assert len(margins) == 17 and min(margins) >= 0.0


def test_a_bad_reference_vehicle_is_refused_before_any_variant_is_drawn(tmp_path, capsys):
    from crosswind.scenarios.cli import main

    bad = tmp_path / "reference.yaml"
    bad.write_text(DEFAULT_VEHICLE.read_text().replace("mass_kg: 54840", "mass_kg: -1", 1))
    assert "mass_kg: -1" in bad.read_text()
    out = tmp_path / "out"
    assert main(["reference-check", "--reference", str(bad), "--variants", "2", "--out", str(out),
                 "--workers", "1", "--no-report"]) == 2
    assert "reference.yaml: car_body.mass_kg" in capsys.readouterr().err
    assert not (out / "variants").exists()  # the variants cost minutes: none was drawn


@pytest.fixture(scope="module")
def adversarial(checked, executor):
    """The same check resumed in a copy of its folder with one adversarial search (variants and surfaces reused)."""
    run, line, tmp = checked
    shutil.copytree(tmp / "out", tmp / "adv")
    settings = AdversarySettings(max_iterations=4)
    adv = run_reference_check(line, tmp / "adv", DEFAULT_VEHICLE, 2, executor, resume=True, report=False,
                              adversaries=1, adversary_settings=settings)
    return adv, line, tmp, settings


def test_the_adversary_is_at_least_as_bad_as_the_worst_random_variant_and_still_compliant(adversarial, executor):
    run, _, tmp, _ = adversarial
    (a,) = run.adversaries
    s = run.to_json()
    for key in ("adversary_starts", "adversary_worst_ratio", "adversary_worst_section", "adversary_vehicle",
                "random_worst_ratio", "bounded_fraction"):
        assert key in s
    assert a.status == "compliant" and a.risk is not None
    assert s["adversary_worst_ratio"] >= s["random_worst_ratio"]  # it starts from the worst variant, and climbs
    assert a.final_ratio >= a.start_ratio == pytest.approx(s["random_worst_ratio"])
    # `crosswind cwc RUN --points required` on the written adversary: the variants' margin, less the root search's
    result = run_cwc(load_run(a.run_file), tmp / "cwc-adversary", "required", executor, report=False)
    assert len(result.points) == 17
    assert min(p.cwc_ms - p.rcwc_ms for p in result.points) >= 0.015
    assert load_vehicle(a.vehicle_file).name == "adversary-01"
    # the comparison covers the variants and the adversary together
    assert run.names == ["variant-01", "variant-02", "adversary-01"]
    assert run.comparison.max_variant_p.shape == run.reference.risk.p_per_passage.shape
    rows = read_rows(run.adversary_csv)
    assert tuple(rows[0]) == ADVERSARY_COLUMNS and rows[0]["name"] == "adversary-01"


def test_a_resumed_adversary_replays_its_logs(adversarial, executor):
    run, line, tmp, settings = adversarial
    again = run_reference_check(line, tmp / "adv", DEFAULT_VEHICLE, 2, executor, resume=True, report=False,
                                adversaries=1, adversary_settings=settings)
    (a,), (b,) = run.adversaries, again.adversaries
    assert b.simulations == 0 and b.sensitivity_simulations == 0  # every answer came from the logs
    assert b.unit == a.unit and b.final_ratio == a.final_ratio


def test_bound_fleet_holds_the_reference_below_a_weaker_vehicle(checked, executor):
    """`calibrate --bound-fleet` alone: two surface nodes where a (made-up) fleet vehicle is 0.3 m/s weaker than the
    whole-table reference become constraints; the recalibrated reference's simulated response there is at or above
    the limit, i.e. its CWC is at most the vehicle's less the margin, and the table points still hold."""
    run, _, tmp = checked
    spec = load_calibration()
    cant = next(iter(run.reference.surfaces))
    surface = run.reference.surfaces[cant]
    a, s, b = 0, int(np.argmax(surface.speeds_kmh)), int(np.flatnonzero(surface.angles_deg == 90.0)[0])
    nodes = [(a, s, b), (a, s, b - 2)]
    bounds = [FleetBound("weaker", cant, float(surface.ancs_ms2[i]), float(surface.speeds_kmh[j]),
                         float(surface.angles_deg[k]), float(surface.cwc_ms[i, j, k]) - 0.3,
                         float(surface.cwc_ms[i, j, k])) for i, j, k in nodes]
    cal = run_gradient(spec, tmp / "bound-fleet", executor, constrain="calibration", bound_fleet=tuple(bounds),
                       report=False)
    assert cal.result.feasible and len(cal.fleet) == 2 and len(cal.fleet_y) == 2
    assert min(cal.fleet_y) >= spec.scenario.env.unloading_limit  # CWC_ref ≤ CWC_vehicle − 0.02 m/s, simulated
    assert len(cal.points) == 16 and np.all(cal.result.y[:16] >= spec.scenario.env.unloading_limit)
    # the bound moved the reference: its root-searched CWC there is now below the vehicle's less the margin
    vehicle = load_scenario(cal.files["vehicle"])
    sim = vehicle.simulator()
    for bd in cal.fleet:
        op = bd.response_point(0.0).operating_point(vehicle.env)
        assert sim.simulate(op, bd.vehicle_cwc_ms - 0.02).max_dq_q0 >= 0.9 - 1e-9


def test_a_reference_fmu_and_a_fleet_of_one_native_and_one_fmu_vehicle(checked, executor):
    """reference-check with vehicle FMUs (issue 26): crosswind's Co-Simulation FMU of the baseline as the reference
    reproduces the native reference's surface (to the round trip's 0.05 m/s) and so its comparison; in the fleet a
    native vehicle 10 % stronger in C_Fy and C_Mx (compliant: it joins) and the toy FMU (CWC about 25 m/s, below
    every required RCWC: checked, reported, not counted) — both in reference-check-fleet.csv and the report."""
    pytest.importorskip("fmpy", reason="fmpy is needed to import an FMU")
    import os

    from tests.fmi.toys import crosswind_fmu, toy_fmu

    run, line, tmp = checked
    fmu = crosswind_fmu(Path(os.environ["CROSSWIND_CACHE"]), "co-simulation", "wind")
    text = (DATA / "vehicles" / "hs-baseline.yaml").read_text().replace("name: hs-baseline", "name: hs-strong")
    (tmp / "strong.yaml").write_text(text.replace(" ../", f" {DATA}/") + "\naero_scale: {C_Mx: 0.9, C_Fy: 0.9}\n")
    toy = toy_fmu(tmp)
    got = run_reference_check(line, tmp / "fmu-reference", fmu, 2, executor, resume=True, adversaries=0,
                              variants_dir=tmp / "out" / "variants", fleet_files=(tmp / "strong.yaml", toy))
    native = next(iter(run.reference.surfaces.values())).cwc_ms
    through_fmu = next(iter(got.reference.surfaces.values())).cwc_ms
    assert np.array_equal(np.isnan(native), np.isnan(through_fmu))
    assert np.nanmax(np.abs(through_fmu - native)) < 0.05
    assert got.reference.name == fmu.stem and all(v.computed == 0 for v in got.variant_risks[:2])
    strong, toy_check = got.fleet_checks
    assert strong.compliant and not toy_check.compliant and toy_check.passing == 0
    assert toy_check.required == strong.required == 17 and toy_check.worst_margin_ms < -1.0
    assert len(got.fleet_risks) == 3 and got.fleet_risks[-1].name == "hs-strong"
    rows = read_rows(got.fleet_csv)
    assert [(r["vehicle"], r["compliant"]) for r in rows] == [("hs-strong", "yes"), (toy.stem, "no")]
    tex = got.report.tex.read_text()
    assert "reference vehicle FMU" in tex and "hs-strong" in tex and toy.stem in tex
    assert "co-simulation" in tex and "separate process" in tex
