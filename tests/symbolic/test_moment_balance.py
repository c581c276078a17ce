"""The whole vehicle's roll-moment balance about the lee rail closes (issue 25, item 0).

Internal forces act in collinear pairs (``kinematics.apply_pair``), so about
a fixed line the sum of the external forces' moments, the d'Alembert forces
and the wheel loads must vanish.  The balance is written here from the
parameter vector alone (positions, masses, inertias), independently of the
element code; with the axle-box couple dropped from the wheel loads it was
short by ~0.9 kN·m under a 23 m/s wind.
"""

from __future__ import annotations

import numpy as np
import pytest
from crosswind.symbolic import OperatingPoint
from crosswind.symbolic.contact_tables import TABLES
from crosswind.symbolic.layout import BODIES, COORDINATES, N_DOF, body_group, parameter_layout
from crosswind.symbolic.track import frame_accelerations
from crosswind.symbolic.variables import View

#: The residual is a sum of terms of ~1e6 N·m (a weight of 5e5 N on arms of ~1.5 m) in double
#: precision, ~1e-10 N·m here: 1 N·m leaves rounding nine orders of magnitude and is 1/870 of the
#: couple that was missing at 23 m/s.
TOLERANCE_NM = 1.0


def contact_points(sim, P, y_w: float) -> tuple[float, float, float]:
    """(lateral place of the a and b contacts relative to the wheelset centre, the wheelset's rise) [m]: ±b0
    and 0 for the linearised contact, the profile pair's tables (held beyond the flange clearance) otherwise."""
    b0 = P["wheelset.contact_half_distance_m"]
    tables = sim.model.structure.contact
    if tables is None:
        return b0, -b0, 0.0
    row = np.asarray(tables.function()(np.clip(y_w, -tables.clearance_m, tables.clearance_m))).ravel()
    value = dict(zip(TABLES, row))
    return b0 + value["arm_a"], -b0 + value["arm_b"], value["rise"]


def lee_rail_residual_nm(sim, p, x, loads, xdot, wheel) -> float:
    """Σ roll moments about the lee rail (y = +b0, z = 0) of every force on the whole vehicle [N·m]."""
    P = View(parameter_layout(sim.model.structure), p)
    b0 = P["wheelset.contact_half_distance_m"]
    a_y, a_z = frame_accelerations(P["op.speed_ms"], P["op.curvature_1_m"], P["op.cant_angle_rad"],
                                   P["env.gravity_ms2"])
    cg_height = {"car_body": P["car_body.cg_height_m"], "bogie": P["bogie.cg_height_m"],
                 "wheelset": P["wheelset.rolling_radius_m"]}
    q, acc = x[:N_DOF], xdot[N_DOF:]

    def coord(vec, name, dof):
        key = f"{name}.{dof}"
        return vec[COORDINATES.index(key)] if key in COORDINATES else 0.0

    def moment(y, z, f_y, f_z):
        return (y - b0) * f_z - z * f_y

    total = 0.0
    for name, _dofs in BODIES:
        group = body_group(name)
        m = P[f"{group}.mass_kg"]
        y, z = coord(q, name, "y"), cg_height[group] + coord(q, name, "z")
        if group == "wheelset":
            z += contact_points(sim, P, y)[2]  # a profile pair raises the wheelset
        # gravity and the curve's pseudo-force, less the d'Alembert force, at the displaced CG
        total += moment(y, z, m * (a_y - coord(acc, name, "y")), m * (a_z - coord(acc, name, "z")))
        if group != "wheelset":  # wheelsets follow the rails in roll
            total -= P[f"{group}.roll_inertia_kgm2"] * coord(acc, name, "roll")
    # aerodynamic loads at the reference point (rail level, track centre) carried with the car body
    f_y, f_z, m_x = loads[0], loads[1], loads[2]
    total += m_x + moment(coord(q, "car_body", "y"), coord(q, "car_body", "z"), f_y, f_z)
    # wheel loads at the contact points (±b0, or where the profiles put them); lateral rail forces at rail
    # level add none
    for w in range(4):
        y_w = coord(q, f"wheelset{w + 1}", "y")
        e_a, e_b, _ = contact_points(sim, P, y_w)
        total += moment(y_w + e_a, 0.0, 0.0, wheel[2 * w]) + moment(y_w + e_b, 0.0, 0.0, wheel[2 * w + 1])
    return float(total)


@pytest.fixture(params=["profiles", "linear"])
def sim(request):
    """The balance is the same law for both contacts: the profile pair's (the default) and the linearised one."""
    return request.getfixturevalue("sim" if request.param == "profiles" else "linear_sim")


def _evaluate(sim, p, x, wind_ms):
    fns = sim.model.functions
    loads = np.asarray(fns["aero"](wind_ms, p)[0]).ravel()
    xdot, wheel = (np.asarray(o).ravel() for o in fns["rhs"](x, loads, p))
    return loads, xdot, wheel


@pytest.mark.parametrize("anc_ms2, cant_m", [(0.0, 0.0), (0.8, 0.150)])
def test_at_rest_and_under_a_steady_wind(sim, anc_ms2, cant_m):
    op = OperatingPoint.from_kmh(300, 90, anc_ms2, cant_m)
    p = sim.parameters(op)
    for wind_ms in (0.0, 23.0):
        eq = sim.equilibrium(op, wind_ms)
        assert eq.status == "ok"
        loads, xdot, wheel = _evaluate(sim, p, eq.state, wind_ms)
        assert np.max(np.abs(xdot[N_DOF:])) < 1e-8  # a true equilibrium: no d'Alembert term hides the error
        residual = lee_rail_residual_nm(sim, p, eq.state, loads, xdot, wheel)
        assert abs(residual) < TOLERANCE_NM, (anc_ms2, wind_ms, residual)


def test_at_the_gust_peak(sim):
    """Mid-gust the bodies accelerate: the d'Alembert forces and roll inertias enter the balance."""
    op = OperatingPoint.from_kmh(300, 90)
    p = sim.parameters(op)
    result = sim.simulate(op, 30.0, keep_states=True)
    assert result.status == "ok"
    i_peak = int(np.argmax(result.wind_ms))
    x = result.states[:, i_peak]
    loads, xdot, wheel = _evaluate(sim, p, x, float(result.wind_ms[i_peak]))
    assert np.allclose(wheel, result.wheel_loads_n[:, i_peak], rtol=1e-9)  # the march's own output
    assert np.max(np.abs(xdot[N_DOF:])) > 1e-3  # it is a dynamic state
    residual = lee_rail_residual_nm(sim, p, x, loads, xdot, wheel)
    assert abs(residual) < TOLERANCE_NM, residual

