"""The reference-check report: does the interoperable (reference) vehicle bound a fleet of compliant variants?

Figures and the PDF from plain data: the risk ratio (largest variant over
reference) along the line, the surface nodes where variants are weaker than
the reference, and the tables.  Numbers that decide "bounded" are printed
with enough digits that a ratio above 1 never reads as 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from crosswind.symbolic.parameters import Provenance
from matplotlib.figure import Figure

from .adversary_report import AdversaryReportData, adversary_blocks
from .figures import _save
from .latex import Report, Table
from .provenance import provenance_rows, provenance_table, run_rows

#: ratios are drawn clipped to this range on the log axis (inf at the top, 0 at the bottom)
RATIO_RANGE = (1e-3, 1e3)
#: most rows of the per-section table in the PDF (the full table stays in reference-check.csv)
MAX_ROWS = 400


def ratio_text(ratio: float) -> str:
    """A ratio with as many digits as it takes to tell it from 1 (never '1.00' for 1.0004)."""
    if ratio is None or ratio != ratio:
        return "--"
    if ratio == float("inf"):
        return "inf"
    for digits in range(3, 16):
        text = f"{ratio:.{digits}g}"
        if (float(text) > 1.0) == (ratio > 1.0) and (float(text) < 1.0) == (ratio < 1.0):
            return text
    return repr(ratio)


def _p(v) -> str:
    return "--" if v is None or v != v else f"{v:.3e}"


def ratio_along_line(from_km, to_km, ratio, unassessed, path: Path, title: str = "") -> Path:
    """Largest variant's probability over the reference's per section, both directions, on a log axis.

    Above 1 the reference does not bound the fleet there; ``ratio`` (2, n)
    is inf where the reference's probability is 0 and a variant's is not,
    NaN where both are 0; unassessed section-directions are shaded.
    """
    lo, hi = RATIO_RANGE
    fig = Figure(figsize=(13, 4.8))
    ax = fig.subplots()
    for d, (name, color) in enumerate((("up", "tab:red"), ("down", "tab:blue"))):
        r = np.asarray(ratio[d], float)
        shown = np.clip(np.where(np.isnan(r), np.nan, np.where(np.isinf(r), hi, r)), lo, hi)
        x = np.column_stack([from_km, to_km]).ravel()
        ax.plot(x, np.repeat(shown, 2), color=color, lw=1.6, label=f"{name}: max variant / reference")
        inf = np.isinf(r)
        if inf.any():
            ax.plot(0.5 * (np.asarray(from_km) + np.asarray(to_km))[inf], np.full(inf.sum(), hi), "^", color=color,
                    label=f"{name}: reference 0, a variant > 0")
    for d in range(2):
        for a, b in zip(np.asarray(from_km)[unassessed[d]], np.asarray(to_km)[unassessed[d]]):
            ax.axvspan(a, b, color="0.85", zorder=0)
    ax.axhline(1.0, color="k", ls="--", lw=1, label="1: reference bounds below")
    ax.set_yscale("log")
    ax.set_ylim(lo, hi * 1.5)
    ax.set_xlabel("chainage [km]")
    ax.set_ylabel("p variant / p reference")
    ax.set_title(title + " (grey: not assessed)", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return _save(fig, path)


def weaker_map(speeds_kmh, angles_deg, ancs_ms2, weaker_count, worst_difference_ms, variants: int, path: Path,
               title: str = "") -> Path:
    """One map per a_nc over speed × β_w: how many variants have a lower CWC than the reference at each node,
    the largest shortfall [m/s] written in the cell."""
    n = len(ancs_ms2)
    fig = Figure(figsize=(5.2 * n + 1.2, 4.6))
    axes = fig.subplots(1, n, squeeze=False).ravel()
    mesh = None
    for k, ax in enumerate(axes):
        z = np.asarray(weaker_count[k], float)
        mesh = ax.pcolormesh(angles_deg, speeds_kmh, np.ma.masked_equal(z, 0), shading="nearest", cmap="Reds",
                             vmin=0, vmax=max(variants, 1))
        for j, s in enumerate(speeds_kmh):
            for i, b in enumerate(angles_deg):
                if z[j, i] > 0:
                    ax.text(b, s, f"{worst_difference_ms[k][j, i]:.2f}", ha="center", va="center", fontsize=5)
        ax.set_title(f"a_nc = {ancs_ms2[k]:g} m/s²" + (" (straight track)" if ancs_ms2[k] == 0 else ""), fontsize=9)
        ax.set_xlabel("wind angle β_w [deg]")
        ax.set_ylabel("speed [km/h]")
        if not z.any():
            ax.text(0.5, 0.5, "no variant weaker here", transform=ax.transAxes, ha="center", va="center",
                    fontsize=9, color="0.4")
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes), label=f"variants weaker than the reference (of {variants})")
    fig.suptitle(title + " — numbers: largest CWC shortfall [m/s]", fontsize=10)
    return _save(fig, path)


@dataclass(frozen=True)
class ReferenceCheckReportData:
    line_name: str
    reference: str
    provenance: list[tuple[str, str, Provenance]]
    files: list[tuple[str, str]]
    rows: list[dict]  # reference-check.csv's rows
    variants: list[dict]  # per draw: index, status, reason, distance, name (compliant ones)
    requested: int
    bounded_fraction: float | None
    worst_ratio: float | None
    worst_section: dict | None
    unassessed: int
    weaker: list[dict]  # per variant: name, nodes weaker, largest shortfall and where
    figures: dict[str, Path]
    margin_ms: float
    required_points: int
    wall_s: float
    extra_run_rows: dict[str, str] = field(default_factory=dict)
    adversary: AdversaryReportData | None = None  # `--adversary N`: the weakest compliant train found
    fleet: list[dict] = field(default_factory=list)  # `--fleet FILE...`: each user vehicle's compliance check


def fleet_blocks(d: ReferenceCheckReportData) -> list:
    """Each user vehicle's compliance at the required points: only the compliant ones are in the comparison."""
    joined = sum(f["compliant"] == "yes" for f in d.fleet)
    return [f"{len(d.fleet)} user vehicles checked at the {d.required_points} required points (CWC ≥ RCWC at every "
            f"one): {joined} compliant, in the comparison beside the variants; {len(d.fleet) - joined} not compliant, "
            "counted for nothing.",
            Table("User vehicles", ["vehicle", "compliant", "passing", "worst margin [m/s]", "failing points"],
                  [[f["vehicle"], f["compliant"], f"{f['passing']} of {f['required_points']}",
                    f["worst_margin_ms"] or "--", f["failing_points"] or "--"] for f in d.fleet], "llrrp{6cm}")]


