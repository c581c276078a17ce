"""Typed loading and validation of the vehicle, coefficient and wind-model files.

Each loader returns the physics layer's frozen objects; every problem raises
a ScenarioError naming the file, the field path, what was expected and what
was found.  Field names are the dataclass field names, so the YAML keys, the
Python attributes and the model variables share one name.
"""

from __future__ import annotations

import dataclasses
import math
from importlib import resources
from pathlib import Path

from crosswind.symbolic import parameters as prm
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.structure import Integration
from crosswind.symbolic.wind import DEFAULT_MODEL, WIND_MODELS, WindModel

from ..errors import ScenarioError
from .fields import build, check_keys, in_range, mapping, name, number, number_list, provenance, whole_number
from .plausibility import check_vehicle
from .yamlio import read_yaml

DATA = Path(str(resources.files("crosswind.scenarios") / "data"))
DEFAULT_VEHICLE = DATA / "vehicles" / "hs-baseline.yaml"
DEFAULT_WIND = DATA / "wind" / "en14067-6-reconstructed.yaml"

#: a wind history longer than this many samples is refused (it would need gigabytes)
MAX_HISTORY_SAMPLES = 2_000_000
#: the highest gust peak a CWC search may try [m/s]; long gusts are checked against it
GUST_CHECK_MS = 80.0
#: largest cant accepted [m] (track geometry needs cant < 2·b0; real track stays below 0.2 m)
MAX_CANT_M = 0.25

__all__ = ["DATA", "DEFAULT_VEHICLE", "DEFAULT_WIND", "coefficients_from_mapping", "load_coefficients",
           "load_vehicle", "load_wind", "read_yaml"]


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
    if beta[-1] > 180:
        raise ScenarioError(file, "beta_deg", "yaw angles within 0-180 degrees", f"up to {beta[-1]:g}")
    curves = {}
    for c in COEFFICIENTS:
        if c not in data:
            raise ScenarioError(file, c, f"a list of {len(beta)} values on beta_deg", "nothing")
        curves[c] = number_list(data[c], file, c, len(beta))
        big = next((v for v in curves[c] if abs(v) > 100), None)
        if big is not None:
            raise ScenarioError(file, c, "coefficients within ±100 (quasi-steady values are of order 1-10)", big)
    area = number(data.get("reference_area_m2", 10.0), file, "reference_area_m2", "m2", "positive")
    length = number(data.get("reference_length_m", 3.0), file, "reference_length_m", "m", "positive")
    return prm.AeroCoefficients(
        name=name(data, file), beta_deg=beta, curves=curves,
        reference_area_m2=in_range(area, 0.5, 100.0, file, "reference_area_m2", "m2"),
        reference_length_m=in_range(length, 0.1, 50.0, file, "reference_length_m", "m"),
        provenance=provenance(data, file))


def load_coefficients(path) -> prm.AeroCoefficients:
    path = Path(path)
    return coefficients_from_mapping(read_yaml(path), path)


# ------------------------------------------------------------------ vehicle
def _bump_stop_checks(bump: prm.BumpStop, path) -> None:
    xs = bump.deflection_m
    if len(bump.force_n) != len(xs):
        raise ScenarioError(path, "bump_stop.force_n", f"{len(xs)} values (one per deflection)",
                            f"{len(bump.force_n)} values")
    if len(xs) < 2 or xs[0] != 0 or any(b <= a for a, b in zip(xs, xs[1:])):
        raise ScenarioError(path, "bump_stop.deflection_m", "at least two strictly increasing deflections "
                            "starting at 0", list(xs))
    if any(b < a for a, b in zip(bump.force_n, bump.force_n[1:])) or bump.force_n[0] != 0:
        raise ScenarioError(path, "bump_stop.force_n", "non-decreasing forces starting at 0", list(bump.force_n))


def _aerodynamics(data: dict, path: Path) -> prm.AeroCoefficients:
    aero = data.get("aerodynamics")
    if isinstance(aero, str):
        aero_path = (path.parent / aero).resolve()
        if not aero_path.is_file():
            raise ScenarioError(path, "aerodynamics", "the path of a coefficient file (relative to this file)", aero)
        return load_coefficients(aero_path)
    if isinstance(aero, dict):
        return coefficients_from_mapping(aero, f"{path} (aerodynamics)")
    raise ScenarioError(path, "aerodynamics", "a coefficient file path or an inline table", aero)


