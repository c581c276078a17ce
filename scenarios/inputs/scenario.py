"""The vehicle, coefficient and wind-model files (keys named as the objects' fields), read into a Scenario."""

from __future__ import annotations

import dataclasses
import typing
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

from crosswind.symbolic import parameters as prm
from crosswind.symbolic.contact_geometry import WheelsetOnTrack
from crosswind.symbolic.contact_tables import WheelRail
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.scenario import Scenario
from crosswind.symbolic.wind import DEFAULT_MODEL, WIND_MODELS, WindModel
from pydantic import AfterValidator, BeforeValidator, create_model

from ..errors import ScenarioError
from .profiles import PROFILES, load_profile
from .schema import (
    DataFile,
    Strict,
    choice,
    fail,
    file_or,
    listof,
    model_of,
    num,
    read,
    renamed,
    text,
    validate,
    whole,
)
from .yamlio import read_yaml

DATA = Path(str(resources.files("crosswind.scenarios") / "data"))
DEFAULT_VEHICLE = DATA / "vehicles" / "hs-baseline.yaml"
DEFAULT_WIND = DATA / "wind" / "en14067-6-reconstructed.yaml"

# the objects refuse fields that do not fit together; these models describe the files
Coefficients = Annotated[create_model(
    "Coefficients", __base__=DataFile, reference_area_m2=(num("aero.reference_area_m2"), 10.0),
    reference_length_m=(num("aero.reference_length_m"), 3.0),
    beta_deg=(listof(num("aero.beta_deg"), "a non-empty list of numbers"), ...),
    **{c: (listof(num("aero.coefficient"), "a list of values on beta_deg"), ...) for c in COEFFICIENTS}),
    AfterValidator(lambda c: prm.AeroCoefficients(
        c.name, tuple(c.beta_deg), {k: tuple(getattr(c, k)) for k in COEFFICIENTS}, c.reference_area_m2,
        c.reference_length_m, c.provenance.record()))]
_aero = file_or(Coefficients, "a coefficient file path or an inline table",
                "the path of a coefficient file (relative to this file)")


def _profile_file(kind: str):
    """A wheel or rail profile named by a vehicle: a file (relative to the vehicle file) or the name of an
    embedded profile (``s1002``, ``uic60``: a copy of a vehicle file then works anywhere); read, with the path
    it came from."""
    def load(value: str, info):
        path = (Path(info.context["reading"]).parent / value).resolve()
        if not path.is_file():
            embedded = PROFILES / f"{value}.yaml"
            if Path(value).name != value or not embedded.is_file():
                names = ", ".join(sorted(p.stem for p in PROFILES.glob("*.yaml")))
                fail(f"an existing {kind} profile file (relative to this file) or an embedded profile ({names})",
                     f"{value} (looked for {path})")
            path = embedded
        try:
            profile = load_profile(path)
        except ScenarioError as exc:
            fail("", "", "", exc)
        if profile.kind != kind:
            fail(f"a {kind} profile", f"the {profile.kind} profile {path.name}")
        return profile, str(path)

    return Annotated[text(f"a {kind} profile file (relative to this file) or an embedded profile's name"),
                     AfterValidator(load)]


#: the contact group of a vehicle file: the linearised contact's fields, and optionally a profile pair
ContactFile = create_model("Contact", __base__=typing.get_args(model_of(prm.Contact))[0],
                           wheel=(_profile_file("wheel") | None, None), rail=(_profile_file("rail") | None, None))


def _vehicle(v) -> prm.Vehicle:
    contact = dict(v.contact)
    wheel, rail = contact.pop("wheel"), contact.pop("rail")
    if (wheel is None) != (rail is None):
        fail("a wheel and a rail profile, or neither (the linearised contact)",
             "only a wheel" if rail is None else "only a rail", "contact")
    pair = None if wheel is None else WheelRail(
        wheel[0], rail[0], WheelsetOnTrack(nominal_radius_mm=v.wheelset.rolling_radius_m * 1e3), wheel[1], rail[1])
    return prm.Vehicle(**{**dict(v), "contact": prm.Contact(**contact), "provenance": v.provenance.record(),
                          "aero_scale": {c: v.aero_scale.get(c, 1.0) for c in COEFFICIENTS}, "wheel_rail": pair})