def summary_blocks(d: ReferenceCheckReportData) -> list:
    compliant = [v for v in d.variants if v["status"] == "compliant"]
    assessed = len(d.rows) - d.unassessed
    bounded = sum(r["bounded"] == "yes" for r in d.rows)
    frac = "--" if d.bounded_fraction is None else ratio_text(d.bounded_fraction)  # never '1' for 0.9999996
    out = [f"{len(compliant)} compliant variants of {d.requested} requested ({len(d.variants)} draws tried, "
           f"{len(d.variants) - len(compliant)} replaced), each with CWC ≥ RCWC + {d.margin_ms:g} m/s at the "
           f"{d.required_points} required points of the table.",
           f"The reference '{d.reference}' bounds every variant in {bounded} of {assessed} assessed "
           f"section-directions (fraction {frac}); {d.unassessed} section-directions are not assessed (some wind "
           "sector touches a surface node without a CWC) and are counted apart, never as bounded."]
    if d.worst_section is not None:
        w = d.worst_section
        out.append(f"Worst ratio (largest variant's probability per passage over the reference's): "
                   f"{ratio_text(d.worst_ratio)} at km {w['from_km']:g}-{w['to_km']:g} {w['direction']} "
                   f"(variant {w['variant']}; reference p = {_p(w['reference_p'])}, variant p = {_p(w['variant_p'])}).")
    failing = [r for r in d.rows if r["bounded"] == "no"]
    if failing:
        out.append(Table(f"Section-directions where a variant's risk exceeds the reference's ({len(failing)})",
                         ["km", "dir.", "p reference", "p max variant", "variant", "ratio"],
                         [[f"{r['from_km']:g}-{r['to_km']:g}", r["direction"], _p(r["reference_p_per_passage"]),
                           _p(r["max_variant_p_per_passage"]), r["worst_variant"], ratio_text(r["ratio"])]
                          for r in failing[:MAX_ROWS]], "llrrlr"))
    return out


