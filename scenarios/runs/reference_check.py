"""`crosswind reference-check`: does a reference vehicle bound the line risk of compliant vehicles?

The application layer's part of issue 16: draw compliant variants in the
calibration file's bounds (``optimise.variants``), write each as a complete
vehicle with its run file, build the CWC surface of the reference and of
every variant on the line (``runs.risk``'s surfaces, content-keyed CSVs
reused by later runs), assess the line with each, and compare per
section-direction: the reference bounds a variant there when the variant's
probability per passage is not above the reference's.
"""

from __future__ import annotations

import csv
import dataclasses
import datetime
import io
import json
import math
import sys
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from crosswind.optimise.adversary import AdversarySettings
from crosswind.optimise.evaluation import Evaluator
from crosswind.optimise.fleet import FleetBound
from crosswind.optimise.risk import Line
from crosswind.optimise.risk.assess import DIRECTIONS
from crosswind.optimise.risk.inputs import SectionArrays
from crosswind.optimise.variants import VariantSet, VariantSettings, compliant_variants, required_response_points
from crosswind.reports import reference_check as report_mod
from crosswind.reports.latex import ReportFiles, build
from crosswind.reports.provenance import fmu_run_rows, vehicle_data
from crosswind.symbolic.parameters import Provenance

from ..inputs import DEFAULT_CALIBRATION, DEFAULT_LINE, CalibrationSpec, load_calibration, load_line, load_scenario
from ..outputs.fleet import write_fleet
from ..outputs.outdir import atomic_write_text, owns_output
from ..outputs.progress import progress_bar
from ..outputs.writer import calibration_record, derived_coefficients, write_run, write_vehicle
from .adversary import ADVERSARY_COLUMNS, Adversary, FleetContext, run_adversaries, vehicle_ratios
from .adversary import report_data as adversary_report_data
from .fleet_check import FleetCheck, check_fleet, write_fleet_checks
from .risk import VehicleRisk, contact_half_distance_m, vehicle_risk

DEFAULT_VARIANTS = 20
DEFAULT_SEED = 2026
DEFAULT_ADVERSARIES = 3
CSV_COLUMNS = ("from_km", "to_km", "direction", "speed_kmh", "anc_ms2", "reference_p_per_passage",
               "max_variant_p_per_passage", "worst_variant", "ratio", "bounded", "unassessed_sectors")


@dataclass(frozen=True)
class Comparison:
    """Per direction (axis 0) and section (axis 1): the reference against the largest variant."""

    reference_p: np.ndarray
    max_variant_p: np.ndarray
    worst_variant: np.ndarray  # index into the variants (-1: no variant has any probability there)
    ratio: np.ndarray  # max variant / reference; inf: reference 0 and a variant not; NaN: both 0
    assessed: np.ndarray  # no wind sector of the reference or any variant touches a node without a CWC
    bounded: np.ndarray  # assessed and max variant ≤ reference (reference 0: every variant 0 too)
    unassessed_sectors: np.ndarray  # the largest count over the reference and the variants

    @property
    def bounded_fraction(self) -> float | None:
        """Bounded section-directions over the assessed ones (None when none is assessed)."""
        n = int(self.assessed.sum())
        return None if n == 0 else float(self.bounded.sum()) / n

    def worst(self) -> tuple[int, int] | None:
        """(direction, section) of the largest ratio among the assessed ones (None: no variant has risk)."""
        r = np.where(self.assessed & ~np.isnan(self.ratio), self.ratio, -1.0)
        if not (r >= 0).any() or float(r.max()) <= 0.0:
            return None
        d, i = np.unravel_index(int(np.argmax(r)), r.shape)
        return int(d), int(i)


