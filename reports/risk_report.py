"""The line-risk report: provenance box, summary, figures, method and assumptions, per-section table."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from crosswind.symbolic.parameters import Provenance

from .latex import Report, ReportFiles, Table, build
from .provenance import fmu_run_rows, provenance_rows, provenance_table, run_rows, vehicle_data

#: rows of the summary's "worst sections" table
WORST_ROWS = 8
#: most rows of the per-section table (a long line's full table stays in risk.csv)
MAX_SECTION_ROWS = 400


@dataclass(frozen=True)
class RiskReportData:
    """Everything the risk report shows, as plain data (rows as risk.csv holds them)."""

    line_name: str
    vehicle: str
    compare: str | None
    provenance: list[tuple[str, str, Provenance]]
    files: list[tuple[str, str]]
    rows: list[dict]
    threshold: str | None
    threshold_per: str | None
    line_annual_exceedances: float
    compare_annual_exceedances: float | None
    figures: dict[str, Path]
    not_assessed: list[tuple]  # (cant, a_nc, speed, angle, status)
    compare_not_assessed: list[tuple]
    gust_factors: list[tuple[str, float, str, str]]  # (climate, G, source, status)
    floor_kmh: float
    bracket_top_ms: float
    surface_nodes: int
    computed: int
    wall_s: float
    executor: str
    extra_run_rows: dict[str, str] = field(default_factory=dict)
    fragility: FragilityReportData | None = None


@dataclass(frozen=True)
class FragilityReportData:
    """The `risk --fragility` section: the turbulent wind, the reduced nodes, both line totals."""

    wind: str
    wind_description: str
    wind_status: str
    record_s: float
    gust_factor: float
    nodes: list[dict]  # one per reduced node: a_nc, speed, angle, deterministic CWC, ratio, spread, status ...
    line_annual_exceedances: float
    realisations_per_node: int
    low_tail_p: float
    simulations: int
    computed: int
    wall_s: float
    listed_factor: float = 10.0


def _p(v) -> str:
    return "--" if v is None or v != v else f"{v:.2e}"


def _km(r: dict) -> str:
    return f"{r['from_km']:g}-{r['to_km']:g}"


def _speed(r: dict) -> str:
    if r["restriction"] == "restricted":
        gap = r["restricted_unassessed_sectors"]
        return f"{r['restricted_speed_kmh']:g}" + (f" ({gap} sectors n.a.)" if gap else "")
    return {"not met at the floor": "below floor", "none needed": "--"}.get(r["restriction"], "")


def worst_table(d: RiskReportData) -> Table:
    rows = sorted(d.rows, key=lambda r: -r["p_per_passage"])[:WORST_ROWS]
    header = ["km", "dir.", "speed", "a_nc", "exposure", "barrier", "worst sector", "β_w", "CWC [m/s]",
              "p per passage", "per year"]
    body = [[_km(r), r["direction"], f"{r['speed_kmh']:g}", f"{r['anc_ms2']:g}", f"{r['exposure']:g}",
             f"{r['barrier']:g}", f"{r['worst_sector_from_deg']:g}°", f"{r['worst_wind_angle_deg']:g}°",
             f"{r['worst_cwc_ms']:.1f}", _p(r["p_per_passage"]), _p(r["exceedances_per_year"])] for r in rows]
    return Table(f"The {len(rows)} worst sections and directions (vehicle '{d.vehicle}')", header, body,
                 "lllrrrrrrrr")


def over_table(d: RiskReportData) -> Table | str:
    key = "p_per_passage" if d.threshold_per == "passage" else "exceedances_per_year"
    rows = [r for r in d.rows if r["restriction"] in ("restricted", "not met at the floor")]
    if not rows:
        return f"No section exceeds the threshold ({d.threshold})."
    body = [[_km(r), r["direction"], f"{r['speed_kmh']:g}", _p(r[key]), _speed(r)] for r in rows]
    return Table(f"Sections over the threshold {d.threshold} and their restricted speeds (10 km/h steps, floor "
                 f"{d.floor_kmh:g} km/h)", ["km", "direction", "line speed", key.replace("_", " "),
                                            "restricted speed"], body, "llrrr")


def section_table(d: RiskReportData) -> Table:
    header = ["km", "dir.", "km/h", "a_nc", "curve", "bearing", "exp.", "barr.", "sector", "β_w", "CWC", "p",
              "p w/o barrier", "per year", "n.a."]
    if d.compare:
        header += ["p compared", "ratio"]
    rows = d.rows
    caption = "Every section and direction (n.a.: wind sectors not assessed)"
    if len(rows) > MAX_SECTION_ROWS:
        keep = set(map(id, sorted(rows, key=lambda r: -r["p_per_passage"])[:MAX_SECTION_ROWS]))
        rows = [r for r in rows if id(r) in keep]
        caption = (f"The {MAX_SECTION_ROWS} section-directions of highest probability, of {len(d.rows)} (all of "
                   "them in risk.csv; n.a.: wind sectors not assessed)")
    body = []
    for r in rows:
        row = [_km(r), r["direction"], f"{r['speed_kmh']:g}", f"{r['anc_ms2']:g}", r["curve"],
               f"{r['bearing_deg']:g}", f"{r['exposure']:g}", f"{r['barrier']:g}", f"{r['worst_sector_from_deg']:g}",
               f"{r['worst_wind_angle_deg']:g}", f"{r['worst_cwc_ms']:.1f}", _p(r["p_per_passage"]),
               _p(r["p_per_passage_without_barrier"]), _p(r["exceedances_per_year"]), str(r["unassessed_sectors"])]
        if d.compare:
            ratio = r["p_ratio_compare"]
            row += [_p(r["p_per_passage_compare"]), "--" if ratio != ratio else f"{ratio:.3g}"]
        body.append(row)
    return Table(caption, header, body, "l" * len(header))


def assumptions(d: RiskReportData) -> list[str]:
    g = "; ".join(f"climate '{n}': G = {v:.3g} from the {src} ({st})" for n, v, src, st in d.gust_factors)
    return [
        "Per sector s of the wind climate (the wind from θ_s), the local gust peak is c·ū with c = exposure × "
        "barrier × G and ū Weibull(A_s, k_s); the probability per passage is p = sum over s of f_s·exp(-(CWC/(c·A_s))^k_s), "
        "the CWC taken at the section's speed, the wind angle β_w = |θ_s - heading| and the a_nc below.",
        f"Gust factor (gust peak over mean wind): {g}.",
        "One independent wind state per passage (an assumption): successive trains are not correlated.",
        "a_nc: the section's value when the wind pushes the train towards the outside of the curve, 0 (the "
        "straight-track CWC) otherwise: conservative, since the cant's inward tilt then helps the vehicle.",
        "The vehicle's coefficients (a leading car's) are used for both travel directions: an assumption.",
        "Below β_w = 10° or above 170° a gust cannot overturn the vehicle at a finite speed within the bracket: "
        "no CWC, probability 0.",
        f"Surface nodes below the limit at the bracket top use the bracket top ({d.bracket_top_ms:g} m/s), a lower "
        "bound of the CWC (conservative); nodes beyond the coefficient table's yaw range are not assessed: a "
        "sector touching one counts 0, a non-conservative gap listed below, not a zero risk.",
        "Interpolation on the surface: linear in speed and β_w, linear between the computed a_nc values. A "
        "restricted speed keeps the curve's radius and cant: a_nc falls with the square of the speed "
        "(not below 0). Sectors not assessed at a restricted speed count 0 there; their number is given beside "
        "the speed (n.a.): such a restriction rests partly on the gap.",
        "Expected exceedances per year: trains per year × p, per direction; line totals sum sections and "
        "directions."]


def not_assessed_table(nodes: list[tuple], vehicle: str) -> Table | str:
    """One row per (cant, a_nc, speed): the wind angles not assessed there."""
    if not nodes:
        return f"Every surface node of '{vehicle}' was assessed."
    grouped: dict[tuple, list] = {}
    for c, a, s, b, st in nodes:
        grouped.setdefault((c, a, s, st), []).append(b)
    body = [[f"{c * 1000:g}", f"{a:g}", f"{s:g}", ", ".join(f"{b:g}" for b in sorted(angles)), st]
            for (c, a, s, st), angles in grouped.items()]
    return Table(f"Surface nodes of '{vehicle}' not assessed ({len(nodes)}): a non-conservative gap",
                 ["cant [mm]", "a_nc", "speed [km/h]", "β_w [deg]", "status"], body, "rrrp{5cm}l")


def fragility_method(f: FragilityReportData) -> list[str]:
    with_curves = sum(n["status"] == "ok" for n in f.nodes)
    return [
        f"Beside the gust-factor result, the risk from fragility curves of the turbulent wind '{f.wind}' "
        f"({f.wind_status}): {f.wind_description}. Per sector the probability per passage is f_s times the integral "
        "of P(max ΔQ/Q0 > limit | U) over the Weibull distribution of the local mean wind U = exposure × barrier × ū "
        "(no gust factor: the turbulence is in the records; the line file's exposure, a gust speed-up, is applied "
        "to the mean wind as well: an assumption; a climate file's own G does not enter this result). The "
        "gust-factor result beside it is computed with the "
        f"turbulent wind's Chinese-hat twin (the same A, I_u and C; G = {f.gust_factor:.3g}), so the two differ "
        "only by the wind model's randomness, not by its constants.",
        f"APPROXIMATION: full curves only at {with_curves} of {len(f.nodes)} reduced nodes of the CWC surface (a "
        "tensor sub-grid: a_nc 0 and the largest used, the speeds nearest the lowest and highest line speed, wind "
        "angles spread over those with a deterministic CWC); every other point of the line gets the curve of its "
        "neighbours carried through the ratio of probabilistic to deterministic CWC and the fitted spread: the "
        "mean wind at each probability over the deterministic CWC's mean wind û/G, interpolated linearly in speed, "
        "β_w and a_nc, probability by probability, times the point's own û/G from the surface. Outside the "
        "reduced nodes' range the nearest nodes' ratios are used (no extrapolation of the ratios).",
        f"Each curve: a Gumbel fit of the record maxima with location and log-scale linear in U, levels reaching "
        f"down to P = {f.low_tail_p:g} or so ({f.realisations_per_node} records per node). Below the lowest simulated "
        "level the curve is an extrapolation: the location continued linearly in U, the scale falling in proportion "
        "to U from its value at the lowest level (the turbulence σ_u = I_u·U scales the fluctuation; the fit's "
        "exponential scale trend, fitted over a narrow range, is not continued), so P vanishes as U does. Where a "
        "section's probability is far below the curves' lowest levels (p per passage well under 1e-8) its result "
        "rests mostly on this extrapolation; the share is in risk.csv (fragility_extrapolated_share) and in the "
        "reasons below. A node whose fitted location does not rise with U is not used.",
        f"Record length: a record covers T·V metres (T = {f.record_s:g} s); a section of length L gets "
        "1 - (1 - P_record(U))^(L/(T·V)) given the wind U (records independent given U, one wind state per "
        "passage), then integrated over the climate. The gust-factor method has no length: one gust per passage.",
        "Speed restrictions, barriers' comparison and a compared vehicle stay gust-factor results."]


def fragility_listed(d: RiskReportData) -> Table | str:
    f = d.fragility
    rows = [r for r in d.rows if _far(r["p_per_passage"], r["p_per_passage_fragility"], f.listed_factor)]
    if not rows:
        return f"No section-direction has the two risk figures more than a factor {f.listed_factor:g} apart."
    body = [[_km(r), r["direction"], _p(r["p_per_passage"]), _p(r["p_per_passage_fragility"]),
             _ratio(r["p_per_passage"], r["p_per_passage_fragility"]), r["fragility_reason"]] for r in rows]
    return Table(f"Section-directions whose two risk figures differ by more than a factor {f.listed_factor:g}, and "
                 "why (the factor that moves most of median shift × spread × record length)",
                 ["km", "dir.", "p gust factor", "p fragility", "ratio", "reason"], body, "llrrrp{8.5cm}")


def _far(p_gust: float, p_frag: float, factor: float) -> bool:
    if p_gust <= 0 or p_frag <= 0:
        return (p_gust > 0) != (p_frag > 0)
    return max(p_gust / p_frag, p_frag / p_gust) > factor


def _ratio(p_gust: float, p_frag: float) -> str:
    return "--" if p_gust <= 0 else f"{p_frag / p_gust:.3g}"


def fragility_nodes_table(f: FragilityReportData) -> Table:
    body = [[f"{n['anc_ms2']:g}", f"{n['speed_kmh']:g}", f"{n['wind_angle_deg']:g}",
             f"{n['cwc_deterministic_ms']:.2f}", _num(n["ratio_p50"]), _num(n["spread"]), _p(n["lowest_level_p"]),
             str(n["realisations"]), n["fit"], n["reason"] or n["status"]] for n in f.nodes]
    return Table("Reduced nodes: deterministic CWC (twin), U50·G/û, spread (U at P = 1e-3 over U50), the fitted "
                 "P at the lowest simulated level, records, goodness of fit",
                 ["a_nc", "km/h", "β_w", "CWC [m/s]", "U50·G/û", "spread", "P lowest", "records", "fit",
                  "status"], body, "rrrrrrrrlp{4cm}")


def _num(v) -> str:
    return "--" if v is None or v != v else f"{v:.3f}"


def fragility_both_table(d: RiskReportData) -> Table:
    rows = sorted(d.rows, key=lambda r: -max(r["p_per_passage"], r["p_per_passage_fragility"]))[:MAX_SECTION_ROWS]
    body = [[_km(r), r["direction"], _p(r["p_per_passage"]), _p(r["p_per_passage_fragility"]),
             _ratio(r["p_per_passage"], r["p_per_passage_fragility"]), _p(r["exceedances_per_year"]),
             _p(r["exceedances_per_year_fragility"]), f"{r['fragility_median_ratio']:.3f}",
             f"{r['records_per_section']:.2f}", f"{r['fragility_extrapolated_share']:.0%}"] for r in rows]
    return Table("Both risk figures per section and direction (highest first): gust factor and fragility curves",
                 ["km", "dir.", "p g.f.", "p fragility", "ratio", "per year g.f.", "per year fr.", "U50·G/û",
                  "records", "extrap."], body, "llrrrrrrrr")


def fragility_section(d: RiskReportData) -> list:
    f = d.fragility
    worst_f = max(d.rows, key=lambda r: r["p_per_passage_fragility"])
    summary = (f"Line total: {d.line_annual_exceedances:.3g} expected exceedances per year from the gust factor, "
               f"{f.line_annual_exceedances:.3g} from the fragility curves. Worst by the curves: km {_km(worst_f)} "
               f"{worst_f['direction']}, p = {worst_f['p_per_passage_fragility']:.2e} per passage. "
               f"{f.simulations} turbulent records in the node curves ({f.computed} curves computed in this run, "
               f"{f.wall_s:.0f} s).")
    blocks: list = [summary, *fragility_method(f), fragility_listed(d)]
    if "fragility_along_line" in d.figures:
        blocks.append((d.figures["fragility_along_line"], "Both risk figures along the line (worse direction) and "
                       "their ratio per direction; the shaded band: within a factor 10."))
    return blocks + [fragility_both_table(d), fragility_nodes_table(f)]


def risk_report(d: RiskReportData) -> Report:
    extra = [("gust factor", n, Provenance(src, st)) for n, _, src, st in d.gust_factors]
    prov_rows, warnings = provenance_rows(d.provenance + extra)
    worst = max(d.rows, key=lambda r: r["p_per_passage"])
    unassessed = sum(r["unassessed_sectors"] > 0 for r in d.rows)
    summary = [f"Line total: {d.line_annual_exceedances:.3g} expected exceedances of the vehicle's CWC per year "
               f"(vehicle '{d.vehicle}', {len(d.rows) // 2} sections, both directions). Worst: km {_km(worst)} "
               f"{worst['direction']}, p = {worst['p_per_passage']:.2e} per passage.",
               f"{len(d.not_assessed)} surface nodes not assessed; {unassessed} section-directions have wind sectors "
               "not assessed (column n.a.)."]
    for r in d.rows:
        if r["barrier"] < 1 and r["direction"] == "up":
            down = next(x for x in d.rows if x["from_km"] == r["from_km"] and x["direction"] == "down")
            summary.append(f"Wind barrier at km {_km(r)} (factor {r['barrier']:g}): p per passage "
                           f"{_p(max(r['p_per_passage_without_barrier'], down['p_per_passage_without_barrier']))} "
                           f"without it, {_p(max(r['p_per_passage'], down['p_per_passage']))} with it "
                           "(worse direction).")
    if d.compare:
        summary.append(f"Compared vehicle '{d.compare}': {d.compare_annual_exceedances:.3g} exceedances per year on "
                       "the line; per-section probabilities and ratios (compared / assessed) in the table below.")
    summary.append(worst_table(d))
    if d.threshold:
        summary.append(over_table(d))
    figures = [(d.figures["along_line"], "Along the line: speed profile (restricted speeds where the threshold "
                "asks), probability per passage of the worse direction on a log axis, exposure and barriers.")]
    figures += [(p, f"Wind rose: {k.removeprefix('wind_rose_')}") for k, p in d.figures.items()
                if k.startswith("wind_rose")]
    figures += [(p, "CWC surface over speed and wind angle, one map per a_nc; crosses: not assessed.")
                for k, p in d.figures.items() if k.startswith("surface")]
    run = run_rows({"executor": d.executor, "wall time": f"{d.wall_s:.1f} s",
                    "surface nodes": f"{d.surface_nodes} ({d.computed} computed now, the others from surface files)",
                    **d.extra_run_rows})
    return Report(
        title=f"Line crosswind risk: {d.line_name}",
        subtitle=f"vehicle '{d.vehicle}'" + (f" compared with '{d.compare}'" if d.compare else ""),
        warnings=warnings,
        sections=[("Summary", summary), ("Figures", figures), ("Method and assumptions", assumptions(d)),
                  ("Inputs and data provenance", [Table("Input files", ["item", "path"], [list(f) for f in d.files],
                                                        "lp{13cm}"), provenance_table(prov_rows)]),
                  *([("Risk from fragility curves", fragility_section(d))] if d.fragility else []),
                  ("Every section", [section_table(d)]),
                  ("Surface nodes not assessed", [not_assessed_table(d.not_assessed, d.vehicle)]
                   + ([not_assessed_table(d.compare_not_assessed, d.compare)] if d.compare else [])),
                  ("Run information", [Table("Run", ["item", "value"], run, "lp{12cm}")])])


def risk_report_files(run, rows: list[dict], out: Path) -> ReportFiles:
    """The PDF report of a risk run (``rows``: risk.csv's rows) in ``out``."""
    line, main, second = run.line, run.vehicle, run.compare
    data = RiskReportData(
        line_name=line.name, vehicle=main.name, compare=None if second is None else second.name,
        provenance=provenance_items(run), files=input_files(run),
        rows=rows, threshold=None if run.threshold is None else
        run.threshold.describe(), threshold_per=None if run.threshold is None else run.threshold.per,
        line_annual_exceedances=main.risk.line_annual_exceedances,
        compare_annual_exceedances=None if second is None else second.risk.line_annual_exceedances,
        figures=run.figures, not_assessed=main.not_assessed(),
        compare_not_assessed=[] if second is None else second.not_assessed(),
        gust_factors=[(c.name, c.gust_factor, c.gust_factor_source, c.gust_factor_status)
                      for c in line.climates.values()],
        floor_kmh=line.restriction_floor_kmh, bracket_top_ms=next(iter(main.surfaces.values())).bracket_top_ms,
        surface_nodes=main.nodes + (second.nodes if second else 0),
        computed=main.computed + (second.computed if second else 0), wall_s=run.wall_s, executor=run.executor,
        fragility=None if run.fragility is None else fragility_data(run.fragility),
        extra_run_rows=fmu_run_rows([v.scenario.vehicle for v in (main, second) if v is not None],
                                    main.scenario.settings.integration))
    return build(risk_report(data), out, "risk-report")


def fragility_data(f) -> FragilityReportData:
    """The report's plain data of a fragility result (``scenarios.runs.risk_fragility.FragilityResult``)."""
    nodes = []
    for n in f.details:
        c = n.curve
        nodes.append({"anc_ms2": n.anc_ms2, "speed_kmh": n.speed_kmh, "wind_angle_deg": n.wind_angle_deg,
                      "cwc_deterministic_ms": n.cwc_deterministic_ms, "ratio_p50": n.ratio(0.5),
                      "spread": None if c is None else n.spread(1e-3),
                      "lowest_level_p": None if c is None else float(c.p_exceed(n.lowest_level_ms())),
                      "scale_slope": None if c is None else c.params.log_scale_slope_per_ms,
                      "realisations": 0 if c is None else int(c.meta.get("realisations", 0)),
                      "fit": "--" if c is None else ("accepted" if c.goodness_of_fit.accepted else "rejected"),
                      "status": n.status if c is None or n.usable else "not used",
                      "reason": n.reason or ("" if c is None or n.usable else "location not rising with U")})
    return FragilityReportData(f.wind.name, f.wind.describe().replace("á", "a"), f.wind.provenance.status, f.wind.record_s,
                               f.wind.gust_factor(), nodes, f.risk.line_annual_exceedances,
                               f.settings.realisations_per_node, f.settings.low_tail_p, f.simulations, f.computed,
                               f.wall_s)


def provenance_items(run) -> list[tuple]:
    line = run.line
    items = [("line", line.name, line.provenance)]
    items += [("wind climate", c.name, c.provenance) for c in line.climates.values()]
    for v in (run.vehicle, run.compare):
        if v is None:
            continue
        veh = v.scenario.vehicle
        items += vehicle_data(veh)
    w = run.vehicle.scenario.wind
    items.append(("wind model", w.name, w.provenance))
    if run.fragility is not None:
        items.append(("turbulent wind model", run.fragility.wind.name, run.fragility.wind.provenance))
    return items


def input_files(run) -> list[tuple[str, str]]:
    files = [("line file", run.line.file)] + [(f"climate '{k}'", v) for k, v in run.line.climate_files.items()]
    files += [("vehicle file", run.vehicle.scenario.vehicle_file)]
    if run.compare is not None:
        files.append(("compared vehicle file", run.compare.scenario.vehicle_file))
    files.append(("wind-model file", run.vehicle.scenario.wind_file))
    files += [("surface file", str(p)) for v in (run.vehicle, run.compare) if v for p in v.surface_files]
    if run.fragility is not None:
        files += [("fragility node log", str(p)) for p in run.fragility.logs]
    return files
