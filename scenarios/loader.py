"""Typed loading and validation of the scenario YAML files.

Each loader returns the physics layer's frozen objects; every problem raises
a ScenarioError naming the file, the field path, what was expected and what
was found.  Field names are the dataclass field names, so the YAML keys, the
Python attributes and the model variables share one name.
"""

from __future__ import annotations

import math
import re
import typing
from dataclasses import MISSING, fields, is_dataclass
from importlib import resources
from pathlib import Path

import yaml
from crosswind.symbolic import parameters as prm
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.wind import ChineseHatGust

from .errors import ScenarioError

DATA = Path(str(resources.files("crosswind.scenarios") / "data"))
DEFAULT_VEHICLE = DATA / "vehicles" / "hs-baseline.yaml"
DEFAULT_WIND = DATA / "wind" / "en14067-6-reconstructed.yaml"

# fields that must be > 0 (by name ending); dampings and optional stiffnesses may be 0
_POSITIVE_SUFFIXES = ("mass_kg", "_inertia_kgm2", "length_m", "spacing_m", "wheelbase_m", "radius_m",
                      "half_distance_m", "stiffness_per_bogie_n_m", "stiffness_per_axle_box_n_m",
                      "stiffness_per_spring_n_m", "flange_stiffness_n_m", "reference_load_n",
                      "f11_n", "f22_n", "friction_coefficient", "clearance_m", "area_m2")
_NON_NEGATIVE_SUFFIXES = ("damping_per_bogie_ns_m", "anti_roll_stiffness_per_bogie_nm_rad", "conicity",
                          "f23_nm", "f33_nm2", "scale", "contact_angle_parameter", "height_m")


