"""`crosswind risk --fragility`: the line's risk from fragility curves, beside the gust-factor result.

The deterministic surface (the turbulent wind's Chinese-hat twin: the same
A, I_u, C) is built by ``risk.run_risk`` as for every risk run.  Here: a
reduced node set of it (``optimise.risk.fragility.reduced_axes``, at most
``max_nodes``), one fragility curve per node through the executor (levels
down to P ≈ ``low_tail_p``), carried to every section's conditions and
integrated over the Weibull climates (``assess_line_fragility``).

Every finished curve is one line of a verified log
``fragility-nodes-KEY.jsonl`` (``optimise.log.EvaluationLog``), KEY the
content of the inputs (vehicle, environment and turbulent wind by value,
cant, level plan, seed, code version); a later run into the same folder
reads the verified curves back and computes only the rest, as the surfaces
are reused: a killed run simply continues.
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from crosswind.optimise.fragility import FragilityCurve, LevelPlan, point_fragility
from crosswind.optimise.log import EvaluationLog
from crosswind.optimise.probabilistic import plan_for
from crosswind.optimise.risk import CwcSurface, Line
from crosswind.optimise.risk.fragility import (
    PROBABILITIES,
    FragilityRisk,
    NodeCurves,
    assess_line_fragility,
    at_probability,
    low_tail_exceedance,
    quantile_ratios,
    reduced_axes,
)
from crosswind.optimise.risk.inputs import SectionArrays
from crosswind.symbolic.batch import Completions
from crosswind.symbolic.grid import GridPoint
from crosswind.symbolic.parameters import Environment, Provenance, Vehicle
from crosswind.symbolic.simulate import BeyondTable, SimulationSettings, cached_simulator
from crosswind.symbolic.wind.turbulent import TurbulentWind

from ..inputs import DATA, Scenario
from ..outputs.progress import progress_bar
from ..outputs.results import fingerprint

#: the embedded turbulent wind file `risk --fragility` uses without --wind
DEFAULT_TURBULENT = DATA / "wind" / "turbulent-reconstructed.yaml"
OK = "ok"
_ANONYMOUS = Provenance("", "assumed")


@dataclass(frozen=True)
class FragilitySettings:
    """How many nodes get full curves and how each curve spends its realisations."""

    max_nodes: int = 40
    realisations_per_node: int = 160
    low_tail_p: float = 1e-3  # the curves' levels reach down to this fitted probability
    seed: int = 0

    def plan(self) -> LevelPlan:
        return plan_for(self.realisations_per_node, self.low_tail_p)


@dataclass(frozen=True)
class NodeTask:
    """One node's curve (picklable, sent to a worker)."""

    vehicle: Vehicle
    env: Environment  # at the surface's cant
    wind: TurbulentWind
    settings: SimulationSettings
    point: GridPoint
    cwc_deterministic_ms: float
    seed: int
    plan: LevelPlan


@dataclass(frozen=True)
class NodeDetail:
    """A reduced node: its deterministic CWC and its curve (None, with the reason, when it has none)."""

    cant_m: float
    anc_ms2: float
    speed_kmh: float
    wind_angle_deg: float
    cwc_deterministic_ms: float
    status: str
    reason: str = ""
    curve: FragilityCurve | None = None
    wall_s: float = 0.0

    @property
    def key(self) -> tuple[float, float, float]:
        return (self.anc_ms2, self.speed_kmh, self.wind_angle_deg)

    @property
    def usable(self) -> bool:
        """A curve whose location rises with U (else its low tail cannot be continued: not used)."""
        return self.curve is not None and self.curve.params.location_slope_per_ms > 0

    def p_exceed(self):
        """The curve as the risk uses it: the fit, its low tail continued (``low_tail_exceedance``)."""
        c = self.curve
        return low_tail_exceedance(c.params.location_at, c.params.scale_at, c.limit, self.lowest_level_ms())

    def ratios(self) -> np.ndarray:
        """U_q / (û/G) at the tabulated probabilities (NaN without a usable curve)."""
        if not self.usable:
            return np.full(len(PROBABILITIES), np.nan)
        return quantile_ratios(self.p_exceed(), self.cwc_deterministic_ms / self.curve.gust_factor)

    def ratio(self, p: float = 0.5) -> float:
        """U_p × G / û: the probabilistic over the deterministic CWC (NaN without a usable curve), from the
        curve's quantiles as the risk uses them (any p, the low tail continued)."""
        return float(at_probability(self.ratios(), PROBABILITIES, p))

    def spread(self, p_low: float = 1e-3) -> float:
        """U at P = ``p_low`` over U at P = 0.5: how far below its median the curve's low tail reaches."""
        return self.ratio(p_low) / self.ratio(0.5)

    def lowest_level_ms(self) -> float:
        return float("nan") if self.curve is None else min(lv.mean_wind_ms for lv in self.curve.levels)

    def to_json(self) -> dict:
        d = {k: getattr(self, k) for k in ("cant_m", "anc_ms2", "speed_kmh", "wind_angle_deg",
                                            "cwc_deterministic_ms", "status", "reason", "wall_s")}
        return d | {"curve": None if self.curve is None else self.curve.to_json()}

    @classmethod
    def from_json(cls, d: dict) -> NodeDetail:
        curve = None if d.get("curve") is None else FragilityCurve.from_json(d["curve"])
        return cls(**{k: v for k, v in d.items() if k != "curve"}, curve=curve)


