"""The 23-DOF vehicle model, written once in CasADi SX (vehicle.md §2–5).

Bodies: car body (y, z, roll, pitch, yaw), two bogie frames (same five) and
four wheelsets (y, yaw); wheelset height and roll follow the rails, so their
wheel loads are explicit outputs.  All vehicle quantities are entries of one
symbolic parameter vector; nothing numeric is baked in.

Algebraic loop (vehicle.md §5): the creep saturation and the normal-force
components need the wheel loads, which need the lateral rail forces.  The
loop is broken explicitly: a first estimate of the loads uses the quasi-static
lateral balance of the wheelset (its lateral inertia term dropped), the rail
forces are computed from it, and the output loads use the actual rail forces.
``load_iterations`` adds fixed-point passes; a test checks that one more pass
changes max ΔQ/Q0 by less than 1e-3.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, fields, is_dataclass
from functools import lru_cache

import casadi as ca

from . import parameters as prm
from .aero import aero_loads, hermite_spline, hermite_tangents
from .conventions import AERO_LOADS, COEFFICIENTS, SIDE_SIGN
from .smooth import smooth_abs, smooth_positive, smooth_sign, softplus
from .track import frame_accelerations
from .variables import Layout, Variable, View, unit_of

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
_DOF_UNITS = {"y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}

# transition widths of the smooth force laws
_ABS_EPS_M = 1e-4
_SOFTPLUS_WIDTH_M = 5e-4
_CREEP_EPS_N = 1.0


def _scalar_fields(cls, prefix: str) -> list[str]:
    hints = typing.get_type_hints(cls)
    out = []
    for f in fields(cls):
        kind = hints[f.name]
        if isinstance(kind, type) and is_dataclass(kind):
            out += _scalar_fields(kind, f"{prefix}{f.name}.")
        elif kind in (float, int):
            out.append(prefix + f.name)
    return out


_VEHICLE_GROUPS = {
    "car_body": prm.CarBody,
    "bogie": prm.Bogie,
    "wheelset": prm.Wheelset,
    "primary": prm.Primary,
    "secondary": prm.Secondary,
    "contact": prm.Contact,
}


@dataclass(frozen=True)
class ModelStructure:
    """What fixes the size of the compiled functions (one library per structure)."""

    n_beta: int = 15
    n_bump: int = 7
    dt_s: float = 0.005
    substeps: int = 2
    chunk_steps: int = 100
    load_iterations: int = 0

    @property
    def macro_dt_s(self) -> float:
        return self.dt_s * self.substeps

    def key(self) -> str:
        return f"b{self.n_beta}_k{self.n_bump}_dt{self.dt_s:g}_s{self.substeps}_c{self.chunk_steps}_i{self.load_iterations}"


@lru_cache(maxsize=32)
def parameter_layout(structure: ModelStructure) -> Layout:
    """Every parameter of the model, in vector order (cached: it depends on the structure only)."""
    variables = []
    for group, cls in _VEHICLE_GROUPS.items():
        for name in _scalar_fields(cls, f"{group}."):
            variables.append(Variable(name, "parameter", unit_of(name)))
    for name in ("bump_stop.clearance_m", "bump_stop.height_m", "bump_stop.scale"):
        variables.append(Variable(name, "parameter", unit_of(name)))
    variables.append(Variable("bump_stop.deflection_m", "parameter", "m", "bump-stop curve abscissae", structure.n_bump))
    variables.append(Variable("bump_stop.force_n", "parameter", "N", "bump-stop curve forces", structure.n_bump))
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
    pos = [Variable(c, "state", _DOF_UNITS[c.split(".")[1]]) for c in COORDINATES]
    vel = [Variable(f"{c}_dot", "state", _DOF_UNITS[c.split(".")[1]] + "/s", f"rate of {c}") for c in COORDINATES]
    return Layout(pos + vel)


def input_layout() -> Layout:
    units = {"F_y": "N", "F_z": "N", "M_x": "N.m", "M_y": "N.m", "M_z": "N.m"}
    return Layout([Variable(f"aero.{n}", "input", units[n], "load at the aerodynamic reference point") for n in AERO_LOADS])


def output_layout() -> Layout:
    return Layout([Variable(n, "output", "N", "vertical wheel load") for n in WHEEL_LOADS])


def dof_inertia(structure: ModelStructure, p_values) -> list[float]:
    """Mass or inertia of every coordinate (kg, kg·m²), from a numeric parameter vector."""
    values = parameter_layout(structure).unpack(p_values)
    out = []
    for body, dofs in BODIES:
        group = body.rstrip("1234")
        for dof in dofs:
            if dof in ("y", "z"):
                out.append(values[f"{group}.mass_kg"])
            else:
                out.append(values[f"{group}.{dof}_inertia_kgm2"])
    return out


# ---------------------------------------------------------------- kinematics
def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(a, b):
    return [a[i] + b[i] for i in range(3)]


def _sub(a, b):
    return [a[i] - b[i] for i in range(3)]


class _Body:
    """A body's small-displacement kinematics and its force/moment accumulators."""

    def __init__(self, cg, u, th, ud, thd):
        self.cg, self.u, self.th, self.ud, self.thd = cg, u, th, ud, thd
        self.force = [0, 0, 0]
        self.moment = [0, 0, 0]

    def displacement(self, r):
        return _add(self.u, _cross(self.th, r))

    def velocity(self, r):
        return _add(self.ud, _cross(self.thd, r))

    def apply(self, r, f, shift=(0, 0, 0)):
        # rotated lever arm: keeps the roll softening of preloaded springs;
        # ``shift`` moves the point of action off the body's own end point
        arm = _add(_add(r, _cross(self.th, r)), shift)
        self.force = _add(self.force, f)
        self.moment = _add(self.moment, _cross(arm, f))


