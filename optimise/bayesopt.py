"""Bayesian optimisation on the unit cube with GPy (calibration.md §3, §4a).

Built for long, interruptible runs:

* the append-only log (JSON lines, one evaluation each, written as soon as it
  finishes) is the source of truth: ``resume`` rebuilds the state from it and
  loses at most the evaluations in flight;
* the schedule is fixed: an initial feasible Latin hypercube, then batches of
  ``batch`` points.  Batch b is a deterministic function of the seed and of
  the evaluations of earlier batches (its own generator
  ``default_rng([seed, b])``; the refit it asks for is seeded by
  ``[seed, b, 1]``, the first fit by ``[seed, 0, 1]``), so a resumed run
  proposes exactly what an uninterrupted one would;
* with ``overlap`` (the default) batch b ≥ 2 is proposed while batch b − 1 is
  still being simulated: it sees the results of batches ≤ b − 2 and batch
  b − 1's points as pending (given the GP's mean there, the "kriging
  believer"), which keeps the workers busy while the main process searches;
* the GP's hyperparameters are refitted only when the data have grown by
  ``refit_growth`` since the hyperparameters in use were fitted (one local
  optimisation from the default start; ``warm_start`` would start from the
  last fit instead).  The refit batch b asks for runs in a worker beside the
  simulations and is used from batch b + 1 on; in between the GP keeps its
  hyperparameters and conditions on the new data (cheap).  Each entry records
  the hyperparameters that proposed it, so a resumed run continues the chain;
* the acquisition is searched inside a trust region around the best point
  (TuRBO-style, its side set by replaying the batches' successes and
  failures, so it too is a function of the log).  Over seeds 1-10 it lowered
  stage 1's median best J from 2.0e-4 to 1.4e-4 and Branin's median gap
  after 50 evaluations from 9e-4 to 1e-4;
* failed evaluations (NaN objective) are logged, left out of the GP, and their
  neighbourhood is discouraged in the acquisition;
* duplicates are dropped before fitting (and counted), so the GP never sees a
  degenerate design silently.

The GP models log J: J is positive and spans orders of magnitude, and its
logarithm is far smoother near the optimum, where the search matters.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from .acquisition import acquisition, maximise_acquisition
from .log import EvaluationLog
from .results import BOEntry, GPHyper, floats, optional_floats
from .surrogate import Surrogate, fit_hyperparameters, fit_surrogate, unique_rows
from .threads import single_thread_blas

__all__ = ["BOEntry", "BOResult", "BOSettings", "GPHyper", "Surrogate", "acquisition", "fit_surrogate",
           "propose_batch", "run", "unique_rows"]


@dataclass(frozen=True)
class BOSettings:
    budget: int = 150
    initial_points: int | None = None  # None: 2·d + 1
    batch: int = 1
    seed: int = 7
    acquisition: str = "ei"  # ei | lcb
    lcb_kappa: float = 2.0
    log_objective: bool = True
    restarts: int = 1  # local fits per refit: the default start, then random ones
    warm_iters: int = 100  # iterations of a warm-started refit
    # refit from the default start rather than the last hyperparameters: warm starts got stuck in poor
    # optima (best J 2.1e-4 and 2.2e-4 against 4.8e-5 at seed 1 on the same space)
    warm_start: bool = False
    refit_growth: float = 1.15  # refit hyperparameters once the data have grown by this factor
    overlap: bool = True  # propose batch b while batch b − 1 runs
    # the value a pending point is given: "mean" (kriging believer); "min" (the best so far) made proposals
    # walk in small steps next to the pending point and stall (Branin: gap 0.11 after 50 evaluations against
    # 0.0009 with "mean", seeds 1-6, batch 1 and 2)
    liar: str = "mean"  # mean | min | max
    # a TuRBO-style trust region: the acquisition searches a box around the best point, scaled by the GP's
    # lengthscales, that doubles after 3 improving batches in a row and halves after enough failing ones
    trust_region: bool = True
    tr_length: tuple[float, float, float] = (0.8, 2.0**-7, 1.6)  # initial, minimum (then reset), maximum side
    acq_starts: int = 4  # L-BFGS-B starts of the acquisition search
    acq_iters: int = 40  # their iteration limit
    acq_candidates: int = 2000
    failure_radius: float = 0.05  # unit-cube radius discouraged around a failed point

    def n_initial(self, dim: int) -> int:
        return self.initial_points or 2 * dim + 1

    def batches(self, dim: int) -> list[tuple[int, int]]:
        """(start, size) of every batch of the schedule."""
        n0 = min(self.n_initial(dim), self.budget)
        out, start = [(0, n0)], n0
        while start < self.budget:
            size = min(self.batch, self.budget - start)
            out.append((start, size))
            start += size
        return out


@dataclass(frozen=True)
class BOResult:
    entries: list[BOEntry]  # in index order
    dropped_duplicates: int = 0
    wall_s: float = 0.0
    main_s: float = 0.0  # CPU time of the main process (fits, acquisition search, bookkeeping)

    @property
    def ok(self) -> list[BOEntry]:
        return [e for e in self.entries if e.ok]

    @property
    def failed(self) -> int:
        return sum(e.status != "ok" for e in self.entries)

    @property
    def best(self) -> BOEntry | None:
        ok = self.ok
        return min(ok, key=lambda e: e.J) if ok else None

    def best_so_far(self) -> list[float]:
        best, out = math.inf, []
        for e in self.entries:
            if e.ok:
                best = min(best, e.J)
            out.append(best)
        return out


# ---------------------------------------------------------------- one proposal
def _training_data(history: list[BOEntry], dim: int) -> tuple[np.ndarray, np.ndarray]:
    ok = [e for e in history if e.ok]
    return np.array([e.x_unit for e in ok]).reshape(-1, dim), np.array([e.J for e in ok])


def _fit_seed(settings: BOSettings, b: int) -> list[int]:
    return [settings.seed, b, 1]  # GPy's restarts of the refit requested at batch b (0: the first fit)


def trust_length(history: list[BOEntry], settings: BOSettings, dim: int) -> float:
    """The trust region's side after the batches in ``history``, replayed in batch order (a resume gets the
    same): a batch succeeds when it improves the best J by more than 0.1 %."""
    init, low, high = settings.tr_length
    length, wins, losses, best = init, 0, 0, math.inf
    patience = math.ceil(max(4.0, dim) / max(settings.batch, 1))
    by_batch: dict[int, list[float]] = {}
    for e in history:
        if e.ok:
            by_batch.setdefault(e.batch, []).append(e.J)
    for b in sorted(by_batch):
        j = min(by_batch[b])
        if b > 0:
            won = j < best - 1e-3 * abs(best)
            wins, losses = (wins + 1, 0) if won else (0, losses + 1)
            if wins >= 3:
                length, wins = min(2.0 * length, high), 0
            elif losses >= patience:
                length, losses = length / 2.0, 0
            if length < low:
                length = init  # collapsed: start a fresh region around the best point
        best = min(best, j)
    return length


def _box(surrogate: Surrogate, length: float) -> tuple[np.ndarray, np.ndarray]:
    ell = surrogate.params[1:-1] * np.ones(surrogate.x.shape[1])
    weights = ell / np.exp(np.mean(np.log(ell)))  # longer side where the GP varies slowly (TuRBO)
    centre = surrogate.x[int(np.argmin(surrogate.y))]
    return np.clip(centre - 0.5 * length * weights, 0.0, 1.0), np.clip(centre + 0.5 * length * weights, 0.0, 1.0)


def propose_batch(history: list[BOEntry], size: int, dim: int, settings: BOSettings, rng: np.random.Generator,
                  feasible: Callable, violation: Callable, pending: list | None = None, gp: GPHyper | None = None,
                  feasible_many: Callable | None = None, violation_many: Callable | None = None,
                  ) -> tuple[list[np.ndarray], int, GPHyper | None]:
    """Next ``size`` points from the evaluations in ``history``; (points, duplicates dropped, GP record).

    ``pending`` points (proposed, not yet evaluated) enter with an assumed
    value (``settings.liar``), like the batch's own earlier points; with
    ``settings.trust_region`` the search stays in the trust region around the
    best point (:func:`trust_length`).  ``gp`` is the record of the
    hyperparameters to use: the GP keeps them and conditions
    on the data.  Without one (the first proposal) they are fitted here.
    """
    failed = np.array([e.x_unit for e in history if e.status != "ok"]).reshape(-1, dim)
    x, j = _training_data(history, dim)
    pending = [np.asarray(p, dtype=float) for p in (pending or [])]
    known = np.vstack([np.array([e.x_unit for e in history]).reshape(-1, dim), *pending]) \
        if pending else np.array([e.x_unit for e in history]).reshape(-1, dim)
    if len(x) < 2:  # nothing to model yet: more space filling
        pts = [p for p in qmc.LatinHypercube(d=dim, rng=rng).random(50 * size) if feasible(p)]
        return pts[:size], 0, gp
    if gp is None:
        gp = GPHyper(floats(fit_hyperparameters(x, j, settings, _fit_seed(settings, 0))), len(x))
    surrogate, dropped = fit_surrogate(x, j, settings, rng, failed, start=gp.params, optimise=False)
    best = surrogate.best
    box = _box(surrogate, trust_length(history, settings, dim)) if settings.trust_region else None
    out: list[np.ndarray] = []
    for p in pending:
        surrogate.condition_on(p, _liar_value(surrogate, p, best, settings))
    for _ in range(size):
        avoid = np.vstack([known, *out]) if out else known
        new = maximise_acquisition(surrogate, best, settings, feasible, violation, rng, avoid, feasible_many,
                                   violation_many, box)
        out.append(new)
        if len(out) < size:
            surrogate.condition_on(new, _liar_value(surrogate, new, best, settings))
    return out, dropped, gp


class _Refits:
    """Hyperparameter refits, each run beside the simulations and used from the batch after the one that asked.

    Batch b conditions the GP on the hyperparameters of batch b − 1 (or of the
    refit batch b − 1 asked for); it asks for a refit on its own history when
    the data have grown by ``refit_growth`` since the hyperparameters in use
    were fitted.  The schedule depends on the log alone, so a resumed run
    recomputes a refit that was in flight when it was killed and continues
    exactly; with an executor the fit runs in a worker while this process
    searches the acquisition.
    """

    def __init__(self, settings: BOSettings, dim: int, executor: Executor | None):
        self.settings, self.dim, self.executor = settings, dim, executor
        self.asked: dict[int, tuple[object, int]] = {}  # batch -> (future or params, n)

    def ask(self, b: int, history: list[BOEntry], gp: GPHyper | None) -> None:
        x, j = _training_data(history, self.dim)
        s = self.settings
        if gp is None or len(x) < max(2, s.refit_growth * gp.n):
            return
        args = (x, j, s, _fit_seed(s, b), gp.params if s.warm_start else None)
        work = self.executor.submit(fit_hyperparameters, *args) if self.executor else fit_hyperparameters(*args)
        self.asked[b] = (work, len(x))

    def for_batch(self, b: int, previous: GPHyper | None) -> GPHyper | None:
        """The hyperparameters batch b uses, given batch b − 1's record ``previous``."""
        if b - 1 not in self.asked:
            return previous
        work, n = self.asked.pop(b - 1)
        return GPHyper(floats(work.result() if hasattr(work, "result") else work), n)

    def drop(self, b: int) -> None:
        work, _ = self.asked.pop(b, (None, 0))
        if hasattr(work, "cancel"):
            work.cancel()


