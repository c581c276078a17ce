"""The vehicle's force elements, assembled like submodels (vehicle.md §3–5).

To add a force element: write one module beside these (``NAME``, ``SITE``,
``PARAMETERS``, ``apply``, ``quasi_static`` — see ``base``) and add it to
``ELEMENTS`` below.  The order here is the order in which forces are summed
on each body, site by site (``base.SITES``): per wheelset the axle boxes,
per bogie the secondary stage, then the car body, the frame, and the
wheel–rail contact, which needs every other force on the wheelset first.
"""

from __future__ import annotations

from . import aero_load, anti_roll, bodies, bump_stop, contact, frame, primary, secondary

ELEMENTS = (primary, secondary, bump_stop, anti_roll, aero_load, frame, contact)

__all__ = ["ELEMENTS", "bodies"]
