"""Bayesian optimisation on the unit cube with GPy (calibration.md §3, §4a).

Built for long, interruptible runs:

* the append-only log (JSON lines, one evaluation each, written as soon as it
  finishes) is the source of truth: ``resume`` rebuilds the state from it and
  loses at most the evaluations in flight;
* the schedule is fixed: an initial feasible Latin hypercube, then batches of
  ``batch`` points.  Batch b is a deterministic function of the seed and of
  the evaluations of earlier batches (its own generator
  ``default_rng([seed, b])`` also seeds GPy's restarts), so a resumed run
  proposes exactly what an uninterrupted one would;
* with ``overlap`` (the default) batch b ≥ 2 is proposed while batch b − 1 is
  still being simulated: it sees the results of batches ≤ b − 2 and batch
  b − 1's points as pending (constant liar), which keeps the workers busy
  while the main process searches;
* the GP's hyperparameters are refitted only when the data have grown by
  ``refit_growth`` since the last fit (one local optimisation from the default
  start; ``warm_start`` would start from the last fit instead); in between the
  GP keeps them and conditions on the new data (cheap).  Each entry records
  the hyperparameters that proposed it, so a resumed run continues the chain;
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
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from .acquisition import acquisition, maximise_acquisition
from .log import EvaluationLog
from .surrogate import Surrogate, fit_surrogate, unique_rows
from .threads import single_thread_blas

__all__ = ["BOResult", "BOSettings", "Surrogate", "acquisition", "fit_surrogate", "propose_batch", "run",
           "unique_rows"]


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
    acq_starts: int = 8  # L-BFGS-B starts of the acquisition search
    acq_iters: int = 60  # their iteration limit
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


@dataclass
class BOResult:
    entries: list[dict]
    dropped_duplicates: int = 0
    wall_s: float = 0.0
    main_s: float = 0.0  # CPU time of the main process (fits, acquisition search, bookkeeping)

    @property
    def ok(self) -> list[dict]:
        return [e for e in self.entries if e["status"] == "ok" and e["J"] is not None]

    @property
    def failed(self) -> int:
        return sum(e["status"] != "ok" for e in self.entries)

    @property
    def best(self) -> dict | None:
        ok = self.ok
        return min(ok, key=lambda e: e["J"]) if ok else None

    def best_so_far(self) -> list[float]:
        best, out = math.inf, []
        for e in self.entries:
            if e["status"] == "ok" and e["J"] is not None:
                best = min(best, e["J"])
            out.append(best)
        return out


# ---------------------------------------------------------------- one proposal
def _needs_refit(gp: dict | None, n: int, settings: BOSettings) -> bool:
    return gp is None or n >= settings.refit_growth * gp["n"]


def propose_batch(history: list[dict], size: int, dim: int, settings: BOSettings, rng: np.random.Generator,
                  feasible: Callable, violation: Callable, pending: list | None = None, gp: dict | None = None,
                  feasible_many: Callable | None = None) -> tuple[list[np.ndarray], int, dict | None]:
    """Next ``size`` points from the evaluations in ``history``; (points, duplicates dropped, GP record).

    ``pending`` points (proposed, not yet evaluated) enter as constant liars,
    like the batch's own earlier points.  ``gp`` is the record of the previous
    proposal's hyperparameters ({"params", "n"}); they are refitted (warm) only
    when the data have grown enough.
    """
    ok = [e for e in history if e["status"] == "ok" and e["J"] is not None]
    failed = np.array([e["x_unit"] for e in history if e["status"] != "ok"]).reshape(-1, dim)
    x = np.array([e["x_unit"] for e in ok]).reshape(-1, dim)
    j = np.array([e["J"] for e in ok])
    pending = [np.asarray(p, dtype=float) for p in (pending or [])]
    known = np.vstack([np.array([e["x_unit"] for e in history]).reshape(-1, dim), *pending]) \
        if pending else np.array([e["x_unit"] for e in history]).reshape(-1, dim)
    if len(ok) < 2:  # nothing to model yet: more space filling
        pts = [p for p in qmc.LatinHypercube(d=dim, rng=rng).random(50 * size) if feasible(p)]
        return pts[:size], 0, gp
    refit = _needs_refit(gp, len(ok), settings)
    warm = gp is not None and (settings.warm_start or not refit)
    surrogate, dropped = fit_surrogate(x, j, settings, rng, failed, start=gp["params"] if warm else None,
                                       optimise=refit)
    record = {"params": [float(v) for v in surrogate.model.param_array], "n": len(ok) if refit else gp["n"]}
    best = float(np.min(surrogate.model.Y))
    out: list[np.ndarray] = []
    for p in pending:  # constant liar: pending points return the best value so far
        _lie(surrogate, p, best)
    for _ in range(size):
        avoid = np.vstack([known, *out]) if out else known
        new = maximise_acquisition(surrogate, best, settings, feasible, violation, rng, avoid, feasible_many)
        out.append(new)
        if len(out) < size:
            _lie(surrogate, new, best)
    return out, dropped, record


def _lie(surrogate: Surrogate, x: np.ndarray, value: float) -> None:
    model = surrogate.model
    model.set_XY(np.vstack([model.X, x]), np.vstack([model.Y, [[value]]]))
    surrogate.refresh()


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
        feasible_many: Callable | None = None) -> BOResult:
    """Minimise ``objective`` over the unit cube.

    ``objective(points)`` either returns [(J or NaN, extra fields)] for the
    batch, or a handle whose ``ready(wait)`` yields (position in the batch, J,
    extra) for each point as it finishes (all remaining ones with ``wait``).
    ``first_point`` (a known, feasible point such as the baseline) opens the
    initial design.
    """
    with single_thread_blas():
        return _run(objective, dim, settings, log, feasible, violation, resume, progress, first_point, feasible_many)


def _run(objective, dim, settings, log, feasible, violation, resume, progress, first_point, feasible_many):
    t0, cpu0 = time.perf_counter(), time.process_time()
    entries = log.read() if resume else []
    log.reset(entries)  # also drops a half-written line
    state = _LoopState(entries, log, progress, settings.budget)
    points_of: dict[int, list] = {}
    gp_of: dict[int, dict | None] = {}
    dropped = 0
    for b, (start, size) in enumerate(settings.batches(dim)):
        indices = list(range(start, start + size))
        if all(i in state.done for i in indices):
            mine = [e for e in state.entries if e["index"] in set(indices)]
            points_of[b], gp_of[b] = [e["x_unit"] for e in mine], (mine[0].get("gp") if mine else None)
            continue
        rng = np.random.default_rng([settings.seed, b])
        lag = 1 if settings.overlap and b >= 2 else 0
        if lag == 0:
            state.finish_all()
        if b == 0:
            pts = [np.asarray(first_point, dtype=float)] if first_point is not None and feasible(first_point) else []
            while len(pts) < size:
                pts += [p for p in qmc.LatinHypercube(d=dim, rng=rng).random(2 * size) if feasible(p)]
            points, gp, source = pts[:size], None, "initial"
        else:
            # in index order: the order in which evaluations finished must not change the GP's numerics
            history = sorted((e for e in state.entries if e["batch"] <= b - 1 - lag), key=lambda e: e["index"])
            points, d, gp = propose_batch(history, size, dim, settings, rng, feasible, violation,
                                          points_of.get(b - 1) if lag else None, gp_of.get(b - 1), feasible_many)
            dropped += d
            source = settings.acquisition
        points_of[b], gp_of[b] = [list(map(float, p)) for p in points], gp
        state.collect(wait=False)
        state.submit(objective, b, source, indices, points, gp)
        state.finish_older_than(b)
    state.finish_all()
    return BOResult(sorted(state.entries, key=lambda e: e["index"]), dropped, time.perf_counter() - t0,
                    time.process_time() - cpu0)


class _LoopState:
    """The entries so far and the batches in flight; logs each evaluation as it is collected."""

    def __init__(self, entries: list[dict], log: EvaluationLog, progress, budget: int):
        self.entries, self.log, self.progress, self.budget = entries, log, progress, budget
        self.done = {e["index"] for e in entries}
        self.flight: list[tuple[int, list, dict, object]] = []  # (batch, todo, fields, handle)

    def submit(self, objective, b: int, source: str, indices, points, gp) -> None:
        todo = [(i, p) for i, p in zip(indices, points) if i not in self.done]
        fields = {"batch": b, "source": source, **({"gp": gp} if gp is not None else {})}
        self.flight.append((b, todo, fields, _submit(objective, [p for _, p in todo])))

    def collect(self, wait: bool, batches=None) -> None:
        for b, todo, fields, handle in self.flight:
            if batches is not None and b not in batches:
                continue
            for k, j, extra in handle.ready(wait):
                i, p = todo[k]
                entry = {"index": i, "batch": fields["batch"], "source": fields["source"],
                         "x_unit": [float(v) for v in p], "J": None if not np.isfinite(j) else float(j),
                         "status": "ok" if np.isfinite(j) else "failed", **extra,
                         **({"gp": fields["gp"]} if "gp" in fields else {})}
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
