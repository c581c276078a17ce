"""Moved: the calibration report's sections live in ``crosswind.reports.calibration`` (one module per section).

Kept for the input layer's screening reader, which names ``ScreeningSummary`` here.
"""

from .calibration import ScreeningSummary

__all__ = ["ScreeningSummary"]
