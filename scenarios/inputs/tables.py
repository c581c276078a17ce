"""The operating-point grid and the target set (Reference CWCs) from their YAML files (method.md §5–6)."""

from __future__ import annotations

from pathlib import Path

from crosswind.symbolic.grid import MARKS, Grid, GridPoint, TargetSet
from crosswind.symbolic.parameters import MIN_SPEED_KMH

from ..errors import ScenarioError
from .fields import check_keys, name, number, provenance
from .yamlio import read_yaml

#: highest train speed a grid may hold [km/h]
MAX_SPEED_KMH = 600.0


def _condition(entry, file, field) -> tuple[float, float]:
    if not isinstance(entry, dict):
        raise ScenarioError(file, field, "a mapping with anc_ms2 and wind_angle_deg", entry)
    anc = number(entry.get("anc_ms2"), file, f"{field}.anc_ms2", "m/s2", "non-negative")
    if anc > 3.0:
        raise ScenarioError(file, f"{field}.anc_ms2", "an uncompensated acceleration within 0-3 m/s2", anc)
    angle = number(entry.get("wind_angle_deg"), file, f"{field}.wind_angle_deg", "deg")
    if not 0 <= angle <= 180:
        raise ScenarioError(file, f"{field}.wind_angle_deg", "an angle within 0-180 degrees", angle)
    return anc, angle


def condition_entries(data: dict, key: str, file, allowed: tuple):
    """(field path, entry, a_nc, wind angle) of each condition of a grid or target file."""
    entries = data.get(key)
    if not isinstance(entries, list) or not entries:
        raise ScenarioError(file, key, f"a list of {key}", entries)
    for i, entry in enumerate(entries):
        field = f"{key}[{i}]"
        anc, angle = _condition(entry, file, field)
        check_keys(entry, allowed, file, field + ".")
        yield field, entry, anc, angle


def speed_table(table, file, field, value_check) -> dict[float, object]:
    if not isinstance(table, dict) or not table:
        raise ScenarioError(file, field, "a mapping speed_kmh -> value", table)
    out = {}
    for speed, value in table.items():
        s = number(speed, file, f"{field} (speed key)", "km/h", "positive")
        out[s] = value_check(value, f"{field}.{speed:g}" if isinstance(speed, (int, float)) else f"{field}.{speed}")
    return dict(sorted(out.items()))


def load_grid(path) -> Grid:
    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "conditions"), path, "")

    def mark(value, field):
        if value not in MARKS:
            raise ScenarioError(path, field, f"a mark {', '.join(MARKS)}", value)
        return value

    points, seen = [], set()
    for field, entry, anc, angle in condition_entries(data, "conditions", path, ("anc_ms2", "wind_angle_deg", "marks")):
        if (anc, angle) in seen:
            raise ScenarioError(path, field, "each condition once", f"a_nc {anc:g}, wind angle {angle:g} again")
        seen.add((anc, angle))
        for speed, m in speed_table(entry.get("marks"), path, f"{field}.marks", mark).items():
            if not MIN_SPEED_KMH <= speed <= MAX_SPEED_KMH:
                raise ScenarioError(path, f"{field}.marks.{speed:g}", f"speeds within {MIN_SPEED_KMH:g}-"
                                    f"{MAX_SPEED_KMH:g} km/h (model range)", speed)
            points.append(GridPoint(anc, angle, speed, m))
    return Grid(name(data, path), tuple(points), provenance(data, path))


def load_targets(path, grid: Grid) -> TargetSet:
    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "curves"), path, "")
    values = {}
    for field, entry, anc, angle in condition_entries(data, "curves", path, ("anc_ms2", "wind_angle_deg", "rcwc_ms",
                                                                             "gust_ms")):
        if "rcwc_ms" in entry and "gust_ms" in entry:
            raise ScenarioError(path, field, "rcwc_ms or its earlier name gust_ms, not both", "both")
        key = "rcwc_ms" if "rcwc_ms" in entry or "gust_ms" not in entry else "gust_ms"  # gust_ms: earlier name
        table = speed_table(entry.get(key), path, f"{field}.{key}",
                            lambda v, f: number(v, path, f, "m/s", "positive"))
        for speed, rcwc in table.items():
            if rcwc > 100:
                raise ScenarioError(path, f"{field}.{key}.{speed:g}", "a target gust within 0-100 m/s", rcwc)
            values[(anc, angle, speed)] = rcwc
    for p in grid.points:
        if p.key not in values:
            raise ScenarioError(path, "curves", f"a target for every grid point of '{grid.name}'",
                                f"none for a_nc {p.anc_ms2:g} m/s2, wind angle {p.wind_angle_deg:g} deg, "
                                f"{p.speed_kmh:g} km/h")
    return TargetSet(name(data, path), values, provenance(data, path))
