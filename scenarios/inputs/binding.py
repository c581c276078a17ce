"""The binding file (issue 26): which variable of a vehicle FMU fills which of crosswind's roles.

An FMU that uses crosswind's own names (``crosswind export fmu``) needs none.  The units are not written
here: they are the FMU's own (its modelDescription.xml), checked against each role when the FMU is loaded.
"""

from __future__ import annotations

from typing import Annotated, Literal

from crosswind.symbolic.fmi import Binding, BogieLoads, LoadInputs, WindInputs
from crosswind.symbolic.fmi.binding import PARAMETER_ROLES, WHEELS_PER_OUTPUT
from crosswind.symbolic.quantities import Quantity
from pydantic import AfterValidator, Discriminator, Field, Tag

from .scenario import Coefficients
from .schema import Strict, choice, file_or, listof, num, read, text

_NAME = text("the name of an FMU variable")
_LENGTH = Quantity("m", "positive", 1.0, 100.0, "a car body of 1-100 m", "length")
_LOAD = Quantity("N", "positive", 1e3, 1e6, "a static wheel load of 1-1000 kN", "load")
_HEIGHT = Quantity("m", "any", -5.0, 10.0, "a reference point within -5 to 10 m of the top of rail", "height")
_coefficients = file_or(Coefficients, "a coefficient file path or an inline table",
                        "the path of a coefficient file (relative to this file)")


class WindFields(Strict):
    kind: Literal["wind"] = Field(description="the FMU computes its own aerodynamics from the wind at the train")
    wind_speed: _NAME
    wind_angle: _NAME


class LoadFields(Strict):
    kind: Literal["loads"] = Field(description="crosswind computes the car-body loads from a coefficient table")
    F_y: _NAME
    F_z: _NAME
    M_x: _NAME
    M_y: _NAME
    M_z: _NAME
    coefficients: _coefficients
    reference_area_m2: num("aero.reference_area_m2") | None = None
    reference_length_m: num("aero.reference_length_m") | None = None
    height_m: num(_HEIGHT) = 0.0


def _kind(value):
    kind = value.get("kind") if isinstance(value, dict) else getattr(value, "kind", None)
    return f"({kind})" if kind in ("wind", "loads") else None


#: told apart by ``kind`` (the tags in parentheses stay out of an error's field path)
_INPUTS = Annotated[Annotated[WindFields, Tag("(wind)")] | Annotated[LoadFields, Tag("(loads)")],
                    Discriminator(_kind, custom_error_type="crosswind", custom_error_message="expected {expected}",
                                  custom_error_context={"expected": "inputs of kind wind or loads"})]


class BogieFields(Strict):
    windward: listof(_NAME, "a list of one to four variable names", 1, 4)
    leeward: listof(_NAME, "a list of one to four variable names", 1, 4)


class OutputFields(Strict):
    per: choice(*WHEELS_PER_OUTPUT) = "wheelset"
    bogies: listof(BogieFields, "two bogies (front, rear)", 2, 2)


class FixedFields(Strict):
    speed_kmh: num("speed_kmh") | None = None
    anc_ms2: num("anc_ms2") | None = None


class BindingFile(Strict):
    name: text("a non-empty name")
    inputs: _INPUTS
    outputs: OutputFields
    parameters: dict[choice(*PARAMETER_ROLES), _NAME] = {}
    fixed: FixedFields = FixedFields()
    car_body_length_m: num(_LENGTH) | None = None
    static_wheel_load_n: num(_LOAD) | None = None
    contact_half_distance_m: num("wheelset.contact_half_distance_m") | None = None


def _inputs(f: WindFields | LoadFields) -> WindInputs | LoadInputs:
    if isinstance(f, WindFields):
        return WindInputs(f.wind_speed, f.wind_angle)
    table = f.coefficients
    return LoadInputs(f.F_y, f.F_z, f.M_x, f.M_y, f.M_z, table,
                      f.reference_area_m2 or table.reference_area_m2,
                      f.reference_length_m or table.reference_length_m, f.height_m)


def _binding(f: BindingFile) -> Binding:
    bogies = tuple(BogieLoads(tuple(b.windward), tuple(b.leeward)) for b in f.outputs.bogies)
    fixed = {k: v for k, v in f.fixed.model_dump().items() if v is not None}
    return Binding(f.name.strip(), _inputs(f.inputs), bogies, f.outputs.per, dict(f.parameters),
                   f.car_body_length_m, f.static_wheel_load_n, fixed, f.contact_half_distance_m)


BINDING_FILE = Annotated[BindingFile, AfterValidator(_binding)]


def load_binding(path) -> Binding:
    """The binding file at ``path``."""
    return read(BINDING_FILE, path)
