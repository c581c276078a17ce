"""The probabilistic CWC report: U_p with its interval beside the deterministic CWC, fragility curves, settings.

Built from plain data (cwc.csv's rows as values, the curves' plot data): reports import no method code.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from crosswind.optimise.results import column_tag, headline_probability
from crosswind.symbolic.parameters import Environment, Provenance, Vehicle
from crosswind.symbolic.wind import WindModel

from . import figures
from .cwc_report import fmt
from .latex import Report, Table
from .provenance import provenance_rows, provenance_table, run_rows

#: stochastic-wind.md §5: the p = 0.5 gust equivalent should lie within about this band of the deterministic CWC
RATIO_BAND = (0.85, 1.15)
#: outside this band the difference is a defect to find, not a setting to explain
DEFECT_BAND = (0.5, 1.5)


def curve_title(anc_ms2: float, wind_angle_deg: float, speed_kmh: float) -> str:
    return f"a_nc {anc_ms2:g} m/s², β_w {wind_angle_deg:g}°, {speed_kmh:g} km/h"


@dataclass(frozen=True)
class ProbabilisticReportData:
    run_name: str
    vehicle: Vehicle
    wind: WindModel  # the turbulent model
    twin: WindModel  # its Chinese-hat twin (the deterministic column)
    env: Environment
    rows: list[dict]  # cwc.csv's rows as values
    figures: dict[str, Path]
    settings: object  # ProbabilisticSettings: probabilities, realisations_per_point, seed, bootstrap_replicates
    which: str
    files: list[tuple[str, str]]
    data: list[tuple[str, str, Provenance]]  # (kind, name, provenance) of every input, the twin included
    summary: dict  # the run's to_json()
    executor: str
    targets: tuple[str, str]


def band_figure(rows: list[dict], probabilities: Sequence[float], vehicle: str, path: Path) -> Path:
    """Figure 2 layout: the gust-equivalent CWC at p = 0.5 (or the first p when 0.5 is not requested) with its
    95 % band, the deterministic CWC (Chinese-hat twin) and the RCWC."""
    p = headline_probability(probabilities)
    t = column_tag(p)

    def series(column: str) -> list[dict]:
        return [{**r, "cwc_ms": r[column]} for r in rows]

    def scaled(r: dict, bound: str):
        mean, gust = r[f"{t}_mean_ms"], r[f"{t}_gust_equivalent_ms"]
        return None if None in (mean, gust, r[f"{t}_{bound}_ms"]) or mean == 0 else r[f"{t}_{bound}_ms"] * gust / mean

    label = f"p = {p:g}, gust equivalent (95 % band)"
    band = [{**r, "low_ms": scaled(r, "low"), "high_ms": scaled(r, "high")} for r in rows]
    return figures.cwc_panels({label: series(f"{t}_gust_equivalent_ms"),
                               "deterministic CWC (Chinese-hat twin)": series("cwc_deterministic_ms")}, path,
                              f"{vehicle}: probabilistic CWC in a turbulent wind", bands={label: band})


def _ratio_text(r) -> str:
    return "--" if r is None else f"{r:.3f}"


def cwc_table(rows: list[dict], p: float, caption: str) -> Table:
    t = column_tag(p)
    return Table(caption, ["a_nc", "β_w", "speed", "mark", f"U_{p:g} [m/s]", "95 % interval", "gust eq.",
                           "deterministic", "ratio", "RCWC", "fit"],
                 [[f"{r['anc_ms2']:g}", f"{r['wind_angle_deg']:g}", f"{r['speed_kmh']:g}", r["mark"],
                   fmt(r[f"{t}_mean_ms"]), f"{fmt(r[f'{t}_low_ms'])} to {fmt(r[f'{t}_high_ms'])}",
                   fmt(r[f"{t}_gust_equivalent_ms"]), fmt(r["cwc_deterministic_ms"]),
                   _ratio_text(r["ratio_to_deterministic"]), fmt(r["rcwc_ms"]),
                   r["status"] if r["status"] != "ok" else "accepted" if r["fit_accepted"] else "REJECTED"]
                  for r in rows],
                 "rrrlrlrrrrl", [not _inside(r["ratio_to_deterministic"], RATIO_BAND) for r in rows])


def _inside(r, band) -> bool:
    return r is None or band[0] <= r <= band[1]


def drivers(wind: WindModel, env: Environment) -> list[str]:
    """The settings that move the probabilistic CWC most, with this run's values (why it differs)."""
    c = wind.constants() if hasattr(wind, "constants") else {}
    g = c.get
    return [
        f"Record length T = {g('record_s', math.nan):g} s: the maximum over a longer record is larger, so the "
        "probabilistic CWC falls as T grows (the exposed length T·V is what the probability refers to).",
        f"Turbulence intensity I_u = {g('turbulence_intensity', math.nan):g} and peak factor "
        f"A = {g('peak_factor', math.nan):g}: I_u sets σ_u = I_u·U; A·I_u sets the gust factor that converts "
        "U_p into a gust equivalent, so A moves the ratio directly.",
        f"Length scale L_u = {g('length_scale_m', math.nan):g} m and decay constants C_y = "
        f"{g('decay_constant', math.nan):g}, C_x = {g('decay_constant_along', math.nan):g}: they set how much "
        "of σ_u lies at the frequencies the car responds to and how well gusts are correlated over its length.",
        f"Evaluation points and admittance (admittance length {g('admittance_length_m', math.nan):g} m; 0 = "
        "off): averaging over the car or an admittance filter removes short gusts and raises the CWC.",
        f"The unloading limit {env.unloading_limit:g} and the {env.filter_hz:g} Hz filter are shared with the "
        "deterministic assessment, but the filter removes more of a turbulent record's short gusts than of the "
        "smooth Chinese hat, so a higher cut-off lowers the probabilistic CWC more than the deterministic one.",
    ]


