"""Helpers of the executed documentation pages: the tables they show are made from the package, never typed.

``setup()`` is the hidden first cell of every executed page: ``%%bash`` cells then run with ``-eo pipefail``, so
any failing command (not only the last one of a cell) fails the docs build.  ``schema_fields(kind)`` flattens the
JSON Schema that ``crosswind schema KIND`` prints into one row per field; ``columns(name)`` gives the documented
columns of an output CSV file, checked against the column list the code writes.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent


def setup() -> None:
    """Make ``%%bash`` cells strict: run with errexit and pipefail, stdout and stderr shown in the order written,
    and any non-zero status an error of the cell (so of the docs build)."""
    from IPython import get_ipython

    ip = get_ipython()

    def strict_bash(line, cell):
        done = subprocess.run(["bash", "-eo", "pipefail", "-c", cell], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
        print(done.stdout, end="")
        if done.returncode:
            raise subprocess.CalledProcessError(done.returncode, cell)

    ip.register_magic_function(strict_bash, "cell", "bash")


def kinds() -> tuple[str, ...]:
    """Every input kind crosswind reads, as ``crosswind schema`` names them."""
    from crosswind.scenarios.inputs.kinds import SCHEMA_KINDS

    return tuple(SCHEMA_KINDS)


def schema(kind: str) -> dict:
    """The JSON Schema of ``kind``: the text ``crosswind schema KIND`` prints (and the package ships)."""
    from crosswind.scenarios.inputs.kinds import schema_text

    return json.loads(schema_text(kind))


def _resolve(node: dict, root: dict) -> dict:
    while "$ref" in node:
        name = node["$ref"].split("/")[-1]
        node = {**root["$defs"][name], **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _number(v) -> str:
    return f"{v:g}" if isinstance(v, float) and math.isfinite(v) else str(v)


def _limits(node: dict) -> str:
    parts = []
    if "enum" in node:
        parts.append(" / ".join(f"`{e}`" for e in node["enum"]))
    if "const" in node:
        parts.append(f"`{node['const']}`")
    low = [(">", node["exclusiveMinimum"])] if "exclusiveMinimum" in node else []
    low += [("≥", node["minimum"])] if "minimum" in node else []
    high = [("<", node["exclusiveMaximum"])] if "exclusiveMaximum" in node else []
    high += [("≤", node["maximum"])] if "maximum" in node else []
    if low:  # the tighter bound of the two is the one that binds
        op, v = max(low, key=lambda b: (b[1], b[0] == ">"))
        parts.append(f"{op} {_number(v)}")
    if high:
        op, v = min(high, key=lambda b: (b[1], b[0] != "<"))
        parts.append(f"{op} {_number(v)}")
    if "minItems" in node and node.get("maxItems") == node["minItems"]:
        parts.append(f"exactly {node['minItems']} entries")
    elif "minItems" in node:
        parts.append(f"at least {node['minItems']} entries")
    if "maxItems" in node and node.get("minItems") != node["maxItems"]:
        parts.append(f"at most {node['maxItems']} entries")
    if node.get("uniqueItems"):
        parts.append("distinct")
    if node.get("minLength"):
        parts.append("non-empty text")
    if "minProperties" in node:
        parts.append(f"at least {node['minProperties']} entries")
    return ", ".join(parts)


def _unit(node: dict) -> str:
    text = node.get("description", "")
    if text.startswith("[") and "]" in text:
        return text[1:text.index("]")]
    items = node.get("items")
    if isinstance(items, dict):
        return _unit(items)
    return "1" if node.get("type") in ("number", "integer") else ""  # a number without a unit is a pure number


def _type(node: dict) -> str:
    t = node.get("type")
    if t == "array":
        inner = node.get("items", {})
        return f"list of {_type(inner) or 'values'}" if isinstance(inner, dict) else "list"
    if t == "object" or "properties" in node:
        return "mapping"
    return t or ("choice" if "enum" in node or "const" in node else "")


def _rows(node: dict, root: dict, path: str, required: bool, out: list) -> None:
    node = _resolve(node, root)
    options = node.get("anyOf") or node.get("oneOf")
    if options:  # optional (one option null) or one of several forms: describe each non-null form
        real = [_resolve(o, root) for o in options if o.get("type") != "null"]
        nullable = len(real) < len(options)
        shared = {k: v for k, v in node.items() if k not in ("anyOf", "oneOf")}
        if len(real) == 1:
            _rows({**real[0], **shared}, root, path, required and not nullable, out)
            return
        for option in real:
            _rows({**option, **shared}, root, path, required and not nullable, out)
        return
    default = node.get("default", None)
    shown_default = "" if "default" not in node else json.dumps(default) if not isinstance(default, (int, float)) \
        else _number(default)
    if node.get("type") == "object" or "properties" in node or "patternProperties" in node \
            or isinstance(node.get("additionalProperties"), dict):
        if path and node.get("properties"):
            out.append((path, "mapping", "", _limits(node), required, shown_default))
        if path and not node.get("properties"):
            out.append((path, "mapping", "", _limits(node), required, shown_default))
        need = set(node.get("required", ()))
        for name, child in node.get("properties", {}).items():
            _rows(child, root, f"{path}.{name}" if path else name, name in need, out)
        for child in node.get("patternProperties", {}).values():  # number keys: a speed in km/h, a yaw angle
            _rows(child, root, f"{path}.<number>", False, out)
        extra = node.get("additionalProperties")
        if isinstance(extra, dict):
            _rows(extra, root, f"{path}.<name>", False, out)
        return
    items = node.get("items")
    if node.get("type") == "array" and isinstance(items, dict):
        inner = _resolve(items, root)
        if inner.get("type") == "object" or "properties" in inner:
            out.append((path, "list of mappings", "", _limits(node), required, shown_default))
            _rows(inner, root, f"{path}[]", True, out)
            return
    out.append((path, _type(node), _unit(node), _limits(node), required, shown_default))


def schema_fields(kind: str) -> list[tuple[str, str, str, str, bool, str]]:
    """(field path, type, unit, allowed values, required, default) for every field of ``kind``'s schema; a kind
    with several forms (a wind file's ``model``) lists each form's fields, the form in the path."""
    root = schema(kind)
    out: list = []
    forms = root.get("oneOf")
    if forms and "properties" not in root:
        for form in forms:
            form = _resolve(form, root)
            label = next((f"model: {p['const']}" for p in form.get("properties", {}).values() if "const" in p), "")
            rows: list = []
            _rows(form, root, "", True, rows)
            out += [(f"{p} ({label})" if label else p, *rest) for p, *rest in rows]
        return out
    _rows(root, root, "", True, out)
    return out


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|") if text else ""


def schema_table(kind: str):
    """The Markdown table of ``kind``'s fields (displayed by an executed cell)."""
    from IPython.display import Markdown

    lines = ["| field | type | unit | allowed | required | default |", "|---|---|---|---|---|---|"]
    for path, typ, unit, allowed, required, default in schema_fields(kind):
        lines.append(f"| `{path}` | {_cell(typ)} | {_cell(unit)} | {_cell(allowed)} | {'yes' if required else ''} | "
                     f"{_cell(default)} |")
    return Markdown("\n".join(lines))


# --- output files ---------------------------------------------------------------------------------------------

#: every column of every CSV file a subcommand writes: (column, unit, meaning).  ``code_columns`` names the
#: tuple the code writes, so that a column added or renamed in the code fails the build until it is documented.
CWC_POINT = [
    ("anc_ms2", "m/s²", "uncompensated lateral acceleration a_nc of the operating point"),
    ("wind_angle_deg", "°", "wind angle β_w to the track"),
    ("speed_kmh", "km/h", "vehicle speed"),
    ("mark", "", "`C` a calibration point, `*` a point the standard requires, empty otherwise"),
]
OUTPUTS: dict[str, dict] = {
    "cwc.csv": {
        "command": "crosswind cwc (a deterministic wind)",
        "code_columns": ("crosswind.scenarios.outputs.results", "COLUMNS"),
        "columns": CWC_POINT + [
            ("cwc_ms", "m/s", "the CWC: gust peak at which the windward bogie reaches the unloading limit (rounded)"),
            ("rcwc_ms", "m/s", "the target (Reference) CWC of the target set at this point"),
            ("margin_ms", "m/s", "cwc_ms − rcwc_ms (negative: below the target, the interoperable vehicle's side)"),
            ("simulations", "1", "simulations the root search used"),
            ("bogie", "1", "the governing bogie: 1 front, 2 rear"),
            ("status", "", "`ok`, or why there is no CWC (e.g. above the bracket top, beyond the coefficient table)"),
            ("wall_s", "s", "wall-clock time of the point"),
            ("reason", "", "why a point has no CWC, in words (a failed simulation's reason, a refused point)"),
            ("cwc_unrounded_ms", "m/s", "the CWC at full precision (what `--resume` reads back)"),
        ]},
    "time_series.csv": {
        "command": "crosswind simulate --out",
        "code_columns": ("crosswind.scenarios.runs.simulate", "SERIES_COLUMNS"),
        "columns": [
            ("t_s", "s", "time"),
            ("wind_ms", "m/s", "the wind speed of the gust at the car"),
            ("dq_q0_front", "1", "ΔQ/Q0 of the front bogie, filtered"),
            ("dq_q0_rear", "1", "ΔQ/Q0 of the rear bogie, filtered"),
            ("dq_q0_front_raw", "1", "ΔQ/Q0 of the front bogie, unfiltered"),
            ("dq_q0_rear_raw", "1", "ΔQ/Q0 of the rear bogie, unfiltered"),
        ] + [(f"Q_{i}{s}_n", "N", f"wheel load Q of wheelset {i}, side {s} ({'+y, leeward' if s == 'a' else '−y, windward'})")
             for i in range(1, 5) for s in "ab"]},
    "cwc.csv (turbulent wind)": {
        "command": "crosswind cwc with a turbulent wind (here with the default --probability 0.5)",
        "code_columns": ("crosswind.scenarios.runs.probabilistic_outputs", "columns", (0.5,)),
        "columns": CWC_POINT + [
            ("cwc_p50_mean_ms", "m/s", "U_0.5: the mean wind at which the fitted fragility curve reaches p = 0.5 "
             "(one group of four columns per requested p, `p50` naming p = 0.5)"),
            ("cwc_p50_low_ms", "m/s", "lower end of its bootstrap 95 % interval"),
            ("cwc_p50_high_ms", "m/s", "upper end of its bootstrap 95 % interval"),
            ("cwc_p50_gust_equivalent_ms", "m/s", "U_0.5 × the gust factor 1 + A·I_u, comparable with a gust peak"),
            ("cwc_deterministic_ms", "m/s", "the deterministic CWC of the Chinese-hat twin at this point"),
            ("rcwc_ms", "m/s", "the target (Reference) CWC"),
            ("margin_ms", "m/s", "gust equivalent − rcwc_ms"),
            ("ratio_to_deterministic", "1", "gust equivalent / cwc_deterministic_ms"),
            ("realisations", "1", "turbulent records simulated at this point"),
            ("simulations", "1", "simulations made for this point"),
            ("levels", "1", "mean-wind levels the records were spent at"),
            ("fit_accepted", "", "whether the pooled Kolmogorov–Smirnov test accepts the Gumbel fit at 5 %"),
            ("fit_p_value", "1", "that test's p-value"),
            ("failures", "1", "records whose simulation failed"),
            ("status", "", "`ok`, or `no-fit` and the like"),
            ("reason", "", "why a point has no result, when it has none"),
        ]},
    "fragility.csv": {
        "command": "crosswind cwc with a turbulent wind",
        "code_columns": ("crosswind.scenarios.runs.probabilistic_outputs", "FRAGILITY_COLUMNS"),
        "columns": CWC_POINT[:3] + [
            ("mean_wind_ms", "m/s", "the mean-wind level U"),
            ("realisations", "1", "records at this level"),
            ("exceedances", "1", "records whose max ΔQ/Q0 exceeded the limit"),
            ("p_exceed", "1", "exceedances / realisations"),
            ("p_exceed_low", "1", "lower end of its Wilson 95 % interval"),
            ("p_exceed_high", "1", "upper end of its Wilson 95 % interval"),
            ("p_exceed_fit", "1", "the fitted curve's probability at U"),
        ]},
    "morris.csv": {
        "command": "crosswind screen (in OUT/screening)",
        "code_columns": ("crosswind.scenarios.runs.screening", "CSV_HEADER"),
        "columns": [
            ("rank", "1", "rank by μ*"),
            ("name", "", "the candidate variable's name"),
            ("mu_star", "1", "μ*: mean absolute elementary effect on max ΔQ/Q0 (over the unit-cube step)"),
            ("mu", "1", "μ: mean elementary effect (its sign: the direction of the effect)"),
            ("sigma", "1", "σ: spread of the elementary effects (interaction, nonlinearity)"),
            ("mu_star_conf", "1", "bootstrap confidence half-width of μ*"),
            ("retained", "", "whether stage 1 calibrates it"),
        ]},
    "risk.csv": {
        "command": "crosswind risk",
        "code_columns": ("crosswind.scenarios.runs.risk_outputs", "COLUMNS"),
        "columns": [
            ("from_km", "km", "section start (chainage of the up direction)"),
            ("to_km", "km", "section end"),
            ("direction", "", "`up` or `down`"),
            ("speed_kmh", "km/h", "line speed"),
            ("anc_ms2", "m/s²", "a_nc at line speed"),
            ("curve", "", "`left`, `right` or `straight`, as this direction sees it"),
            ("cant_mm", "mm", "cant"),
            ("bearing_deg", "°", "heading of this direction, clockwise from north"),
            ("exposure", "1", "local speed-up of the climate's reference wind"),
            ("barrier", "1", "sheltering factor of a wind barrier (1: none)"),
            ("climate", "", "the section's climate name"),
            ("trains_per_year", "1/year", "passages per year in this direction"),
            ("worst_sector_from_deg", "°", "the wind sector (from) that contributes most"),
            ("worst_wind_angle_deg", "°", "its wind angle β_w to the track"),
            ("worst_anc_ms2", "m/s²", "the a_nc used for it (0 when the wind pushes towards the inside of the curve)"),
            ("worst_cwc_ms", "m/s", "the CWC at that sector's conditions"),
            ("p_per_passage", "1", "probability per passage that a gust exceeds the CWC, summed over sectors"),
            ("exceedances_per_year", "1/year", "p_per_passage × trains_per_year"),
            ("p_per_passage_without_barrier", "1", "the same without the barrier"),
            ("unassessed_sectors", "1", "sectors that take the vehicle beyond its coefficient table"),
            ("restricted_speed_kmh", "km/h", "the speed that meets the threshold (empty: none needed)"),
            ("restriction", "", "the restriction in words (empty when none is needed)"),
            ("restricted_unassessed_sectors", "1", "sectors not assessed at the restricted speed"),
        ]},
    "risk.csv (--compare)": {
        "command": "crosswind risk --compare VEHICLE (columns added)",
        "code_columns": ("crosswind.scenarios.runs.risk_outputs", "COMPARE_COLUMNS"),
        "columns": [
            ("compare_vehicle", "", "the second vehicle's name"),
            ("p_per_passage_compare", "1", "its probability per passage"),
            ("exceedances_per_year_compare", "1/year", "its exceedances per year"),
            ("p_ratio_compare", "1", "p_per_passage_compare / p_per_passage"),
        ]},
    "risk.csv (--fragility)": {
        "command": "crosswind risk --fragility (columns added)",
        "code_columns": ("crosswind.scenarios.runs.risk_outputs", "FRAGILITY_COLUMNS"),
        "columns": [
            ("p_per_passage_fragility", "1", "probability per passage from the fragility curves"),
            ("exceedances_per_year_fragility", "1/year", "the same per year"),
            ("p_ratio_fragility", "1", "p_per_passage_fragility / p_per_passage"),
            ("fragility_worst_sector_from_deg", "°", "the sector contributing most to the fragility figure"),
            ("fragility_worst_wind_angle_deg", "°", "its wind angle to the track"),
            ("fragility_median_ratio", "1", "U50·G/û: the curve's median against the gust-factor CWC"),
            ("p_fragility_one_record", "1", "the same without the record-length scaling (the section as one record)"),
            ("p_fragility_median_step", "1", "the figure had each curve been a step at its median"),
            ("records_per_section", "1", "section length / (record length T × speed V)"),
            ("fragility_extrapolated_share", "1", "share of the figure from below the lowest simulated level"),
            ("fragility_half_p_record", "1", "worst sector: half its integral comes from where the record's P is "
             "below this"),
            ("fragility_uncovered_sectors", "1", "sectors with wind whose curve fell back to the step at û/G"),
            ("fragility_reason", "", "why the two figures differ by more than a factor 10, when they do"),
        ]},
    "reference-check.csv": {
        "command": "crosswind reference-check",
        "code_columns": ("crosswind.scenarios.runs.reference_check", "CSV_COLUMNS"),
        "columns": [
            ("from_km", "km", "section start"),
            ("to_km", "km", "section end"),
            ("direction", "", "`up` or `down`"),
            ("speed_kmh", "km/h", "line speed"),
            ("anc_ms2", "m/s²", "a_nc at line speed"),
            ("reference_p_per_passage", "1", "the reference vehicle's probability per passage"),
            ("max_variant_p_per_passage", "1", "the largest of the variants'"),
            ("worst_variant", "", "which variant that is"),
            ("ratio", "1", "max_variant_p_per_passage / reference_p_per_passage"),
            ("bounded", "", "whether the reference's risk is at least every variant's"),
            ("unassessed_sectors", "1", "sectors that take some vehicle beyond its coefficient table"),
        ]},
    "reference-check-weaker.csv": {
        "command": "crosswind reference-check",
        "code_columns": ("crosswind.scenarios.runs.reference_check", "WEAKER_COLUMNS"),
        "columns": [
            ("variant", "", "the variant that is weaker than the reference at this surface node"),
            ("cant_mm", "mm", "cant of the node"),
            ("anc_ms2", "m/s²", "a_nc of the node"),
            ("speed_kmh", "km/h", "speed of the node"),
            ("wind_angle_deg", "°", "wind angle of the node"),
            ("reference_cwc_ms", "m/s", "the reference's CWC there"),
            ("variant_cwc_ms", "m/s", "the variant's CWC there"),
            ("shortfall_ms", "m/s", "reference_cwc_ms − variant_cwc_ms"),
        ]},
    "adversary.csv": {
        "command": "crosswind reference-check --adversary N (N > 0)",
        "code_columns": ("crosswind.scenarios.runs.adversary", "ADVERSARY_COLUMNS"),
        "columns": [
            ("name", "", "the adversary (adversary-NN)"),
            ("start_variant", "", "the variant the search started from"),
            ("start_ratio", "1", "its ratio to the reference among the risks that matter"),
            ("final_ratio", "1", "the delivered adversary's ratio"),
            ("line_total_ratio", "1", "the ratio of the line totals"),
            ("from_km", "km", "where the final ratio is: section start"),
            ("to_km", "km", "section end"),
            ("direction", "", "`up` or `down`"),
            ("vehicle", "", "the adversary's vehicle file"),
            ("iterations", "1", "SLSQP iterations"),
            ("simulations", "1", "simulations this run made (a replay from the logs counts none)"),
            ("sensitivity_simulations", "1", "simulations with an adjoint sweep"),
            ("min_required_margin_ms", "m/s", "the smallest CWC − RCWC at the required points"),
            ("status", "", "how the search ended"),
        ]},
    "rounds.csv": {
        "command": "crosswind reference-check --robust",
        "code_columns": ("crosswind.scenarios.runs.robust", "ROUND_COLUMNS"),
        "columns": [
            ("round", "1", "round number, from 0"),
            ("reference", "", "the round's reference vehicle file"),
            ("worst_ratio", "1", "the worst ratio among the risks that matter"),
            ("worst_section", "", "where it is"),
            ("min_margin_ms", "m/s", "the reference's smallest CWC − RCWC over the 77 points"),
            ("max_margin_ms", "m/s", "its largest"),
            ("constraints_added", "1", "fleet bounds this round added"),
            ("constraints", "1", "fleet bounds in force"),
            ("unboundable", "1", "nodes where a vehicle exceeds the limit without wind (no bound possible)"),
            ("adversaries", "1", "adversary searches this round"),
            ("feasible", "", "whether a vehicle inside the bounds met every constraint"),
            ("wall_s", "s", "wall-clock time of the round"),
        ]},
    "geometry.csv": {
        "command": "crosswind contact",
        "code_columns": ("crosswind.scenarios.runs.contact", "GEOMETRY_COLUMNS"),
        "columns": [
            ("y_mm", "mm", "lateral displacement of the wheelset"),
            ("delta_r_mm", "mm", "rolling-radius difference Δr (left − right)"),
            ("contact_angle_left_deg", "°", "contact angle, left wheel"),
            ("contact_angle_right_deg", "°", "contact angle, right wheel"),
            ("wheelset_roll_rad", "rad", "wheelset roll angle"),
            ("rise_mm", "mm", "rise of the wheelset centre"),
            ("rolling_radius_left_mm", "mm", "rolling radius, left wheel"),
            ("rolling_radius_right_mm", "mm", "rolling radius, right wheel"),
            ("wheel_y_left_mm", "mm", "contact point on the left wheel profile, y"),
            ("wheel_z_left_mm", "mm", "contact point on the left wheel profile, z"),
            ("rail_y_left_mm", "mm", "contact point on the left rail profile, y"),
            ("rail_z_left_mm", "mm", "contact point on the left rail profile, z"),
            ("wheel_y_right_mm", "mm", "contact point on the right wheel profile, y"),
            ("wheel_z_right_mm", "mm", "contact point on the right wheel profile, z"),
            ("rail_y_right_mm", "mm", "contact point on the right rail profile, y"),
            ("rail_z_right_mm", "mm", "contact point on the right rail profile, z"),
            ("two_point_left", "", "whether the left wheel touches at two points"),
            ("two_point_right", "", "whether the right wheel touches at two points"),
        ]},
    "conicity.csv": {
        "command": "crosswind contact",
        "code_columns": ("crosswind.scenarios.runs.contact", "CONICITY_COLUMNS"),
        "columns": [
            ("amplitude_mm", "mm", "amplitude of the wheelset's lateral oscillation"),
            ("equivalent_conicity", "1", "tan γe by EN 15302's integration (empty where the oscillation leaves the "
             "displacement range)"),
        ]},
}


def code_columns(name: str) -> tuple[str, ...]:
    """The column tuple the code writes for output ``name``."""
    import importlib

    where = OUTPUTS[name]["code_columns"]
    value = getattr(importlib.import_module(where[0]), where[1])
    return tuple(value(*where[2:]) if callable(value) else value)


def columns_table(name: str):
    """The Markdown table of output ``name``'s columns; refuses to render when the code writes other columns."""
    from IPython.display import Markdown

    documented = tuple(c for c, _, _ in OUTPUTS[name]["columns"])
    written = code_columns(name)
    if documented != written:
        raise AssertionError(f"{name}: the docs list {documented}, the code writes {written}")
    lines = ["| column | unit | meaning |", "|---|---|---|"]
    lines += [f"| `{c}` | {u or '—'} | {m} |" for c, u, m in OUTPUTS[name]["columns"]]
    return Markdown("\n".join(lines))
