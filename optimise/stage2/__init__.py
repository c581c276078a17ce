"""Stage 2: constrained refinement of the aerodynamic curves over factor knots (calibration.md §4).

``knots`` defines the decision variables and their linear curve constraints,
``gp`` the per-point response models and their closed CasADi form, ``nlp``
the Ipopt problem, ``loop`` the verify loop that only ever reports simulated
values.
"""

from .knots import DEFAULT_KNOTS_DEG, KNOTTED, curve_constraints, knot_space, knotted_vehicle
from .loop import Stage2Result, Stage2Settings, refine

__all__ = ["DEFAULT_KNOTS_DEG", "KNOTTED", "Stage2Result", "Stage2Settings", "curve_constraints", "knot_space",
           "knotted_vehicle", "refine"]
