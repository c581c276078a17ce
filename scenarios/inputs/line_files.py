"""Line and wind-climate files (line-risk.md §1): validated into ``optimise.risk`` objects.

Every problem is a ScenarioError naming the file, the field path, what was
expected and what was found (one line, exit status 2 at the command line).
"""

from __future__ import annotations

import math
from pathlib import Path

from crosswind.optimise.risk.inputs import CURVE_SIGN, SECTOR_FROM_DEG, Line, Section, Threshold, WindClimate
from crosswind.symbolic.parameters import MIN_SPEED_KMH
from crosswind.symbolic.wind import WindModel

from ..errors import ScenarioError
from .fields import check_keys, in_range, mapping, name, number, provenance, text
from .loader import DATA
from .yamlio import read_yaml

DEFAULT_LINE = DATA / "lines" / "example-hs-line.yaml"
#: lowest speed a restriction goes down to when the line file does not say [km/h]
DEFAULT_FLOOR_KMH = 120.0
MAX_SPEED_KMH = 600.0
#: tolerance on the sum of the sector frequencies and on the contiguity of sections
FREQUENCY_TOLERANCE = 0.005
CHAINAGE_TOLERANCE_KM = 1e-6

SECTION_REQUIRED = ("from_km", "to_km", "speed_kmh", "anc_ms2", "curve", "bearing_deg", "exposure", "climate",
                    "trains_per_year")
SECTION_OPTIONAL = ("cant_mm", "barrier")
SECTOR_FIELDS = ("from_deg", "frequency", "weibull_a_ms", "weibull_k")


# ------------------------------------------------------------------ wind climate
def climate_from_mapping(data: dict, file, wind: WindModel) -> WindClimate:
    check_keys(data, ("name", "provenance", "gust_factor", "sectors"), file, "")
    prov = provenance(data, file)
    sectors = data.get("sectors")
    if not isinstance(sectors, list) or len(sectors) != len(SECTOR_FROM_DEG):
        found = f"{len(sectors)} entries" if isinstance(sectors, list) else sectors
        raise ScenarioError(file, "sectors", "a list of 12 sectors (from_deg 0, 30, ..., 330)", found)
    columns = {k: [] for k in SECTOR_FIELDS}
    for i, (entry, centre) in enumerate(zip(sectors, SECTOR_FROM_DEG)):
        field = f"sectors[{i}]"
        if not isinstance(entry, dict):
            raise ScenarioError(file, field, "a mapping with " + ", ".join(SECTOR_FIELDS), entry)
        check_keys(entry, SECTOR_FIELDS, file, field + ".")
        for key in SECTOR_FIELDS:
            if key not in entry:
                raise ScenarioError(file, f"{field}.{key}", "this field (required)", "nothing")
        start = number(entry["from_deg"], file, f"{field}.from_deg", "deg")
        if abs(start - centre) > 1e-9:
            raise ScenarioError(file, f"{field}.from_deg", f"{centre:g} (sectors in order, 30° apart from north)", start)
        columns["frequency"].append(in_range(number(entry["frequency"], file, f"{field}.frequency", "", "non-negative"),
                                             0.0, 1.0, file, f"{field}.frequency"))
        columns["weibull_a_ms"].append(number(entry["weibull_a_ms"], file, f"{field}.weibull_a_ms", "m/s", "positive"))
        k = number(entry["weibull_k"], file, f"{field}.weibull_k", "", "positive")
        columns["weibull_k"].append(in_range(k, 0.3, 10.0, file, f"{field}.weibull_k"))
    total = sum(columns["frequency"])
    if abs(total - 1.0) > FREQUENCY_TOLERANCE:
        raise ScenarioError(file, "sectors[*].frequency", "frequencies summing to 1", f"a sum of {total:.4g}")
    if "gust_factor" in data:
        g = in_range(number(data["gust_factor"], file, "gust_factor", "", "positive"), 1.0, 3.0, file, "gust_factor")
        source, status = f"climate file '{data.get('name')}'", prov.status
    else:
        g = wind.gust_factor()
        source, status = f"wind model '{wind.name}' (1 + A·I_u)", wind.provenance.status
    return WindClimate(name(data, file), tuple(columns["frequency"]), tuple(columns["weibull_a_ms"]),
                       tuple(columns["weibull_k"]), g, source, prov, status)


def load_climate(path, wind: WindModel) -> WindClimate:
    path = Path(path)
    return climate_from_mapping(read_yaml(path), path, wind)


def _climates(data: dict, path: Path, wind: WindModel) -> tuple[dict[str, WindClimate], dict[str, str]]:
    block = data.get("climates")
    if not isinstance(block, dict) or not block:
        raise ScenarioError(path, "climates", "a mapping name -> climate file (relative to this file) or inline "
                            "climate", block)
    climates, files = {}, {}
    for key, value in block.items():
        field = f"climates.{key}"
        if isinstance(value, str):
            file = (path.parent / value).resolve()
            if not file.is_file():
                raise ScenarioError(path, field, "the path of a climate file (relative to this file)", value)
            climates[str(key)], files[str(key)] = load_climate(file, wind), str(file)
        elif isinstance(value, dict):
            climates[str(key)] = climate_from_mapping(value, f"{path} ({field})", wind)
            files[str(key)] = f"{path} (inline)"
        else:
            raise ScenarioError(path, field, "a climate file path or an inline climate", value)
    return climates, files