@dataclass(frozen=True)
class FragilityResult:
    """The fragility side of a risk run."""

    wind: TurbulentWind
    wind_file: str
    settings: FragilitySettings
    details: tuple[NodeDetail, ...]
    nodes: dict[float, NodeCurves]
    risk: FragilityRisk
    logs: tuple[Path, ...]
    computed: int  # curves computed in this run (the others read back from the logs)
    wall_s: float
    extra: dict = field(default_factory=dict)

    @property
    def with_curves(self) -> int:
        """Nodes whose curve the risk uses."""
        return sum(d.usable for d in self.details)

    @property
    def simulations(self) -> int:
        return sum(int(d.curve.meta.get("simulations", 0)) for d in self.details if d.curve is not None)

    @property
    def realisations(self) -> int:
        return sum(int(d.curve.meta.get("realisations", 0)) for d in self.details if d.curve is not None)


def solve_node(task: NodeTask) -> NodeDetail:
    """The fragility curve of one reduced node (runs in a worker)."""
    t0 = time.perf_counter()
    p = task.point
    base = NodeDetail(task.env.default_cant_m, p.anc_ms2, p.speed_kmh, p.wind_angle_deg, task.cwc_deterministic_ms,
                      OK)
    sim = cached_simulator(task.vehicle, task.env, task.wind, task.settings)
    try:
        curve = point_fragility(sim, task.wind, p.operating_point(task.env.default_cant_m), task.cwc_deterministic_ms,
                                task.seed, (0.5,), task.plan, replicates=0)
    except (BeyondTable, ValueError) as exc:  # the table ends inside a record; a fit without data to fit
        return dataclasses.replace(base, status="no curve", reason=" ".join(str(exc).split()),
                                   wall_s=time.perf_counter() - t0)
    return dataclasses.replace(base, curve=curve, wall_s=time.perf_counter() - t0)


def log_key(scenario: Scenario, wind: TurbulentWind, cant_m: float, settings: FragilitySettings,
            version: str) -> str:
    """The content of a node log's inputs: values, not names."""
    plain = dataclasses.replace(wind, name="", provenance=_ANONYMOUS)
    vehicle = dataclasses.replace(scenario.vehicle, name="", provenance=_ANONYMOUS)
    return fingerprint("risk-fragility-nodes", vehicle, scenario.env, plain, scenario.settings, round(cant_m, 9),
                       settings.plan(), settings.seed, version)


def _read_log(log: EvaluationLog) -> dict[tuple, NodeDetail]:
    """The verified curves of a log of these inputs; the log rewritten as exactly those (a kill's half line gone)."""
    entries = log.read() if log.stored_key() == log.key else []
    log.reset(entries)
    return {d.key: d for d in (NodeDetail.from_json(e["node"]) for e in entries)}


def node_tasks(scenario: Scenario, wind: TurbulentWind, surface: CwcSurface, axes, settings: FragilitySettings):
    """(tasks for nodes with a deterministic CWC, details of the nodes without one), in grid order."""
    env = dataclasses.replace(scenario.env, default_cant_m=surface.cant_m)
    tasks, without = [], []
    for a in axes[0]:
        for s in axes[1]:
            for b in axes[2]:
                i, j, k = (int(np.flatnonzero(ax == v)[0]) for ax, v in
                           ((surface.ancs_ms2, a), (surface.speeds_kmh, s), (surface.angles_deg, b)))
                cwc, status = float(surface.cwc_ms[i, j, k]), str(surface.status[i, j, k])
                point = GridPoint(float(a), float(b), float(s), "F")
                if status == OK and np.isfinite(cwc) and cwc > 0:
                    tasks.append(NodeTask(scenario.vehicle, env, wind, scenario.settings, point, cwc, settings.seed,
                                          settings.plan()))
                else:
                    without.append(NodeDetail(surface.cant_m, float(a), float(s), float(b), cwc, "no curve",
                                              f"deterministic CWC: {status}"))
    return tasks, without