def ratio_paragraph(rows: list[dict], p: float = 0.5) -> str:
    ratios = [r["ratio_to_deterministic"] for r in rows if r["ratio_to_deterministic"] is not None]
    if not ratios:
        return "No point has both a probabilistic and a deterministic CWC."
    if p != 0.5:  # the band of stochastic-wind.md §5 is about the median
        return (f"Ratio of the gust-equivalent CWC at p = {p:g} to the deterministic CWC: {min(ratios):.3f} to "
                f"{max(ratios):.3f} over {len(ratios)} points (the 0.85-1.15 band of stochastic-wind.md §5 is "
                "about p = 0.5, which this run did not request).")
    outside = [r for r in rows if not _inside(r["ratio_to_deterministic"], RATIO_BAND)]
    defect = [r for r in rows if not _inside(r["ratio_to_deterministic"], DEFECT_BAND)]
    text = (f"Ratio of the gust-equivalent probabilistic CWC to the deterministic CWC: {min(ratios):.3f} to "
            f"{max(ratios):.3f} over {len(ratios)} points (expected within about {RATIO_BAND[0]:g}-"
            f"{RATIO_BAND[1]:g}, stochastic-wind.md §5). ")
    if defect:
        text += (f"{len(defect)} points lie outside {DEFECT_BAND[0]:g}-{DEFECT_BAND[1]:g}: that is not a setting "
                 "to explain but a defect to look for (a fit REJECTED, a level plan that did not bracket p). ")
    if outside:
        where = "; ".join(curve_title(r["anc_ms2"], r["wind_angle_deg"], r["speed_kmh"]) for r in outside)
        return text + (f"Outside the band at {len(outside)} points ({where}); the settings of the next section, "
                       "with this run's values, are what drives the difference.")
    return text + "Every point lies inside the band; the settings below would move it."


def settings_rows(d: ProbabilisticReportData) -> list[list[str]]:
    s = d.settings
    return [["turbulent wind", f"{d.wind.name}: {d.wind.describe()}"],
            ["deterministic column", f"{d.twin.name}: {d.twin.describe()}"],
            ["probabilities", ", ".join(f"{p:g}" for p in s.probabilities)],
            ["realisations per point", f"{s.realisations_per_point} (pilot levels of 16 bracket p, then batches "
                                       "of 16 at the fitted crossing)"],
            ["base seed", f"{s.seed}: realisation (seed, point, level, index) is the same on any executor"],
            ["intervals", f"percentile bootstrap, {s.bootstrap_replicates} replicates, resampled within levels"],
            ["fragility model", "Gumbel maxima, location and log-scale linear in U, maximum likelihood; one "
                                "pooled Kolmogorov-Smirnov test at 5 %"],
            ["aerodynamic admittance", "off" if getattr(d.wind, "admittance_length_m", 0.0) <= 0 else "on"],
            ["points", d.which], ["unloading limit", f"{d.env.unloading_limit:g}"]]


def probabilistic_report(d: ProbabilisticReportData) -> Report:
    s = d.summary
    p = headline_probability(d.settings.probabilities)
    calibration = [r for r in d.rows if str(r["mark"]).startswith("C")] or d.rows
    prov, warnings = provenance_rows(d.data)
    run = run_rows({"executor": d.executor, "wall time": f"{s['wall_s']:.1f} s ({s['computed']} points computed "
                    f"now, {s['points'] - s['computed']} resumed)", "records simulated": str(s["simulations"]),
                    "deterministic simulations": str(s["deterministic_simulations"])})
    verdict = (f"{s['points']} points, {s['failed']} without a probabilistic CWC; {s['simulations']} turbulent "
               f"records of {d.wind.constants().get('record_s', math.nan):g} s assessed.")
    curves = ([(d.figures["fragility"], "Fragility curves: the fitted P(U) (line), the empirical fraction per "
                "level with its 95 % Wilson interval (squares), U_p with its bootstrap interval (red).")]
              if "fragility" in d.figures else [])
    return Report(
        title=f"Probabilistic characteristic wind curves: {d.vehicle.name}",
        subtitle=f"run '{d.run_name}' in the turbulent wind '{d.wind.name}' against '{d.targets[0]}' "
                 f"({d.targets[1]})", warnings=warnings,
        sections=[
            ("Summary", [verdict, ratio_paragraph(d.rows, p),
                         cwc_table(calibration, p, "Probabilistic CWC at the calibration points")]),
            ("What drives the difference", ["\n\n".join(drivers(d.wind, d.env))]),
            ("Characteristic wind curves", [(d.figures["cwc"], "Gust-equivalent probabilistic CWC with its 95 % "
                                             "band (an arrowhead marks the finite end of an interval that is open at "
                                             "the other: bootstrap replicates without a crossing), the deterministic "
                                             "CWC of the same A, I_u and C, and the RCWC.")]),
            ("Fragility curves", curves or ["No point has a fragility curve."]),
            ("Settings and data provenance", [Table("Settings", ["item", "value"], settings_rows(d), "lp{13cm}"),
                                              Table("Input files", ["what", "path"], [list(f) for f in d.files],
                                                    "lp{13cm}"), provenance_table(prov)]),
            ("All points", [cwc_table(d.rows, p, "All computed points")]),
            ("Run information", [Table("Run", ["item", "value"], run, "lp{12cm}")]),
        ])
