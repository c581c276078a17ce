"""The JSON Schema of every file kind: shipped as printed, validating the embedded files, refusing bad ones."""

from __future__ import annotations

import copy
import json

import jsonschema
import pytest
from crosswind.scenarios.inputs import DATA, SCHEMA_KINDS, read_yaml, schema_text
from crosswind.scenarios.inputs.kinds import SCHEMAS

EMBEDDED = {"vehicle": "vehicles", "coefficients": "coefficients", "wind": "wind", "grid": "grids",
            "targets": "targets", "run": "runs", "calibration": "calibration", "line": "lines", "climate": "climates",
            "profile": "profiles", "binding": "bindings"}
RETAINED = {"calibration": "x", "retained": ["C_Mx"], "fixed": [], "ranking": ["C_Mx"], "trajectories": 2,
            "levels": 4, "seed": 1, "model": "mbd", "simulations": 50, "no_equilibrium": 0, "point": "p",
            "figure": "mu_star.png", "date": "d",
            "rows": [{"rank": 1, "name": "C_Mx", "mu_star": 1.0, "mu": 1.0, "sigma": 0.1, "mu_star_conf": 0.1}]}


def _validator(kind):
    return jsonschema.Draft202012Validator(json.loads(schema_text(kind)))


def _as_json(data):
    return json.loads(json.dumps(data))  # what an editor sees: mapping keys (speeds) as text


def _embedded(kind):
    if kind == "retained":
        return [RETAINED]
    return [read_yaml(p) for p in sorted((DATA / EMBEDDED[kind]).glob("*.yaml"))]


@pytest.mark.parametrize("kind", SCHEMA_KINDS)
def test_the_shipped_schema_is_what_the_command_prints(kind):
    assert (SCHEMAS / f"{kind}.schema.json").read_text() == schema_text(kind)
    jsonschema.Draft202012Validator.check_schema(json.loads(schema_text(kind)))


@pytest.mark.parametrize("kind", SCHEMA_KINDS)
def test_each_schema_validates_every_embedded_file_of_its_kind(kind):
    files = _embedded(kind)
    assert files
    for data in files:
        _validator(kind).validate(_as_json(data))


@pytest.mark.parametrize("kind", SCHEMA_KINDS)
def test_each_schema_refuses_unknown_keys(kind):
    data = _as_json(_embedded(kind)[0])
    data["colour"] = "red"
    assert not _validator(kind).is_valid(data)


def _set(*path_value):
    *path, value = path_value

    def change(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return change


def _drop(*path):
    def change(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]
    return change


#: the hand-written bad files of the test suite that a schema can tell (cross-field checks, and ranges of numbers
#: written as mapping keys, such as a grid's speeds, stay with crosswind's own checks)
BAD = [
    ("vehicle", _set("car_body", "colour", "red")), ("vehicle", _drop("bogie", "mass_kg")),
    ("vehicle", _set("car_body", "mass_kg", "heavy")), ("vehicle", _set("car_body", "mass_kg", -54840)),
    ("vehicle", _set("primary", "vertical_stiffness_per_bogie_n_m", 0)), ("vehicle", _set("car_body", "mass_kg", 40.0)),
    ("vehicle", _set("provenance", "status", "measured-ish")), ("vehicle", _drop("contact")),
    ("vehicle", _set("car_body", "length_m", True)), ("vehicle", _set("aero_scale", {"C_Mx": 1e9})),
    ("vehicle", _set("wheelset", "rolling_radius_m", -0.46)),
    ("coefficients", _set("reference_area_m2", 1e-300)),
    ("wind", _set("peak_factor", -1.0)), ("wind", _set("wind_points", 0)), ("wind", _set("unloading_limit", 1.5)),
    ("wind", _set("model", "tornado")), ("wind", _set("default_cant_m", 1.6)), ("wind", _set("wind_points", "3")),
    ("wind", _set("filter", {"cutoff_hz": 2.0, "order": "two"})),
    ("grid", _set("conditions", 0, "marks", "300", "X")),
    ("grid", _set("conditions", 0, "marks", "fast", "V")), ("grid", _set("conditions", 1, "wind_angle_deg", 200)), ("grid", _set("conditions", [])),
    ("grid", _set("conditions", 0, "colour", "red")), ("grid", _set("conditions", 0, "anc_ms2", 5.0)),
    ("targets", _set("curves", 0, "rcwc_ms", "300", -31.7)),
    ("calibration", _set("stage1", "acquisition", "pi")), ("calibration", _set("stage2", "half_width", 0.9)),
    ("calibration", _set("stage2", "tighten", "yes")), ("calibration", _set("stage2", "iterations", 0)),
    ("calibration", _set("stage2", "sigma", 2)), ("calibration", _set("screening", "seed", -1)),
    ("line", _set("sections", 0, "exposure", -0.5)), ("line", _drop("sections", 0, "exposure")),
    ("line", _set("sections", 9, "barrier", 1.5)), ("line", _set("sections", 0, "speed_kmh", 100)),
    ("line", _set("sections", 0, "curve", "sideways")), ("line", _set("sections", 0, "bearing_deg", 360)),
    ("line", _set("sections", 0, "trains_per_year", -1)), ("line", _set("sections", 0, "speed", 300)),
    ("line", _set("threshold", {"per_passage": 5})), ("line", _set("restriction_floor_kmh", 50)),
    ("line", _drop("provenance")), ("climate", _set("sectors", 0, "weibull_a_ms", 0)),
    ("climate", _set("sectors", 0, "weibull_a_ms", 1e300)), ("climate", _set("sectors", 0, "frequency", 1.5)),
    ("retained", _set("rows", 0, "mu_star", "big")), ("retained", _set("seed", -1)),
    ("retained", _set("trajectories", -2)), ("retained", _set("retained", "C_Mx")),
]


@pytest.mark.parametrize("kind,change", BAD, ids=[f"{k}-{i}" for i, (k, _) in enumerate(BAD)])
def test_each_schema_rejects_the_hand_written_bad_files(kind, change):
    data = _as_json(copy.deepcopy(_embedded(kind)[0]))
    change(data)
    assert not _validator(kind).is_valid(data)
