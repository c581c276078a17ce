"""Line and wind-climate files (line-risk.md §1): validated into ``optimise.risk`` objects."""

import math
from pathlib import Path
from typing import Annotated

from crosswind.optimise.risk.inputs import CURVE_SIGN, SECTOR_FROM_DEG, Line, Section, Threshold, WindClimate
from crosswind.symbolic.wind import WindModel
from pydantic import AfterValidator

from ..errors import ScenarioError
from .scenario import DATA
from .schema import DataFile, Strict, choice, fail, file_or, listof, num, read, validate
from .yamlio import read_yaml

DEFAULT_LINE = DATA / "lines" / "example-hs-line.yaml"
#: lowest speed a restriction goes down to when the line file does not say [km/h]
DEFAULT_FLOOR_KMH = 120.0
#: tolerance on the sum of the sector frequencies and on the contiguity of sections
FREQUENCY_TOLERANCE = 0.005
CHAINAGE_TOLERANCE_KM = 1e-6


class Sector(Strict):
    from_deg: num("sector.from_deg")
    frequency: num("sector.frequency")
    weibull_a_ms: num("sector.weibull_a_ms")
    weibull_k: num("sector.weibull_k")


class Climate(DataFile):
    gust_factor: num("climate.gust_factor") | None = None
    sectors: listof(Sector, "a list of 12 sectors (from_deg 0, 30, ..., 330)")


def _climate(c, info) -> WindClimate:
    if len(c.sectors) != len(SECTOR_FROM_DEG):
        fail("a list of 12 sectors (from_deg 0, 30, ..., 330)", f"{len(c.sectors)} entries", "sectors")
    for i, (s, start) in enumerate(zip(c.sectors, SECTOR_FROM_DEG)):
        if abs(s.from_deg - start) > 1e-9:
            fail(f"{start:g} (sectors in order, 30° apart from north)", s.from_deg, f"sectors[{i}].from_deg")
    total = sum(s.frequency for s in c.sectors)
    if abs(total - 1.0) > FREQUENCY_TOLERANCE:
        fail("frequencies summing to 1", f"a sum of {total:.4g}", "sectors[*].frequency")
    prov, wind = c.provenance.record(), info.context["wind"]
    if c.gust_factor is not None:
        g, source, status = c.gust_factor, f"climate file '{c.name}'", prov.status
    else:
        g, source, status = wind.gust_factor(), f"wind model '{wind.name}' (1 + A·I_u)", wind.provenance.status
    return WindClimate(c.name, tuple(s.frequency for s in c.sectors), tuple(s.weibull_a_ms for s in c.sectors),
                       tuple(s.weibull_k for s in c.sectors), g, source, prov, status)


CLIMATE = Annotated[Climate, AfterValidator(_climate)]


class SectionEntry(Strict):
    from_km: num("section.from_km")
    to_km: num("section.to_km")
    speed_kmh: num("speed_kmh")
    anc_ms2: num("anc_ms2")
    curve: choice(*CURVE_SIGN, what="left, right or straight")
    cant_mm: num("cant_mm") | None = None
    bearing_deg: num("section.bearing_deg")
    exposure: num("section.exposure")
    barrier: num("section.barrier") = 1.0
    climate: str
    trains_per_year: num("section.trains_per_year")


class ThresholdEntry(Strict):
    per_passage: num("threshold.per_passage") | None = None
    per_year: num("threshold.per_year") | None = None


class LineFile(DataFile):
    climates: dict[str, file_or(CLIMATE, "a climate file path or an inline climate",
                                "the path of a climate file (relative to this file)")]
    sections: listof(SectionEntry, "a non-empty list of sections")
    restriction_floor_kmh: num("speed_kmh") = DEFAULT_FLOOR_KMH
    threshold: ThresholdEntry | None = None


def load_climate(path, wind: WindModel) -> WindClimate:
    return read(CLIMATE, Path(path), wind=wind)


def _section(s: SectionEntry, i: int, path: Path, climates: dict, default_cant_m: float) -> Section:
    field = f"sections[{i}]"
    if s.to_km <= s.from_km:
        raise ScenarioError(path, f"{field}.to_km", f"a chainage beyond from_km ({s.from_km:g} km)", s.to_km)
    if s.curve == "straight" and s.anc_ms2 > 0:
        raise ScenarioError(path, f"{field}.anc_ms2", "0 on straight track (or a curve: left or right)", s.anc_ms2)
    if s.climate not in climates:
        raise ScenarioError(path, f"{field}.climate", f"one of the line's climates ({', '.join(climates)})",
                            s.climate)
    cant_m = default_cant_m if s.cant_mm is None else s.cant_mm / 1000
    return Section(s.from_km, s.to_km, s.speed_kmh, s.anc_ms2, s.curve, s.bearing_deg, s.exposure, s.climate,
                   s.trains_per_year, round(cant_m, 6), s.barrier)


def load_line(path, wind: WindModel, default_cant_m: float) -> Line:
    """A line with its climates; ``wind`` gives the default gust factor, ``default_cant_m`` the default cant."""
    path = Path(path)
    data = read_yaml(path)
    line, climates = validate(LineFile, data, path, wind=wind), data["climates"]
    if not climates:
        raise ScenarioError(path, "climates", "a mapping name -> climate file (relative to this file) or inline "
                            "climate", {})
    files = {k: str((path.parent / v).resolve()) if isinstance(v, str) else f"{path} (inline)"
             for k, v in climates.items()}
    sections = [_section(s, i, path, line.climates, default_cant_m) for i, s in enumerate(line.sections)]
    for i, (a, b) in enumerate(zip(sections, sections[1:]), start=1):
        if not math.isclose(b.from_km, a.to_km, abs_tol=CHAINAGE_TOLERANCE_KM):
            what = "overlapping" if b.from_km < a.to_km else "a gap"
            raise ScenarioError(path, f"sections[{i}].from_km",
                                f"{a.to_km:g} (sections contiguous and increasing: the previous to_km)",
                                f"{b.from_km:g} ({what})")
    t = line.threshold if line.threshold is not None and line.threshold.model_fields_set else None
    if t is not None and (t.per_passage is None) == (t.per_year is None):
        raise ScenarioError(path, "threshold", "one of per_passage or per_year", ", ".join(t.model_fields_set))
    threshold = None if t is None else Threshold(t.per_passage, "passage") if t.per_year is None else Threshold(
        t.per_year, "year")
    return Line(line.name, tuple(sections), line.climates, line.provenance.record(), line.restriction_floor_kmh,
                threshold, str(path), files)
