"""Line-level crosswind risk (line-risk.md): the vehicle's CWC surface, and the risk of a line from it.

``inputs`` holds the line, its sections and wind climates as plain typed
objects; ``surface`` builds the CWC surface over speed × wind angle × a_nc
through an executor and interpolates it; ``assess`` integrates the Weibull
wind climates against it, vectorised over sections and sectors.
"""

from .assess import LineRisk, assess_line, restricted_speeds
from .inputs import Line, Section, Threshold, WindClimate
from .surface import CwcSurface, content_key, surface_axes, surface_nodes

__all__ = ["CwcSurface", "Line", "LineRisk", "Section", "Threshold", "WindClimate", "assess_line", "content_key",
           "restricted_speeds", "surface_axes", "surface_nodes"]
