"""Every section of the calibration reports, built from the optimisers' records (``crosswind.optimise.results``)
and plain data; the application only chooses which report a run gets.

One module per section: ``screening``, ``stage1``, ``stage2``, ``validation``,
``gradient``; ``tables`` holds the tables they share (responses y_k, CWCs at
the calibration points, parameters), ``context`` the inputs every report
names and the report around the sections, ``pipeline`` the report of the
whole two-stage calibration.
"""

from .context import CalibrationContext, CalibrationReportData, calibration_report
from .gradient import GradientFacts, gradient_convergence, gradient_report, gradient_section
from .pipeline import PipelineFacts, pipeline_report
from .screening import ScreeningSummary, screening_section, screening_table_tex
from .stage1 import Stage1Facts, stage1_report, stage1_section
from .stage2 import Stage2Facts, stage2_section
from .tables import VariableRow, final_parameters_table, response_rows, variable_rows
from .validation import condition_extremes, validation_section

__all__ = ["CalibrationContext", "CalibrationReportData", "GradientFacts", "PipelineFacts", "ScreeningSummary",
           "Stage1Facts", "Stage2Facts", "VariableRow", "calibration_report", "condition_extremes",
           "final_parameters_table", "gradient_convergence", "gradient_report", "gradient_section", "pipeline_report",
           "response_rows", "screening_section", "screening_table_tex", "stage1_report", "stage1_section",
           "stage2_section", "validation_section", "variable_rows"]