def _element(a: _Body, b: _Body, point, stiffness, damping, preload):
    """Linear spring-damper from a point of A to the same point of B; returns f on A."""
    ra, rb = _sub(point, a.cg), _sub(point, b.cg)
    delta = _sub(b.displacement(rb), a.displacement(ra))
    rate = _sub(b.velocity(rb), a.velocity(ra))
    f = [stiffness[i] * delta[i] + damping[i] * rate[i] + preload[i] for i in range(3)]
    _apply_pair(a, ra, b, rb, delta, f)
    return f


def _apply_pair(a: _Body, ra, b: _Body, rb, delta, f):
    """f on A and -f on B, both acting at the midpoint of the displaced end points.

    With diagonal stiffness the force is not along the element, so applying it
    at each body's own end point leaves a couple Δ×f: for a preloaded air
    spring sheared by a strong wind that spurious couple is a fifth of the
    overturning moment.  A common point of action keeps action and reaction
    collinear, so the whole vehicle's moment balance about the lee rail
    (the quasi-static check) holds exactly.
    """
    half = [0.5 * d for d in delta]
    a.apply(ra, f, half)
    b.apply(rb, [-fi for fi in f], [-h for h in half])


def _lateral_nonlinear(a: _Body, b: _Body, point, law):
    ra, rb = _sub(point, a.cg), _sub(point, b.cg)
    delta = _sub(b.displacement(rb), a.displacement(ra))
    f = [0, law(delta[1]), 0]
    _apply_pair(a, ra, b, rb, delta, f)
    return f


def _bump_stop_law(P):
    """Force of the lateral bump stop on the bogie for a car–bogie deflection dy."""
    xs = P.vector("bump_stop.deflection_m")
    fs = P.vector("bump_stop.force_n")
    _, slopes = hermite_tangents(xs, fs)

    def law(dy):
        excess = softplus(smooth_abs(dy, _ABS_EPS_M) - P["bump_stop.clearance_m"], _SOFTPLUS_WIDTH_M)
        beyond = softplus(excess - xs[-1], _SOFTPLUS_WIDTH_M)  # continue with the last slope
        force = hermite_spline(excess, xs, fs) + slopes[-1] * beyond
        return P["bump_stop.scale"] * force * smooth_sign(dy, _ABS_EPS_M)

    return law


# ---------------------------------------------------------------- contact
def _rail_forces(P, y, yd, psi, psid, loads):
    """Lateral rail force on a wheelset, its yaw moment, for wheel loads (N_a, N_b)."""
    v = P["op.speed_ms"]
    r0 = P["wheelset.rolling_radius_m"]
    b0 = P["wheelset.contact_half_distance_m"]
    lam = P["contact.conicity"]
    d0 = P["contact.contact_angle_rad"]
    eps = P["contact.contact_angle_parameter"]
    mu = P["contact.friction_coefficient"]
    n_ref = P["contact.kalker.reference_load_n"]
    curv = P["op.curvature_1_m"]
    total_y = 0
    total_mz = 0
    for side, sign in enumerate(SIDE_SIGN):
        n = smooth_positive(loads[side], 0.01 * n_ref)
        scale = (n / n_ref) ** (2.0 / 3.0)  # Hertz: a·b ∝ N^(2/3)
        f11 = P["contact.kalker.f11_n"] * scale
        f22 = P["contact.kalker.f22_n"] * scale
        f23 = P["contact.kalker.f23_nm"] * scale ** 1.5
        f33 = P["contact.kalker.f33_nm2"] * scale ** 2
        xi_x = -sign * (lam * y / r0 + b0 * psid / v) + sign * b0 * curv
        xi_y = yd / v - psi
        xi_sp = psid / v - sign * d0 / r0
        fx = -f11 * xi_x
        fy = -f22 * xi_y - f23 * xi_sp
        mz = f23 * xi_y - f33 * xi_sp
        resultant = ca.sqrt(fx * fx + fy * fy + _CREEP_EPS_N**2)
        limit = mu * n
        sat = limit * ca.tanh(resultant / limit) / resultant
        fx, fy, mz = sat * fx, sat * fy, sat * mz
        # normal force: contact angle grows on the wheel the wheelset moves towards
        angle = d0 + sign * eps * y / b0
        total_y = total_y - sign * loads[side] * ca.tan(angle) + fy
        total_mz = total_mz - sign * b0 * fx + mz
    excess = softplus(smooth_abs(y, _ABS_EPS_M) - P["contact.flange_clearance_m"], _SOFTPLUS_WIDTH_M / 5)
    total_y = total_y - P["contact.flange_stiffness_n_m"] * excess * smooth_sign(y, _ABS_EPS_M)
    return total_y, total_mz


