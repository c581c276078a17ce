"""The model's variables: bodies and coordinates, and the parameter, state, input and output vectors.

Parameter names are the dotted field paths of the typed vehicle objects
(``car_body.mass_kg``), so a quantity has one name in YAML, Python, the
compiled functions, the C export and the FMU.
"""

from __future__ import annotations

import typing
from dataclasses import fields, is_dataclass
from functools import lru_cache

from .conventions import AERO_LOADS, COEFFICIENTS
from .parameters import VEHICLE_GROUPS
from .structure import ModelStructure
from .variables import Layout, Variable, unit_of

RIGID_DOFS = ("y", "z", "roll", "pitch", "yaw")
WHEELSET_DOFS = ("y", "yaw")
BODIES = (("car_body", RIGID_DOFS), ("bogie1", RIGID_DOFS), ("bogie2", RIGID_DOFS)) + tuple(
    (f"wheelset{i}", WHEELSET_DOFS) for i in range(1, 5)
)
COORDINATES = tuple(f"{body}.{dof}" for body, dofs in BODIES for dof in dofs)
N_DOF = len(COORDINATES)  # 23
N_STATES = 2 * N_DOF
#: wheel-load outputs: wheelset i, side a (leeward) then b (windward)
WHEEL_LOADS = tuple(f"wheelset{i}.Q_{s}" for i in range(1, 5) for s in ("a", "b"))
DOF_UNITS = {"y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
AERO_LOAD_UNITS = {"F_y": "N", "F_z": "N", "M_x": "N.m", "M_y": "N.m", "M_z": "N.m"}

#: vector-valued vehicle fields and the structure attribute that fixes their length
_VECTOR_SIZES = {"bump_stop.deflection_m": "n_bump", "bump_stop.force_n": "n_bump"}
_VECTOR_DESCRIPTIONS = {"bump_stop.deflection_m": "bump-stop curve abscissae",
                        "bump_stop.force_n": "bump-stop curve forces"}


def _group_variables(cls, prefix: str, structure: ModelStructure) -> list[Variable]:
    """Scalars of a group in field order (nested groups inline), then its vectors."""
    hints = typing.get_type_hints(cls)
    scalars, vectors = [], []
    for f in fields(cls):
        kind, name = hints[f.name], prefix + f.name
        if isinstance(kind, type) and is_dataclass(kind):
            scalars += _group_variables(kind, name + ".", structure)
        elif kind in (float, int):
            scalars.append(Variable(name, "parameter", unit_of(name)))
        elif typing.get_origin(kind) is tuple:
            size = getattr(structure, _VECTOR_SIZES[name])
            vectors.append(Variable(name, "parameter", unit_of(name), _VECTOR_DESCRIPTIONS[name], size))
    return scalars + vectors


@lru_cache(maxsize=32)
def parameter_layout(structure: ModelStructure) -> Layout:
    """Every parameter of the model, in vector order (cached: it depends on the structure only)."""
    variables = []
    for group, cls in VEHICLE_GROUPS:
        variables += _group_variables(cls, f"{group}.", structure)
    variables.append(Variable("aero.reference_area_m2", "parameter", "m2"))
    variables.append(Variable("aero.reference_length_m", "parameter", "m"))
    variables.append(Variable("aero.beta_deg", "parameter", "deg", "coefficient table yaw angles", structure.n_beta))
    for c in COEFFICIENTS:
        variables.append(Variable(f"aero.{c}", "parameter", "1", f"{c} table", structure.n_beta))
    for c in COEFFICIENTS:
        variables.append(Variable(f"aero_scale.{c}", "parameter", "1", f"whole-curve factor on {c}"))
    variables += [
        Variable("env.air_density_kg_m3", "parameter", "kg/m3"),
        Variable("env.gravity_ms2", "parameter", "m/s2"),
        Variable("op.speed_ms", "parameter", "m/s", "train speed"),
        Variable("op.wind_angle_rad", "parameter", "rad", "wind angle to the track"),
        Variable("op.curvature_1_m", "parameter", "1/m", "track curvature 1/R"),
        Variable("op.cant_angle_rad", "parameter", "rad", "track-plane roll angle"),
    ]
    return Layout(variables)


def state_layout() -> Layout:
    pos = [Variable(c, "state", DOF_UNITS[c.split(".")[1]]) for c in COORDINATES]
    vel = [Variable(f"{c}_dot", "state", DOF_UNITS[c.split(".")[1]] + "/s", f"rate of {c}") for c in COORDINATES]
    return Layout(pos + vel)


def input_layout() -> Layout:
    return Layout([Variable(f"aero.{n}", "input", AERO_LOAD_UNITS[n], "load at the aerodynamic reference point")
                   for n in AERO_LOADS])


def output_layout() -> Layout:
    return Layout([Variable(n, "output", "N", "vertical wheel load") for n in WHEEL_LOADS])


def body_group(body: str) -> str:
    """Parameter group of a body (``bogie2`` -> ``bogie``)."""
    return body.rstrip("1234")


def dof_inertia_names() -> list[str]:
    """The parameter holding the mass or inertia of every coordinate, in layout.COORDINATES order."""
    out = []
    for body, dofs in BODIES:
        group = body_group(body)
        for dof in dofs:
            out.append(f"{group}.mass_kg" if dof in ("y", "z") else f"{group}.{dof}_inertia_kgm2")
    return out


def dof_inertia(structure: ModelStructure, p_values) -> list[float]:
    """Mass or inertia of every coordinate (kg, kg·m²), from a numeric parameter vector."""
    values = parameter_layout(structure).unpack(p_values)
    return [values[name] for name in dof_inertia_names()]
