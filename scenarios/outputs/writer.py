"""Writing complete vehicle and run files that every command accepts as they are."""

from __future__ import annotations

from pathlib import Path

import yaml
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.parameters import VEHICLE_GROUP_NAMES, Provenance, Vehicle, flatten

from ..outputs.outdir import atomic_write_text


def _nested(flat: dict) -> dict:
    out: dict = {}
    for path, value in flat.items():
        node = out
        *head, last = path.split(".")
        for key in head:
            node = node.setdefault(key, {})
        node[last] = list(value) if isinstance(value, tuple) else float(value)
    return out


def _provenance(p: Provenance) -> dict:
    return {"source": p.source, "status": p.status, **({"field_status": dict(p.field_status)} if p.field_status else {})}


def calibration_record(vehicle: Vehicle, extra: dict | None = None) -> dict:
    """The factors a calibrated vehicle carries (for the record; already folded into its table)."""
    record = {"aero_scale": {c: float(vehicle.aero_scale.get(c, 1.0)) for c in COEFFICIENTS}}
    if vehicle.aero_knots is not None:
        record["aero_knots"] = {"beta_deg": list(vehicle.aero_knots.beta_deg),
                                **{c: [float(f) for f in v] for c, v in vehicle.aero_knots.factors.items()}}
    return record | (extra or {})


def vehicle_document(vehicle: Vehicle, provenance: Provenance, coefficient_provenance: Provenance,
                     record: dict | None = None) -> dict:
    """The vehicle as a YAML document: its coefficient table inline with every factor applied.

    ``record`` (the applied factors and the calibration's other values) goes
    under ``calibration_factors:``; loading the file never applies it again.
    """
    aero = vehicle.aerodynamics
    final = vehicle.final_coefficients()
    calibrated = vehicle.aero_knots is not None or any(f != 1.0 for f in vehicle.aero_scale.values())
    doc = {"name": vehicle.name, "provenance": _provenance(provenance)}
    doc["aerodynamics"] = {
        "name": f"{aero.name}-calibrated" if calibrated else aero.name,
        "provenance": _provenance(coefficient_provenance),
        "reference_area_m2": final.reference_area_m2, "reference_length_m": final.reference_length_m,
        "beta_deg": [float(b) for b in final.beta_deg],
        **{c: [round(float(v), 10) for v in final.curves[c]] for c in COEFFICIENTS}}
    for group in VEHICLE_GROUP_NAMES:
        doc[group] = _nested(flatten(getattr(vehicle, group)))
    pair = vehicle.wheel_rail
    if pair is not None:  # the profile files as read (absolute paths: the written file may live anywhere)
        doc["contact"] = {"wheel": pair.wheel_source, "rail": pair.rail_source, **doc["contact"]}
    if record:
        doc["calibration_factors"] = record
    return doc


def write_vehicle(path: Path, vehicle: Vehicle, provenance: Provenance, coefficient_provenance: Provenance,
                  header: str = "", record: dict | None = None) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(vehicle_document(vehicle, provenance, coefficient_provenance, record), sort_keys=False,
                          width=110, allow_unicode=True)
    return atomic_write_text(path, "".join(f"# {line}\n" for line in header.splitlines()) + text)


def write_run(path: Path, name: str, vehicle: Path, wind: Path, grid: Path, targets: Path, output_dir: str,
              tolerance_ms: float = 0.05, bracket_top_ms: float = 80.0) -> Path:
    # no coefficients override: the calibrated vehicle carries its own (final) table
    doc = {"name": name, "vehicle": str(Path(vehicle).resolve()), "wind": str(Path(wind).resolve()),
           "grid": str(Path(grid).resolve()), "targets": str(Path(targets).resolve()),
           "search": {"tolerance_ms": tolerance_ms, "bracket_top_ms": bracket_top_ms},
           "outputs": {"directory": output_dir, "report": True}}
    return atomic_write_text(Path(path), yaml.safe_dump(doc, sort_keys=False))


def derived_coefficients(base: Vehicle, what: str) -> Provenance:
    """The provenance of a derived vehicle's coefficient table: the baseline's, with ``what`` applied."""
    return Provenance(f"'{base.aerodynamics.name}' with {what} applied; {base.aerodynamics.provenance.source}",
                      base.aerodynamics.provenance.status)
