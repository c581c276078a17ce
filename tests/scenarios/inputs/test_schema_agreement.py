"""The schema and the tool give the same verdict on every single-field change of every embedded file (issue 27).

Every field of every embedded file (and of a written screening result) is changed one at a time: a number to
0, its negative, 1000 times itself, 1e300, 1e-300, a whole number to one more and one less and a fraction, any
value to text, true, null, an empty text, an empty list or mapping, and each key is deleted (entries of a list
after the first: their numbers only).  The schema's verdict (``jsonschema`` on the file as JSON, as an editor sees it) and crosswind's (the
file loaded as the CLI loads it) must agree.  Where crosswind refuses a change for a rule that spans fields or
files, the refusal is matched to one of ``CROSS_FIELD`` below, by name, with its reason; those rules are the ones
listed in README "Input files and their schemas".  Long lists (a profile's points, a coefficient table) are
sampled deterministically: their first two entries and their last, as are the entries of ``ALIKE`` mappings.
"""

from __future__ import annotations

import copy
import json
import re
import shutil
from functools import cache
from pathlib import Path

import jsonschema
import pytest
import yaml
from crosswind.scenarios.inputs import (
    DATA,
    ScenarioError,
    load_binding,
    load_calibration,
    load_climate,
    load_coefficients,
    load_grid,
    load_line,
    load_profile,
    load_run,
    load_targets,
    load_vehicle,
    load_wind,
    read_screening,
    read_yaml,
    schema_text,
)

from .test_schemas import EMBEDDED, RETAINED

DELETE = object()
#: the rules crosswind applies that the JSON Schema of one file cannot state (README "Input files and their
#: schemas" lists them): name -> (kind, field path, what crosswind expected (patterns), why no schema can)
CROSS_FIELD = {
    "named files exist": (None, r".*", r"an existing|the path of a", "a schema cannot look at the file system"),
    "bump-stop curve": ("vehicle", r"^bump_stop\.(deflection_m|force_n)$", r"one per deflection|increasing|non-decreasing",
                        "deflections increasing from 0, one force per deflection: entries of two lists together"),
    "coefficient table": ("coefficients", r"^(beta_deg(\[\d+\])?|C_[FM][xyz])$",
                          r"grid covering|strictly increasing|one per table point",
                          "yaw angles increasing over 0-90 deg at least, one value per angle: entries together"),
    "gust history length": ("wind", r".", r"gust history", "the constants together set the history's length"),
    "turbulent period": ("wind", r"^period_s$", r"run_in_s \+ record_s", "period_s against run_in_s + record_s"),
    "turbulent Nyquist": ("wind", r"^cutoff_hz$", r"Nyquist", "cutoff_hz against the time step's Nyquist frequency"),
    "conditions once": ("grid", r"^conditions\[\d+\]$", r"each condition once", "two entries of one list"),
    "targets cover the grid": ("targets", r"^curves$", r"a target for every grid point", "another file (the grid)"),
    "sections contiguous": ("line", r"^sections\[\d+\]\.(from_km|to_km)$", r"contiguous|chainage beyond",
                            "a section's chainage against its own other end and the previous section's"),
    "straight track": ("line", r"^sections\[\d+\]\.anc_ms2$", r"on straight track", "a_nc against curve"),
    "section climate": ("line", r"^sections\[\d+\]\.climate$", r"one of the line's climates",
                        "a section's climate against the keys of climates"),
    "one threshold": ("line", r"^threshold$", r"one of per_passage or per_year", "two fields together"),
    "sector order": ("climate", r"^sectors\[\d+\]\.from_deg$", r"sectors in order",
                     "a sector's direction against its place in the list"),
    "frequencies sum to 1": ("climate", r"^sectors\[\*\]\.frequency$", r"summing to 1", "all sectors together"),
    "points or points_file": ("profile", r"^$", r"one of points or points_file", "two fields together"),
    "profile pair": ("vehicle", r"^contact$", r"a wheel and a rail profile, or neither",
                     "contact.wheel and contact.rail together"),
    "design variable of the vehicle": ("calibration", r"^variables\.[^.]+(\.field)?$",
                                       r"a numeric field of the vehicle|exactly one of|bounds",
                                       "a variable's field must name a number of the run's vehicle (another file), "
                                       "its bounds (fleet values, relative span) fit that number; relative or fleet"),
    "frequency band ordered": ("calibration", r"^frequency_band_hz$", r"lower < upper", "two entries together"),
    "screening in the space": ("calibration", r"^screening(\.force_fix|\.fix_smallest)?$",
                               r"condition and speed of the grid|names of design variables|<= \d+",
                               "the condition must be in the run's grid, the names the variables'"),
    "stage 2 in the space": ("calibration", r"^stage2\.(coefficients|knots_deg)$",
                             r"whose scale is a design variable|one relative range|increasing",
                             "its coefficients' scales must be design variables of one span; knots increasing"),
    "retained in the calibration": ("retained", r"^(retained|rows)$", r"design variables \(|screening rows",
                                    "its names against the calibration's variables (another file)"),
}


class _Dumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
    """Writes YAML crosswind reads back as the data: texts that look like numbers to YAML 1.2 (1e5) quoted."""


_Dumper.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(r"^[-+]?([0-9]+(\.[0-9]*)?|\.[0-9]+)"
                                                                   r"[eE][-+]?[0-9]+$"), list("-+0123456789."))


def _yaml_text(data) -> str:
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True)


def _number_changes(v):
    out = [("zero", 0), ("negative", -v if v else -1), ("x1000", v * 1000 if v else 1000.0), ("huge", 1e300),
           ("tiny", 1e-300), ("text", str(v))]
    if type(v) is int:
        out += [("+1", v + 1), ("-1", v - 1), ("fraction", v + 0.5)]
    return out


