"""Executors for batches: local worker processes (default), a Dask cluster, or in-process.

Every batch API of the lower layers accepts any ``concurrent.futures.Executor``
and only calls ``submit``; choosing and creating the pool or cluster happens
here, in the application layer.  Local workers watch their parent and exit
by themselves when it dies (SIGKILL included), so a killed run leaves no
orphans behind.

Worker start is what a user waits for: a spawned worker used to re-import
the parent's main module (the whole command line: reports, optimisers,
plotting - a second per worker) before its first task.  Workers here skip
that (they need only the picklable tasks' own modules), start at once when
the pool is made, and load the model library in their initializer, so the
first task finds it ready.
"""

from __future__ import annotations

import os
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from crosswind.scenarios.execution.dask_executor import DaskExecutor
from crosswind.symbolic.batch import LazyFuture, NoMainSpawnContext, worker_ready, worker_start
from crosswind.symbolic.structure import ModelStructure


class SerialExecutor(Executor):
    """Runs tasks in this process, one at a time, as their results are waited for (tests, one worker)."""

    name = "serial (this process)"

    def submit(self, fn, /, *args, **kwargs) -> Future:
        return LazyFuture(fn, args, kwargs)


class LocalExecutor(ProcessPoolExecutor):
    """Worker processes on this machine (spawned: CasADi and fork do not mix well).

    Tasks must be importable by module name (functions defined in a script's ``__main__`` are not).
    ``preload``: model structures each worker loads before its first task (default: the default one).
    """

    def __init__(self, workers: int | None = None, preload: tuple[ModelStructure, ...] = (ModelStructure(),)):
        self.workers = workers or os.cpu_count() or 1
        self.name = f"local ({self.workers} worker processes)"
        super().__init__(self.workers, mp_context=NoMainSpawnContext(), initializer=worker_start,
                         initargs=(os.getpid(), tuple(preload)))
        for _ in range(self.workers):  # start every worker now: they import and load while the caller prepares
            self.submit(worker_ready)

    def close(self) -> None:
        self.shutdown(wait=True, cancel_futures=True)


def make_executor(workers: int | None = None, dask_address: str | None = None, **dask_options) -> Executor:
    """The executor the command line asks for: Dask at an address, one in-process worker, or local processes."""
    if dask_address is not None:
        return DaskExecutor.connect(dask_address, **dask_options)
    if workers == 1:
        return SerialExecutor()
    return LocalExecutor(workers)


def executor_name(executor: Executor) -> str:
    return getattr(executor, "name", type(executor).__name__)


def close(executor: Executor) -> None:
    closer = getattr(executor, "close", None)
    if callable(closer):
        closer()
    else:
        executor.shutdown(wait=True, cancel_futures=True)


__all__ = ["LocalExecutor", "SerialExecutor", "close", "executor_name", "make_executor"]