_YAML12_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def read_yaml(path: Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(path, "", "an existing YAML file", "no such file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else "the file"
        raise ScenarioError(path, "", "valid YAML", f"a syntax error at {where}") from None
    if not isinstance(data, dict):
        raise ScenarioError(path, "", "a mapping of fields", type(data).__name__)
    return data


def number(value, file, field: str, unit: str = "", rule: str = "") -> float:
    what = f"a {rule + ' ' if rule else ''}number{f' [{unit}]' if unit else ''}"
    if isinstance(value, str) and _YAML12_FLOAT.match(value.strip()):
        value = float(value)  # PyYAML (YAML 1.1) reads 5.0e6 as text; YAML 1.2 and people read a number
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(file, field, what, value)
    value = float(value)
    if not math.isfinite(value):
        raise ScenarioError(file, field, f"a finite {what[2:]}", value)
    if rule == "positive" and value <= 0:
        raise ScenarioError(file, field, what, value)
    if rule == "non-negative" and value < 0:
        raise ScenarioError(file, field, what, value)
    return value


def number_list(value, file, field: str, length: int | None = None) -> tuple:
    if not isinstance(value, list) or not value:
        raise ScenarioError(file, field, "a non-empty list of numbers", value)
    if length is not None and len(value) != length:
        raise ScenarioError(file, field, f"{length} values (one per table point)", f"{len(value)} values")
    return tuple(number(v, file, f"{field}[{i}]") for i, v in enumerate(value))


def _rule(name: str) -> str:
    if name.endswith(_POSITIVE_SUFFIXES):
        return "positive"
    if name.endswith(_NON_NEGATIVE_SUFFIXES):
        return "non-negative"
    return ""


def check_keys(data: dict, allowed, file, prefix: str) -> None:
    for key in data:
        if key not in allowed:
            raise ScenarioError(file, f"{prefix}{key}", f"one of the known fields ({', '.join(sorted(allowed))})",
                                f"unknown key {key!r}")


def build(cls, data, file, prefix: str = "", skip: tuple = ()):
    """A dataclass of floats (and nested dataclasses) from a mapping, validated."""
    from crosswind.symbolic.variables import unit_of

    if not isinstance(data, dict):
        raise ScenarioError(file, prefix.rstrip(".") or "", "a mapping of fields", data)
    hints = typing.get_type_hints(cls)
    allowed = [f.name for f in fields(cls) if f.name not in skip]
    check_keys(data, allowed, file, prefix)
    kwargs = {}
    for f in fields(cls):
        if f.name in skip:
            continue
        path = prefix + f.name
        if f.name not in data:
            if f.default is MISSING:
                raise ScenarioError(file, path, "this field (required)", "nothing")
            continue
        kind = hints[f.name]
        value = data[f.name]
        if isinstance(kind, type) and is_dataclass(kind):
            kwargs[f.name] = build(kind, value, file, path + ".")
        elif kind is tuple:
            kwargs[f.name] = number_list(value, file, path)
        else:
            kwargs[f.name] = number(value, file, path, unit_of(path), _rule(f.name))
    return cls(**kwargs)


def provenance(data: dict, file, field: str = "provenance") -> prm.Provenance:
    block = data.get(field)
    if not isinstance(block, dict):
        raise ScenarioError(file, field, "a provenance block with 'source' and 'status'", block)
    check_keys(block, ("source", "status", "field_status"), file, field + ".")
    source = block.get("source")
    if not isinstance(source, str) or not source.strip():
        raise ScenarioError(file, f"{field}.source", "a text saying where the numbers come from", source)
    statuses = prm.PROVENANCE_STATUSES
    status = block.get("status")
    if status not in statuses:
        raise ScenarioError(file, f"{field}.status", f"one of {', '.join(statuses)}", status)
    per_field = block.get("field_status", {}) or {}
    if not isinstance(per_field, dict):
        raise ScenarioError(file, f"{field}.field_status", "a mapping field -> status", per_field)
    for key, value in per_field.items():
        if value not in statuses:
            raise ScenarioError(file, f"{field}.field_status.{key}", f"one of {', '.join(statuses)}", value)
    return prm.Provenance(source.strip(), status, dict(per_field))


def _name(data, file) -> str:
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(file, "name", "a non-empty name", name)
    return name


# ------------------------------------------------------------------ coefficients
def coefficients_from_mapping(data: dict, file) -> prm.AeroCoefficients:
    allowed = ("name", "provenance", "reference_area_m2", "reference_length_m", "beta_deg", *COEFFICIENTS)
    check_keys(data, allowed, file, "")
    beta = number_list(data.get("beta_deg"), file, "beta_deg")
    if any(b2 <= b1 for b1, b2 in zip(beta, beta[1:])):
        i = next(i for i, (b1, b2) in enumerate(zip(beta, beta[1:])) if b2 <= b1)
        raise ScenarioError(file, f"beta_deg[{i + 1}]", "strictly increasing yaw angles", beta[i + 1])
    if beta[0] > 0 or beta[-1] < 90:
        raise ScenarioError(file, "beta_deg", "a grid covering 0 to 90 degrees", f"{beta[0]:g} to {beta[-1]:g}")
    curves = {}
    for c in COEFFICIENTS:
        if c not in data:
            raise ScenarioError(file, c, f"a list of {len(beta)} values on beta_deg", "nothing")
        curves[c] = number_list(data[c], file, c, len(beta))
    return prm.AeroCoefficients(
        name=_name(data, file), beta_deg=beta, curves=curves,
        reference_area_m2=number(data.get("reference_area_m2", 10.0), file, "reference_area_m2", "m2", "positive"),
        reference_length_m=number(data.get("reference_length_m", 3.0), file, "reference_length_m", "m", "positive"),
        provenance=provenance(data, file))


def load_coefficients(path) -> prm.AeroCoefficients:
    path = Path(path)
    return coefficients_from_mapping(read_yaml(path), path)


# ------------------------------------------------------------------ vehicle
_VEHICLE_GROUPS = ("car_body", "bogie", "wheelset", "primary", "secondary", "bump_stop", "contact")


def load_vehicle(path=DEFAULT_VEHICLE) -> prm.Vehicle:
    """A complete vehicle: its file names (or contains) its coefficient table."""
    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "aerodynamics", "aero_scale", *_VEHICLE_GROUPS), path, "")
    groups = {}
    hints = typing.get_type_hints(prm.Vehicle)
    for group in _VEHICLE_GROUPS:
        if group not in data:
            raise ScenarioError(path, group, f"a '{group}' block", "nothing")
        groups[group] = build(hints[group], data[group], path, group + ".")
    bump = groups["bump_stop"]
    xs = bump.deflection_m
    if len(bump.force_n) != len(xs):
        raise ScenarioError(path, "bump_stop.force_n", f"{len(xs)} values (one per deflection)", f"{len(bump.force_n)} values")
    if xs[0] != 0 or any(b <= a for a, b in zip(xs, xs[1:])):
        raise ScenarioError(path, "bump_stop.deflection_m", "strictly increasing deflections starting at 0", list(xs))
    if any(b < a for a, b in zip(bump.force_n, bump.force_n[1:])) or bump.force_n[0] != 0:
        raise ScenarioError(path, "bump_stop.force_n", "non-decreasing forces starting at 0", list(bump.force_n))
    aero = data.get("aerodynamics")
    if isinstance(aero, str):
        aero_path = (path.parent / aero).resolve()
        if not aero_path.is_file():
            raise ScenarioError(path, "aerodynamics", "the path of a coefficient file (relative to this file)", aero)
        coefficients = load_coefficients(aero_path)
    elif isinstance(aero, dict):
        coefficients = coefficients_from_mapping(aero, f"{path} (aerodynamics)")
    else:
        raise ScenarioError(path, "aerodynamics", "a coefficient file path or an inline table", aero)
    scale_data = data.get("aero_scale", {}) or {}
    if not isinstance(scale_data, dict):
        raise ScenarioError(path, "aero_scale", "a mapping coefficient -> factor", scale_data)
    check_keys(scale_data, COEFFICIENTS, path, "aero_scale.")
    scale = {c: number(scale_data.get(c, 1.0), path, f"aero_scale.{c}", "", "positive") for c in COEFFICIENTS}
    return prm.Vehicle(name=_name(data, path), aerodynamics=coefficients, aero_scale=scale,
                       provenance=provenance(data, path), **groups)


