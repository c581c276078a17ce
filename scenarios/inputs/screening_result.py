"""The screening result a later stage reads back (``retained.yaml`` written by ``crosswind screen``)."""

from __future__ import annotations

from pathlib import Path

from crosswind.reports.calibration_report import ScreeningSummary

from ..errors import ScenarioError
from .calibration import CalibrationSpec
from .fields import check_keys, number, whole_number
from .yamlio import read_yaml


def read_screening(path: Path, spec: CalibrationSpec) -> ScreeningSummary:
    """The screening a later stage uses, from its retained-set file (validated: it is an input file too)."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(path, "", "the screening result (run 'crosswind screen' first)", "no such file")
    data = read_yaml(path)
    check_keys(data, ("calibration", "retained", "fixed", "ranking", "trajectories", "levels", "seed", "model",
                      "simulations", "no_equilibrium", "point", "rows", "figure", "date"), path, "")
    known = [v.name for v in spec.space.variables]
    names = data.get("retained")
    if not isinstance(names, list) or not names or any(n not in known for n in names) or len(set(names)) != len(names):
        raise ScenarioError(path, "retained", f"a list of distinct design variables ({', '.join(known)})", names)
    rows = data.get("rows")
    if not isinstance(rows, list) or not rows or any(not isinstance(r, dict) or not isinstance(r.get("name"), str)
                                                     or r.get("name") not in known for r in rows):
        raise ScenarioError(path, "rows", "the ranked screening rows written by 'crosswind screen'", rows)
    missing = [n for n in names if n not in {r["name"] for r in rows}]
    if missing:
        raise ScenarioError(path, "rows", "a row for every retained variable", f"none for {', '.join(missing)}")
    for i, r in enumerate(rows):
        for k in ("mu_star", "mu", "sigma"):
            r[k] = number(r.get(k), path, f"rows[{i}].{k}")
        if "rank" in r:
            r["rank"] = whole_number(r["rank"], path, f"rows[{i}].rank", 1)
    figure = data.get("figure")
    if figure is not None and (not isinstance(figure, str) or Path(figure).name != figure):
        raise ScenarioError(path, "figure", "the file name of the figure beside this file", figure)
    return ScreeningSummary(
        rows, names, whole_number(data.get("trajectories", 0), path, "trajectories"),
        whole_number(data.get("levels", 4), path, "levels"), whole_number(data.get("seed", 0), path, "seed"),
        whole_number(data.get("simulations", 0), path, "simulations"),
        whole_number(data.get("no_equilibrium", 0), path, "no_equilibrium"), str(data.get("point", "")), str(path),
        path.parent / figure if isinstance(figure, str) else None)