def _liar_value(surrogate: Surrogate, x: np.ndarray, best: float, settings) -> float:
    if settings.liar not in ("mean", "min", "max"):
        raise ValueError(f"BOSettings.liar: expected mean, min or max, found {settings.liar!r}")
    if settings.liar == "min":
        return best
    if settings.liar == "max":
        return float(np.max(surrogate.y))
    return float(surrogate.predict(np.atleast_2d(x))[0][0])  # "mean": kriging believer


# ---------------------------------------------------------------- the loop
class _Done:
    """Results of an objective that evaluates a whole batch at once (a plain function)."""

    def __init__(self, results):
        self._results = list(enumerate(results))

    def ready(self, wait: bool):
        out, self._results = self._results, []
        return [(k, j, extra) for k, (j, extra) in out]


def _submit(objective, points):
    handle = objective(points)
    return handle if hasattr(handle, "ready") else _Done(handle)


def run(objective: Callable, dim: int, settings: BOSettings, log: EvaluationLog, feasible: Callable,
        violation: Callable = lambda x: 0.0, resume: bool = False,
        progress: Callable[[int, int], None] | None = None, first_point: np.ndarray | None = None,
        feasible_many: Callable | None = None, violation_many: Callable | None = None,
        executor: Executor | None = None) -> BOResult:
    """Minimise ``objective`` over the unit cube.

    ``objective(points)`` either returns [(J or NaN, extra fields)] for the
    batch, or a handle whose ``ready(wait)`` yields (position in the batch, J,
    extra) for each point as it finishes (all remaining ones with ``wait``).
    ``first_point`` (a known, feasible point such as the baseline) opens the
    initial design.
    """
    with single_thread_blas():
        return _run(objective, dim, settings, log, feasible, violation, resume, progress, first_point, feasible_many,
                    violation_many, executor)