# ------------------------------------------------------------------ wind model
def load_wind(path=DEFAULT_WIND) -> tuple[ChineseHatGust, prm.Environment, int]:
    """(wind model, environment/assessment settings, wind points along the car)."""
    path = Path(path)
    data = read_yaml(path)
    allowed = ("name", "provenance", "model", "peak_factor", "turbulence_intensity", "decay_constant",
               "frequency_hz", "start_fraction", "tail_s", "wind_points", "air_density_kg_m3",
               "default_cant_m", "unloading_limit", "filter")
    check_keys(data, allowed, path, "")
    if data.get("model", "chinese-hat") != "chinese-hat":
        raise ScenarioError(path, "model", "'chinese-hat' (the only wind model so far)", data.get("model"))

    def num(key, default, rule="positive"):
        return number(data.get(key, default), path, key, "", rule)

    gust = ChineseHatGust(
        name=_name(data, path), peak_factor=num("peak_factor", 3.0), turbulence_intensity=num("turbulence_intensity", 0.1),
        decay_constant=num("decay_constant", 5.0), frequency_hz=num("frequency_hz", 0.1),
        start_fraction=num("start_fraction", 0.01), tail_s=num("tail_s", 2.0, "non-negative"),
        provenance=provenance(data, path))
    if not 0 < gust.start_fraction < 1:
        raise ScenarioError(path, "start_fraction", "a fraction between 0 and 1", gust.start_fraction)
    points = data.get("wind_points", 1)
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise ScenarioError(path, "wind_points", "a whole number >= 1", points)
    filt = data.get("filter", {"cutoff_hz": 2.0, "order": 2})
    if filt in (None, "none"):
        cutoff, order = None, 2
    elif isinstance(filt, dict):
        check_keys(filt, ("cutoff_hz", "order"), path, "filter.")
        cutoff = filt.get("cutoff_hz", 2.0)
        cutoff = None if cutoff is None else number(cutoff, path, "filter.cutoff_hz", "Hz", "positive")
        order = filt.get("order", 2)
        if isinstance(order, bool) or not isinstance(order, int) or order < 1:
            raise ScenarioError(path, "filter.order", "a whole number >= 1", order)
    else:
        raise ScenarioError(path, "filter", "a mapping with cutoff_hz and order, or 'none'", filt)
    limit = num("unloading_limit", 0.9)
    if not 0 < limit <= 1:
        raise ScenarioError(path, "unloading_limit", "a fraction in (0, 1]", limit)
    env = prm.Environment(air_density_kg_m3=num("air_density_kg_m3", 1.225), default_cant_m=num("default_cant_m", 0.15, "non-negative"),
                          unloading_limit=limit, filter_hz=cutoff, filter_order=order)
    return gust, env, points


