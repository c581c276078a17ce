"""The pieces every file kind's pydantic model is made of, and pydantic's errors as the project's one line.

Numbers are described by the quantity table (``symbolic.quantities``): the
same rule checks a file, builds its JSON Schema and, for the operating point,
checks a command-line flag.  Validators raise their own message (what was
expected, what was found), so an error reads as it always has.
"""

from __future__ import annotations

import dataclasses
import sys
import typing
from typing import Annotated, Any

import pydantic
from crosswind.symbolic.parameters import Provenance as Record
from crosswind.symbolic.quantities import QUANTITIES, QUANTITY, Quantity
from pydantic import BaseModel, BeforeValidator, ConfigDict, Discriminator, PlainValidator, Tag, WithJsonSchema
from pydantic_core import PydanticCustomError

from ..errors import ScenarioError

STRICT = ConfigDict(extra="forbid")
#: how a number written as a mapping key (a speed in km/h) looks once the file is JSON
NUMBER_KEY = r"^[-+]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][-+]?[0-9]+)?$"


class Strict(BaseModel):
    model_config = STRICT


def fail(expected: str, found) -> typing.NoReturn:
    raise PydanticCustomError("crosswind", "expected {expected}", {"expected": expected, "found": found})


def _kind(q: Quantity) -> str:
    return f"a {q.sign + ' ' if q.sign != 'any' else ''}number" + ("" if q.unit == "1" else f" [{q.unit}]")


def number_schema(q: Quantity) -> dict:
    out: dict[str, Any] = {"type": "number", **({"description": f"[{q.unit}]"} if q.unit != "1" else {})}
    if q.sign != "any":
        out["exclusiveMinimum" if q.sign == "positive" else "minimum"] = 0
    if q.low is not None and q.low > (0 if q.sign != "any" else -float("inf")):
        out["minimum"] = q.low
    if q.high is not None:
        out["exclusiveMaximum" if q.high_open else "maximum"] = q.high
    return out


def num(q: Quantity | str, key: bool = False):
    """A finite number obeying ``q`` (a Quantity or a key of the table); ``key``: written as a mapping key."""
    q = QUANTITIES[q] if isinstance(q, str) else q

    def check(value):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            fail(_kind(q), value)
        problem = q.problem(float(value))
        if problem is not None:
            fail(problem, float(value))
        return float(value)

    schema = {"type": "string", "pattern": NUMBER_KEY, "description": f"a number [{q.unit}]"} if key else \
        number_schema(q)
    return Annotated[float, PlainValidator(check), WithJsonSchema(schema)]


def whole(low: int = 0, high: int | None = None):
    expected = f"a whole number >= {low}" + (f" and <= {high}" if high is not None else "")

    def check(value):
        if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
            fail(expected, value)
        return value

    return Annotated[int, PlainValidator(check), WithJsonSchema(
        {"type": "integer", "minimum": low, **({"maximum": high} if high is not None else {})})]


def choice(*values: str, what: str = ""):
    def check(value):
        if not isinstance(value, str) or value not in values:
            fail(what or f"one of {', '.join(values)}", value)
        return value

    return Annotated[str, PlainValidator(check), WithJsonSchema({"enum": list(values)})]


def text(what: str = "a non-empty text"):
    def check(value):
        if not isinstance(value, str) or not value.strip():
            fail(what, value)
        return value

    return Annotated[str, PlainValidator(check), WithJsonSchema({"type": "string", "minLength": 1})]


def listof(item, what: str, min_length: int = 1):
    """A list of ``item`` with at least ``min_length`` entries; anything else is refused as ``what``."""
    def check(value):
        if not isinstance(value, list) or len(value) < min_length:
            fail(what, value)
        return value

    return Annotated[list[item], BeforeValidator(check), pydantic.Field(min_length=min_length)]


def file_or(model, what: str):
    """A file path (relative to the file naming it) or the same content inline."""
    def tag(value):
        return "(file)" if isinstance(value, str) else "(inline)" if isinstance(value, (dict, BaseModel)) else None

    return Annotated[Annotated[str, Tag("(file)")] | Annotated[model, Tag("(inline)")], Discriminator(
        tag, custom_error_type="crosswind", custom_error_message="expected {expected}",
        custom_error_context={"expected": what})]


