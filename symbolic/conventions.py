"""Sign conventions of the whole model — the one place they are fixed.

Track-following frame, moving with the vehicle:

* ``x`` points forward (direction of travel);
* ``y`` points **leeward**: the direction the crosswind pushes the vehicle.
  In a curve the wind blows towards the outside (method.md §4), so ``y`` also
  points to the outside of the curve;
* ``z`` points up, normal to the (canted) track plane.

The frame is right-handed, so small rotations follow the right-hand rule:
roll ``phi`` about ``x``, pitch ``theta`` about ``y``, yaw ``psi`` about ``z``.
With these axes a *leeward* overturning roll is a **negative** roll angle
(a point above the axis moves by ``phi × r`` = ``-phi·z`` in ``y``), a nose-up
pitch is a negative pitch angle and a nose-leeward yaw is a positive yaw.

Wheels: side ``a`` sits at ``y = +b0`` (leeward, outer rail in a curve) and
side ``b`` at ``y = -b0`` (windward, inner rail).  Windward wheels are the
``b`` wheels; unloading is computed from them.

The aerodynamic coefficient tables follow the usual wind-tunnel signs
(data.md §3): C_Fy positive leeward, C_Fz positive upward, C_Mx positive
overturning towards leeward, C_My positive nose up, C_Mz positive turning the
nose leeward.  ``AERO_LOAD_SIGN`` maps them onto the frame above.
"""

from __future__ import annotations

#: index of the windward wheel within a wheelset's (a, b) pair
WINDWARD_SIDE = 1
#: lateral coordinate sign of the (a, b) wheels: a at +b0, b at -b0
SIDE_SIGN = (+1.0, -1.0)

#: order of the aerodynamic loads passed between wind and vehicle blocks
AERO_LOADS = ("F_y", "F_z", "M_x", "M_y", "M_z")
#: order of the coefficient curves in tables and scale factors
COEFFICIENTS = ("C_Fx", "C_Fy", "C_Fz", "C_Mx", "C_My", "C_Mz")

#: frame sign of each load given the tunnel sign of its coefficient.
#: F_y = +q·A·C_Fy (leeward = +y); F_z = +q·A·C_Fz (lift = +z);
#: M_x = -q·A·d·C_Mx (leeward overturning is a negative x moment);
#: M_y = -q·A·d·C_My (nose up is a negative y moment);
#: M_z = +q·A·d·C_Mz (nose leeward is a positive z moment).
AERO_LOAD_SIGN = {"F_y": +1.0, "F_z": +1.0, "M_x": -1.0, "M_y": -1.0, "M_z": +1.0}
#: coefficient that drives each load
AERO_LOAD_COEFFICIENT = {"F_y": "C_Fy", "F_z": "C_Fz", "M_x": "C_Mx", "M_y": "C_My", "M_z": "C_Mz"}
#: loads that are moments (they carry the reference length d)
AERO_MOMENTS = ("M_x", "M_y", "M_z")

#: standard gravity [m/s²]
GRAVITY_MS2 = 9.81
