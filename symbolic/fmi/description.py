"""An FMU's model description, read and checked against a binding before anything runs (issue 26).

Everything here reads the archive only (``fmpy.read_model_description``); no FMU code is loaded.  A refusal
is one line naming the file, what was expected and what was found.
"""

from __future__ import annotations

import hashlib
import platform
import sys
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from .binding import UNITS, Binding

FMI_VERSIONS = ("2.0", "3.0")
FLOAT_TYPES = ("Real", "Float64", "Float32")


class FmuRefused(ValueError):
    """An FMU (or its binding) crosswind cannot assess: ``file``: ``expected``, found ``found``."""

    def __init__(self, file, expected: str, found: str, field: str = ""):
        self.file, self.expected, self.found, self.field = str(file), expected, found, field
        at = f" {field}:" if field else ""
        super().__init__(f"{file}:{at} expected {expected}, found {found}")


@dataclass(frozen=True)
class Variable:
    name: str
    causality: str
    variability: str
    type: str
    unit: str | None
    value_reference: int
    start: str | None


@dataclass(frozen=True)
class FmuInfo:
    """What the provenance block names, and the variables by name."""

    path: Path
    sha256: str
    guid: str
    generation_tool: str
    fmi_version: str
    kinds: tuple[str, ...]  # "model-exchange", "co-simulation"
    model_identifier: dict[str, str]  # kind -> model identifier
    description: str
    variables: dict[str, Variable] = field(repr=False, compare=False)

    def provenance(self, kind: str) -> dict[str, str]:
        return {"FMU": str(self.path), "FMU GUID": self.guid, "FMU generating tool": self.generation_tool,
                "FMU FMI version": self.fmi_version, "FMU kind": kind, "FMU sha256": self.sha256[:16]}


def fmpy_module():
    """FMPy, imported when an FMU is first used (it is an extra: ``pip install crosswind[fmi]``)."""
    try:
        import fmpy
    except ImportError:
        raise FmuRefused("crosswind", "FMPy to load an FMU (pip install fmpy)", "it is not installed") from None
    return fmpy


def platform_folder(fmi_version: str) -> str:
    """The binaries/ folder of this machine: FMI 2 names (linux64) or FMI 3 names (x86_64-linux)."""
    machine = {"AMD64": "x86_64", "arm64": "aarch64"}.get(platform.machine(), platform.machine())
    system = {"linux": "linux", "darwin": "darwin", "win32": "windows"}.get(sys.platform, sys.platform)
    if fmi_version.startswith("2"):
        return {"linux": "linux64", "darwin": "darwin64", "windows": "win64"}[system]
    return f"{machine}-{system}"


def _variables(md) -> dict[str, Variable]:
    out = {}
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if getattr(v, "declaredType", None) is not None else None)
        out[v.name] = Variable(v.name, v.causality, v.variability, v.type, unit, int(v.valueReference), v.start)
    return out


def _archive(path: Path) -> list[str]:
    if not path.is_file():
        raise FmuRefused(path, "an FMU file", "no such file")
    if not zipfile.is_zipfile(path):
        raise FmuRefused(path, "an FMU (a zip archive)", "a file that is not a zip archive")
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        if "modelDescription.xml" not in names:
            raise FmuRefused(path, "modelDescription.xml at the top of the archive", "none")
        text = z.read("modelDescription.xml")
    try:  # the version first: FMPy reads other versions' descriptions differently, or not at all
        version = ET.fromstring(text).get("fmiVersion")
    except ET.ParseError as exc:
        raise FmuRefused(path, "a well-formed modelDescription.xml", f"XML error: {exc}") from None
    if version not in FMI_VERSIONS:
        raise FmuRefused(path, f"FMI {' or '.join(FMI_VERSIONS)}", f"FMI {version}")
    return names


def read_fmu(path: Path) -> FmuInfo:
    """The FMU at ``path`` described, or FmuRefused (not a zip, no description, FMI 1, no binary here)."""
    path = Path(path).resolve()
    names = _archive(path)
    try:
        md = fmpy_module().read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exceptions for a malformed description
        raise FmuRefused(path, "a readable modelDescription.xml", f"{type(exc).__name__}: {exc}"[:200]) from None
    if md.fmiVersion not in FMI_VERSIONS:
        raise FmuRefused(path, f"FMI {' or '.join(FMI_VERSIONS)}", f"FMI {md.fmiVersion}")
    kinds = {"model-exchange": md.modelExchange, "co-simulation": md.coSimulation}
    ids = {k: t.modelIdentifier for k, t in kinds.items() if t is not None}
    folder = platform_folder(md.fmiVersion)
    suffix = {"linux": ".so", "darwin": ".dylib", "win32": ".dll"}.get(sys.platform, ".so")
    have = {k: i for k, i in ids.items() if f"binaries/{folder}/{i}{suffix}" in names}
    if not have:
        wanted = ", ".join(f"binaries/{folder}/{i}{suffix}" for i in ids.values()) or "a Model Exchange or " \
                                                                                     "Co-Simulation interface"
        raise FmuRefused(path, f"a binary for this platform ({wanted})", "none")
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return FmuInfo(path, digest, md.guid or "", md.generationTool or "(not stated)", md.fmiVersion,
                   tuple(have), have, md.description or "", _variables(md))


def unit_factor(info: FmuInfo, field: str, name: str, quantity: str, binding_file: str) -> float:
    """The factor from the variable's unit to SI, or FmuRefused (a missing variable, an unknown unit)."""
    v = info.variables.get(name)
    where = binding_file or "the binding"
    if v is None:
        raise FmuRefused(where, f"a variable of {info.path.name}", f"{name!r}, which it does not have", field)
    if v.type not in FLOAT_TYPES:
        raise FmuRefused(info.path, f"a floating-point variable {name!r} ({field})", f"type {v.type}")
    allowed = UNITS[quantity]
    if v.unit not in allowed:
        raise FmuRefused(info.path, f"variable {name!r} ({field}) in {' or '.join(allowed)}",
                         f"unit {v.unit!r}" if v.unit else "no unit")
    return allowed[v.unit]


def _causality(info: FmuInfo, field: str, name: str) -> None:
    want = "input" if field.startswith("inputs.") else "output" if field.startswith("outputs.") else "parameter"
    found = info.variables[name].causality
    if found != want and not (want == "output" and found == "local"):
        raise FmuRefused(info.path, f"{name!r} ({field}) with causality {want}", f"causality {found}")


def check_binding(info: FmuInfo, binding: Binding, binding_file: str = "") -> dict[str, float]:
    """Unit factors of every bound variable (by name), after checking each exists with the right unit."""
    if not binding.bogies or not all(b.windward for b in binding.bogies):
        raise FmuRefused(binding_file or info.path, "windward wheel-load outputs for every bogie", "none")
    factors = {}
    for field_path, (name, quantity) in binding.roles().items():
        factors[name] = unit_factor(info, field_path, name, quantity, binding_file)
        _causality(info, field_path, name)
    return factors
