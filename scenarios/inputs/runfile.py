"""Run files: which vehicle, wind model, grid and targets an assessment uses, and where it writes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import ScenarioError
from .fields import check_keys, in_range, mapping, number
from .loader import DATA
from .yamlio import read_yaml

DEFAULT_RUN = DATA / "runs" / "cwc-baseline.yaml"


@dataclass(frozen=True)
class RunSpec:
    name: str
    file: Path
    vehicle: Path
    wind: Path
    grid: Path
    targets: Path
    coefficients: Path | None = None  # overrides the table the vehicle file names
    tolerance_ms: float = 0.05
    bracket_top_ms: float = 80.0
    output_dir: Path = Path("out/cwc")
    report: bool = True


def _path(data, key, base: Path, file) -> Path:
    value = data.get(key)
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError(file, key, "a file path (relative to the run file)", value)
    path = (base / value).resolve()
    if not path.is_file():
        raise ScenarioError(file, key, "an existing file", f"{value} (looked for {path})")
    return path


def load_run(path=DEFAULT_RUN) -> RunSpec:
    path = Path(path).resolve()
    data = read_yaml(path)
    check_keys(data, ("name", "vehicle", "coefficients", "wind", "grid", "targets", "search", "outputs"), path, "")
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(path, "name", "a non-empty name", name)
    base = path.parent
    search = mapping(data.get("search"), path, "search")
    check_keys(search, ("tolerance_ms", "bracket_top_ms"), path, "search.")
    outputs = mapping(data.get("outputs"), path, "outputs")
    check_keys(outputs, ("directory", "report"), path, "outputs.")
    report = outputs.get("report", True)
    if not isinstance(report, bool):
        raise ScenarioError(path, "outputs.report", "true or false", report)
    directory = outputs.get("directory", f"out/{name}")
    if not isinstance(directory, str):
        raise ScenarioError(path, "outputs.directory", "a directory path", directory)
    tolerance = number(search.get("tolerance_ms", 0.05), path, "search.tolerance_ms", "m/s", "positive")
    in_range(tolerance, 1e-4, 2.0, path, "search.tolerance_ms", "m/s")
    top = number(search.get("bracket_top_ms", 80.0), path, "search.bracket_top_ms", "m/s", "positive")
    in_range(top, 5.0, 150.0, path, "search.bracket_top_ms", "m/s")
    return RunSpec(
        name=name, file=path, vehicle=_path(data, "vehicle", base, path), wind=_path(data, "wind", base, path),
        grid=_path(data, "grid", base, path), targets=_path(data, "targets", base, path),
        coefficients=_path(data, "coefficients", base, path) if data.get("coefficients") is not None else None,
        tolerance_ms=tolerance, bracket_top_ms=top, output_dir=Path(directory), report=report)
