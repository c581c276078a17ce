"""Validated values from YAML mappings: numbers with units and rules, lists, keys, nested dataclasses.

Every check raises a ScenarioError naming the file, the field path, what was
expected and what was found.
"""

from __future__ import annotations

import math
import re
import typing
from dataclasses import MISSING, fields, is_dataclass

from crosswind.symbolic import parameters as prm
from crosswind.symbolic.variables import unit_of

from ..errors import ScenarioError

_YAML12_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

# fields that must be > 0 (by name ending); dampings and optional stiffnesses may be 0
_POSITIVE_SUFFIXES = ("mass_kg", "_inertia_kgm2", "length_m", "spacing_m", "wheelbase_m", "radius_m",
                      "half_distance_m", "stiffness_per_bogie_n_m", "stiffness_per_axle_box_n_m",
                      "stiffness_per_spring_n_m", "flange_stiffness_n_m", "reference_load_n",
                      "f11_n", "f22_n", "friction_coefficient", "clearance_m", "area_m2")
_NON_NEGATIVE_SUFFIXES = ("damping_per_bogie_ns_m", "anti_roll_stiffness_per_bogie_nm_rad", "conicity",
                          "f23_nm", "f33_nm2", "scale", "contact_angle_parameter", "height_m")


def number(value, file, field: str, unit: str = "", rule: str = "") -> float:
    """A finite number; ``rule`` 'positive' or 'non-negative' adds a sign check."""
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


def in_range(value: float, low: float, high: float, file, field: str, unit: str = "") -> float:
    if not low <= value <= high:
        u = f" {unit}" if unit else ""
        raise ScenarioError(file, field, f"a value within {low:g}-{high:g}{u}", value)
    return value


def whole_number(value, file, field: str, minimum: int = 0, maximum: int | None = None) -> int:
    top = f" and <= {maximum}" if maximum is not None else ""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum or (
            maximum is not None and value > maximum):
        raise ScenarioError(file, field, f"a whole number >= {minimum}{top}", value)
    return value


def number_list(value, file, field: str, length: int | None = None) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise ScenarioError(file, field, "a non-empty list of numbers", value)
    if length is not None and len(value) != length:
        raise ScenarioError(file, field, f"{length} values (one per table point)", f"{len(value)} values")
    return tuple(number(v, file, f"{field}[{i}]") for i, v in enumerate(value))


def mapping(value, file, field: str, what: str = "a mapping of fields") -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ScenarioError(file, field, what, value)
    return value


def text(value, file, field: str, what: str = "a non-empty text") -> str:
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError(file, field, what, value)
    return value


def rule_of(name: str) -> str:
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
    """A dataclass of floats (and nested dataclasses and number tuples) from a mapping, validated."""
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
        elif typing.get_origin(kind) is tuple:
            kwargs[f.name] = number_list(value, file, path)
        else:
            kwargs[f.name] = number(value, file, path, unit_of(path), rule_of(f.name))
    return cls(**kwargs)


def provenance(data: dict, file, field: str = "provenance") -> prm.Provenance:
    block = data.get(field)
    if not isinstance(block, dict):
        raise ScenarioError(file, field, "a provenance block with 'source' and 'status'", block)
    check_keys(block, ("source", "status", "field_status"), file, field + ".")
    source = text(block.get("source"), file, f"{field}.source", "a text saying where the numbers come from")
    statuses = prm.PROVENANCE_STATUSES
    status = block.get("status")
    if status not in statuses:
        raise ScenarioError(file, f"{field}.status", f"one of {', '.join(statuses)}", status)
    per_field = mapping(block.get("field_status"), file, f"{field}.field_status", "a mapping field -> status")
    for key, value in per_field.items():
        if value not in statuses:
            raise ScenarioError(file, f"{field}.field_status.{key}", f"one of {', '.join(statuses)}", value)
    return prm.Provenance(source.strip(), status, dict(per_field))


def name(data, file) -> str:
    return text(data.get("name"), file, "name", "a non-empty name")
