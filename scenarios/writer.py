"""Writing complete vehicle and run files that every command accepts as they are."""

from __future__ import annotations

from pathlib import Path

import yaml
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.parameters import Provenance, Vehicle, flatten


def _nested(flat: dict) -> dict:
    out: dict = {}
    for path, value in flat.items():
        node = out
        *head, last = path.split(".")
        for key in head:
            node = node.setdefault(key, {})
        node[last] = list(value) if isinstance(value, tuple) else float(value)
    return out


def vehicle_document(vehicle: Vehicle, provenance: Provenance, coefficient_provenance: Provenance) -> dict:
    """The vehicle as a YAML document with its coefficient table inline, scale factors applied."""
    aero = vehicle.aerodynamics
    scaled = aero.scaled(vehicle.aero_scale)
    doc = {"name": vehicle.name,
           "provenance": {"source": provenance.source, "status": provenance.status,
                          **({"field_status": dict(provenance.field_status)} if provenance.field_status else {})}}
    doc["aerodynamics"] = {
        "name": aero.name if all(f == 1.0 for f in vehicle.aero_scale.values()) else f"{aero.name}-scaled",
        "provenance": {"source": coefficient_provenance.source, "status": coefficient_provenance.status},
        "reference_area_m2": aero.reference_area_m2, "reference_length_m": aero.reference_length_m,
        "beta_deg": list(aero.beta_deg), **{c: [round(float(v), 10) for v in scaled.curves[c]] for c in COEFFICIENTS}}
    for group in ("car_body", "bogie", "wheelset", "primary", "secondary", "bump_stop", "contact"):
        doc[group] = _nested(flatten(getattr(vehicle, group)))
    return doc


def write_vehicle(path: Path, vehicle: Vehicle, provenance: Provenance, coefficient_provenance: Provenance,
                  header: str = "") -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(vehicle_document(vehicle, provenance, coefficient_provenance), sort_keys=False,
                          width=110)
    path.write_text("".join(f"# {line}\n" for line in header.splitlines()) + text)
    return path


def write_run(path: Path, name: str, vehicle: Path, wind: Path, grid: Path, targets: Path, output_dir: str,
              tolerance_ms: float = 0.05, bracket_top_ms: float = 80.0) -> Path:
    path = Path(path)
    # no coefficients override: the calibrated vehicle carries its own (scaled) table
    doc = {"name": name, "vehicle": str(Path(vehicle).resolve()), "wind": str(Path(wind).resolve()),
           "grid": str(Path(grid).resolve()), "targets": str(Path(targets).resolve()),
           "search": {"tolerance_ms": tolerance_ms, "bracket_top_ms": bracket_top_ms},
           "outputs": {"directory": output_dir, "report": True}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path