def node_curves(details: list[NodeDetail], axes, gust_factor: float) -> NodeCurves:
    """The reduced grid's quantile ratios from its nodes' curves (NaN rows where a node has none)."""
    ancs, speeds, angles = axes
    by_key = {d.key: d for d in details}
    rows, lowest = {}, np.full((len(ancs), len(speeds), len(angles)), np.nan)
    for i, a in enumerate(ancs):
        for j, s in enumerate(speeds):
            for k, b in enumerate(angles):
                d = by_key.get((float(a), float(s), float(b)))
                if d is not None and d.usable:
                    rows[i, j, k] = d.ratios()
                    lowest[i, j, k] = d.lowest_level_ms() * gust_factor / d.cwc_deterministic_ms
    q = len(next(iter(rows.values()))) if rows else 1
    ratios = np.full(lowest.shape + (q,), np.nan)
    for index, row in rows.items():
        ratios[index] = row
    return NodeCurves(np.asarray(ancs, float), np.asarray(speeds, float), np.asarray(angles, float), ratios, lowest)


def _key(task: NodeTask) -> tuple[float, float, float]:
    return (task.point.anc_ms2, task.point.speed_kmh, task.point.wind_angle_deg)


def run_nodes(tasks: list[NodeTask], known: dict[tuple, NodeDetail], log: EvaluationLog, executor: Executor,
              bar) -> dict[tuple, NodeDetail]:
    """Submit the tasks not known; append every finished node to the log as it comes."""
    pending = Completions()
    for t in tasks:
        if _key(t) not in known:
            pending.add(executor.submit(solve_node, t))
    done = dict(known)
    while pending:
        for fut in pending.take(wait=True):
            d = fut.result()
            log.append({"index": len(done), "node": d.to_json()})
            done[d.key] = d
            bar.update(1)
    return done


def build_fragility(turbulent: Scenario, line: Line, sections: SectionArrays, surfaces: dict[float, CwcSurface],
                    out_dir: Path, executor: Executor, settings: FragilitySettings, version: str,
                    progress: bool = False) -> FragilityResult:
    """Curves at the reduced nodes of every surface (resumed from their logs), and the line's risk from them."""
    t0 = time.perf_counter()
    wind = turbulent.wind
    g = wind.gust_factor()
    speeds = [s.speed_kmh for s in line.sections]
    plans, logs = [], []
    for cant, surface in surfaces.items():
        ancs = [s.anc_ms2 for s in line.sections if s.curve != "straight" and round(s.cant_m, 6) == round(cant, 6)]
        axes = reduced_axes(surface, speeds, ancs, max(1, settings.max_nodes // len(surfaces)))
        tasks, without = node_tasks(turbulent, wind, surface, axes, settings)
        key = log_key(turbulent, wind, cant, settings, version)
        log = EvaluationLog(Path(out_dir) / f"fragility-nodes-{key[:16]}.jsonl", key)
        plans.append((cant, axes, tasks, without, log, _read_log(log)))
        logs.append(log.path)
    todo = sum(_key(t) not in known for *_, tasks, _, _, known in plans for t in tasks)
    details, nodes, computed = [], {}, 0
    with progress_bar(todo, progress, "fragility nodes", "node") as bar:
        for cant, axes, tasks, without, log, known in plans:
            done = run_nodes(tasks, known, log, executor, bar)
            computed += len(done) - len(known)
            ordered = [done[_key(t)] for t in tasks] + without
            details += sorted(ordered, key=lambda d: d.key)
            nodes[cant] = node_curves(ordered, axes, g)
    climates = [line.climates[c] for c in line.climate_names]
    risk = assess_line_fragility(sections, surfaces, climates, nodes, g, wind.record_s)
    return FragilityResult(wind, turbulent.wind_file, settings, tuple(details), nodes, risk, tuple(logs), computed,
                           time.perf_counter() - t0)
