"""The vehicle model as a ``casadi.DaeBuilder``: named, unit-carrying variables
with causality, ready for Modelica/FMI tools (an FMU export builds on this).

Vector parameters become FMI array elements (``aero.C_Fy[3]``, 1-based).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .equations import build_functions
from .layout import input_layout, output_layout, parameter_layout, state_layout
from .structure import ModelStructure


def scalar_names(layout) -> list[tuple[str, object]]:
    """(FMI name, variable) of every vector entry."""
    return list(zip(layout.scalar_names(), [v for v in layout.variables for _ in range(v.size)]))


def to_dae_builder(structure: ModelStructure, parameter_values: np.ndarray | None = None,
                   name: str = "crosswind_vehicle") -> ca.DaeBuilder:
    """A DaeBuilder holding the 23-DOF model; parameter start values from ``parameter_values``."""
    dae = ca.DaeBuilder(name)
    rhs = build_functions(structure)["rhs"]
    p_layout = parameter_layout(structure)
    p = [dae.add(n, "parameter", "tunable", {"unit": v.unit, "description": v.description or n})
         for n, v in scalar_names(p_layout)]
    x = [dae.add(v.name, "local", "continuous", {"unit": v.unit, "description": v.description or v.name})
         for v in state_layout().variables]
    u = [dae.add(v.name, "input", "continuous", {"unit": v.unit, "description": v.description})
         for v in input_layout().variables]
    y = [dae.add(v.name, "output", "continuous", {"unit": v.unit, "description": v.description})
         for v in output_layout().variables]
    xdot, wheel = rhs(ca.vertcat(*x), ca.vertcat(*u), ca.vertcat(*p))
    for i, xi in enumerate(x):
        dae.eq(dae.der(xi), xdot[i])
    for j, yj in enumerate(y):
        dae.eq(yj, wheel[j])
    if parameter_values is not None:
        for (n, _), value in zip(scalar_names(p_layout), np.asarray(parameter_values, dtype=float), strict=True):
            dae.set_start(n, float(value))
    return dae
