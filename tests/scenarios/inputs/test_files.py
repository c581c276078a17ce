"""Ranges of line and climate files, earlier spellings, big files and the restriction floor above a line speed."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from crosswind.optimise.risk import CwcSurface, Section, Threshold, WindClimate, restricted_speeds
from crosswind.optimise.risk.inputs import SectionArrays
from crosswind.optimise.risk.surface import surface_axes
from crosswind.scenarios.inputs import (
    DATA,
    DEFAULT_LINE,
    ScenarioError,
    load_grid,
    load_line,
    load_run,
    load_targets,
    load_wind,
    read_yaml,
)
from crosswind.symbolic.parameters import Provenance

WIND, ENV, _ = load_wind()


def _line(tmp_path, change=None, sections=None):
    data = read_yaml(DEFAULT_LINE)
    data["climates"] = {"westerly": read_yaml(DATA / "climates" / "example-westerly.yaml")}
    if sections is not None:
        data["sections"] = sections
    if change:
        change(data)
    path = tmp_path / "line.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _sector(key, value):
    def change(d):
        d["climates"]["westerly"]["sectors"][0][key] = value
    return change


@pytest.mark.parametrize("change,words", [
    (_sector("weibull_a_ms", 1e300), ["climates.westerly.sectors[0].weibull_a_ms", "within 0-50 m/s"]),
    (_sector("weibull_k", 50.0), ["sectors[0].weibull_k", "0.3-10"]),
    (_sector("frequency", 1.5), ["sectors[0].frequency", "probability within 0-1"]),
    (lambda d: d["sections"][0].update(trains_per_year=1e300), ["sections[0].trains_per_year", "0-1e+06"]),
    (lambda d: d.update(threshold={"per_passage": 5}), ["threshold.per_passage", "within 0-1"]),
    (lambda d: d.update(threshold={"per_year": 1e300}), ["threshold.per_year", "0-1e+06"]),
    (lambda d: d["sections"][0].update(exposure=float("nan")), ["sections[0].exposure", "finite"]),
    (lambda d: d.update(threshold={"per_passage": 1e-7, "per_year": 1.0}), ["threshold", "one of per_passage", "found per_passage, per_year"]),
])
def test_every_number_of_a_line_file_is_range_checked(tmp_path, change, words):
    with pytest.raises(ScenarioError) as err:
        load_line(_line(tmp_path, change), WIND, ENV.default_cant_m)
    for w in words:
        assert w in str(err.value), str(err.value)


def test_a_restriction_floor_above_a_line_speed_loads_and_is_reported_not_met(tmp_path):
    line = load_line(_line(tmp_path, lambda d: d.update(restriction_floor_kmh=350)), WIND, ENV.default_cant_m)
    assert line.restriction_floor_kmh == 350.0
    speeds, angles, ancs = surface_axes(300.0, 300.0, (0.0,))
    values = np.full((len(ancs), len(speeds), len(angles)), 10.0)  # a weak vehicle: every section fails
    surface = CwcSurface(speeds, angles, ancs, values, np.full(values.shape, "ok", dtype=object), 0.15)
    section = Section(0.0, 1.0, 300.0, 0.0, "straight", 0.0, 1.0, "c", 1e4, 0.15)
    climate = WindClimate("c", tuple([1 / 12] * 12), tuple([6.0] * 12), tuple([2.0] * 12), 1.3, "test",
                          Provenance("test", "illustrative"))
    restricted, gaps = restricted_speeds(SectionArrays.of([section], ["c"]), {0.15: surface}, [climate],
                                         Threshold(1e-9), floor_kmh=350.0)
    assert np.all(restricted == -np.inf) and not gaps.any()  # nothing to restrict to: "not met at the floor"


def test_earlier_spellings_still_load_with_one_deprecation_line_each(tmp_path, capsys):
    targets = read_yaml(DATA / "targets" / "tsi-hs-illustrative.yaml")
    targets["curves"][0]["gust_ms"] = targets["curves"][0].pop("rcwc_ms")
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(targets))
    run = load_run()
    grid = load_grid(run.grid)
    assert load_targets(tmp_path / "t.yaml", grid).rcwc_ms == load_targets(run.targets, grid).rcwc_ms
    data = read_yaml(run.file)
    data["search"] = {"tol_ms": 0.1, "top_ms": 70.0}
    for k in ("vehicle", "coefficients", "wind", "grid", "targets"):
        data[k] = str((run.file.parent / data[k]).resolve())
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(data))
    old = load_run(tmp_path / "r.yaml")
    assert (old.tolerance_ms, old.bracket_top_ms) == (0.1, 70.0)
    wind = read_yaml(DATA / "wind" / "en14067-6-reconstructed.yaml")
    del wind["filter"]
    wind["filter_hz"] = 1.5
    (tmp_path / "w.yaml").write_text(yaml.safe_dump(wind))
    assert load_wind(tmp_path / "w.yaml")[1].filter_hz == 1.5
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 4 and all("deprecated" in x for x in lines)
    assert "'curves[0].gust_ms' is deprecated, write 'curves[0].rcwc_ms'" in lines[0]
    assert "search.tol_ms" in lines[1] and "search.top_ms" in lines[2] and "filter_hz" in lines[3]


def _head() -> str:
    """The example line's text up to its sections, its climate file named absolutely."""
    head = DEFAULT_LINE.read_text().split("\nsections:")[0] + "\n"
    return head.replace("../climates/example-westerly.yaml", str(DATA / "climates" / "example-westerly.yaml"))


def test_a_line_of_twenty_thousand_sections_loads(tmp_path):
    """A big file without aliases is not an alias bomb (issue 17): 20,000 sections, one per line (about 3 MB)."""
    rows = [f"  - {{from_km: {i * 0.05:.2f}, to_km: {(i + 1) * 0.05:.2f}, speed_kmh: 300, anc_ms2: 0.6, curve: left, "
            f"cant_mm: 150, bearing_deg: 45, exposure: 1.25, barrier: 0.8, climate: westerly, trains_per_year: 22000}}"
            for i in range(20_000)]
    path = tmp_path / "long.yaml"
    path.write_text(_head() + "sections:\n" + "\n".join(rows) + "\n")
    assert path.stat().st_size > 3_000_000
    line = load_line(path, WIND, ENV.default_cant_m)
    assert len(line.sections) == 20_000 and line.sections[-1].to_km == pytest.approx(1000.0)


def test_aliases_that_only_share_a_block_are_not_a_bomb(tmp_path):
    """Sections written as a shared block plus their chainage (YAML merge keys) load however many there are."""
    head = _head()
    rows = [f"  - {{<<: *plain, from_km: {i}, to_km: {i + 1}}}" for i in range(1, 30_000)]
    text = head + ("sections:\n  - &plain {from_km: 0, to_km: 1, speed_kmh: 300, anc_ms2: 0.0, curve: straight, "
                   "bearing_deg: 45, exposure: 1.0, climate: westerly, trains_per_year: 22000}\n") + "\n".join(rows)
    path = tmp_path / "merged.yaml"
    path.write_text(text + "\n")
    line = load_line(path, WIND, ENV.default_cant_m)
    assert len(line.sections) == 30_000 and line.sections[-1].exposure == 1.0
