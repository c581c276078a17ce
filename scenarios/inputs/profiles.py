"""Wheel and rail profile files, read into ``symbolic.profiles.Profile`` (y to the field side, z up, mm).

Three ways to give a profile:

- a profile YAML file (kind ``profile``): ``kind`` (wheel or rail), ``units: mm``, ``inclination`` (a rail's cant
  already in its points), ``provenance`` and either ``points`` ([[y_mm, z_mm], ...], in the project's convention)
  or ``points_file`` (one of the point-list files below, relative to the YAML file, converted on reading);
- a SIMPACK profile (``.prw`` wheel, ``.prr`` rail): its header's ``type`` (0 rail, 1 wheel), shift, mirror and
  length-unit factor applied as SIMPACK applies them; SIMPACK's profile z points *down* and its y, once
  mirrored as the header says, towards the field side (the benchmark wheel's flange back then sits at -70 mm),
  so only z changes sign;
- a two-column ``.dat``/``.txt`` (y, z [mm], as the EN 15302 profiles of ``criogenox/A_WRCC``): already in the
  project's convention (y to the field side, z up), lines starting with ``#`` or ``!`` skipped.

A bare point list carries no provenance and no inclination: it is read as ``assumed`` data (source: the file)
with inclination 0; a YAML file wrapping it (``points_file``) says both.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path
from typing import Annotated

import numpy as np
from crosswind.symbolic.parameters import Provenance as Record
from crosswind.symbolic.profiles import Profile
from crosswind.symbolic.quantities import Invalid
from pydantic import BeforeValidator, Field, WrapValidator

from ..errors import ScenarioError
from .schema import DataFile, choice, fail, file_path, listof, num, read

PROFILES = Path(str(resources.files("crosswind.scenarios") / "data")) / "profiles"
DEFAULT_WHEEL = PROFILES / "s1002.yaml"
DEFAULT_RAIL = PROFILES / "uic60.yaml"  # the 60E1 (UIC60) rail
#: the point-list formats by suffix (anything else is read as a profile YAML file)
SIMPACK = {".prw": "wheel", ".prr": "rail"}
COLUMNS = (".dat", ".txt")
_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

Point = Annotated[list[num("profile.coordinate_mm")], Field(min_length=2, max_length=2), BeforeValidator(
    lambda p: p if isinstance(p, list) and len(p) == 2 else fail("a point [y_mm, z_mm]", p))]


class ProfileFile(DataFile):
    kind: choice("wheel", "rail", what="wheel or rail")
    units: choice("mm", what="mm (the points' unit)") = "mm"
    inclination: num("profile.inclination") = 0.0
    points: listof(Point, "a list of at least 4 points [y_mm, z_mm]", 4) | None = None
    points_file: file_path("the path of a .prw, .prr, .dat or .txt point list (relative to this file)") | None = None


def _profile(data, handler, info) -> Profile:
    f = handler(data)
    if (f.points is None) == (f.points_file is None):
        fail("one of points or points_file", "both" if f.points else "neither", "")
    if f.points_file is not None:
        y, z = _point_list(Path(f.points_file), f.kind)
    else:
        y, z = (tuple(c) for c in zip(*f.points))
    try:
        return Profile(f.kind, y, z, f.name, f.inclination, f.provenance.record())
    except Invalid as exc:
        fail(exc.expected, exc.found, "points_file" if f.points_file else "points")


PROFILE_FILE = Annotated[ProfileFile, WrapValidator(_profile)]


def load_profile(path, kind: str | None = None) -> Profile:
    """The profile in ``path`` (a profile YAML file or a point list, by suffix); ``kind``: the one expected."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in SIMPACK or suffix in COLUMNS:
        if not path.is_file():
            raise ScenarioError(path, "", "an existing profile file", "no such file")
        guess = SIMPACK.get(suffix, kind or "wheel")
        y, z = _point_list(path, guess)
        record = Record(f"points read from {path.name} (no provenance in the file)", "assumed")
        profile = _built(path, guess, y, z, record)
    else:
        profile = read(PROFILE_FILE, path)
    if kind is not None and profile.kind != kind:
        raise ScenarioError(path, "kind", f"a {kind} profile", profile.kind)
    return profile


