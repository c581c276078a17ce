"""The FMU's model as a ``casadi.DaeBuilder`` (spec exports.md §2).

Parameters: every vehicle quantity under the model's own name (tunable),
and the operating point as train speed, a_nc and cant; inputs: the wind at
the train (speed and angle to the track); outputs: the eight wheel loads,
the unfiltered ΔQ/Q0 of each bogie and the car-body roll.  The track
geometry (curvature, cant angle) follows from the operating point inside
the model, as ``symbolic.track.track_case`` does.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..assessment import WINDWARD_ROWS
from ..conventions import GRAVITY_MS2
from ..equations import build_functions
from ..layout import COORDINATES, WHEEL_LOADS, parameter_layout, state_layout
from ..structure import ModelStructure

#: operating-point parameters of the FMU (the model's op.* entries follow from them and the wind input)
OPERATING_POINT = (("op.speed_ms", "m/s", "train speed"),
                   ("op.anc_ms2", "m/s2", "uncompensated lateral acceleration a_nc (0: straight, level track)"),
                   ("op.cant_m", "m", "cant in the curve (ignored on straight track, a_nc = 0)"))
INPUTS = (("wind_speed_ms", "m/s", "wind speed at the train (e.g. a Chinese-hat gust history)"),
          ("wind_angle_rad", "rad", "angle between wind and track (pi/2: perpendicular)"))
WHEEL_OUTPUTS = tuple(f"wheel_load_{k}_n" for k in range(1, len(WHEEL_LOADS) + 1))
UNLOADING_OUTPUTS = ("dq_q0_bogie_1", "dq_q0_bogie_2")
ROLL_OUTPUT = "car_body_roll_rad"


def _track(P: dict, speed, anc, cant):
    """(curvature, cant angle) as track_case: straight track (a_nc = 0) is level."""
    b0, g = P["wheelset.contact_half_distance_m"], P["env.gravity_ms2"]
    curvature = ca.if_else(anc == 0, 0, (anc + g * cant / (2.0 * b0)) / (speed * speed))
    return curvature, ca.if_else(anc == 0, 0, ca.asin(cant / (2.0 * b0)))


def _parameters(dae: ca.DaeBuilder, structure: ModelStructure, start: np.ndarray) -> dict:
    """Every model parameter but op.*: name -> symbol (vectors as lists of FMI array elements)."""
    layout = parameter_layout(structure)
    P = {}
    for v in layout.variables:
        if v.name.startswith("op."):
            continue
        s = layout.offsets[v.name]
        names = [v.name] if v.size == 1 else [f"{v.name}[{i + 1}]" for i in range(v.size)]
        syms = [dae.add(n, "parameter", "tunable", {"unit": v.unit, "description": v.description or v.name,
                                                     "start": float(start[s.start + i])})
                for i, n in enumerate(names)]
        P[v.name] = syms[0] if v.size == 1 else syms
    return P


def _parameter_vector(structure: ModelStructure, P: dict, op: dict, wind_angle):
    layout = parameter_layout(structure)
    curvature, cant_angle = _track(P, op["op.speed_ms"], op["op.anc_ms2"], op["op.cant_m"])
    full = dict(P) | {"op.speed_ms": op["op.speed_ms"], "op.wind_angle_rad": wind_angle,
                      "op.curvature_1_m": curvature, "op.cant_angle_rad": cant_angle}
    entries = []
    for v in layout.variables:
        value = full[v.name]
        entries += value if isinstance(value, list) else [value]
    return ca.vertcat(*entries)


def fmu_dae(structure: ModelStructure, p_start: np.ndarray, point: dict[str, float], x_start: np.ndarray,
            wind_start: dict[str, float], name: str = "crosswind_vehicle") -> ca.DaeBuilder:
    """The DaeBuilder of the FMU; ``point``: start values of op.speed_ms/op.anc_ms2/op.cant_m."""
    functions = build_functions(structure)
    dae = ca.DaeBuilder(name)
    dae.add("t", "independent")
    P = _parameters(dae, structure, p_start)
    op = {n: dae.add(n, "parameter", "tunable", {"unit": u, "description": d, "start": float(point[n])})
          for n, u, d in OPERATING_POINT}
    u = {n: dae.add(n, "input", "continuous", {"unit": un, "description": d, "start": float(wind_start[n])})
         for n, un, d in INPUTS}
    x = [dae.add(v.name, "local", "continuous", {"unit": v.unit, "description": v.description or v.name})
         for v in state_layout().variables]
    p = _parameter_vector(structure, P, op, u["wind_angle_rad"])
    loads = functions["aero"](u["wind_speed_ms"], p)[0]
    xdot, wheel = functions["rhs"](ca.vertcat(*x), loads, p)
    for i, xi in enumerate(x):
        dae.eq(dae.der(xi), xdot[i])
    for k, n in enumerate(WHEEL_OUTPUTS):
        dae.eq(dae.add(n, "output", "continuous", {"unit": "N", "description": f"vertical wheel load "
                                                   f"{WHEEL_LOADS[k]} (a leeward, b windward)"}), wheel[k])
    q0 = (P["car_body.mass_kg"] + 2 * P["bogie.mass_kg"] + 4 * P["wheelset.mass_kg"]) * GRAVITY_MS2 / 8.0
    for j, (n, (a, b)) in enumerate(zip(UNLOADING_OUTPUTS, WINDWARD_ROWS)):
        dae.eq(dae.add(n, "output", "continuous", {"unit": "1", "description": (
            f"windward wheel unloading dQ/Q0 of bogie {j + 1} ({'front' if j == 0 else 'rear'}), UNFILTERED: "
            "the assessment filters it (2 Hz zero-phase) before taking the maximum")}),
            1.0 - (wheel[a] + wheel[b]) / (2.0 * q0))
    dae.eq(dae.add(ROLL_OUTPUT, "output", "continuous", {"unit": "rad", "description": "car-body roll angle"}),
           x[COORDINATES.index("car_body.roll")])
    for v, value in zip(state_layout().variables, x_start, strict=True):
        dae.set_start(v.name, float(value))
    return dae