def load_vehicle(path=DEFAULT_VEHICLE) -> prm.Vehicle:
    """A complete vehicle: its file names (or contains) its coefficient table.

    ``calibration_factors`` (written by ``calibrate``) are a record of factors
    already folded into the table; they are kept, never applied again.
    """
    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "aerodynamics", "aero_scale", "calibration_factors",
                      *prm.VEHICLE_GROUP_NAMES), path, "")
    groups = {}
    for group, cls in prm.VEHICLE_GROUPS:
        if group not in data:
            raise ScenarioError(path, group, f"a '{group}' block", "nothing")
        groups[group] = build(cls, data[group], path, group + ".")
    _bump_stop_checks(groups["bump_stop"], path)
    scale_data = mapping(data.get("aero_scale"), path, "aero_scale", "a mapping coefficient -> factor")
    check_keys(scale_data, COEFFICIENTS, path, "aero_scale.")
    scale = {c: number(scale_data.get(c, 1.0), path, f"aero_scale.{c}", "", "positive") for c in COEFFICIENTS}
    record = mapping(data.get("calibration_factors"), path, "calibration_factors", "a mapping (a record of factors)")
    vehicle = prm.Vehicle(name=name(data, path), aerodynamics=_aerodynamics(data, path), aero_scale=scale,
                          provenance=provenance(data, path), calibration_factors=dict(record), **groups)
    check_vehicle(vehicle, path)
    return vehicle


# ------------------------------------------------------------------ wind model and assessment settings
def wind_model_class(data: dict, path) -> type[WindModel]:
    key = data.get("model", DEFAULT_MODEL)
    cls = WIND_MODELS.get(key) if isinstance(key, str) else None
    if cls is None:
        raise ScenarioError(path, "model", f"one of the wind models ({', '.join(WIND_MODELS)})", key)
    return cls


def wind_model_from_mapping(data: dict, path) -> WindModel:
    """The wind model class the ``model:`` key names, its constants validated from the mapping."""
    cls = wind_model_class(data, path)
    constants = [f for f in dataclasses.fields(cls) if f.name not in ("name", "provenance")]
    values = {}
    for f in constants:
        if f.name in data:
            rule = "non-negative" if f.name in getattr(cls, "NON_NEGATIVE", ()) else "positive"
            values[f.name] = number(data[f.name], path, f.name, "", rule)
    model = cls(name=name(data, path), provenance=provenance(data, path), **values)
    for field, expected, found in model.problems():
        raise ScenarioError(path, field, expected, found)
    samples = model.history(GUST_CHECK_MS, prm.MIN_SPEED_MS, 30.0).duration_s / Integration().macro_dt_s
    if not math.isfinite(samples) or samples > MAX_HISTORY_SAMPLES:
        raise ScenarioError(path, ", ".join(f.name for f in constants), "constants whose gust history stays "
                            f"below {MAX_HISTORY_SAMPLES:.0e} samples (at {GUST_CHECK_MS:g} m/s and "
                            f"{prm.MIN_SPEED_KMH:.0f} km/h)", f"{samples:.3g} samples")
    return model


def _filter(data: dict, path) -> tuple[float | None, int]:
    filt = data.get("filter", {"cutoff_hz": 2.0, "order": 2})
    if filt in (None, "none"):
        return None, 2
    if not isinstance(filt, dict):
        raise ScenarioError(path, "filter", "a mapping with cutoff_hz and order, or 'none'", filt)
    check_keys(filt, ("cutoff_hz", "order"), path, "filter.")
    cutoff = filt.get("cutoff_hz", 2.0)
    cutoff = None if cutoff is None else number(cutoff, path, "filter.cutoff_hz", "Hz", "positive")
    nyquist = 0.5 / Integration().macro_dt_s
    if cutoff is not None and cutoff >= nyquist:
        raise ScenarioError(path, "filter.cutoff_hz", f"a cutoff below the Nyquist frequency of the "
                            f"{1 / Integration().macro_dt_s:g} Hz samples ({nyquist:g} Hz)", cutoff)
    order = whole_number(filt.get("order", 2), path, "filter.order", 1, 8)
    return cutoff, order


def load_wind(path=DEFAULT_WIND) -> tuple[WindModel, prm.Environment, int]:
    """(wind model, environment/assessment settings, wind points along the car)."""
    path = Path(path)
    data = read_yaml(path)
    model_fields = [f.name for f in dataclasses.fields(wind_model_class(data, path))]
    allowed = ("name", "provenance", "model", "wind_points", "air_density_kg_m3", "default_cant_m",
               "unloading_limit", "filter", *model_fields)
    check_keys(data, allowed, path, "")
    wind = wind_model_from_mapping(data, path)
    points = whole_number(data.get("wind_points", 1), path, "wind_points", 1, 101)
    cutoff, order = _filter(data, path)
    limit = number(data.get("unloading_limit", 0.9), path, "unloading_limit", "", "positive")
    if not 0 < limit <= 1:
        raise ScenarioError(path, "unloading_limit", "a fraction in (0, 1]", limit)
    cant = number(data.get("default_cant_m", 0.15), path, "default_cant_m", "m", "non-negative")
    if cant > MAX_CANT_M:
        raise ScenarioError(path, "default_cant_m", f"a cant within 0-{MAX_CANT_M:g} m", cant)
    density = number(data.get("air_density_kg_m3", 1.225), path, "air_density_kg_m3", "kg/m3", "positive")
    if not 0.5 <= density <= 2.0:
        raise ScenarioError(path, "air_density_kg_m3", "an air density within 0.5-2 kg/m3", density)
    env = prm.Environment(air_density_kg_m3=density, default_cant_m=cant, unloading_limit=limit, filter_hz=cutoff,
                          filter_order=order)
    return wind, env, points