class Provenance(Strict):
    source: text("a text saying where the numbers come from")
    status: choice("published", "assumed", "illustrative", "reconstructed")
    field_status: dict[str, choice("published", "assumed", "illustrative", "reconstructed")] = {}

    def record(self) -> Record:
        return Record(self.source.strip(), self.status, dict(self.field_status))


def model_of(cls, skip: tuple = ()) -> type[BaseModel]:
    """The strict pydantic model of a physics dataclass: its fields with the quantities their metadata names."""
    hints = typing.get_type_hints(cls)
    fields = {}
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            kind = model_of(kind)
        elif typing.get_origin(kind) is tuple:
            kind = listof(num(f.metadata[QUANTITY]), "a non-empty list of numbers")
        else:
            kind = num(f.metadata[QUANTITY])
        fields[f.name] = (kind, ... if f.default is dataclasses.MISSING else f.default)
    return pydantic.create_model(cls.__name__, __config__=STRICT, **fields)


def build(cls, data: dict):
    """The dataclass ``cls`` from a validated model's dump (nested groups too, lists as tuples)."""
    hints = typing.get_type_hints(cls)
    return cls(**{k: build(hints[k], v) if dataclasses.is_dataclass(hints[k]) else tuple(v) if isinstance(v, list)
                  else v for k, v in data.items()})


def renamed(data, names: dict[str, str], file, where: str = ""):
    """``data`` with each earlier spelling of a field moved to its documented name (one deprecation line each)."""
    if not isinstance(data, dict):
        return data
    for old, new in names.items():
        if old in data:
            if new in data:
                raise ScenarioError(file, where.rstrip("."), f"{new} or its earlier name {old}, not both", "both")
            print(f"crosswind: {file}: '{where}{old}' is deprecated, write '{where}{new}'", file=sys.stderr)
            data = {(new if k == old else k): v for k, v in data.items()}
    return data


def _models(kind):
    if isinstance(kind, type) and issubclass(kind, BaseModel):
        yield kind
    for arg in typing.get_args(kind):
        yield from _models(arg)


def _fields(model) -> dict:
    return {info.alias or name: info for name, info in model.model_fields.items()}


def _model_at(model, loc):
    for key in loc:
        if isinstance(key, str) and model is not None and key in _fields(model):
            model = next(_models(_fields(model)[key].annotation), None)
    return model


def validate(model: type[BaseModel], data, file, prefix: str = "") -> BaseModel:
    """``data`` as ``model``, or a ScenarioError naming the first problem: file, field path, expected, found."""
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as exc:
        err = exc.errors(include_url=False)[0]
    loc = [k for k in err["loc"] if not (isinstance(k, str) and k.startswith(("(", "[key]")))]
    path = prefix + _path(data, loc)
    kind, ctx, found = err["type"], err.get("ctx") or {}, err.get("input")
    if kind == "crosswind":
        expected, found = ctx["expected"], ctx.get("found", found)
    elif kind == "extra_forbidden":
        expected = f"one of the known fields ({', '.join(sorted(_fields(_model_at(model, loc[:-1]))))})"
        found = f"unknown key {loc[-1]!r}"
    elif kind == "missing":
        block = next(_models(_fields(_model_at(model, loc[:-1]))[loc[-1]].annotation), None) if loc else None
        expected, found = (f"a '{loc[-1]}' block" if block else "this field") + " (required)", "nothing"
    else:
        expected = {"model_type": "a mapping of fields", "dict_type": "a mapping of fields", "list_type": "a list",
                    "bool_type": "true or false", "string_type": "a text"}.get(kind, err["msg"])
    raise ScenarioError(file, path, expected, found) from None


def _path(data, loc) -> str:
    """``sections[3].exposure``: list entries by index, mapping entries (a speed of a table too) by key."""
    out = ""
    for key in loc:
        out += f"[{key}]" if isinstance(data, list) else f".{key}"
        try:
            data = data[key]
        except (LookupError, TypeError):
            data = None
    return out.lstrip(".")