def _built(path: Path, kind: str, y, z, record: Record) -> Profile:
    try:
        return Profile(kind, y, z, path.stem, 0.0, record)
    except Invalid as exc:
        raise ScenarioError(path, "points", exc.expected, exc.found) from None


def _point_list(path: Path, kind: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(y, z) of a SIMPACK or two-column file in the project's convention; a ScenarioError naming the line."""
    try:
        lines = path.read_text(encoding="utf-8", errors="strict").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(path, "", "a readable UTF-8 text file", str(exc)) from None
    if path.suffix.lower() in SIMPACK:
        return _simpack(path, lines, kind)
    rows = [_numbers(path, i, line, 2) for i, line in enumerate(lines) if line.strip()
            and not line.lstrip().startswith(("#", "!"))]
    return _checked(path, rows)


def _numbers(path: Path, index: int, line: str, at_least: int) -> list[float]:
    cells = line.replace(",", " ").split()
    if len(cells) < at_least or not all(_NUMBER.match(c) for c in cells[:at_least]):
        raise ScenarioError(path, f"line {index + 1}", f"{at_least} numbers (y z)", line.strip()[:60])
    return [float(c) for c in cells[:2]]


def _checked(path: Path, rows: list[list[float]]):
    if len(rows) < 4:
        raise ScenarioError(path, "points", "at least 4 points (y z)", f"{len(rows)} points")
    y, z = np.array(rows, float).T
    if not np.isfinite(y).all() or not np.isfinite(z).all():
        raise ScenarioError(path, "points", "finite coordinates", "a NaN or infinite value")
    return tuple(map(float, y)), tuple(map(float, z))


def _simpack(path: Path, lines: list[str], kind: str):
    """SIMPACK's header.begin/spline.begin/point.begin blocks: ``key = value ! comment`` and data rows."""
    keys, rows, block = {}, [], []
    for i, raw in enumerate(lines):
        line = raw.split("!", 1)[0].strip()
        if not line:
            continue
        if line.endswith((".begin", ".end")):
            name, _, edge = line.rpartition(".")
            block = [*block, name] if edge == "begin" else block[:-1]
        elif "=" in line:
            key, _, value = line.partition("=")
            keys[".".join([*block[:1], key.strip()])] = value.strip().strip("'")
        elif block[-1:] == ["point"]:
            rows.append(_numbers(path, i, line, 2))
    wanted = {"rail": "0", "wheel": "1"}[kind]
    if keys.get("header.type", wanted) != wanted:
        raise ScenarioError(path, "header.type", f"{wanted} (a {kind} profile, by the file's suffix)",
                            keys["header.type"])
    y, z = np.array(_checked(path, rows), float)
    factor = _real(path, keys, "spline.units.len.f", 1000.0)  # user length units per metre: 1000 is mm
    if _real(path, keys, "spline.rotate", 0.0) != 0.0:
        raise ScenarioError(path, "spline.rotate", "0 (a rotated SIMPACK profile is not read)",
                            keys["spline.rotate"])
    y, z = y + _real(path, keys, "spline.shift.y", 0.0), z + _real(path, keys, "spline.shift.z", 0.0)
    if keys.get("spline.mirror.y", "0") == "1":
        y = -y
    if keys.get("spline.mirror.z", "0") == "1":
        z = -z
    scale = 1000.0 / factor
    return tuple(map(float, y * scale)), tuple(map(float, -z * scale))


def _real(path: Path, keys: dict, key: str, default: float) -> float:
    text = keys.get(key)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or (key.endswith("len.f") and value <= 0):
        raise ScenarioError(path, key, "a finite number" + (" > 0" if key.endswith("len.f") else ""), text)
    return value