Vehicle = Annotated[create_model(
    "Vehicle", __base__=DataFile, aerodynamics=(_aero, ...),
    aero_scale=(dict[choice(*COEFFICIENTS), num("aero_scale.factor")], {}),
    calibration_factors=(dict[str, Any], {}),
    **{g: (ContactFile if g == "contact" else model_of(cls), ...) for g, cls in prm.VEHICLE_GROUPS}),
    AfterValidator(_vehicle)]


def load_coefficients(path) -> prm.AeroCoefficients:
    return read(Coefficients, Path(path))


def load_vehicle(path=DEFAULT_VEHICLE) -> prm.Vehicle:
    """A complete vehicle: its file names (or contains) its coefficient table.  ``calibration_factors`` (written
    by ``calibrate``) are a record of factors already folded into the table; they are kept, never applied again."""
    return read(Vehicle, Path(path))


Filter = create_model("Filter", __base__=Strict, cutoff_hz=(num("env.filter_hz") | None, 2.0),
                      order=(whole(1, 8), 2))
#: 'none' (or null): no filter, the cutoff None
_filter = Annotated[Filter | None, BeforeValidator(lambda v: {"cutoff_hz": None} if v in ("none", None) else v)]
_ENV = ("air_density_kg_m3", "default_cant_m", "unloading_limit")


@cache
def wind_file_model(cls: type[WindModel]):
    """The wind file of one wind model: its constants (optional, the model's defaults) and the settings."""
    return create_model(f"Wind_{cls.__name__}", __base__=DataFile, model=(choice(*WIND_MODELS), DEFAULT_MODEL),
                        wind_points=(whole(1, 101), 1), filter=(_filter, Filter()),
                        **{k: (num(f"env.{k}"), getattr(prm.Environment(), k)) for k in _ENV},
                        **{k: (num(f"wind.{k}") | None, None) for k in cls().constants()})


def load_wind(path=DEFAULT_WIND) -> tuple[WindModel, prm.Environment, int]:
    """(wind model, environment/assessment settings, wind points along the car)."""
    data = renamed(read_yaml(path := Path(path)), {"filter_hz": "filter"}, path)
    if "filter" in data and not isinstance(data["filter"], (dict, str, type(None))):
        data["filter"] = {"cutoff_hz": data["filter"]}  # the earlier top-level filter_hz: a cutoff
    key = data.get("model", DEFAULT_MODEL)
    if not isinstance(key, str) or key not in WIND_MODELS:
        raise ScenarioError(path, "model", f"one of the wind models ({', '.join(WIND_MODELS)})", key)
    w = validate(wind_file_model(cls := WIND_MODELS[key]), data, path)
    given = {k: getattr(w, k) for k in cls().constants() if getattr(w, k) is not None}
    model = cls(name=w.name, provenance=w.provenance.record(), **given)
    env = prm.Environment(filter_hz=w.filter.cutoff_hz, filter_order=w.filter.order,
                          **{k: getattr(w, k) for k in _ENV})
    # the file's names: the filter's cutoff, and of the constants that set the history's length those it wrote
    names = {"filter_hz": "filter.cutoff_hz", model.constants_field(): ", ".join(given)}
    for field, expected, found in model.problems() + env.problems():
        raise ScenarioError(path, names.get(field, field), expected, found)
    return model, env, w.wind_points


def load_scenario(vehicle_file: str | Path | None = None, wind_file: str | Path | None = None,
                  coefficients_file: str | Path | None = None) -> Scenario:
    """Vehicle and wind model from files; ``coefficients_file`` replaces the vehicle's own table."""
    vehicle_file, wind_file = Path(vehicle_file or DEFAULT_VEHICLE), Path(wind_file or DEFAULT_WIND)
    wind, env, points = load_wind(wind_file)
    vehicle = load_vehicle(vehicle_file)
    if coefficients_file is not None:
        vehicle = dataclasses.replace(vehicle, aerodynamics=load_coefficients(coefficients_file))
    return Scenario(vehicle, wind, env, points, str(vehicle_file), str(wind_file))