def compare(reference: VehicleRisk, variants: list[VehicleRisk]) -> Comparison:
    """The comparison of the reference's line risk with every variant's (no tolerance on 'bounded')."""
    ref = reference.risk.p_per_passage
    ps = np.array([v.risk.p_per_passage for v in variants])
    top = ps.max(axis=0)
    worst = np.where(top > 0, ps.argmax(axis=0), -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(ref > 0, top / np.where(ref > 0, ref, 1.0), np.where(top > 0, np.inf, np.nan))
    gaps = np.max([reference.risk.unassessed_sectors] + [v.risk.unassessed_sectors for v in variants], axis=0)
    assessed = gaps == 0
    return Comparison(ref, top, worst, ratio, assessed, assessed & (top <= ref), gaps)


@dataclass(frozen=True)
class WeakerNodes:
    """Surface nodes (a_nc, speed, angle) of one cant where variants have a lower CWC than the reference."""

    cant_m: float
    speeds_kmh: np.ndarray
    angles_deg: np.ndarray
    ancs_ms2: np.ndarray
    count: np.ndarray  # (A, S, B) variants weaker there
    worst_shortfall_ms: np.ndarray  # (A, S, B) largest reference − variant CWC (0 where none is weaker)
    # per variant: (a_nc, speed, β_w, shortfall, reference CWC, variant CWC) of every node where it is weaker
    by_variant: tuple[tuple[tuple[float, ...], ...], ...]


def fleet_bounds(weaker, names: list[str]) -> list[FleetBound]:
    """Every (vehicle, surface node) where a fleet vehicle's CWC lies below the reference's."""
    return [FleetBound(name, w.cant_m, anc, speed, angle, var_cwc, ref_cwc) for k, name in enumerate(names)
            for w in weaker for anc, speed, angle, _, ref_cwc, var_cwc in w.by_variant[k]]


def weaker_nodes(reference: VehicleRisk, variants: list[VehicleRisk]) -> list[WeakerNodes]:
    """Per cant: where each variant's CWC lies below the reference's (both assessed; same nodes by construction)."""
    out = []
    for cant, ref in reference.surfaces.items():
        diffs = np.array([ref.cwc_ms - v.surfaces[cant].cwc_ms for v in variants])  # > 0: the variant is weaker
        weaker = np.nan_to_num(diffs, nan=0.0) > 0
        per = tuple(tuple((float(ref.ancs_ms2[a]), float(ref.speeds_kmh[s]), float(ref.angles_deg[b]),
                           float(diffs[k, a, s, b]), float(ref.cwc_ms[a, s, b]), float(ref.cwc_ms[a, s, b] - diffs[
                               k, a, s, b])) for a, s, b in np.argwhere(weaker[k])) for k in range(len(variants)))
        out.append(WeakerNodes(cant, ref.speeds_kmh, ref.angles_deg, ref.ancs_ms2, weaker.sum(axis=0),
                               np.where(weaker, diffs, 0.0).max(axis=0), per))
    return out


@dataclass(frozen=True)
class ReferenceCheckRun:
    line: Line
    sections: SectionArrays
    reference: VehicleRisk
    variant_risks: tuple[VehicleRisk, ...]
    variant_set: VariantSet
    variant_files: tuple[tuple[Path, Path], ...]  # (vehicle, run file) per compliant variant
    comparison: Comparison
    weaker: tuple[WeakerNodes, ...]
    csv: Path
    variants_dir: Path
    figures: dict
    report: ReportFiles | None
    wall_s: float
    margin_ms: float = 0.02
    weaker_csv: Path | None = None
    adversaries: tuple[Adversary, ...] = ()  # `--adversary N`: the searches from the worst variants
    adversary_csv: Path | None = None
    random_worst_ratio: float = math.nan  # the random variants' worst ratio by the adversary's rule
    level: object = None  # the probability per passage from which a section-direction's risk matters
    fleet_checks: tuple[FleetCheck, ...] = ()  # `--fleet FILE...`: each user vehicle's compliance
    fleet_csv: Path | None = None

    @property
    def fleet_risks(self) -> tuple[VehicleRisk, ...]:
        """The compliant variants, then every delivered adversary: the fleet the comparison covers."""
        return self.variant_risks + tuple(a.risk for a in self.adversaries if a.risk is not None)

    @property
    def names(self) -> list[str]:
        return [v.name for v in self.fleet_risks]

    def worst_adversary(self) -> Adversary | None:
        found = [a for a in self.adversaries if a.risk is not None and not math.isnan(a.final_ratio)]
        return max(found, key=lambda a: a.final_ratio, default=None)

    def adversary_json(self) -> dict:
        """The adversary's part of ``to_json`` (issue 24, item 4)."""
        if not self.adversaries:
            return {}
        worst = self.worst_adversary()
        where = None
        if worst is not None and worst.where is not None:
            d, i = worst.where
            where = {"from_km": float(self.sections.from_km[i]), "to_km": float(self.sections.to_km[i]),
                     "direction": DIRECTIONS[d], "vehicle": worst.name}
        return {"adversary_starts": len(self.adversaries),
                "adversary_worst_ratio": None if worst is None else _json_ratio(worst.final_ratio),
                "adversary_worst_section": where,
                "adversary_vehicle": None if worst is None else str(worst.vehicle_file),
                "adversary_csv": None if self.adversary_csv is None else str(self.adversary_csv),
                "random_worst_ratio": _json_ratio(self.random_worst_ratio),
                "adversaries": [a.row(self.sections) for a in self.adversaries]}

    def worst_section(self) -> dict | None:
        w = self.comparison.worst()
        if w is None:
            return None
        d, i = w
        c, s = self.comparison, self.sections
        return {"from_km": float(s.from_km[i]), "to_km": float(s.to_km[i]), "direction": DIRECTIONS[d],
                "variant": self.names[int(c.worst_variant[d, i])], "reference_p": float(c.reference_p[d, i]),
                "variant_p": float(c.max_variant_p[d, i])}

    def weaker_summary(self) -> list[dict]:
        """Per variant: surface nodes where its CWC is below the reference's, the largest shortfall and where."""
        out = []
        for k, name in enumerate(self.names):
            nodes = [(w.cant_m, *node) for w in self.weaker for node in w.by_variant[k]]
            worst = max(nodes, key=lambda x: x[4], default=None)
            out.append({"variant": name, "nodes": len(nodes), "worst_shortfall_ms": worst[4] if worst else 0.0,
                        "where": None if worst is None else {"cant_mm": round(worst[0] * 1000, 3),
                                                              "anc_ms2": worst[1], "speed_kmh": worst[2],
                                                              "wind_angle_deg": worst[3]}})
        return out

    def to_json(self) -> dict:
        c, w = self.comparison, self.comparison.worst()
        ratio = None if w is None else float(c.ratio[w])
        return {"line": self.line.name, "reference": self.reference.name, "variants": self.variant_set.requested,
                "compliant_variants": len(self.variant_set.compliant), "draws": len(self.variant_set.draws),
                "replaced": [{"draw": d.index, "status": d.status, "reason": d.reason}
                             for d in self.variant_set.replaced],
                "section_directions": int(c.reference_p.size), "bounded_fraction": c.bounded_fraction,
                "bounded": int(c.bounded.sum()), "not_bounded": int((c.assessed & ~c.bounded).sum()),
                "worst_ratio": "inf" if ratio == math.inf else ratio, "worst_section": self.worst_section(),
                "unassessed": int((~c.assessed).sum()),
                "weaker": self.weaker_summary(), "csv": str(self.csv),
                "weaker_csv": None if self.weaker_csv is None else str(self.weaker_csv), "variants_dir": str(self.variants_dir),
                "report": str(self.report.pdf) if self.report and self.report.pdf else None,
                "report_reason": None if self.report is None else self.report.reason,
                "figures": {k: str(v) for k, v in self.figures.items()}, "wall_s": round(self.wall_s, 3),
                **self.adversary_json(), **({"fleet": [c.row() for c in self.fleet_checks],
                                             "fleet_csv": str(self.fleet_csv)} if self.fleet_checks else {})}


def _json_ratio(r: float):
    return None if math.isnan(r) else "inf" if r == math.inf else float(r)


# ---------------------------------------------------------------- variants as files
def variant_provenance(spec: CalibrationSpec, settings: VariantSettings, draw, n_points: int
                       ) -> tuple[Provenance, Provenance]:
    base = spec.scenario.vehicle
    prov = Provenance(
        f"crosswind reference-check variant ({datetime.date.today().isoformat()}): draw {draw.index} of the seeded "
        f"{settings.sampler} sequence (seed {settings.seed}) in the bounds of {spec.file.name}, moved by "
        f"{draw.distance:.4f} (unit cube) to CWC >= RCWC + {settings.margin_ms:g} m/s at the {n_points} required "
        f"points of '{spec.targets.name}' ({spec.targets.provenance.status}); inherits the baseline "
        f"'{base.name}' data.", "illustrative")
    coef = derived_coefficients(base, "the variant's scale factors")
    return prov, coef


def write_variants(spec: CalibrationSpec, variants: VariantSet, settings: VariantSettings, directory: Path,
                   n_points: int) -> list[tuple[object, Path, Path]]:
    """(vehicle, vehicle file, run file) of every compliant variant: variant-NN.yaml and cwc-variant-NN.yaml."""
    space = spec.whole_space
    out = []
    for k, draw in enumerate(variants.compliant, start=1):
        name = f"variant-{k:02d}"
        vehicle = dataclasses.replace(space.vehicle(np.array(draw.unit)), name=name)
        prov, coef = variant_provenance(spec, settings, draw, n_points)
        record = calibration_record(vehicle, {"variant": {"draw": draw.index, "distance": draw.distance,
                                                          "values": space.named_values(np.array(draw.unit))}})
        path = write_vehicle(directory / f"{name}.yaml", vehicle, prov, coef,
                             f"Compliant variant {k} (reference check).\nWritten by crosswind reference-check; "
                             "accepted by simulate and cwc as it is.", record)
        run = write_run(directory / f"cwc-{name}.yaml", f"cwc-{name}", path, spec.run.wind, spec.run.grid,
                        spec.run.targets, str(directory / f"cwc-{name}"), spec.run.tolerance_ms,
                        spec.run.bracket_top_ms)
        out.append((vehicle, path, run))
    return out


def draw_variants(spec: CalibrationSpec, n: int, executor: Executor, settings: VariantSettings, directory: Path,
                  resume: bool, progress: bool) -> VariantSet:
    """The compliant variants of the calibration file's whole space (all candidates active)."""
    space = spec.whole_space
    points = required_response_points(spec.grid.select("required"), spec.targets, settings.margin_ms)
    env = spec.scenario.env
    evaluator = Evaluator(space, env, spec.scenario.wind, points, executor, spec.scenario.settings)
    with progress_bar(n, progress, "compliant variants", "variant") as bar:
        def moved(draw):
            bar.update(int(draw.compliant))
            if progress and not draw.compliant:
                bar.write(f"draw {draw.index} replaced ({draw.status}): {draw.reason}", file=sys.stderr)

        return compliant_variants(evaluator, executor, n, settings, directory, resume, moved)


# ---------------------------------------------------------------- outputs
def _g(x) -> str:
    if isinstance(x, float):
        return "" if math.isnan(x) else "inf" if x == math.inf else format(x, ".9g")
    return str(x)


def rows_of(line: Line, c: Comparison, names: list[str]) -> list[dict]:
    rows = []
    for i, sec in enumerate(line.sections):
        for d, direction in enumerate(DIRECTIONS):
            k = int(c.worst_variant[d, i])
            rows.append({"from_km": sec.from_km, "to_km": sec.to_km, "direction": direction,
                         "speed_kmh": sec.speed_kmh, "anc_ms2": sec.anc_ms2,
                         "reference_p_per_passage": float(c.reference_p[d, i]),
                         "max_variant_p_per_passage": float(c.max_variant_p[d, i]),
                         "worst_variant": names[k] if k >= 0 else "", "ratio": float(c.ratio[d, i]),
                         "bounded": "not assessed" if not c.assessed[d, i] else "yes" if c.bounded[d, i] else "no",
                         "unassessed_sectors": int(c.unassessed_sectors[d, i])})
    return rows


def write_csv(path: Path, rows: list[dict]) -> Path:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in rows:
        w.writerow([_g(r[c]) for c in CSV_COLUMNS])
    return atomic_write_text(Path(path), buf.getvalue())


def figures_of(run_parts: dict, out: Path) -> dict:
    line, s, c, weaker, n = (run_parts[k] for k in ("line", "sections", "comparison", "weaker", "variants"))
    figs = {"ratio_along_line": report_mod.ratio_along_line(
        s.from_km, s.to_km, c.ratio, ~c.assessed, out / "reference-check-ratio.png",
        f"{line.name} ({line.provenance.status}): largest of {n} variants over the reference")}
    for k, w in enumerate(weaker):
        suffix = "" if len(weaker) == 1 else f"-{k + 1}"
        figs["weaker_surface" + suffix.replace("-", "_")] = report_mod.weaker_map(
            w.speeds_kmh, w.angles_deg, w.ancs_ms2, w.count, w.worst_shortfall_ms, n,
            out / f"reference-check-weaker{suffix}.png", f"cant {w.cant_m * 1000:g} mm in curves")
    figs.setdefault("weaker_surface", figs.get("weaker_surface_1"))
    return figs


def _weaker_rows(run: ReferenceCheckRun) -> list[dict]:
    return [w | {"name": w["variant"], "where": "" if w["where"] is None else
                 f"a_nc {w['where']['anc_ms2']:g}, {w['where']['speed_kmh']:g} km/h, {w['where']['wind_angle_deg']:g} deg"}
            for w in run.weaker_summary()]


WEAKER_COLUMNS = ("variant", "cant_mm", "anc_ms2", "speed_kmh", "wind_angle_deg", "reference_cwc_ms",
                  "variant_cwc_ms", "shortfall_ms")


def write_weaker_csv(path: Path, weaker: tuple[WeakerNodes, ...], names: list[str]) -> Path:
    """Every surface node where a compliant variant is weaker than the reference, one row per variant and node."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(WEAKER_COLUMNS)
    for k, name in enumerate(names):
        for wn in weaker:
            for anc, speed, angle, shortfall, ref_cwc, var_cwc in wn.by_variant[k]:
                w.writerow([name, _g(round(wn.cant_m * 1000, 3)), _g(anc), _g(speed), _g(angle), _g(ref_cwc),
                            _g(var_cwc), _g(shortfall)])
    return atomic_write_text(Path(path), buf.getvalue())


def report_of(run: ReferenceCheckRun, spec: CalibrationSpec, rows: list[dict], out: Path) -> ReportFiles:
    names = {d.index: f"variant-{k:02d}" for k, d in enumerate(run.variant_set.compliant, start=1)}
    line, ref = run.line, run.reference.scenario.vehicle
    prov = [("line", line.name, line.provenance)] + [("wind climate", c.name, c.provenance)
                                                     for c in line.climates.values()]
    prov += vehicle_data(ref, "reference vehicle") + [
             ("target set", spec.targets.name, spec.targets.provenance),
             ("variants", f"{len(run.variant_risks)} compliant variants"
              + (f" and {len(run.adversaries)} adversaries" if run.adversaries else ""), Provenance(
                 f"drawn in the bounds of {spec.file.name} and moved to compliance with '{spec.targets.name}'",
                 "illustrative")),
             ("calibration file (bounds)", spec.name, spec.provenance),
             ("wind model", run.reference.scenario.wind.name, run.reference.scenario.wind.provenance)]
    files = [("line file", line.file), ("reference vehicle file", run.reference.scenario.vehicle_file),
             ("calibration file", str(spec.file)), ("variants", str(run.variants_dir)), ("csv", str(run.csv))]
    summary = run.to_json()
    data = report_mod.ReferenceCheckReportData(
        line.name, ref.name, prov, files, rows,
        [{"index": d.index, "status": d.status, "reason": d.reason, "distance": d.distance,
          "name": names.get(d.index)} for d in run.variant_set.draws],
        run.variant_set.requested, summary["bounded_fraction"],
        None if summary["worst_ratio"] is None else float(summary["worst_ratio"]), summary["worst_section"],
        summary["unassessed"], _weaker_rows(run), run.figures, run.margin_ms,
        len(spec.grid.select("required")), run.wall_s, adversary=adversary_report_data(run, spec, out),
        fleet=[c.row() for c in run.fleet_checks],
        extra_run_rows=fmu_run_rows([ref] + [r.scenario.vehicle for r in run.fleet_risks],
                                    run.reference.scenario.settings.integration))
    return build(report_mod.reference_check_report(data), out, "reference-check-report")


# ---------------------------------------------------------------- the run
@owns_output()
def run_reference_check(line_file: Path | None, out_dir: Path, reference_vehicle_file: Path, variants: int,
                        executor: Executor, calibration_file: Path | None = None, seed: int = DEFAULT_SEED,
                        progress: bool = False, report: bool = True, resume: bool = False,
                        settings: VariantSettings | None = None, adversaries: int = DEFAULT_ADVERSARIES,
                        adversary_settings: AdversarySettings | None = None, say=None,
                        variants_dir: Path | None = None, extra_fleet: tuple[FleetMember, ...] = (),
                        fleet_files: tuple[Path, ...] = ()) -> ReferenceCheckRun:
    """The whole check; ``settings`` overrides the variant settings (seed and limit are set here);
    ``adversaries``: searches from the worst fleet members for the worst compliant vehicle (0: none); ``say``: a
    callable given one line per adversary as it finishes; ``variants_dir``: a variants folder shared with other
    checks (default OUT/variants; its surfaces beside it), the adversaries then in OUT/adversaries;
    ``extra_fleet``: compliant vehicles from files joining the variants (e.g. earlier adversaries);
    ``fleet_files``: user vehicles, each checked for compliance at the required points first (only the compliant
    ones join the variants; every one is in reference-check-fleet.csv and the report)."""
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    shared = variants_dir is not None
    variants_dir = Path(variants_dir) if shared else out_dir / "variants"
    spec = load_calibration(calibration_file or DEFAULT_CALIBRATION)
    # every input file is read (and refused when bad) before the variants' minutes of work
    reference = load_scenario(reference_vehicle_file, spec.run.wind)
    line = load_line(line_file or DEFAULT_LINE, reference.wind, reference.env.default_cant_m)
    for path in fleet_files:
        load_scenario(path, spec.run.wind)
    checks = check_fleet(fleet_files, spec, executor)
    extra_fleet = tuple(extra_fleet) + tuple(FleetMember(c.name, c.file) for c in checks if c.compliant)
    s = dataclasses.replace(settings or VariantSettings(), seed=seed, limit=spec.scenario.env.unloading_limit)
    vset = draw_variants(spec, variants, executor, s, variants_dir, resume, progress)
    written = write_variants(spec, vset, s, variants_dir, len(spec.grid.select("required")))
    sections = line.arrays(contact_half_distance_m(reference.vehicle))
    surfaces_dir = (variants_dir.parent if shared else out_dir) / "surfaces"
    ref_risk = vehicle_risk(reference, line, sections, surfaces_dir, executor, None, progress)
    # each variant as `crosswind cwc` sees it: loaded back from its written file
    risks = tuple(vehicle_risk(load_scenario(path, spec.run.wind), line, sections, surfaces_dir, executor, None,
                               progress) for _, path, _ in written)
    if not risks:
        raise ValueError(f"no compliant variant in {len(vset.draws)} draws (cap {vset.cap}): nothing to compare")
    extra = tuple(vehicle_risk(load_scenario(m.vehicle_file, spec.run.wind), line, sections, surfaces_dir, executor,
                               None, progress) for m in extra_fleet)
    adv = dataclasses.replace(adversary_settings or AdversarySettings(), limit=s.limit, tolerance=s.tolerance)
    starts = [(r, d.unit) for r, d in zip(risks, vset.compliant)] + [
        (r, m.unit) for r, m in zip(extra, extra_fleet) if m.unit is not None]
    ctx = FleetContext(spec, line, sections, ref_risk, tuple(r for r, _ in starts), tuple(u for _, u in starts), s,
                       adv, executor, out_dir / "adversaries" if shared else variants_dir, surfaces_dir)
    found = tuple(run_adversaries(ctx, adversaries, resume, progress, say, 1 + len(extra_fleet))
                  ) if adversaries > 0 else ()
    fleet = list(risks + extra) + [a.risk for a in found if a.risk is not None]  # as ReferenceCheckRun.fleet_risks
    comparison, weaker = compare(ref_risk, fleet), tuple(weaker_nodes(ref_risk, fleet))
    rows, files = write_outputs(out_dir, line, sections, ref_risk, comparison, weaker, fleet, found)
    run = ReferenceCheckRun(line, sections, ref_risk, risks + extra, vset, tuple((p, r) for _, p, r in written),
                            comparison, weaker, files["csv"], variants_dir, files["figures"], None,
                            time.perf_counter() - t0, s.margin_ms, files["weaker_csv"], found, files["adversary_csv"],
                            random_worst(ref_risk, risks, ctx.level), ctx.level, checks,
                            write_fleet_checks(out_dir / "reference-check-fleet.csv", checks) if checks else None)
    if report:
        run = dataclasses.replace(run, report=report_of(run, spec, rows, out_dir))
        run = dataclasses.replace(run, wall_s=time.perf_counter() - t0)
    atomic_write_text(out_dir / "summary.json", json.dumps(run.to_json(), indent=2))
    return run


def random_worst(reference: VehicleRisk, variants, level) -> float:
    """The random variants' worst ratio by the adversary's rule (the risks that matter only)."""
    ratios = [r for r, _ in vehicle_ratios(reference, variants, level) if not math.isnan(r)]
    return max(ratios) if ratios else math.nan


def write_outputs(out_dir: Path, line: Line, sections: SectionArrays, reference: VehicleRisk, comparison: Comparison,
                  weaker, fleet: list[VehicleRisk], adversaries) -> tuple[list[dict], dict]:
    """The comparison's files: reference-check.csv, the weaker nodes, the fleet bounds, adversary.csv, figures."""
    names = [v.name for v in fleet]
    rows = rows_of(line, comparison, names)
    files = {"csv": write_csv(out_dir / "reference-check.csv", rows),
             "weaker_csv": write_weaker_csv(out_dir / "reference-check-weaker.csv", weaker, names),
             "fleet": write_fleet(out_dir, reference.name, fleet_bounds(weaker, names)),
             "adversary_csv": (write_adversary_csv(out_dir / "adversary.csv", adversaries, sections)
                               if adversaries else None),
             "figures": figures_of({"line": line, "sections": sections, "comparison": comparison, "weaker": weaker,
                                    "variants": len(fleet)}, out_dir)}
    return rows, files


def write_adversary_csv(path: Path, adversaries, sections: SectionArrays) -> Path:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(ADVERSARY_COLUMNS)
    for a in adversaries:
        r = a.row(sections)
        w.writerow([_g(r[c]) for c in ADVERSARY_COLUMNS])
    return atomic_write_text(Path(path), buf.getvalue())


@dataclass(frozen=True)
class FleetMember:
    """A compliant vehicle from a file that joins the variants (``unit``: its design point, when it has one)."""

    name: str
    vehicle_file: Path
    unit: tuple[float, ...] | None = None


__all__ = ["CSV_COLUMNS", "Comparison", "DEFAULT_ADVERSARIES", "DEFAULT_SEED", "FleetMember", "DEFAULT_VARIANTS", "ReferenceCheckRun", "WeakerNodes",
           "WEAKER_COLUMNS", "compare", "run_reference_check", "weaker_nodes", "write_variants",
           "write_weaker_csv"]