def _wheel_loads(P, p_a, p_b, rail_y, f_py, a_z):
    """Explicit loads of one wheelset from its vertical and roll balance (vehicle.md §5)."""
    b0 = P["wheelset.contact_half_distance_m"]
    total = p_a + p_b + P["wheelset.mass_kg"] * (-a_z)
    moment = (P["primary.half_spacing_m"] * (p_a - p_b) - P["wheelset.rolling_radius_m"] * rail_y
              + P["primary.height_above_axle_m"] * f_py)
    diff = moment / b0
    return [0.5 * (total + diff), 0.5 * (total - diff)]


# ---------------------------------------------------------------- equations
def equations(structure: ModelStructure, x, loads, p):
    """(ẋ, wheel loads) for state x, reference-point loads and parameters p."""
    P = View(parameter_layout(structure), p)
    g = P["env.gravity_ms2"]
    a_y, a_z = frame_accelerations(P["op.speed_ms"], P["op.curvature_1_m"], P["op.cant_angle_rad"], g,
                                   cos=ca.cos, sin=ca.sin)
    q = [x[i] for i in range(N_DOF)]
    qd = [x[N_DOF + i] for i in range(N_DOF)]

    m_c, m_b, m_w = P["car_body.mass_kg"], P["bogie.mass_kg"], P["wheelset.mass_kg"]
    a2 = 0.5 * P["bogie.centre_spacing_m"]
    a1 = 0.5 * P["bogie.wheelbase_m"]
    r0 = P["wheelset.rolling_radius_m"]
    bogie_x = [a2, -a2]
    wheelset_x = [bogie_x[0] + a1, bogie_x[0] - a1, bogie_x[1] + a1, bogie_x[1] - a1]

    bodies: dict[str, _Body] = {}
    k = 0
    for name, dofs in BODIES:
        coord = dict(zip(dofs, range(k, k + len(dofs))))
        k += len(dofs)

        def pick(vec, dof, coord=coord):
            return vec[coord[dof]] if dof in coord else 0

        u = [0, pick(q, "y"), pick(q, "z")]
        ud = [0, pick(qd, "y"), pick(qd, "z")]
        th = [pick(q, "roll"), pick(q, "pitch"), pick(q, "yaw")]
        thd = [pick(qd, "roll"), pick(qd, "pitch"), pick(qd, "yaw")]
        if name == "car_body":
            cg = [0, 0, P["car_body.cg_height_m"]]
        elif name.startswith("bogie"):
            cg = [bogie_x[int(name[-1]) - 1], 0, P["bogie.cg_height_m"]]
        else:
            cg = [wheelset_x[int(name[-1]) - 1], 0, r0]
        bodies[name] = _Body(cg, u, th, ud, thd)
    car = bodies["car_body"]

    # primary suspension: wheelset (A) to bogie (B) at each axle box
    kz1 = P["primary.vertical_stiffness_per_bogie_n_m"] / 4
    cz1 = P["primary.vertical_damping_per_bogie_ns_m"] / 4
    primary_preload = -(0.5 * m_c + m_b) * g / 4
    primary_forces = []
    for w in range(4):
        ws, bg = bodies[f"wheelset{w + 1}"], bodies[f"bogie{w // 2 + 1}"]
        per_side = []
        for sign in SIDE_SIGN:
            point = [wheelset_x[w], sign * P["primary.half_spacing_m"], r0 + P["primary.height_above_axle_m"]]
            per_side.append(_element(
                ws, bg, point,
                [P["primary.longitudinal_stiffness_per_axle_box_n_m"], P["primary.lateral_stiffness_per_axle_box_n_m"], kz1],
                [0, 0, cz1], [0, 0, primary_preload]))
        primary_forces.append(per_side)

    # secondary suspension: bogie (A) to car body (B)
    bump = _bump_stop_law(P)
    for j in range(2):
        bg = bodies[f"bogie{j + 1}"]
        for sign in SIDE_SIGN:
            _element(bg, car, [bogie_x[j], sign * P["secondary.half_spacing_m"], P["secondary.height_m"]],
                     [P["secondary.longitudinal_stiffness_per_spring_n_m"],
                      P["secondary.lateral_stiffness_per_bogie_n_m"] / 2,
                      P["secondary.vertical_stiffness_per_bogie_n_m"] / 2],
                     [0, 0, P["secondary.vertical_damping_per_bogie_ns_m"] / 2], [0, 0, -m_c * g / 4])
            _element(bg, car, [bogie_x[j], sign * P["secondary.yaw_damper_half_spacing_m"], P["secondary.yaw_damper_height_m"]],
                     [0, 0, 0], [P["secondary.yaw_damping_per_bogie_ns_m"] / 2, 0, 0], [0, 0, 0])
        _element(bg, car, [bogie_x[j], 0, P["secondary.lateral_damper_height_m"]],
                 [0, 0, 0], [0, P["secondary.lateral_damping_per_bogie_ns_m"], 0], [0, 0, 0])
        _lateral_nonlinear(bg, car, [bogie_x[j], 0, P["bump_stop.height_m"]], bump)
        roll = P["secondary.anti_roll_stiffness_per_bogie_nm_rad"] * (car.th[0] - bg.th[0])
        car.moment[0] = car.moment[0] - roll
        bg.moment[0] = bg.moment[0] + roll

    # aerodynamic loads act on the car body, moved from rail level to its CG
    f_aero = [0, loads[0], loads[1]]
    car.force = _add(car.force, f_aero)
    arm = [0, 0, -P["car_body.cg_height_m"]]
    car.moment = _add(car.moment, _add([loads[2], loads[3], loads[4]], _cross(arm, f_aero)))

    # frame pseudo-forces (gravity and centrifugal, in track axes)
    for name, body in bodies.items():
        m = m_c if name == "car_body" else m_b if name.startswith("bogie") else m_w
        body.force = _add(body.force, [0, m * a_y, m * a_z])

    # wheel–rail contact with the explicit wheel loads
    wheel_q = []
    for w in range(4):
        ws = bodies[f"wheelset{w + 1}"]
        (fa, fb) = primary_forces[w]
        p_a, p_b = -fa[2], -fb[2]  # compressive primary loads
        f_py = ws.force[1] - m_w * a_y  # primary lateral force on the wheelset
        estimate = _wheel_loads(P, p_a, p_b, -f_py - m_w * a_y, f_py, a_z)
        for _ in range(structure.load_iterations + 1):
            rail_y, rail_mz = _rail_forces(P, ws.u[1], ws.ud[1], ws.th[2], ws.thd[2], estimate)
            loads_q = _wheel_loads(P, p_a, p_b, rail_y, f_py, a_z)
            estimate = loads_q
        ws.force = _add(ws.force, [0, rail_y, 0])
        ws.moment = _add(ws.moment, [0, 0, rail_mz])
        wheel_q += loads_q

    inertia = {
        "car_body": (m_c, P["car_body.roll_inertia_kgm2"], P["car_body.pitch_inertia_kgm2"], P["car_body.yaw_inertia_kgm2"]),
        "bogie": (m_b, P["bogie.roll_inertia_kgm2"], P["bogie.pitch_inertia_kgm2"], P["bogie.yaw_inertia_kgm2"]),
        "wheelset": (m_w, P["wheelset.roll_inertia_kgm2"], 1.0, P["wheelset.yaw_inertia_kgm2"]),
    }
    acc = []
    for name, dofs in BODIES:
        body = bodies[name]
        m, ix, iy, iz = inertia[name.rstrip("1234")]
        gen = {"y": body.force[1] / m, "z": body.force[2] / m, "roll": body.moment[0] / ix,
               "pitch": body.moment[1] / iy, "yaw": body.moment[2] / iz}
        acc += [gen[d] for d in dofs]
    return ca.vertcat(*qd, *acc), ca.vertcat(*wheel_q)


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
    from .aero import coefficient_curves

    coeffs = ca.Function("cw_coefficients", [beta, p], [coefficient_curves(beta, view)], ["beta_deg", "p"], ["c"])
    return {"rhs": rhs, "rhs_jac": rhs_jac, "statics": statics, "aero": aero, "coefficients": coeffs}