def _run(objective, dim, settings, log, feasible, violation, resume, progress, first_point, feasible_many,
         violation_many, executor):
    t0, cpu0 = time.perf_counter(), time.process_time()
    entries = [BOEntry.from_json(e) for e in log.read()] if resume else []
    log.reset(entries)  # also drops a half-written line
    state = _LoopState(entries, log, progress, settings.budget)
    points_of: dict[int, list] = {}
    gp_of: dict[int, GPHyper | None] = {}
    refits = _Refits(settings, dim, executor)
    dropped = 0

    def history(b: int) -> list[BOEntry]:
        # in index order: the order in which evaluations finished must not change the GP's numerics
        lag = 1 if settings.overlap and b >= 2 else 0
        return sorted((e for e in state.entries if e.batch <= b - 1 - lag), key=lambda e: e.index)

    skipped = None
    schedule = settings.batches(dim)
    for b, (start, size) in enumerate(schedule):
        indices = list(range(start, start + size))
        if all(i in state.done for i in indices):
            # in index order, as proposed (the order the pending points are conditioned in)
            mine = sorted((e for e in state.entries if e.index in set(indices)), key=lambda e: e.index)
            points_of[b], gp_of[b] = [list(e.x_unit) for e in mine], (mine[0].gp if mine else None)
            refits.drop(b - 1)  # a refit asked for a batch that is already done is not needed
            skipped = b
            continue
        lag = 1 if settings.overlap and b >= 2 else 0
        # a resumed run may have re-submitted an earlier batch: what batch b sees must be complete first
        state.finish_older_than(b - lag)
        if skipped is not None and skipped == b - 1 and b >= 2:  # resumed: the refit batch b − 1 asked for
            refits.ask(b - 1, history(b - 1), gp_of.get(b - 1))
        rng = np.random.default_rng([settings.seed, b])
        if lag == 0:
            state.finish_all()
        if b == 0:
            pts = [np.asarray(first_point, dtype=float)] if first_point is not None and feasible(first_point) else []
            while len(pts) < size:
                pts += [p for p in qmc.LatinHypercube(d=dim, rng=rng).random(2 * size) if feasible(p)]
            points, gp, source = pts[:size], None, "initial"
        else:
            seen = history(b)
            points, d, gp = propose_batch(seen, size, dim, settings, rng, feasible, violation,
                                          points_of.get(b - 1) if lag else None,
                                          refits.for_batch(b, gp_of.get(b - 1)), feasible_many, violation_many)
            if b + 1 < len(schedule):  # the last batch's refit would never be used
                refits.ask(b, seen, gp)
            dropped += d
            source = settings.acquisition
        points_of[b], gp_of[b] = [list(map(float, p)) for p in points], gp
        state.collect(wait=False)
        state.submit(objective, b, source, indices, points, gp)
        state.finish_older_than(b)
    state.finish_all()
    return BOResult(sorted(state.entries, key=lambda e: e.index), dropped, time.perf_counter() - t0,
                    time.process_time() - cpu0)


