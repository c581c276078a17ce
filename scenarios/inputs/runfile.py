"""Run files: which vehicle, wind model, grid and targets an assessment uses, and where it writes."""

from dataclasses import dataclass, field
from pathlib import Path

from pydantic import StrictBool

from ..errors import ScenarioError
from .loader import DATA
from .schema import Strict, listof, num, renamed, text, validate, whole
from .yamlio import read_yaml

DEFAULT_RUN = DATA / "runs" / "cwc-baseline.yaml"


@dataclass(frozen=True)
class ProbabilisticSettings:
    """How a probabilistic CWC spends its realisations (used when the run's wind is turbulent)."""

    probabilities: tuple[float, ...] = (0.5,)
    realisations_per_point: int = 160
    seed: int = 0
    bootstrap_replicates: int = 200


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
    probabilistic: ProbabilisticSettings = field(default_factory=ProbabilisticSettings)


class Search(Strict):
    tolerance_ms: num("search.tolerance_ms") = 0.05
    bracket_top_ms: num("search.bracket_top_ms") = 80.0


class Probabilistic(Strict):
    probabilities: listof(num("probabilistic.probability"), "a non-empty list of probabilities strictly between 0 and 1") = [0.5]
    realisations_per_point: whole(32, 100_000) = 160
    seed: whole(0) = 0
    bootstrap_replicates: whole(0, 100_000) = 200


class Outputs(Strict):
    directory: text("a directory path") | None = None
    report: StrictBool = True


_file = text("a file path (relative to the run file)")


class RunFile(Strict):
    name: text("a non-empty name")
    vehicle: _file
    wind: _file
    grid: _file
    targets: _file
    coefficients: _file | None = None
    search: Search = Search()
    outputs: Outputs = Outputs()
    probabilistic: Probabilistic = Probabilistic()


def _path(value: str, key: str, base: Path, file) -> Path:
    path = (base / value).resolve()
    if not path.is_file():
        raise ScenarioError(file, key, "an existing file", f"{value} (looked for {path})")
    return path


def load_run(path=DEFAULT_RUN) -> RunSpec:
    path = Path(path).resolve()
    data = read_yaml(path)
    for block in ("search", "outputs", "probabilistic"):  # an empty block (null) means the defaults
        data[block] = {} if data.get(block) is None else data[block]
    data["search"] = renamed(data["search"], {"tol_ms": "tolerance_ms", "top_ms": "bracket_top_ms"}, path, "search.")
    r = validate(RunFile, data, path)
    files = {k: _path(getattr(r, k), k, path.parent, path) for k in ("vehicle", "wind", "grid", "targets")}
    return RunSpec(name=r.name, file=path, **files, coefficients=None if r.coefficients is None else _path(
        r.coefficients, "coefficients", path.parent, path), tolerance_ms=r.search.tolerance_ms,
        bracket_top_ms=r.search.bracket_top_ms, output_dir=Path(r.outputs.directory or f"out/{r.name}"),
        report=r.outputs.report, probabilistic=ProbabilisticSettings(
            tuple(r.probabilistic.probabilities), r.probabilistic.realisations_per_point, r.probabilistic.seed,
            r.probabilistic.bootstrap_replicates))
