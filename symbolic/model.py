"""The vehicle model as a ready-to-run object: symbolic functions, compiled code,
and the mapping from typed parameter objects to the parameter vector."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

from .calls import PlainCall, fast_call
from .codegen import LEGACY_CFLAGS, CompilerUnavailable, find_compiler, index, load_or_vm
from .contact_tables import ContactTables, WheelRail, contact_tables
from .conventions import COEFFICIENTS
from .equations import build_functions
from .integrator import chunk
from .layout import input_layout, output_layout, parameter_layout, state_layout
from .parameters import VEHICLE_GROUP_NAMES, Environment, OperatingPoint, Vehicle, flatten
from .structure import Integration, ModelStructure
from .track import track_case
from .variables import Layout

#: the functions each compiled library holds
FUNCTIONS = ("rhs", "rhs_jac", "statics", "aero", "coefficients", "chunk")


def structure_for(vehicle: Vehicle, integration: Integration | None = None, legacy: bool = False) -> ModelStructure:
    pair = vehicle.wheel_rail
    return ModelStructure(n_beta=len(vehicle.model_coefficients().beta_deg),
                          n_bump=len(vehicle.bump_stop.deflection_m), integration=integration or Integration(),
                          legacy=legacy, contact=tables_of(pair) if pair is not None else None)


def describe_contact(vehicle: Vehicle) -> str:
    """The wheel-rail contact a vehicle's model uses, in words for reports."""
    if vehicle.wheel_rail is not None:
        return tables_of(vehicle.wheel_rail).describe()
    c = vehicle.contact
    return (f"linearised: equivalent conicity {c.conicity:g}, contact angle {c.contact_angle_rad:g} rad + "
            f"{c.contact_angle_parameter:g}·y/b0, flange spring {c.flange_stiffness_n_m / 1e6:g} MN/m beyond "
            f"{c.flange_clearance_m * 1e3:g} mm")


@lru_cache(maxsize=8)
def tables_of(pair: WheelRail) -> ContactTables:
    """A profile pair's tables, once per process (the rigid geometry takes about two seconds)."""
    return contact_tables(pair)


def parameter_values(vehicle: Vehicle, env: Environment, op: OperatingPoint) -> dict[str, object]:
    """Every model parameter by name, from the typed objects (SI)."""
    values: dict[str, object] = {}
    for group in VEHICLE_GROUP_NAMES:
        values.update(flatten(getattr(vehicle, group), f"{group}."))
    aero = vehicle.model_coefficients()
    values["aero.reference_area_m2"] = aero.reference_area_m2
    values["aero.reference_length_m"] = aero.reference_length_m
    values["aero.beta_deg"] = aero.beta_deg
    for c in COEFFICIENTS:
        values[f"aero.{c}"] = aero.curves[c]
        values[f"aero_scale.{c}"] = vehicle.aero_scale.get(c, 1.0)
    b0 = vehicle.wheelset.contact_half_distance_m
    curvature, cant = track_case(op.speed_ms, op.anc_ms2, op.cant_m, b0, env.gravity_ms2)
    values.update({
        "env.air_density_kg_m3": env.air_density_kg_m3,
        "env.gravity_ms2": env.gravity_ms2,
        "op.speed_ms": op.speed_ms,
        "op.wind_angle_rad": math.radians(op.wind_angle_deg),
        "op.curvature_1_m": curvature,
        "op.cant_angle_rad": cant,
    })
    return values


@dataclass
class VehicleModel:
    """Symbolic functions of one model structure, and their evaluated form."""

    structure: ModelStructure
    backend: str = "compiled"
    functions: dict = field(init=False)
    library: Path | None = field(init=False, default=None)
    #: the functions as Python calls returning NumPy arrays (buffered; plain DM calls for the legacy path)
    calls: dict = field(init=False)
    _symbolic: dict | None = field(init=False, default=None, repr=False)

    def __post_init__(self):
        self.functions = self._indexed() if self.backend == "compiled" and not self.structure.legacy else None
        if self.functions is None:
            ordered = [self.symbolic[k] for k in FUNCTIONS]
            flags = LEGACY_CFLAGS if self.structure.legacy else None
            loaded, self.backend, self.library = load_or_vm(ordered, self.backend, flags)
            self.functions = {k: loaded[self.symbolic[k].name()] for k in FUNCTIONS}
            if self.library is not None and not self.structure.legacy:
                index.record(repr(self.structure), find_compiler(), self.library,
                             [self.symbolic[k].name() for k in FUNCTIONS])
        wrap = PlainCall if self.structure.legacy else fast_call
        self.calls = {k: wrap(f) for k, f in self.functions.items()}

    def _indexed(self) -> dict | None:
        """The compiled functions straight from the cache index (no symbolic build), or None."""
        try:
            found = index.lookup(repr(self.structure), find_compiler())
            if found is None:
                return None
            library, names = found
            loaded = {k: ca.external(name, str(library)) for k, name in zip(FUNCTIONS, names)}
        except (CompilerUnavailable, RuntimeError, OSError, ValueError):
            return None
        self.library = library
        return loaded

    @property
    def symbolic(self) -> dict:
        """The symbolic functions (built on first use: a worker that only simulates never needs them)."""
        if self._symbolic is None:
            self._symbolic = symbolic_functions(self.structure)
        return self._symbolic

    @property
    def parameters(self) -> Layout:
        return parameter_layout(self.structure)

    @property
    def states(self) -> Layout:
        return state_layout()

    @property
    def inputs(self) -> Layout:
        return input_layout()

    @property
    def outputs(self) -> Layout:
        return output_layout()

    def parameter_vector(self, vehicle: Vehicle, env: Environment, op: OperatingPoint) -> np.ndarray:
        return self.parameters.pack(parameter_values(vehicle, env, op))

    def n_instructions(self) -> int:
        return int(self.symbolic["rhs"].n_instructions())


def symbolic_functions(structure: ModelStructure) -> dict:
    """Every function of the compiled library, symbolic (the one generation step for cache and export)."""
    functions = build_functions(structure)
    functions["chunk"] = chunk(structure, functions["rhs"], functions["aero"])
    return functions


@lru_cache(maxsize=8)
def get_model(structure: ModelStructure, backend: str = "compiled") -> VehicleModel:
    """One model object (and one compiled library) per structure and backend, per process."""
    return VehicleModel(structure, backend)
