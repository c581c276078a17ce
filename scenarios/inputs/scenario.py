"""The vehicle, coefficient and wind-model files, validated into the physics layer's frozen objects: a Scenario.

Field names are the dataclass field names, so the YAML keys, the Python
attributes and the model variables share one name; the models below are made
from those dataclasses and the quantity table their fields carry.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

from crosswind.symbolic import parameters as prm
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.quantities import QUANTITIES
from crosswind.symbolic.simulate import SimulationSettings, Simulator
from crosswind.symbolic.structure import Integration
from crosswind.symbolic.wind import DEFAULT_MODEL, WIND_MODELS, WindModel
from pydantic import AfterValidator, BeforeValidator, create_model

from ..errors import ScenarioError
from .schema import DataFile, Strict, choice, fail, file_or, listof, model_of, num, read, renamed, validate, whole
from .yamlio import read_yaml

DATA = Path(str(resources.files("crosswind.scenarios") / "data"))
DEFAULT_VEHICLE = DATA / "vehicles" / "hs-baseline.yaml"
DEFAULT_WIND = DATA / "wind" / "en14067-6-reconstructed.yaml"
#: a wind history longer than this many samples is refused (it would need gigabytes)
MAX_HISTORY_SAMPLES = 2_000_000
#: the highest gust peak a CWC search may try [m/s]; long gusts are checked against it
GUST_CHECK_MS = 80.0


def _coefficients(c) -> prm.AeroCoefficients:
    beta = tuple(c.beta_deg)
    bad = next((i for i, (b1, b2) in enumerate(zip(beta, beta[1:]), start=1) if b2 <= b1), None)
    if bad is not None:
        fail("strictly increasing yaw angles", beta[bad], f"beta_deg[{bad}]")
    if beta[0] > 0 or beta[-1] < 90:
        fail("a grid covering 0 to 90 degrees", f"{beta[0]:g} to {beta[-1]:g}", "beta_deg")
    for name in COEFFICIENTS:
        if len(getattr(c, name)) != len(beta):
            fail(f"{len(beta)} values (one per table point)", f"{len(getattr(c, name))} values", name)
    return prm.AeroCoefficients(c.name, beta, {k: tuple(getattr(c, k)) for k in COEFFICIENTS}, c.reference_area_m2,
                                c.reference_length_m, c.provenance.record())


_curve = listof(num("aero.coefficient"), "a list of values on beta_deg")
Coefficients = Annotated[create_model(
    "Coefficients", __base__=DataFile, reference_area_m2=(num("aero.reference_area_m2"), 10.0),
    reference_length_m=(num("aero.reference_length_m"), 3.0),
    beta_deg=(listof(num("aero.beta_deg"), "a non-empty list of numbers"), ...),
    **{c: (_curve, ...) for c in COEFFICIENTS}), AfterValidator(_coefficients)]


def _vehicle(v) -> prm.Vehicle:
    """The vehicle, once its bump stop is a curve that starts at rest and its bogies fit under the car body."""
    xs, fs = v.bump_stop.deflection_m, v.bump_stop.force_n
    if len(fs) != len(xs):
        fail(f"{len(xs)} values (one per deflection)", f"{len(fs)} values", "bump_stop.force_n")
    if len(xs) < 2 or xs[0] != 0 or any(b <= a for a, b in zip(xs, xs[1:])):
        fail("at least two strictly increasing deflections starting at 0", list(xs), "bump_stop.deflection_m")
    if any(b < a for a, b in zip(fs, fs[1:])) or fs[0] != 0:
        fail("non-decreasing forces starting at 0", list(fs), "bump_stop.force_n")
    b, length_m = v.bogie, v.car_body.length_m
    if b.centre_spacing_m < b.wheelbase_m:
        fail(f"a bogie spacing of at least the wheelbase ({b.wheelbase_m:g} m): the wheelsets of the two bogies "
             "would overlap", b.centre_spacing_m, "bogie.centre_spacing_m")
    if b.centre_spacing_m + b.wheelbase_m > 1.5 * length_m:
        fail(f"bogies within the car body ({length_m:g} m long)", b.centre_spacing_m, "bogie.centre_spacing_m")
    return prm.Vehicle(name=v.name, aerodynamics=v.aerodynamics, provenance=v.provenance.record(),
                       aero_scale={c: v.aero_scale.get(c, 1.0) for c in COEFFICIENTS},
                       calibration_factors=dict(v.calibration_factors),
                       **{g: getattr(v, g) for g in prm.VEHICLE_GROUP_NAMES})


_aero = file_or(Coefficients, "a coefficient file path or an inline table",
                "the path of a coefficient file (relative to this file)")
Vehicle = Annotated[create_model(
    "Vehicle", __base__=DataFile, aerodynamics=(_aero, ...),
    aero_scale=(dict[choice(*COEFFICIENTS), num("aero_scale.factor")], {}),
    calibration_factors=(dict[str, Any], {}), **{g: (model_of(cls), ...) for g, cls in prm.VEHICLE_GROUPS}),
    AfterValidator(_vehicle)]


def load_coefficients(path) -> prm.AeroCoefficients:
    return read(Coefficients, Path(path))


def load_vehicle(path=DEFAULT_VEHICLE) -> prm.Vehicle:
    """A complete vehicle: its file names (or contains) its coefficient table.

    ``calibration_factors`` (written by ``calibrate``) are a record of factors
    already folded into the table; they are kept, never applied again.
    """
    return read(Vehicle, Path(path))


class Filter(Strict):
    cutoff_hz: num("env.filter_hz") | None = 2.0
    order: whole(1, 8) = 2


#: 'none' (or null): no filter
_filter = Annotated[Filter | None, BeforeValidator(lambda v: None if v == "none" else v)]
_ENV = ("air_density_kg_m3", "default_cant_m", "unloading_limit")


@cache
def wind_file_model(cls: type[WindModel]):
    """The wind file of one wind model: its constants (optional, the model's defaults) and the settings."""
    constants = {f.name: (num(QUANTITIES[f"wind.{f.name}"]) | None, None) for f in dataclasses.fields(cls)
                 if f.name not in ("name", "provenance")}
    env = {f.name: (num(f"env.{f.name}"), f.default) for f in dataclasses.fields(prm.Environment)
           if f.name in _ENV}
    return create_model(f"Wind_{cls.__name__}", __base__=DataFile, model=(choice(*WIND_MODELS), DEFAULT_MODEL),
                        wind_points=(whole(1, 101), 1), filter=(_filter, Filter()), **env, **constants)


def _wind_class(data: dict, path) -> type[WindModel]:
    key = data.get("model", DEFAULT_MODEL)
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
    cls = _wind_class(data, path)
    w = validate(wind_file_model(cls), data, path)
    constants = {f.name: getattr(w, f.name) for f in dataclasses.fields(cls)
                 if f.name not in ("name", "provenance") and getattr(w, f.name) is not None}
    model = cls(name=w.name, provenance=w.provenance.record(), **constants)
    for field, expected, found in model.problems():
        raise ScenarioError(path, field, expected, found)
    dt_s = Integration().macro_dt_s
    samples = model.history(GUST_CHECK_MS, prm.MIN_SPEED_MS, 30.0).duration_s / dt_s
    if not math.isfinite(samples) or samples > MAX_HISTORY_SAMPLES:
        raise ScenarioError(path, ", ".join(constants), "constants whose gust history stays below "
                            f"{MAX_HISTORY_SAMPLES:.0e} samples (at {GUST_CHECK_MS:g} m/s and "
                            f"{prm.MIN_SPEED_KMH:.0f} km/h)", f"{samples:.3g} samples")
    cutoff, order = (None, 2) if w.filter is None else (w.filter.cutoff_hz, w.filter.order)
    if cutoff is not None and cutoff >= 0.5 / dt_s:
        raise ScenarioError(path, "filter.cutoff_hz", f"a cutoff below the Nyquist frequency of the "
                            f"{1 / dt_s:g} Hz samples ({0.5 / dt_s:g} Hz)", cutoff)
    env = prm.Environment(filter_hz=cutoff, filter_order=order, **{k: getattr(w, k) for k in _ENV})
    return model, env, w.wind_points


@dataclass(frozen=True)
class Scenario:
    """A complete vehicle with its wind model and assessment settings."""

    vehicle: prm.Vehicle
    wind: WindModel
    env: prm.Environment
    wind_points: int = 1
    vehicle_file: str = str(DEFAULT_VEHICLE)
    wind_file: str = str(DEFAULT_WIND)

    def provenance(self) -> dict[str, str]:
        """Name -> provenance status summary of every data set used."""
        return {
            f"vehicle {self.vehicle.name}": self.vehicle.provenance.summary(),
            f"coefficients {self.vehicle.aerodynamics.name}": self.vehicle.aerodynamics.provenance.summary(),
            f"wind model {self.wind.name}": self.wind.provenance.summary(),
        }

    @property
    def settings(self) -> SimulationSettings:
        """The simulation settings of this scenario (the default integration)."""
        return SimulationSettings(wind_points=self.wind_points)

    def simulator(self, backend: str = "compiled") -> Simulator:
        return Simulator(self.vehicle, self.env, self.wind, dataclasses.replace(self.settings, backend=backend))


def load_scenario(vehicle_file: str | Path | None = None, wind_file: str | Path | None = None,
                  coefficients_file: str | Path | None = None) -> Scenario:
    """Vehicle and wind model from files; ``coefficients_file`` replaces the vehicle's own table."""
    vehicle_file = Path(vehicle_file or DEFAULT_VEHICLE)
    wind_file = Path(wind_file or DEFAULT_WIND)
    wind, env, points = load_wind(wind_file)
    vehicle = load_vehicle(vehicle_file)
    if coefficients_file is not None:
        vehicle = dataclasses.replace(vehicle, aerodynamics=load_coefficients(coefficients_file))
    return Scenario(vehicle, wind, env, points, str(vehicle_file), str(wind_file))
