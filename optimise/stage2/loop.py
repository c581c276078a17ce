"""Stage 2's verify loop (calibration.md §4): design → GPs → NLP → simulate the optimum → refit → ...

* The initial design is the stage-1 point (all factors 1) and a Latin
  hypercube in the knot box, every point simulated at all calibration points.
* Each iteration fits one GP per calibration point on every simulation so far
  (in the executor's workers, warm-started from the previous iteration's
  hyperparameters), solves the NLP from the best point so far, and simulates
  its optimum.  Where a simulated ``y_k`` falls short of the limit, that
  point's constraint is tightened by the shortfall for the next solve.
* It stops when the simulated optimum is compliant and the objective improved
  by less than ``improvement_tol`` over the best compliant one before, or when
  the iterations run out.  Only simulated values are results.

The log holds the whole state (responses, the hyperparameters fitted and the
tightening used at each iteration), so ``resume`` replays it and continues
exactly where an uninterrupted run would be.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace

import numpy as np
from crosswind.symbolic.conventions import COEFFICIENTS
from crosswind.symbolic.quantities import Invalid
from scipy.stats import qmc

from ..evaluation import Evaluation, Evaluator
from ..log import EvaluationLog
from ..results import Stage2Entry, Stage2Iteration, floats, optional_floats
from ..surrogate import unique_rows
from ..threads import single_thread_blas
from . import gp
from .knots import DEFAULT_KNOTS_DEG, KNOTTED, LinearConstraints
from .nlp import NlpProblem, solve


@dataclass(frozen=True)
class Stage2Settings:
    knots_deg: tuple[float, ...] = DEFAULT_KNOTS_DEG
    coefficients: tuple[str, ...] = KNOTTED
    half_width: float = 0.04  # knot box (where the GPs are fitted): factors within 1 ± this
    knot_step: float | None = 0.01  # largest change of factor between neighbouring knots (None: no bound)
    initial_points: int | None = None  # None: 2·d + 1 (the stage-1 point and a Latin hypercube)
    iterations: int = 12  # verify iterations (one NLP solve and 16 simulations each)
    kappa: float = 0.0  # robust constraint mean − κ·σ ≥ limit
    margin: float = 0.001  # required y_k − limit in the NLP (a hair on the safe side)
    tighten: bool = True  # verify-and-tighten where a simulated y_k fell short
    improvement_tol: float = 0.02  # a compliant optimum must improve J by this fraction to count as progress
    patience: int = 2  # stop after this many verify iterations without progress (once compliant)
    seed: int = 11
    limit: float = 0.9
    max_change: float = 0.40  # cumulative change against the original curves

    def __post_init__(self):
        unknown = [c for c in self.coefficients if c not in COEFFICIENTS]
        if unknown:
            raise Invalid("coefficients", f"coefficient names ({', '.join(COEFFICIENTS)})", ", ".join(unknown))
        if len(set(self.coefficients)) != len(self.coefficients):
            raise Invalid("coefficients", "a list of distinct coefficient names", list(self.coefficients))
        k = self.knots_deg
        if len(k) < 2 or any(b <= a for a, b in zip(k, k[1:])) or k[0] < 0 or k[-1] > 90:
            raise Invalid("knots_deg", "at least two increasing yaw angles within 0-90 deg", list(k))

    def n_initial(self, dim: int) -> int:
        return self.initial_points or 2 * dim + 1


def objective(y, limit: float) -> float:
    return float(np.sum((np.asarray(y, dtype=float) - limit) ** 2))


def shortfall(y, limit: float) -> float:
    """The largest amount by which a y_k falls below the limit (0: compliant)."""
    return float(max(0.0, np.max(limit - np.asarray(y, dtype=float))))


def best_entry(entries: list[Stage2Entry]) -> Stage2Entry | None:
    """Compliant with the smallest objective, else the smallest violation (the compliant-most)."""
    ok = [e for e in entries if e.status == "ok"]
    if not ok:
        return None
    return min(ok, key=lambda e: (e.violation > 0, e.violation, e.J))


def _progress_flags(entries: list[Stage2Entry], tol: float) -> list[bool]:
    """Per NLP entry: did it improve the best compliant objective before it by more than ``tol`` (or become the
    first compliant point)?"""
    flags, best = [], None
    for e in sorted(entries, key=lambda e: e.index):
        compliant = e.status == "ok" and e.violation == 0
        if e.source == "nlp":
            flags.append(compliant and (best is None or best - e.J > tol * best))
        if compliant:
            best = e.J if best is None else min(best, e.J)
    return flags


def converged(entries: list[Stage2Entry], tol: float, patience: int = 2) -> bool:
    """A compliant point exists and the last ``patience`` NLP optima made no progress."""
    if best_entry(entries) is None or best_entry(entries).violation > 0:
        return False
    flags = _progress_flags(entries, tol)
    return len(flags) >= patience and not any(flags[-patience:])


def trust_radius(entries: list[Stage2Entry], tol: float) -> float:
    """Unit-cube radius of the next NLP around the best point: halved after each iteration without progress
    since the last one with progress (the GPs are best near the data they have), never below 1/16."""
    stalls = 0
    for flag in _progress_flags(entries, tol):
        stalls = 0 if flag else stalls + 1
    return max(0.5 * 0.5**stalls, 1.0 / 16.0)


@dataclass(frozen=True)
class Stage2Result:
    entries: list[Stage2Entry]
    space: object
    settings: Stage2Settings
    converged: bool
    wall_s: float = 0.0
    main_s: float = 0.0  # CPU time of the main process (design, NLP builds and solves, bookkeeping)
    history: list[Stage2Iteration] = field(default_factory=list)  # one per verify iteration

    @property
    def best(self) -> Stage2Entry:
        best = best_entry(self.entries)
        if best is None:
            raise RuntimeError("stage 2 produced no successful evaluation")
        return best

    @property
    def compliant(self) -> bool:
        return self.best.violation == 0

    def best_vehicle(self):
        return self.space.vehicle(np.asarray(self.best.x_unit))


def _entry(index: int, source: str, unit, ev: Evaluation, limit: float, space, **nlp) -> Stage2Entry:
    y = optional_floats(None if not np.isfinite(v) else v for v in ev.y)
    ok = ev.status == "ok" and all(v is not None for v in y)
    return Stage2Entry(index, source, floats(unit), floats(space.to_physical(unit)), y, tuple(ev.statuses),
                       "ok" if ok else "failed", objective(y, limit) if ok else None,
                       shortfall(y, limit) if ok else None, ev.wall_s, **nlp)


def initial_design(start_unit: np.ndarray, n: int, seed: int) -> list[np.ndarray]:
    """The stage-1 point (all factors 1; not the box centre where a ±40 % bound cuts the box) and a Latin
    hypercube over the box."""
    dim = len(start_unit)
    return [np.asarray(start_unit, dtype=float)] + list(
        qmc.LatinHypercube(d=dim, rng=np.random.default_rng(seed)).random(n - 1))


def _fit_task(z: np.ndarray, y: np.ndarray, start) -> tuple[tuple[float, ...], gp.ClosedForm]:
    with single_thread_blas():  # runs in a worker, beside the other worker
        fitted = gp.fit(z, y, start)
        # the posterior's constants travel back, not the GPy object: rebuilding 16 GPy models in the
        # main process cost more than the NLP
        return fitted.hyper, gp.ClosedForm.of(fitted.model)


def fit_models(entries: list[Stage2Entry], starts: list, executor: Executor) -> tuple[list, list[tuple]]:
    """One GP per calibration point on the successful entries (fits in the workers); (posteriors, hyperparameters)."""
    ok = [e for e in entries if e.status == "ok"]
    x = np.array([e.x_unit for e in ok])
    keep = unique_rows(x)
    z = 2.0 * x[keep] - 1.0
    y = np.array([e.y for e in ok])[keep]
    futures = [executor.submit(_fit_task, z, y[:, k], starts[k]) for k in range(y.shape[1])]
    fits = [f.result() for f in futures]
    return [form for _, form in fits], [hyper for hyper, _ in fits]


def refine(space, evaluator: Evaluator, curves: LinearConstraints, settings: Stage2Settings, log: EvaluationLog,
           resume: bool = False, progress: Callable[[int, int], None] | None = None) -> Stage2Result:
    with single_thread_blas():
        return _refine(space, evaluator, curves, settings, log, resume, progress)


def _refine(space, evaluator, curves, settings, log, resume, progress) -> Stage2Result:
    t0, cpu0 = time.perf_counter(), time.process_time()
    entries = [Stage2Entry.from_json(e) for e in log.read()] if resume else []
    log.reset(entries)  # also drops a half-written line
    done = {e.index for e in entries}
    n0 = settings.n_initial(space.dim)
    total = n0 + settings.iterations
    design = initial_design(space.nominal_unit(), n0, settings.seed)
    todo = [(i, u) for i, u in enumerate(design) if i not in done]
    for j, ev in evaluator.evaluate_as_completed([u for _, u in todo]):
        i, u = todo[j]
        entries.append(_entry(i, "initial", u, ev, settings.limit, space))
        log.append(entries[-1])
        if progress:
            progress(len(entries), total)
    entries.sort(key=lambda e: e.index)
    problem_base = dict(curves=curves, lower=space.to_physical(np.zeros(space.dim)),
                        span=space.to_physical(np.ones(space.dim)) - space.to_physical(np.zeros(space.dim)),
                        limit=settings.limit, margin=settings.margin, kappa=settings.kappa)
    # one parametric model function and one solver for the whole stage: iterations change only the numbers
    # (a log resumed with a smaller iteration budget than it was written with may already hold more entries)
    layout = gp.PosteriorLayout(len(evaluator.points), max(n0 + settings.iterations, len(entries)), space.dim)
    solvers: dict = {}
    for it in range(1, settings.iterations + 1):
        index = n0 + it - 1
        if converged(entries, settings.improvement_tol, settings.patience):
            break
        if index in done:
            continue
        previous = next((e for e in reversed(entries) if e.source == "nlp"), None)
        starts = list(previous.gp_hyper) if previous else [None] * len(evaluator.points)
        tighten = np.asarray(previous.tighten_next) if previous else np.zeros(len(evaluator.points))
        forms, hypers = fit_models(entries, starts, evaluator.executor)
        radius = trust_radius(entries, settings.improvement_tol)
        problem = NlpProblem((layout.function,), **problem_base, parameters=layout.pack(forms))
        solution = solve(problem, np.asarray(best_entry(entries).x_unit), tighten, radius, solvers)
        ev = evaluator.evaluate([solution.unit])[0]
        entry = _entry(index, "nlp", solution.unit, ev, settings.limit, space, iteration=it,
                       predicted=floats(solution.predicted), spread=floats(solution.spread),
                       nlp_status=solution.status, nlp_objective=solution.objective, tighten=floats(tighten),
                       radius=radius, gp_hyper=tuple(floats(h) for h in hypers))
        entry = replace(entry, tighten_next=_next_tighten(tighten, entry, settings))
        entries.append(entry)
        log.append(entry)
        if progress:
            progress(len(entries), total)
    history = [Stage2Iteration.of(e) for e in entries if e.source == "nlp"]
    return Stage2Result(entries, space, settings, converged(entries, settings.improvement_tol, settings.patience),
                        time.perf_counter() - t0, time.process_time() - cpu0, history)


def _next_tighten(tighten: np.ndarray, entry: Stage2Entry, settings: Stage2Settings) -> tuple[float, ...]:
    """Raise each point's constraint by the amount its simulated response fell short of limit + margin."""
    if not settings.tighten or entry.status != "ok":
        return floats(tighten)
    target = settings.limit + settings.margin
    short = np.maximum(0.0, target - np.asarray(entry.y, dtype=float))
    return floats(tighten + short)
