"""A line, its sections and its wind climates made in Python are held to the rules of a line file."""

from __future__ import annotations

import pytest
from crosswind.optimise.risk import Line, Section, WindClimate
from crosswind.optimise.risk.inputs import SECTOR_FROM_DEG
from crosswind.symbolic.parameters import Provenance
from crosswind.symbolic.quantities import Invalid

PROV = Provenance("test", "illustrative")


def climate(frequency=(1 / 12,) * 12, sectors: int = 12, **kw) -> WindClimate:
    return WindClimate("c", tuple(frequency)[:sectors], (6.0,) * sectors, (2.0,) * sectors, 1.3, "test", PROV, **kw)


def section(**kw) -> Section:
    base = dict(from_km=0.0, to_km=1.0, speed_kmh=300.0, anc_ms2=0.0, curve="straight", bearing_deg=0.0,
                exposure=1.0, climate="c", trains_per_year=1e4, cant_m=0.15)
    return Section(**(base | kw))


def line(*sections: Section) -> Line:
    return Line("l", sections, {"c": climate()}, PROV)


def refused(make) -> Invalid:
    with pytest.raises(Invalid) as err:
        make()
    return err.value


def test_a_climate_of_twelve_sectors_summing_to_one_is_accepted_with_or_without_their_directions():
    assert climate().frequency == climate(from_deg=SECTOR_FROM_DEG).frequency == (1 / 12,) * 12
    assert climate((0.5, 0.5) + (0.0,) * 10).frequency[0] == 0.5


def test_a_climate_needs_twelve_sectors():
    err = refused(lambda: climate(sectors=11))
    assert (err.field, err.expected, err.found) == ("sectors", "a list of 12 sectors (from_deg 0, 30, ..., 330)",
                                                    "11 entries")


def test_a_climate_takes_its_sectors_in_order_30_degrees_apart():
    err = refused(lambda: climate(from_deg=(0.0, 60.0, 30.0) + SECTOR_FROM_DEG[3:]))
    assert (err.field, err.expected, err.found) == ("sectors[1].from_deg",
                                                    "30 (sectors in order, 30° apart from north)", 60.0)


def test_the_sector_frequencies_sum_to_one_within_the_rounding_of_the_data():
    assert climate((1 / 12 + 0.004 / 12,) * 12).frequency  # within the tolerance (0.005)
    err = refused(lambda: climate((0.1,) * 12))
    assert (err.field, err.expected, err.found) == ("sectors[*].frequency", "frequencies summing to 1",
                                                    "a sum of 1.2")


def test_a_section_ends_beyond_where_it_starts():
    err = refused(lambda: section(from_km=2.0, to_km=2.0))
    assert (err.field, err.expected, err.found) == ("to_km", "a chainage beyond from_km (2 km)", 2.0)


def test_straight_track_has_no_uncompensated_acceleration():
    assert section(curve="left", anc_ms2=0.5).anc_ms2 == 0.5
    err = refused(lambda: section(anc_ms2=0.5))
    assert (err.field, err.expected, err.found) == ("anc_ms2", "0 on straight track (or a curve: left or right)", 0.5)


def test_each_section_of_a_line_uses_one_of_its_climates():
    err = refused(lambda: line(section(), section(from_km=1.0, to_km=2.0, climate="gusty")))
    assert (err.field, err.expected, err.found) == ("sections[1].climate", "one of the line's climates (c)", "gusty")


@pytest.mark.parametrize("from_km,found", [(1.5, "1.5 (a gap)"), (0.5, "0.5 (overlapping)")])
def test_the_sections_of_a_line_are_contiguous(from_km, found):
    assert len(line(section(), section(from_km=1.0 + 1e-7, to_km=2.0)).sections) == 2  # chainages rounded
    err = refused(lambda: line(section(), section(from_km=from_km, to_km=2.0)))
    assert (err.field, err.expected, err.found) == (
        "sections[1].from_km", "1 (sections contiguous and increasing: the previous to_km)", found)


def test_a_section_curves_left_right_or_not_at_all():
    err = refused(lambda: section(curve="rigth"))
    assert (err.field, err.expected, err.found) == ("curve", "left, right or straight", "rigth")
