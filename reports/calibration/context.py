"""What every calibration report knows of its inputs, and the report around the sections."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..latex import Report, Table
from ..provenance import provenance_rows, provenance_table, run_rows


@dataclass(frozen=True)
class CalibrationContext:
    """The calibration's inputs as plain data: names, provenance of every input file, the calibration points
    (objects with ``point`` and ``gust_peak_ms``) and the candidate variables (objects with ``name``,
    ``lower``, ``nominal``, ``upper``, ``rule``)."""

    name: str  # the calibration
    baseline: str  # the baseline vehicle
    targets: str  # the target set
    data: list[tuple]  # (kind, name, Provenance) of every input
    points: Sequence = ()
    variables: Sequence = ()


@dataclass(frozen=True)
class CalibrationReportData:
    name: str
    baseline: str
    targets: str
    data: list[tuple]  # (kind, name, Provenance) of every input
    sections: list[tuple[str, list]]  # stage sections in order (screening, stage 1, ...)
    run: dict[str, str] = field(default_factory=dict)
    subtitle: str = ""


def report_data(ctx: CalibrationContext, sections: list[tuple[str, list]], run: dict[str, str],
                subtitle: str) -> CalibrationReportData:
    return CalibrationReportData(ctx.name, ctx.baseline, ctx.targets, ctx.data, sections, run, subtitle)


def calibration_report(d: CalibrationReportData) -> Report:
    prov_rows, warnings = provenance_rows(d.data)
    warnings.append("the calibrated vehicle itself is marked illustrative: it is fitted to illustrative targets.")
    sections = list(d.sections) + [
        ("Data provenance", [provenance_table(prov_rows)]),
        ("Run information", [Table("Run", ["item", "value"], run_rows(d.run), "lp{13cm}")]),
    ]
    return Report(f"Interoperable vehicle calibration: {d.name}",
                  d.subtitle or f"on '{d.baseline}' against '{d.targets}'", warnings, sections)
