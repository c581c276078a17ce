"""The report of `calibrate --stage all`: screening, stage 1, stage 2, validation and the final parameters."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from crosswind.symbolic.cwc_table import CwcPoint
from crosswind.symbolic.parameters import Vehicle

from .context import CalibrationContext, CalibrationReportData, report_data
from .screening import ScreeningSummary, screening_section
from .stage1 import Stage1Facts, stage1_section
from .stage2 import Stage2Facts, stage2_section
from .tables import final_parameters_section
from .validation import validation_section


@dataclass(frozen=True)
class PipelineFacts:
    screening: ScreeningSummary
    stage1: Stage1Facts
    stage2: Stage2Facts
    tables: dict[str, Sequence[CwcPoint]]  # label -> that vehicle's CWC at every grid point
    vehicles: dict[str, Vehicle]  # label -> vehicle (nominal, stage 1, stage 2)
    final_values: Mapping[str, float]  # every candidate's value on the final vehicle
    stages: dict[str, dict]  # per stage: wall_s, simulations, main_process_share, skipped
    wall_s: float
    vehicle_file: Path
    run_file: Path


def _stage_text(stages: dict[str, dict]) -> str:
    return "; ".join(f"{name}: {s['wall_s']:.1f} s, {s['simulations']} simulations, main-process share "
                     f"{s['main_process_share']:.2f}{' (complete results reused)' if s['skipped'] else ''}"
                     for name, s in stages.items())


def pipeline_report(ctx: CalibrationContext, p: PipelineFacts, out_dir: Path) -> CalibrationReportData:
    """The whole calibration's report; the validation figures are written into ``out_dir``."""
    sections = [screening_section(p.screening), stage1_section(ctx, p.stage1), stage2_section(ctx, p.stage2),
                validation_section(p.tables, p.vehicles, out_dir, ctx.targets, p.stage2.max_change),
                final_parameters_section(ctx.variables, p.final_values, set(p.stage1.active),
                                         list(p.stage2.coefficients))]
    return report_data(
        ctx, sections,
        {"wall time": f"{p.wall_s:.1f} s", "stages": _stage_text(p.stages), "final vehicle": str(p.vehicle_file),
         "run file": str(p.run_file)},
        f"screening, stage 1, stage 2 and validation of '{ctx.baseline}' against '{ctx.targets}'")