class _LoopState:
    """The entries so far and the batches in flight; logs each evaluation as it is collected."""

    def __init__(self, entries: list[BOEntry], log: EvaluationLog, progress, budget: int):
        self.entries, self.log, self.progress, self.budget = entries, log, progress, budget
        self.done = {e.index for e in entries}
        self.flight: list[tuple[int, list, tuple, object]] = []  # (batch, todo, (source, gp), handle)

    def submit(self, objective, b: int, source: str, indices, points, gp: GPHyper | None) -> None:
        todo = [(i, p) for i, p in zip(indices, points) if i not in self.done]
        self.flight.append((b, todo, (source, gp), _submit(objective, [p for _, p in todo])))

    def collect(self, wait: bool, batches=None) -> None:
        for b, todo, fields, handle in self.flight:
            if batches is not None and b not in batches:
                continue
            for k, j, extra in handle.ready(wait):
                i, p = todo[k]
                entry = _entry(i, b, fields, p, j, extra)
                self.log.append(entry)
                self.entries.append(entry)
                self.done.add(i)
                if self.progress:
                    self.progress(len(self.entries), self.budget)
        if wait:
            self.flight = [f for f in self.flight if batches is not None and f[0] not in batches]

    def finish_older_than(self, b: int) -> None:
        older = {f[0] for f in self.flight if f[0] < b}
        if older:
            self.collect(wait=True, batches=older)

    def finish_all(self) -> None:
        self.collect(wait=True)


def _entry(index: int, batch: int, fields: tuple, point, j: float, extra: dict) -> BOEntry:
    """The record of one finished evaluation; ``extra`` are the objective's own fields (stage 1: y, statuses,
    x, frequency_hz, wall_s; others are kept as they come)."""
    source, gp = fields
    known = {k: extra[k] for k in ("y", "statuses", "x", "frequency_hz", "wall_s") if k in extra}
    rest = {k: v for k, v in extra.items() if k not in known}
    if "y" in known:
        known["y"] = optional_floats(known["y"])
    if "statuses" in known:
        known["statuses"] = tuple(known["statuses"])
    return BOEntry(index, batch, source, floats(point), None if not np.isfinite(j) else float(j),
                   "ok" if np.isfinite(j) else "failed", **known, extra=rest, gp=gp)
