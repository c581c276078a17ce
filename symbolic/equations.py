"""The equations of motion assembled from the element modules, and the symbolic model functions.

Bodies: car body (y, z, roll, pitch, yaw), two bogie frames (same five) and
four wheelsets (y, yaw); wheelset height and roll follow the rails, so their
wheel loads are explicit outputs.  All vehicle quantities are entries of one
symbolic parameter vector; nothing numeric is baked in.  Each element reads
only the parameters it declares.
"""

from __future__ import annotations

import casadi as ca

from .aero import aero_loads, coefficient_curves
from .conventions import AERO_LOADS
from .elements import ELEMENTS, bodies
from .elements.base import SITES, Assembly
from .layout import N_DOF, N_STATES, parameter_layout
from .structure import ModelStructure
from .track import frame_accelerations
from .variables import View


def equations(structure: ModelStructure, x, loads, p):
    """(ẋ, wheel loads) for state x, reference-point loads and parameters p."""
    P = View(parameter_layout(structure), p)
    a_y, a_z = frame_accelerations(P["op.speed_ms"], P["op.curvature_1_m"], P["op.cant_angle_rad"],
                                   P["env.gravity_ms2"], cos=ca.cos, sin=ca.sin)
    body_view = P.restricted(bodies.PARAMETERS, bodies.NAME)
    geo = bodies.geometry(body_view)
    ctx = Assembly(bodies.make_bodies(body_view, x, geo, structure.contact), geo,
                   [loads[i] for i in range(len(AERO_LOADS))], a_y, a_z, structure.load_iterations,
                   structure.legacy, profiles=structure.contact is not None)
    views = {e.NAME: P.restricted(e.PARAMETERS, e.NAME) for e in ELEMENTS}
    for site, count in SITES.items():
        for index in range(count):
            for element in ELEMENTS:
                if element.SITE == site:
                    element.apply(views[element.NAME], ctx, index)
    acc = bodies.accelerations(body_view, ctx.bodies)
    return ca.vertcat(*[x[N_DOF + i] for i in range(N_DOF)], *acc), ca.vertcat(*ctx.wheel_loads)


def build_functions(structure: ModelStructure) -> dict[str, ca.Function]:
    """The symbolic model functions of one structure (no integrator)."""
    pl = parameter_layout(structure)
    x = ca.SX.sym("x", N_STATES)
    loads = ca.SX.sym("loads", len(AERO_LOADS))
    p = ca.SX.sym("p", pl.size)
    wind = ca.SX.sym("wind_ms")
    beta = ca.SX.sym("beta_deg")
    xdot, wheel = equations(structure, x, loads, p)
    rhs = ca.Function("cw_rhs", [x, loads, p], [xdot, wheel], ["x", "loads", "p"], ["xdot", "wheel_loads"])
    rhs_jac = ca.Function("cw_rhs_jac", [x, loads, p], [ca.jacobian(xdot, x)], ["x", "loads", "p"], ["dxdot_dx"])
    q = x[:N_DOF]
    x_static = ca.vertcat(q, ca.SX.zeros(N_DOF))
    acc, wheel_s = rhs(x_static, loads, p)
    acc = acc[N_DOF:]
    statics = ca.Function("cw_statics", [q, loads, p], [acc, ca.jacobian(acc, q), wheel_s],
                          ["q", "loads", "p"], ["acc", "jac", "wheel_loads"])
    view = View(pl, p)
    load_vec, beta_deg = aero_loads(wind, view)
    aero = ca.Function("cw_aero", [wind, p], [load_vec, beta_deg], ["wind_ms", "p"], ["loads", "beta_deg"])
    coeffs = ca.Function("cw_coefficients", [beta, p], [coefficient_curves(beta, view)], ["beta_deg", "p"], ["c"])
    return {"rhs": rhs, "rhs_jac": rhs_jac, "statics": statics, "aero": aero, "coefficients": coeffs}


#: vehicle quantities the equations do not read (they stay model parameters for exports and reports)
OUTSIDE_THE_EQUATIONS = {"car_body.length_m": "the wind is evaluated along the car; the forces act at its CG"}


def declared_parameters() -> set[str]:
    """Every parameter some part of the equations declares (a test checks it covers the layout)."""
    names = set(bodies.PARAMETERS)
    for e in ELEMENTS:
        names |= set(e.PARAMETERS)
    return names
