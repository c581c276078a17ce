"""One source per quantity: every numeric physics field names its quantity, and the table's rules hold."""

from __future__ import annotations

import dataclasses
import typing

import pytest
from crosswind.symbolic import parameters as prm
from crosswind.symbolic.quantities import OPERATING_LIMITS, QUANTITIES, QUANTITY, check_operating_value
from crosswind.symbolic.variables import DIMENSIONLESS, UNIT_SUFFIXES, unit_of
from crosswind.symbolic.wind import WIND_MODELS

CLASSES = [cls for _, cls in prm.VEHICLE_GROUPS] + [prm.Kalker, prm.Environment, prm.OperatingPoint,
                                                      prm.AeroCoefficients]


def _numeric(cls):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind) or kind in (str, prm.Provenance) or f.name == "field_status":
            continue
        yield f


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_every_numeric_field_of_the_physics_has_a_quantity(cls):
    missing = [f.name for f in _numeric(cls) if QUANTITY not in f.metadata]
    assert not missing, f"{cls.__name__}: {missing} carry no quantity (symbolic/quantities.py)"


def test_every_wind_model_constant_has_a_quantity():
    for key, cls in WIND_MODELS.items():
        missing = [f.name for f in dataclasses.fields(cls) if f.name not in ("name", "provenance")
                   and f"wind.{f.name}" not in QUANTITIES]
        assert not missing, (key, missing)


def test_every_vehicle_quantity_has_a_plausible_range():
    for group, cls in prm.VEHICLE_GROUPS:
        for f in _numeric(cls):
            q = f.metadata[QUANTITY]
            assert q.low is not None and q.high is not None and q.low < q.high, (group, f.name)


def test_the_table_units_agree_with_the_name_suffixes():
    for path, q in QUANTITIES.items():
        leaf = path.rsplit(".", 1)[-1]
        by_name = "1" if leaf in DIMENSIONLESS else next((u for s, u in UNIT_SUFFIXES if leaf.endswith(s)), None)
        assert by_name in (None, q.unit), (path, q.unit, by_name)
        assert unit_of(path) == q.unit


@pytest.mark.parametrize("name,good,bad,words", [
    ("speed_kmh", 300, 80, "within 108-600 km/h"), ("wind_angle_deg", 90, 200, "within 0-180"),
    ("anc_ms2", 1.0, -0.5, "must not be negative"), ("anc_ms2", 3.0, 5.0, "0-3"),
    ("cant_mm", 150, 2000, "0-250"), ("gust_peak_ms", 30, 151, "0-150"), ("mean_wind_ms", 20, -1, "negative")])
def test_operating_limits_live_in_one_place(name, good, bad, words):
    assert check_operating_value(name, good) == good
    with pytest.raises(ValueError, match=words):
        check_operating_value(name, bad)
    assert OPERATING_LIMITS[name].flag() == "--" + name.replace("_", "-")


def test_metadata_changes_nothing_in_the_physics_objects():
    op = prm.OperatingPoint.from_kmh(300.0, 90.0)
    assert (op.anc_ms2, op.cant_m) == (0.0, 0.150) and prm.Environment().filter_hz == 2.0
    assert prm.MIN_SPEED_KMH == 108.0
