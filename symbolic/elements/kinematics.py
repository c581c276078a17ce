"""Small-displacement kinematics of rigid bodies and the force laws that connect them (vehicle.md §3).

Each body has its centre of gravity and small rotations Θ = (φ, θ, ψ); a
point r fixed in the body (relative to its CG) moves by δ = u + Θ × r.  An
element from a point of body A to the same point of body B has relative
displacement Δ = δ_B − δ_A and exerts f on A (−f on B).  Works on CasADi
symbols and on numbers alike.
"""

from __future__ import annotations


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


class Body:
    """A body's small-displacement kinematics and its force/moment accumulators."""

    def __init__(self, cg, u, th, ud, thd):
        self.cg, self.u, self.th, self.ud, self.thd = cg, u, th, ud, thd
        self.contact: dict | None = None  # a wheelset's profile-pair tables at its displacement (bodies.make_bodies)
        self.force = [0, 0, 0]
        self.moment = [0, 0, 0]

    def displacement(self, r):
        return add(self.u, cross(self.th, r))

    def velocity(self, r):
        return add(self.ud, cross(self.thd, r))

    def apply(self, r, f, shift=(0, 0, 0)):
        # rotated lever arm: keeps the roll softening of preloaded springs;
        # ``shift`` moves the point of action off the body's own end point
        arm = add(add(r, cross(self.th, r)), shift)
        self.force = add(self.force, f)
        self.moment = add(self.moment, cross(arm, f))


def linear_element(a: Body, b: Body, point, stiffness, damping, preload):
    """Linear spring-damper from a point of A to the same point of B; returns f on A."""
    ra, rb = sub(point, a.cg), sub(point, b.cg)
    delta = sub(b.displacement(rb), a.displacement(ra))
    rate = sub(b.velocity(rb), a.velocity(ra))
    f = [stiffness[i] * delta[i] + damping[i] * rate[i] + preload[i] for i in range(3)]
    apply_pair(a, ra, b, rb, delta, f)
    return f


def lateral_law_element(a: Body, b: Body, point, law):
    """A lateral force ``law(Δy)`` between a point of A and the same point of B; returns f on A."""
    ra, rb = sub(point, a.cg), sub(point, b.cg)
    delta = sub(b.displacement(rb), a.displacement(ra))
    f = [0, law(delta[1]), 0]
    apply_pair(a, ra, b, rb, delta, f)
    return f


def apply_pair(a: Body, ra, b: Body, rb, delta, f):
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