def weaker_table(d: ReferenceCheckReportData) -> Table | str:
    if not any(w["nodes"] for w in d.weaker):
        return "No compliant variant has a lower CWC than the reference at any surface node."
    body = [[w["name"], str(w["nodes"]), f"{w['worst_shortfall_ms']:.2f}" if w["nodes"] else "--",
             w["where"] if w["nodes"] else "--"] for w in d.weaker]
    return Table("Surface nodes (speed, wind angle, a_nc) where a compliant variant is weaker than the reference",
                 ["variant", "nodes weaker", "largest shortfall [m/s]", "there"], body, "lrrl")


def draws_table(d: ReferenceCheckReportData) -> Table:
    body = [[str(v["index"]), v.get("name") or "--", v["status"],
             "--" if v["distance"] != v["distance"] else f"{v['distance']:.4f}", v["reason"]] for v in d.variants]
    return Table("Every draw tried (replaced draws included)", ["draw", "variant", "status", "distance", "reason"],
                 body, "rllrp{9cm}", [v["status"] != "compliant" for v in d.variants])


def rows_table(d: ReferenceCheckReportData) -> Table:
    rows = d.rows[:MAX_ROWS]
    body = [[f"{r['from_km']:g}-{r['to_km']:g}", r["direction"], f"{r['speed_kmh']:g}", _p(r["reference_p_per_passage"]),
             _p(r["max_variant_p_per_passage"]), r["worst_variant"] or "--", ratio_text(r["ratio"]), r["bounded"]]
            for r in rows]
    return Table("Every section-direction" + (f" (first {MAX_ROWS} of {len(d.rows)})" if len(d.rows) > MAX_ROWS else ""),
                 ["km", "dir.", "km/h", "p reference", "p max variant", "variant", "ratio", "bounded"], body,
                 "llrrrlrl", [r["bounded"] == "no" for r in rows])


def limits() -> list[str]:
    return [
        "The variants are drawn in the calibration file's bounds (illustrative fleet ranges) and moved to the "
        "nearest vehicle meeting the table at its required points; they are not real trains. The fleet is the "
        "calibration file's parameter family inside its bounds: a real train outside it is not covered.",
        "An adversary is the worst compliant vehicle a local search found from the worst variants, not a proof "
        "that none is worse: a ratio at most 1 after the adversary is evidence, not a guarantee.",
        "Compliance is checked only at the table's required points; the line risk integrates the whole CWC "
        "surface. A variant weaker than the reference between the table's points is exactly what this check "
        "looks for: it is compliant and still riskier there.",
        "The risk model is line-risk.md's: one wind state per passage, Weibull climates, the surface interpolated "
        "linearly; the same assumptions hold for the reference and every variant.",
        "A section-direction is bounded when no variant's probability per passage exceeds the reference's, with no "
        "tolerance; where the reference's probability is 0 only if every variant's is 0 too. A section-direction "
        "with a wind sector touching a surface node without a CWC (beyond the coefficient table) is not assessed "
        "and counted apart, never as bounded; the bounded fraction is over the assessed ones."]


def reference_check_report(d: ReferenceCheckReportData) -> Report:
    prov_rows, warnings = provenance_rows(d.provenance)
    figures = [(d.figures["ratio_along_line"], "Largest variant's probability per passage over the reference's, "
                "along the line (above 1: not bounded)."),
               (d.figures["weaker_surface"], "Where on the CWC surface compliant variants are weaker than the "
                "reference (number of variants per node, largest shortfall in m/s).")]
    run = run_rows({"wall time": f"{d.wall_s:.1f} s", **d.extra_run_rows})
    return Report(
        title=f"Reference check: {d.line_name}", subtitle=f"reference '{d.reference}' against {d.requested} "
        "compliant variants", warnings=warnings,
        sections=[("Summary", summary_blocks(d)), ("Figures", figures),
                  *([("The weakest compliant train found", adversary_blocks(d.adversary))] if d.adversary else []),
                  *([("User vehicles (--fleet)", fleet_blocks(d))] if d.fleet else []),
                  ("Where variants are weaker", [weaker_table(d)]),
                  ("What the check shows and what it does not", limits()),
                  ("Inputs and data provenance", [Table("Input files", ["item", "path"], [list(f) for f in d.files],
                                                        "lp{13cm}"), provenance_table(prov_rows)]),
                  ("Every section-direction", [rows_table(d)]), ("Draws", [draws_table(d)]),
                  ("Run information", [Table("Run", ["item", "value"], run, "lp{12cm}")])])


__all__ = ["ReferenceCheckReportData", "ratio_along_line", "ratio_text", "reference_check_report", "weaker_map"]