# ------------------------------------------------------------------ line
def _section(entry, i: int, path: Path, climates: dict, default_cant_m: float) -> Section:
    field = f"sections[{i}]"
    if not isinstance(entry, dict):
        raise ScenarioError(path, field, "a mapping with " + ", ".join(SECTION_REQUIRED), entry)
    check_keys(entry, SECTION_REQUIRED + SECTION_OPTIONAL, path, field + ".")
    for key in SECTION_REQUIRED:
        if key not in entry:
            raise ScenarioError(path, f"{field}.{key}", "this field (required)", "nothing")

    def num(key, unit="", rule=""):
        return number(entry[key], path, f"{field}.{key}", unit, rule)

    start, end = num("from_km", "km"), num("to_km", "km")
    if end <= start:
        raise ScenarioError(path, f"{field}.to_km", f"a chainage beyond from_km ({start:g} km)", end)
    speed = num("speed_kmh", "km/h", "positive")
    if speed < MIN_SPEED_KMH:
        raise ScenarioError(path, f"{field}.speed_kmh", f"a line speed of at least {MIN_SPEED_KMH:.0f} km/h (the "
                            "model's lower limit)", speed)
    in_range(speed, MIN_SPEED_KMH, MAX_SPEED_KMH, path, f"{field}.speed_kmh", "km/h")
    curve = entry["curve"]
    if curve not in CURVE_SIGN:
        raise ScenarioError(path, f"{field}.curve", "left, right or straight", curve)
    anc = in_range(num("anc_ms2", "m/s2", "non-negative"), 0.0, 3.0, path, f"{field}.anc_ms2", "m/s2")
    if curve == "straight" and anc > 0:
        raise ScenarioError(path, f"{field}.anc_ms2", "0 on straight track (or a curve: left or right)", anc)
    bearing = num("bearing_deg", "deg")
    if not 0 <= bearing < 360:
        raise ScenarioError(path, f"{field}.bearing_deg", "a bearing within 0-360 degrees (clockwise from north)",
                            bearing)
    climate = entry["climate"]
    if climate not in climates:
        raise ScenarioError(path, f"{field}.climate", f"one of the line's climates ({', '.join(climates)})", climate)
    exposure = in_range(num("exposure", "", "non-negative"), 0.0, 5.0, path, f"{field}.exposure")
    barrier = number(entry.get("barrier", 1.0), path, f"{field}.barrier")
    if not 0 < barrier <= 1:
        raise ScenarioError(path, f"{field}.barrier", "a sheltering factor in (0, 1]", barrier)
    cant_mm = entry.get("cant_mm")
    cant_m = default_cant_m if cant_mm is None else in_range(
        number(cant_mm, path, f"{field}.cant_mm", "mm", "non-negative"), 0.0, 250.0, path, f"{field}.cant_mm") / 1000
    trains = num("trains_per_year", "", "non-negative")
    return Section(start, end, speed, anc, curve, bearing, exposure, climate, trains, round(cant_m, 6), barrier)


def _threshold(data: dict, path: Path) -> Threshold | None:
    block = mapping(data.get("threshold"), path, "threshold", "a mapping with per_passage or per_year")
    if not block:
        return None
    check_keys(block, ("per_passage", "per_year"), path, "threshold.")
    if len(block) != 1:
        raise ScenarioError(path, "threshold", "one of per_passage or per_year", ", ".join(block))
    per, value = next(iter(block.items()))
    return Threshold(number(value, path, f"threshold.{per}", "", "positive"), per.removeprefix("per_"))


def load_line(path, wind: WindModel, default_cant_m: float) -> Line:
    """A line with its climates; ``wind`` gives the default gust factor, ``default_cant_m`` the default cant."""
    path = Path(path)
    data = read_yaml(path)
    check_keys(data, ("name", "provenance", "climates", "sections", "restriction_floor_kmh", "threshold"), path, "")
    line_name = name(data, path)
    prov = provenance(data, path)
    climates, files = _climates(data, path, wind)
    entries = data.get("sections")
    if not isinstance(entries, list) or not entries:
        raise ScenarioError(path, "sections", "a non-empty list of sections", entries)
    sections = [_section(e, i, path, climates, default_cant_m) for i, e in enumerate(entries)]
    for i, (a, b) in enumerate(zip(sections, sections[1:]), start=1):
        if not math.isclose(b.from_km, a.to_km, abs_tol=CHAINAGE_TOLERANCE_KM):
            what = "overlapping" if b.from_km < a.to_km else "a gap"
            raise ScenarioError(path, f"sections[{i}].from_km", f"{a.to_km:g} (sections contiguous and increasing: "
                                "the previous to_km)", f"{b.from_km:g} ({what})")
    floor = number(data.get("restriction_floor_kmh", DEFAULT_FLOOR_KMH), path, "restriction_floor_kmh", "km/h")
    in_range(floor, MIN_SPEED_KMH, MAX_SPEED_KMH, path, "restriction_floor_kmh", "km/h")
    text(line_name, path, "name")
    return Line(line_name, tuple(sections), climates, prov, floor, _threshold(data, path), str(path), files)
