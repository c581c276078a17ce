"""The operating-point grid and the target set (Reference CWCs) from their YAML files (method.md §5–6)."""

from pathlib import Path

from crosswind.symbolic.grid import MARKS, Grid, GridPoint, TargetSet

from ..errors import ScenarioError
from .schema import Provenance, Strict, choice, listof, num, renamed, text, validate
from .yamlio import read_yaml

_speed = num("speed_kmh", key=True)


class Condition(Strict):
    anc_ms2: num("anc_ms2")
    wind_angle_deg: num("wind_angle_deg")
    marks: dict[_speed, choice(*MARKS, what=f"a mark {', '.join(MARKS)}")]


class GridFile(Strict):
    name: text("a non-empty name")
    provenance: Provenance
    conditions: listof(Condition, "a list of conditions")


class Curve(Strict):
    anc_ms2: num("anc_ms2")
    wind_angle_deg: num("wind_angle_deg")
    rcwc_ms: dict[_speed, num("targets.rcwc_ms")]


class TargetsFile(Strict):
    name: text("a non-empty name")
    provenance: Provenance
    curves: listof(Curve, "a list of curves")


def load_grid(path) -> Grid:
    path = Path(path)
    g = validate(GridFile, read_yaml(path), path)
    points, seen = [], set()
    for i, c in enumerate(g.conditions):
        if (c.anc_ms2, c.wind_angle_deg) in seen:
            raise ScenarioError(path, f"conditions[{i}]", "each condition once",
                                f"a_nc {c.anc_ms2:g}, wind angle {c.wind_angle_deg:g} again")
        seen.add((c.anc_ms2, c.wind_angle_deg))
        points += [GridPoint(c.anc_ms2, c.wind_angle_deg, s, m) for s, m in sorted(c.marks.items())]
    return Grid(g.name, tuple(points), g.provenance.record())


def load_targets(path, grid: Grid) -> TargetSet:
    path = Path(path)
    data = read_yaml(path)
    if isinstance(data.get("curves"), list):  # rcwc_ms was gust_ms
        data["curves"] = [renamed(c, {"gust_ms": "rcwc_ms"}, path, f"curves[{i}].")
                          for i, c in enumerate(data["curves"])]
    t = validate(TargetsFile, data, path)
    values = {(c.anc_ms2, c.wind_angle_deg, s): v for c in t.curves for s, v in sorted(c.rcwc_ms.items())}
    for p in grid.points:
        if p.key not in values:
            raise ScenarioError(path, "curves", f"a target for every grid point of '{grid.name}'",
                                f"none for a_nc {p.anc_ms2:g} m/s2, wind angle {p.wind_angle_deg:g} deg, "
                                f"{p.speed_kmh:g} km/h")
    return TargetSet(t.name, values, t.provenance.record())