# ------------------------------------------------------------------ grid, targets, run files
_MARKS = ("C", "V", "C*", "V*")


def _condition(entry, file, field) -> tuple[float, float]:
    if not isinstance(entry, dict):
        raise ScenarioError(file, field, "a mapping with anc_ms2 and wind_angle_deg", entry)
    anc = number(entry.get("anc_ms2"), file, f"{field}.anc_ms2", "m/s2", "non-negative")
    angle = number(entry.get("wind_angle_deg"), file, f"{field}.wind_angle_deg", "deg")
    if not 0 <= angle <= 180:
        raise ScenarioError(file, f"{field}.wind_angle_deg", "an angle within 0-180 degrees", angle)
    return anc, angle


def _condition_entries(data: dict, key: str, file, allowed: tuple):
    """(field path, entry, a_nc, wind angle) of each condition of a grid or target file."""
    entries = data.get(key)
    if not isinstance(entries, list) or not entries:
        raise ScenarioError(file, key, f"a list of {key}", entries)
    for i, entry in enumerate(entries):
        field = f"{key}[{i}]"
        anc, angle = _condition(entry, file, field)
        check_keys(entry, allowed, file, field + ".")
        yield field, entry, anc, angle


def _speed_table(table, file, field, value_check) -> dict[float, object]:
    if not isinstance(table, dict) or not table:
        raise ScenarioError(file, field, "a mapping speed_kmh -> value", table)
    out = {}
    for speed, value in table.items():
        s = number(speed, file, f"{field} (speed key)", "km/h", "positive")
        out[s] = value_check(value, f"{field}.{speed:g}" if isinstance(speed, (int, float)) else f"{field}.{speed}")
    return dict(sorted(out.items()))


def load_grid(path):
    from crosswind.symbolic.grid import Grid, GridPoint

    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "conditions"), path, "")

    def mark(value, field):
        if value not in _MARKS:
            raise ScenarioError(path, field, f"a mark {', '.join(_MARKS)}", value)
        return value

    points, seen = [], set()
    for field, entry, anc, angle in _condition_entries(data, "conditions", path, ("anc_ms2", "wind_angle_deg", "marks")):
        if (anc, angle) in seen:
            raise ScenarioError(path, field, "each condition once", f"a_nc {anc:g}, wind angle {angle:g} again")
        seen.add((anc, angle))
        for speed, m in _speed_table(entry.get("marks"), path, f"{field}.marks", mark).items():
            if speed < 108:
                raise ScenarioError(path, f"{field}.marks.{speed:g}", "speeds of at least 108 km/h (model range)", speed)
            points.append(GridPoint(anc, angle, speed, m))
    return Grid(_name(data, path), tuple(points), provenance(data, path))


def load_targets(path, grid):
    from crosswind.symbolic.grid import TargetSet

    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "curves"), path, "")
    values = {}
    for field, entry, anc, angle in _condition_entries(data, "curves", path, ("anc_ms2", "wind_angle_deg", "gust_ms")):
        table = _speed_table(entry.get("gust_ms"), path, f"{field}.gust_ms",
                             lambda v, f: number(v, path, f, "m/s", "positive"))
        for speed, gust in table.items():
            values[(anc, angle, speed)] = gust
    for p in grid.points:
        if p.key not in values:
            raise ScenarioError(path, "curves", f"a target for every grid point of '{grid.name}'",
                                f"none for a_nc {p.anc_ms2:g} m/s2, wind angle {p.wind_angle_deg:g} deg, "
                                f"{p.speed_kmh:g} km/h")
    return TargetSet(_name(data, path), values, provenance(data, path))
