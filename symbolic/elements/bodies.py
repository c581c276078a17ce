"""The bodies: car body, two bogie frames, four wheelsets — their geometry, inertia and accelerations.

Not a force element: it places the bodies, reads their coordinates from the
state, and turns the summed forces into accelerations.  Its quasi-static
counterpart is ``masses_and_heights`` (the three masses each bogie carries).
"""

from __future__ import annotations

from ..contact_tables import ContactTables
from ..layout import BODIES, N_DOF, body_group
from .base import Geometry
from .kinematics import Body

NAME = "bodies"
PARAMETERS = (
    "car_body.mass_kg", "car_body.cg_height_m", "car_body.roll_inertia_kgm2", "car_body.pitch_inertia_kgm2",
    "car_body.yaw_inertia_kgm2",
    "bogie.mass_kg", "bogie.cg_height_m", "bogie.roll_inertia_kgm2", "bogie.pitch_inertia_kgm2",
    "bogie.yaw_inertia_kgm2", "bogie.centre_spacing_m", "bogie.wheelbase_m",
    "wheelset.mass_kg", "wheelset.roll_inertia_kgm2", "wheelset.yaw_inertia_kgm2", "wheelset.rolling_radius_m",
)


def geometry(P) -> Geometry:
    a2 = 0.5 * P["bogie.centre_spacing_m"]
    a1 = 0.5 * P["bogie.wheelbase_m"]
    r0 = P["wheelset.rolling_radius_m"]
    bogie_x = [a2, -a2]
    wheelset_x = [bogie_x[0] + a1, bogie_x[0] - a1, bogie_x[1] + a1, bogie_x[1] - a1]
    return Geometry(bogie_x, wheelset_x, r0)


def make_bodies(P, x, geo: Geometry, contact: ContactTables | None = None) -> dict[str, Body]:
    """Every body at state x (positions then rates, in layout.COORDINATES order).

    With a profile pair (``contact``) each wheelset carries its tables at its lateral displacement
    (``Body.contact``), and its roll and rise are the ones its profiles impose there; otherwise they follow
    the rails (zero in the track frame).  The accelerations of that roll and rise are left out of the
    wheelset's balance: its own inertia under a rise of tenths of a millimetre is a few newtons against
    wheel loads of 80 kN.
    """
    function = contact.function() if contact is not None else None
    q = [x[i] for i in range(N_DOF)]
    qd = [x[N_DOF + i] for i in range(N_DOF)]
    bodies: dict[str, Body] = {}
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
            cg = [geo.bogie_x[int(name[-1]) - 1], 0, P["bogie.cg_height_m"]]
        else:
            cg = [geo.wheelset_x[int(name[-1]) - 1], 0, geo.rolling_radius]
            tables = contact.evaluate(function, u[1], ud[1]) if contact is not None else None
            if tables is not None:
                u[2], th[0] = tables["rise"], tables["roll"]
                ud[2], thd[0] = tables["rise_rate"], tables["roll_rate"]
        bodies[name] = Body(cg, u, th, ud, thd)
        if name.startswith("wheelset"):
            bodies[name].contact = tables
    return bodies


def mass(P, body: str):
    return P[f"{body_group(body)}.mass_kg"]


def accelerations(P, bodies: dict[str, Body]) -> list:
    """Generalised accelerations of every coordinate, in layout.COORDINATES order.

    Wheelsets have no pitch coordinate; their unit pitch inertia is never used.
    """
    inertia = {
        "car_body": (P["car_body.mass_kg"], P["car_body.roll_inertia_kgm2"], P["car_body.pitch_inertia_kgm2"],
                     P["car_body.yaw_inertia_kgm2"]),
        "bogie": (P["bogie.mass_kg"], P["bogie.roll_inertia_kgm2"], P["bogie.pitch_inertia_kgm2"],
                  P["bogie.yaw_inertia_kgm2"]),
        "wheelset": (P["wheelset.mass_kg"], P["wheelset.roll_inertia_kgm2"], 1.0, P["wheelset.yaw_inertia_kgm2"]),
    }
    acc = []
    for name, dofs in BODIES:
        body = bodies[name]
        m, ix, iy, iz = inertia[body_group(name)]
        gen = {"y": body.force[1] / m, "z": body.force[2] / m, "roll": body.moment[0] / ix,
               "pitch": body.moment[1] / iy, "yaw": body.moment[2] / iz}
        acc += [gen[d] for d in dofs]
    return acc


def masses_and_heights(vehicle) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The three masses one bogie carries (half the car body, the bogie, its two wheelsets) and their CG heights."""
    cb, bg, ws = vehicle.car_body, vehicle.bogie, vehicle.wheelset
    return (0.5 * cb.mass_kg, bg.mass_kg, 2 * ws.mass_kg), (cb.cg_height_m, bg.cg_height_m, ws.rolling_radius_m)