def _changes(v):
    common = [("null", None), ("true", True), ("empty-text", ""), ("empty-list", []), ("empty-map", {})]
    if isinstance(v, bool):
        return [("text", str(v).lower()), ("one", 1), ("null", None)]
    if isinstance(v, (int, float)):
        return _number_changes(v) + common
    if isinstance(v, str):
        return [("blank", "  "), ("number", 7), ("unknown", "zz-unknown")] + common
    if isinstance(v, list):
        return [("one-entry", v[:1]), ("repeated", v + v[-1:])] + common if v else common
    return [("text", "x")] + common


def _sampled(seq):
    return range(len(seq)) if len(seq) <= 4 else (0, 1, len(seq) - 1)


#: mappings whose entries are alike (a calibration's design variables: relative ones first, fleet ones last),
#: sampled as a list's entries are
ALIKE = {("variables",)}


def _fields(node, path=()):
    """(path, value) of every field below ``node``, list entries sampled; mapping keys are not changed."""
    if isinstance(node, dict):
        keys = list(node)
        items = ((keys[i], node[keys[i]]) for i in _sampled(keys)) if path in ALIKE else node.items()
    else:
        items = ((i, node[i]) for i in _sampled(node)) if isinstance(node, list) else ()
    for key, value in items:
        yield (*path, key), value
        yield from _fields(value, (*path, key))


def _changed(data, path, value):
    out = copy.deepcopy(data)
    node = out
    for k in path[:-1]:
        node = node[k]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


def _mutants(data):
    for path, value in _fields(data):
        if isinstance(path[-1], str):
            yield path, "deleted", _changed(data, path, DELETE)
        changes = _changes(value)
        if any(isinstance(k, int) and k > 0 for k in path):  # a later entry of a list: its numbers' range only
            changes = [(label, new) for label, new in changes if isinstance(new, (int, float)) and label != "true"]
        for label, new in changes:
            yield path, label, _changed(data, path, new)


@cache
def _validator(kind):
    return jsonschema.Draft202012Validator(json.loads(schema_text(kind)))


def _schema_accepts(kind, data) -> bool:
    return _validator(kind).is_valid(json.loads(json.dumps(data)))


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """A copy of the embedded data (files name each other relatively), and what some kinds are loaded with."""
    root = tmp_path_factory.mktemp("data")
    shutil.copytree(DATA, root / "data")
    wind, env, _ = load_wind()
    run = load_run()
    return {"root": root / "data", "wind": wind, "cant": env.default_cant_m, "grid": load_grid(run.grid),
            "spec": load_calibration()}


def _load(kind, path: Path, w):
    loaders = {"vehicle": load_vehicle, "coefficients": load_coefficients, "wind": load_wind, "grid": load_grid,
               "targets": lambda p: load_targets(p, w["grid"]), "run": load_run, "calibration": load_calibration,
               "line": lambda p: load_line(p, w["wind"], w["cant"]), "climate": lambda p: load_climate(p, w["wind"]),
               "profile": load_profile, "binding": load_binding, "retained": lambda p: read_screening(p, w["spec"])}
    return loaders[kind](path)


def _tool_refusal(kind, data, w) -> ScenarioError | None:
    folder = w["root"] / EMBEDDED.get(kind, "calibration")
    path = folder / "_mutant.yaml"
    path.write_text(_yaml_text(data))
    try:
        _load(kind, path, w)
    except ScenarioError as exc:
        return exc
    return None


def _cross_field(kind, err: ScenarioError):
    """The name of the cross-field rule ``err`` reports, or None."""
    return next((name for name, (k, at, expected, _why) in CROSS_FIELD.items()
                 if k in (None, kind) and re.search(at, err.field) and re.search(expected, err.expected)), None)


def _originals(kind):
    if kind == "retained":
        return [("retained.yaml", RETAINED)]
    return [(p.name, read_yaml(p)) for p in sorted((DATA / EMBEDDED[kind]).glob("*.yaml"))]


KINDS = [*EMBEDDED, "retained"]


def disagreements(kind, w):
    """(file, field path, change, schema verdict, crosswind's refusal) of each change the two judge apart."""
    out, counts = [], {"mutations": 0, "cross-field": 0}
    for name, data in _originals(kind):
        for path, label, mutant in _mutants(data):
            counts["mutations"] += 1
            schema_ok, refusal = _schema_accepts(kind, mutant), _tool_refusal(kind, mutant, w)
            if schema_ok == (refusal is None):
                continue
            if schema_ok and _cross_field(kind, refusal):
                counts["cross-field"] += 1
                continue
            out.append((name, ".".join(map(str, path)), label, schema_ok, str(refusal) if refusal else None))
    return out, counts


@pytest.mark.parametrize("kind", KINDS)
def test_the_schema_and_crosswind_agree_on_every_single_field_change(kind, world):
    found, counts = disagreements(kind, world)
    assert counts["mutations"] > 20
    assert not found, f"{len(found)} of {counts['mutations']}:\n" + "\n".join(map(str, found[:40]))


@pytest.mark.parametrize("kind,path,value", [
    ("vehicle", ("car_body", "mass_kg"), "1e5"), ("line", ("threshold", "per_passage"), "1e-07"),
    ("wind", ("peak_factor",), "3"), ("grid", ("conditions", 0, "anc_ms2"), "0.5"),
])
def test_text_where_a_number_is_meant_is_refused_by_both_saying_it_is_text(kind, path, value, world):
    (_, data), = _originals(kind)[:1]
    mutant = _changed(data, path, value)
    assert not _schema_accepts(kind, mutant)
    refusal = _tool_refusal(kind, mutant, world)
    assert refusal is not None and f'found the text "{value}"' in str(refusal), refusal
