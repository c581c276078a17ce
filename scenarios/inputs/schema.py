"""The pieces every file kind's pydantic model is made of, and pydantic's errors as the project's one line.

Numbers are described by the quantity table (``symbolic.quantities``): the
same rule checks a file, builds its JSON Schema and, for the operating point,
checks a command-line flag.  Validators raise their own message (what was
expected, what was found), so an error reads as it always has.  A file kind is
a model whose validation returns the physics or method layer's object: its
cross-field checks fail at a field path below the model (``at``), and a file
path it names is resolved against the file being read (the context's ``reading``).
"""

import dataclasses
import sys
import typing
from functools import cache
from pathlib import Path
from typing import Annotated, Any

import pydantic
from crosswind.symbolic.parameters import PROVENANCE_STATUSES
from crosswind.symbolic.parameters import Provenance as Record
from crosswind.symbolic.quantities import QUANTITIES, QUANTITY, Invalid, Quantity
from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, PlainValidator, Tag, WithJsonSchema
from pydantic_core import PydanticCustomError

from ..errors import ScenarioError
from .yamlio import read_yaml

STRICT = ConfigDict(extra="forbid")
#: how a number written as a mapping key (a speed in km/h) looks once the file is JSON
NUMBER_KEY = r"^[-+]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][-+]?[0-9]+)?$"


class Strict(BaseModel):
    model_config = STRICT


def fail(expected: str, found, at: str | None = None, error: ScenarioError | None = None) -> typing.NoReturn:
    """Refuse a value.  A check of a file as a whole (fields together, a file it names) gives ``at``, the field
    path below the one validated, and is reported only when no single value is wrong: a file's values are
    checked before the file as a whole.  ``error``: the problem of a file it names."""
    raise PydanticCustomError("crosswind", "expected {expected}",
                              {"expected": expected, "found": found, "at": at, "error": error})


def shown(value):
    """What was found, as the error says it: a text where a number is meant is said to be text."""
    return f'the text "{value}"' if isinstance(value, str) else value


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
            fail(_kind(q), shown(value))
        problem = q.problem(float(value))
        if problem is not None:
            fail(problem, float(value))
        return float(value)

    schema = {"type": "string", "pattern": NUMBER_KEY, "description": f"a number [{q.unit}]"} if key else \
        number_schema(q)
    return Annotated[float, PlainValidator(check), WithJsonSchema(schema)]


def _rule(kind: type, expected: str, ok, schema: dict, convert=None):
    """``kind`` values for which ``ok`` holds, taken as written (or ``convert``-ed); anything else is refused as
    ``expected``."""
    def check(value):
        if not ok(value):
            fail(expected, shown(value) if kind is not str else value)
        return value if convert is None else convert(value)

    return Annotated[kind, PlainValidator(check), WithJsonSchema(schema)]


def _is_whole(v) -> bool:
    # 4.0 is a whole number, as a JSON Schema's "integer" says
    return type(v) is int or (type(v) is float and v.is_integer())


def whole(low: int = 0, high: int | None = None):
    top = {} if high is None else {"maximum": high}
    return _rule(int, f"a whole number >= {low}" + (f" and <= {high}" if top else ""),
                 lambda v: _is_whole(v) and low <= v and (not top or v <= high),
                 {"type": "integer", "minimum": low, **top}, int)


def choice(*values: str, what: str = ""):
    return _rule(str, what or f"one of {', '.join(values)}", lambda v: isinstance(v, str) and v in values,
                 {"enum": list(values)})


def text(what: str = "a non-empty text"):
    """A text with more than blanks in it."""
    return _rule(str, what, lambda v: isinstance(v, str) and bool(v.strip()),
                 {"type": "string", "minLength": 1, "pattern": r"\S"})


def listof(item, what: str, min_length: int = 1, max_length: int | None = None, unique: bool = False):
    """A list of ``item`` with ``min_length`` to ``max_length`` entries (``unique``: no entry twice); anything else
    is refused as ``what``."""
    def check(value):
        if not isinstance(value, list) or len(value) < min_length or len(value) > (max_length or len(value)) or (
                unique and any(v == w for i, v in enumerate(value) for w in value[:i])):
            fail(what, value)
        return value

    extra = {"json_schema_extra": {"uniqueItems": True}} if unique else {}
    return Annotated[list[item], pydantic.BeforeValidator(check),
                     pydantic.Field(min_length=min_length, max_length=max_length, **extra)]


def nonempty(mapping, what: str):
    """A mapping (``dict[...]``) of at least one entry; an empty one is refused as ``what``."""
    def check(value):
        if isinstance(value, dict) and not value:
            fail(what, value)
        return value

    return Annotated[mapping, pydantic.BeforeValidator(check), pydantic.Field(json_schema_extra={"minProperties": 1})]


def _resolve(value: str, info, missing: str, looked: bool) -> Path:
    path = (Path(info.context["reading"]).parent / value).resolve()
    if not path.is_file():
        fail(missing, f"{value} (looked for {path})" if looked else value, "")
    return path


