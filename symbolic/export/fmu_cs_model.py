"""The generated functions inside the Co-Simulation FMU (spec exports.md §2; issue 26 item 4).

The FMU carries the C package's driver (equilibrium, aero loads) and one
more function: an RK4 step of free length with the loads held over it.
FMI 3.0 Co-Simulation hands an input over once per communication step (no
input derivatives), so the loads are held at their value at the step's
start (zero-order hold) where crosswind's own march interpolates them
linearly between samples; the step length is an argument so the FMU can
follow any communication step the importer chooses.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

from ..conventions import AERO_LOADS
from ..layout import N_STATES
from ..model import symbolic_functions
from ..structure import ModelStructure

#: the C package's functions the driver files call (cw_model.c sizes its work arrays from these)
DRIVER_FUNCTIONS = ("statics", "aero", "chunk")
STEP_NAME = "cw_fmu_step"


def held_load_step(rhs: ca.Function) -> ca.Function:
    """(x, loads, p, h) -> (x after one RK4 step of h [s] with the loads held, wheel loads there)."""
    x = ca.MX.sym("x", N_STATES)
    loads = ca.MX.sym("loads", len(AERO_LOADS))
    p = ca.MX.sym("p", rhs.size1_in(2))
    h = ca.MX.sym("h_s")
    k1 = rhs(x, loads, p)[0]
    k2 = rhs(x + 0.5 * h * k1, loads, p)[0]
    k3 = rhs(x + 0.5 * h * k2, loads, p)[0]
    k4 = rhs(x + h * k3, loads, p)[0]
    x_next = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    # the wheel loads do not depend on the aerodynamic loads directly (no feedthrough), so the held
    # loads give the wheel loads at the step's end exactly
    return ca.Function(STEP_NAME, [x, loads, p, h], [x_next, rhs(x_next, loads, p)[1]],
                       ["x", "loads", "p", "h_s"], ["x_next", "wheel_loads"])


@lru_cache(maxsize=4)
def cs_functions(structure: ModelStructure) -> tuple[ca.Function, ...]:
    """The functions generated into the FMU's model source, in the C package's naming (built once per structure:
    the wind and the load FMU share them)."""
    functions = symbolic_functions(structure)
    return (*(functions[k] for k in DRIVER_FUNCTIONS), held_load_step(functions["rhs"]))
