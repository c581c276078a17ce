"""The vehicle, coefficient and wind-model files, validated into the physics layer's frozen objects.

Field names are the dataclass field names, so the YAML keys, the Python
attributes and the model variables share one name; the models below are made
from those dataclasses and the quantity table their fields carry.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

from crosswind.symbolic import parameters as prm
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.quantities import QUANTITIES
from crosswind.symbolic.structure import Integration
from crosswind.symbolic.wind import DEFAULT_MODEL, WIND_MODELS, WindModel
from pydantic import BeforeValidator, create_model

from ..errors import ScenarioError
from .schema import (
    STRICT,
    Provenance,
    Strict,
    build,
    choice,
    file_or,
    listof,
    model_of,
    num,
    renamed,
    text,
    validate,
    whole,
)
from .yamlio import read_yaml

DATA = Path(str(resources.files("crosswind.scenarios") / "data"))
DEFAULT_VEHICLE = DATA / "vehicles" / "hs-baseline.yaml"
DEFAULT_WIND = DATA / "wind" / "en14067-6-reconstructed.yaml"
#: a wind history longer than this many samples is refused (it would need gigabytes)
MAX_HISTORY_SAMPLES = 2_000_000
#: the highest gust peak a CWC search may try [m/s]; long gusts are checked against it
GUST_CHECK_MS = 80.0

_curve = listof(num("aero.coefficient"), "a list of values on beta_deg")
Coefficients = create_model(
    "Coefficients", __config__=STRICT, name=(text("a non-empty name"), ...), provenance=(Provenance, ...),
    reference_area_m2=(num("aero.reference_area_m2"), 10.0), reference_length_m=(num("aero.reference_length_m"), 3.0),
    beta_deg=(listof(num("aero.beta_deg"), "a non-empty list of numbers"), ...), **{c: (_curve, ...) for c in COEFFICIENTS})
Vehicle = create_model(
    "Vehicle", __config__=STRICT, name=(text("a non-empty name"), ...), provenance=(Provenance, ...),
    aerodynamics=(file_or(Coefficients, "a coefficient file path or an inline table"), ...),
    aero_scale=(dict[choice(*COEFFICIENTS), num("aero_scale.factor")], {}),
    calibration_factors=(dict[str, Any], {}), **{g: (model_of(cls), ...) for g, cls in prm.VEHICLE_GROUPS})


class Filter(Strict):
    cutoff_hz: num("env.filter_hz") | None = 2.0
    order: whole(1, 8) = 2


#: 'none' (or null): no filter
_filter = Annotated[Filter | None, BeforeValidator(lambda v: None if v == "none" else v)]


@cache
def wind_file_model(cls: type[WindModel]):
    """The wind file of one wind model: its constants (optional, the model's defaults) and the settings."""
    constants = {f.name: (num(QUANTITIES[f"wind.{f.name}"]) | None, None) for f in dataclasses.fields(cls)
                 if f.name not in ("name", "provenance")}
    env = {k: (num(f"env.{k}"), v) for k, v in (("air_density_kg_m3", 1.225), ("default_cant_m", 0.15),
                                                 ("unloading_limit", 0.9))}
    return create_model(f"Wind_{cls.__name__}", __config__=STRICT, name=(text("a non-empty name"), ...),
                        provenance=(Provenance, ...), model=(choice(*WIND_MODELS), DEFAULT_MODEL),
                        wind_points=(whole(1, 101), 1), filter=(_filter, Filter()), **env, **constants)


def coefficients_from_mapping(data: dict, file, prefix: str = "") -> prm.AeroCoefficients:
    c = validate(Coefficients, data, file, prefix)
    beta = tuple(c.beta_deg)
    bad = next((i for i, (b1, b2) in enumerate(zip(beta, beta[1:]), start=1) if b2 <= b1), None)
    if bad is not None:
        raise ScenarioError(file, f"{prefix}beta_deg[{bad}]", "strictly increasing yaw angles", beta[bad])
    if beta[0] > 0 or beta[-1] < 90:
        raise ScenarioError(file, prefix + "beta_deg", "a grid covering 0 to 90 degrees", f"{beta[0]:g} to {beta[-1]:g}")
    for name in COEFFICIENTS:
        if len(getattr(c, name)) != len(beta):
            raise ScenarioError(file, prefix + name, f"{len(beta)} values (one per table point)",
                                f"{len(getattr(c, name))} values")
    return prm.AeroCoefficients(c.name, beta, {k: tuple(getattr(c, k)) for k in COEFFICIENTS}, c.reference_area_m2,
                                c.reference_length_m, c.provenance.record())


def load_coefficients(path) -> prm.AeroCoefficients:
    path = Path(path)
    return coefficients_from_mapping(read_yaml(path), path)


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


def _bogie_checks(vehicle: prm.Vehicle, file) -> None:
    b = vehicle.bogie
    if b.centre_spacing_m < b.wheelbase_m:
        raise ScenarioError(file, "bogie.centre_spacing_m", f"a bogie spacing of at least the wheelbase "
                            f"({b.wheelbase_m:g} m): the wheelsets of the two bogies would overlap", b.centre_spacing_m)
    if b.centre_spacing_m + b.wheelbase_m > 1.5 * vehicle.car_body.length_m:
        raise ScenarioError(file, "bogie.centre_spacing_m", f"bogies within the car body "
                            f"({vehicle.car_body.length_m:g} m long)", b.centre_spacing_m)


def load_vehicle(path=DEFAULT_VEHICLE) -> prm.Vehicle:
    """A complete vehicle: its file names (or contains) its coefficient table.

    ``calibration_factors`` (written by ``calibrate``) are a record of factors
    already folded into the table; they are kept, never applied again.
    """
    path = Path(path)
    data = read_yaml(path)
    v = validate(Vehicle, data, path)
    groups = {g: build(cls, getattr(v, g).model_dump()) for g, cls in prm.VEHICLE_GROUPS}
    _bump_stop_checks(groups["bump_stop"], path)
    if isinstance(v.aerodynamics, str):
        aero_path = (path.parent / v.aerodynamics).resolve()
        if not aero_path.is_file():
            raise ScenarioError(path, "aerodynamics", "the path of a coefficient file (relative to this file)",
                                v.aerodynamics)
        aero = load_coefficients(aero_path)
    else:
        aero = coefficients_from_mapping(data["aerodynamics"], path, "aerodynamics.")
    vehicle = prm.Vehicle(name=v.name, aerodynamics=aero, aero_scale={c: v.aero_scale.get(c, 1.0) for c in COEFFICIENTS},
                          provenance=v.provenance.record(), calibration_factors=dict(v.calibration_factors),
                          **groups)
    _bogie_checks(vehicle, path)
    return vehicle


def wind_model_class(data: dict, path) -> type[WindModel]:
    key = data.get("model", DEFAULT_MODEL) if isinstance(data, dict) else DEFAULT_MODEL
    cls = WIND_MODELS.get(key) if isinstance(key, str) else None
    if cls is None:
        raise ScenarioError(path, "model", f"one of the wind models ({', '.join(WIND_MODELS)})", key)
    return cls


def load_wind(path=DEFAULT_WIND) -> tuple[WindModel, prm.Environment, int]:
    """(wind model, environment/assessment settings, wind points along the car)."""
    path = Path(path)
    data = renamed(read_yaml(path), {"filter_hz": "filter"}, path)
    if "filter" in data and not isinstance(data["filter"], (dict, str, type(None))):
        data["filter"] = {"cutoff_hz": data["filter"]}  # the earlier top-level filter_hz: a cutoff
    cls = wind_model_class(data, path)
    w = validate(wind_file_model(cls), data, path)
    constants = {k: getattr(w, k) for k in type(w).model_fields if k in {f.name for f in dataclasses.fields(cls)}
                 and k not in ("name", "provenance") and getattr(w, k) is not None}
    model = cls(name=w.name, provenance=w.provenance.record(), **constants)
    for field, expected, found in model.problems():
        raise ScenarioError(path, field, expected, found)
    samples = model.history(GUST_CHECK_MS, prm.MIN_SPEED_MS, 30.0).duration_s / Integration().macro_dt_s
    if not math.isfinite(samples) or samples > MAX_HISTORY_SAMPLES:
        raise ScenarioError(path, ", ".join(constants), "constants whose gust history stays below "
                            f"{MAX_HISTORY_SAMPLES:.0e} samples (at {GUST_CHECK_MS:g} m/s and "
                            f"{prm.MIN_SPEED_KMH:.0f} km/h)", f"{samples:.3g} samples")
    cutoff, order = (None, 2) if w.filter is None else (w.filter.cutoff_hz, w.filter.order)
    nyquist = 0.5 / Integration().macro_dt_s
    if cutoff is not None and cutoff >= nyquist:
        raise ScenarioError(path, "filter.cutoff_hz", f"a cutoff below the Nyquist frequency of the "
                            f"{1 / Integration().macro_dt_s:g} Hz samples ({nyquist:g} Hz)", cutoff)
    env = prm.Environment(air_density_kg_m3=w.air_density_kg_m3, default_cant_m=w.default_cant_m,
                          unloading_limit=w.unloading_limit, filter_hz=cutoff, filter_order=order)
    return model, env, w.wind_points