def file_path(what: str, missing: str = "an existing file"):
    """The path of an existing file, written relative to the file naming it."""
    return Annotated[text(what), AfterValidator(lambda value, info: _resolve(value, info, missing, True))]


def file_or(kind, what: str, missing: str):
    """A file of ``kind`` (its path, relative to the file naming it) or the same content inline."""
    def tag(value):
        return "(file)" if isinstance(value, str) else "(inline)" if isinstance(value, (dict, BaseModel)) else None

    def load(value, info):
        path = _resolve(value, info, missing, False)
        try:
            return validate(kind, read_yaml(path), path, **info.context)
        except ScenarioError as exc:
            fail("", "", "", exc)

    return Annotated[Annotated[text(missing), AfterValidator(load), Tag("(file)")] | Annotated[kind, Tag("(inline)")],
                     Discriminator(tag, custom_error_type="crosswind", custom_error_message="expected {expected}",
                                   custom_error_context={"expected": what})]


class Provenance(Strict):
    source: text("a text saying where the numbers come from")
    status: choice(*PROVENANCE_STATUSES)
    field_status: dict[str, choice(*PROVENANCE_STATUSES)] = {}

    def record(self) -> Record:
        return Record(self.source.strip(), self.status, dict(self.field_status))


class DataFile(Strict):
    """A data set: its name and where its numbers come from."""

    name: text("a non-empty name")
    provenance: Provenance


def model_of(cls):
    """The strict pydantic model of a physics dataclass (its fields with the quantities their metadata names),
    validated into ``cls`` itself."""
    hints, fields = typing.get_type_hints(cls), {}
    for f in dataclasses.fields(cls):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            kind = model_of(kind)
        elif typing.get_origin(kind) is tuple:
            values = listof(num(f.metadata[QUANTITY]), "a non-empty list of numbers")
            kind = Annotated[values, AfterValidator(tuple)]
        else:
            kind = num(f.metadata[QUANTITY])
        fields[f.name] = (kind, ... if f.default is dataclasses.MISSING else f.default)
    model = pydantic.create_model(cls.__name__, __config__=STRICT, **fields)
    return Annotated[model, AfterValidator(lambda m: cls(**dict(m)))]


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


def _model_at(model, loc, want: str | None = None):
    """The model holding the field at ``loc``; of a union's models, the one that has ``want`` (or the path on)."""
    models = [model]
    for key in [*loc, want]:
        owner = next((m for m in models if m is not None and isinstance(key, str) and key in _fields(m)), None)
        if owner is None:
            continue
        if key is want:
            return owner
        models = list(_models(_fields(owner)[key].annotation)) or [None]
    return models[0]


@cache
def _adapter(kind) -> pydantic.TypeAdapter:
    return pydantic.TypeAdapter(kind)


def validate(kind, data, file, **context):
    """``data`` as ``kind`` (a model, or a model validated into an object), or a ScenarioError naming the first
    problem: file, field path, expected, found.  ``context`` reaches the validators, with the file's path."""
    try:
        return _adapter(kind).validate_python(data, context={**context, "reading": Path(file)})
    except pydantic.ValidationError as exc:
        errors = exc.errors(include_url=False)
    err = min(errors, key=_whole_file)  # single values first
    model = next(_models(kind))
    loc = [k for k in err["loc"] if not (isinstance(k, str) and k.startswith(("(", "[key]")))]
    problem, ctx, found = err["type"], err.get("ctx") or {}, err.get("input")
    if isinstance(ctx.get("error"), Invalid):  # an object refusing its fields together
        problem, ctx = "crosswind", {"expected": ctx["error"].expected, "found": ctx["error"].found,
                                     "at": ctx["error"].field}
    path = ".".join(p for p in (_path(data, loc), ctx.get("at")) if p)
    if isinstance(ctx.get("error"), ScenarioError):
        raise ctx["error"] from None
    if problem == "crosswind":
        expected, found = ctx["expected"], ctx.get("found", found)
    elif problem == "extra_forbidden":
        expected = f"one of the known fields ({', '.join(sorted(_fields(_model_at(model, loc[:-1]))))})"
        found = f"unknown key {loc[-1]!r}"
    elif problem == "missing":
        block = next(_models(_fields(_model_at(model, loc[:-1], loc[-1]))[loc[-1]].annotation), None) if loc else None
        expected, found = (f"a '{loc[-1]}' block" if block else "this field") + " (required)", "nothing"
    else:
        expected = {"model_type": "a mapping of fields", "dict_type": "a mapping of fields", "list_type": "a list",
                    "bool_type": "true or false", "string_type": "a text"}.get(problem, err["msg"])
    raise ScenarioError(file, path, expected, found) from None


def _whole_file(err) -> bool:
    ctx = err.get("ctx") or {}
    return ctx.get("at") is not None or isinstance(ctx.get("error"), Invalid)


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


def read(kind, path, **context):
    """The file at ``path`` read as ``kind``."""
    return validate(kind, read_yaml(path), path, **context)
