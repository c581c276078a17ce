"""Provenance and run information every report carries (spec README, provenance rule)."""

from __future__ import annotations

import datetime
import platform
import subprocess
from pathlib import Path

from crosswind.symbolic.parameters import VEHICLE_GROUP_NAMES, Provenance, Vehicle, flatten
from crosswind.symbolic.variables import unit_of

from .latex import Table


def git_revision() -> str:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=here, capture_output=True, text=True, timeout=10)
        if out.returncode == 0:
            return out.stdout.strip() + ("+local changes" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown (not a git checkout)"


def versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in ("crosswind", "casadi", "numpy", "scipy", "matplotlib", "GPy", "SALib"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def run_rows(extra: dict[str, str]) -> list[list[str]]:
    """Versions, git revision and date, then ``extra`` (wall time, executor, seeds...)."""
    info = versions() | {"git revision": git_revision(), "date": datetime.datetime.now().isoformat(timespec="seconds")}
    return [[k, str(v)] for k, v in (info | extra).items()]


def provenance_rows(items: list[tuple[str, str, Provenance]]) -> tuple[list[list], list[str]]:
    """Rows (kind, name, status, source) and the warning lines for non-published data."""
    rows, warnings = [], []
    for kind, name, prov in items:
        rows.append([kind, name, prov.summary(), prov.source])
        for status in prov.statuses():
            if status != "published":
                fields = sorted(k for k, v in prov.field_status.items() if v == status)
                what = f"fields {', '.join(fields)}" if fields and status != prov.status else "all values"
                warnings.append(f"{kind} '{name}': {what} {status}.")
    return rows, warnings


def vehicle_data(vehicle: Vehicle, kind: str = "vehicle") -> list[tuple[str, str, Provenance]]:
    """(kind, name, provenance) of a vehicle's own data sets: the vehicle, its coefficients, its profiles."""
    items = [(kind, vehicle.name, vehicle.provenance),
             ("coefficients", vehicle.aerodynamics.name, vehicle.aerodynamics.provenance)]
    pair = vehicle.wheel_rail
    if pair is not None:
        unknown = Provenance("not recorded", "assumed")
        items += [("wheel profile", pair.wheel.name, pair.wheel.provenance or unknown),
                  ("rail profile", pair.rail.name, pair.rail.provenance or unknown)]
    return items


def provenance_table(rows: list[list]) -> Table:
    return Table("Data provenance", ["kind", "name", "status", "source"], rows, "p{1.8cm}p{3.6cm}p{2.8cm}p{7.4cm}")


def vehicle_table(vehicle: Vehicle) -> Table:
    prov = vehicle.provenance
    rows = []
    for group in VEHICLE_GROUP_NAMES:
        for path, value in flatten(getattr(vehicle, group), f"{group}.").items():
            status = prov.field_status.get(path) or prov.field_status.get(path.split(".")[0]) or prov.status
            shown = ", ".join(f"{v:g}" for v in value) if isinstance(value, tuple) else f"{value:g}"
            rows.append([path, shown, unit_of(path), status])
    for c, f in vehicle.aero_scale.items():
        rows.append([f"aero_scale.{c}", f"{f:g}", "1", prov.status])
    return Table(f"Parameters of vehicle '{vehicle.name}'", ["parameter", "value", "unit", "status"], rows, "llll")
