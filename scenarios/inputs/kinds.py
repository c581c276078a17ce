"""Every file kind crosswind reads, by name, and its JSON Schema (``crosswind schema KIND``)."""

import json
from importlib import resources

from crosswind.symbolic.wind import DEFAULT_MODEL, WIND_MODELS
from pydantic import TypeAdapter

from .binding import BINDING_FILE
from .calibration import CalibrationFile
from .line_files import Climate, LineFile
from .profiles import ProfileFile
from .retained import Retained
from .runfile import GridFile, RunFile, TargetsFile
from .scenario import Coefficients, Vehicle, wind_file_model

MODELS = {"vehicle": Vehicle, "coefficients": Coefficients, "wind": wind_file_model(WIND_MODELS[DEFAULT_MODEL]),
          "grid": GridFile, "targets": TargetsFile, "run": RunFile, "calibration": CalibrationFile,
          "line": LineFile, "climate": Climate, "retained": Retained,
          "profile": ProfileFile, "binding": BINDING_FILE}
SCHEMA_KINDS: tuple[str, ...] = tuple(MODELS)
#: where the package ships the schemas (one ``<kind>.schema.json`` each, equal to schema_text(kind))
SCHEMAS = resources.files("crosswind.scenarios.inputs") / "schemas"


def schema_text(kind: str) -> str:
    """The JSON Schema of a file kind (one of SCHEMA_KINDS), as the text the package ships."""
    if kind not in MODELS:
        raise KeyError(f"unknown file kind {kind!r} (one of {', '.join(SCHEMA_KINDS)})")
    body = _wind_schema() if kind == "wind" else TypeAdapter(MODELS[kind]).json_schema(mode="validation")
    schema = {"$schema": "https://json-schema.org/draft/2020-12/schema", **_closed(body)}
    schema["title"] = f"crosswind {kind} file"
    return json.dumps(schema, indent=2, ensure_ascii=False) + "\n"


def _wind_schema() -> dict:
    """One schema per registered wind model, told apart by ``model`` (absent: the default model)."""
    defs, parts = {}, []
    for key, cls in WIND_MODELS.items():
        part = wind_file_model(cls).model_json_schema(mode="validation")
        defs |= part.pop("$defs", {})
        part["properties"]["model"] = {"const": key, "description": f"the wind model ({key})"}
        if key != DEFAULT_MODEL:
            part["required"] = sorted({*part.get("required", ()), "model"})
        parts.append(part)
    return {"$defs": defs, "oneOf": parts}


def _closed(node):
    """Mappings keyed by numbers (speed tables) take no other keys, as crosswind refuses them."""
    if isinstance(node, dict):
        if "patternProperties" in node:
            node.setdefault("additionalProperties", False)
        return {k: _closed(v) for k, v in node.items()}
    return [_closed(v) for v in node] if isinstance(node, list) else node
