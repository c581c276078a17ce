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
import signal
import threading
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from crosswind.scenarios.execution.dask_executor import DaskExecutor
from crosswind.symbolic.batch import LazyFuture, NoMainSpawnContext, worker_ready, worker_start
from crosswind.symbolic.structure import ModelStructure


class SerialExecutor(Executor):
    """Runs tasks in this process, one at a time, as their results are waited for (tests, one worker)."""

    name = "serial (this process)"

    def submit(self, fn, /, *args, **kwargs) -> Future:
        return LazyFuture(fn, args, kwargs)


class _Handoff(LazyFuture):
    """A task submitted before any worker was ready: run here if waited for first, else by a worker."""

    def __init__(self, fn, args, kwargs):
        super().__init__(fn, args, kwargs)
        self._claim_lock = threading.Lock()
        self._claimed = False

    def claim(self) -> bool:
        with self._claim_lock:
            taken, self._claimed = self._claimed, True
        return not taken

    def run(self) -> None:
        if self.claim():
            super().run()


class LocalExecutor(ProcessPoolExecutor):
    """Worker processes on this machine (spawned: CasADi and fork do not mix well).

    The workers start at once.  Until the first of them is ready, a submitted task waits in this
    process, and runs here if the caller waits for it first (the caller has nothing else to do):
    a batch too small to pay for the workers' start is done serially, without a rule of thumb,
    and a large one loses nothing while the pool warms up.  Once a worker is ready every waiting
    task not yet started goes to the pool.

    Tasks must be importable by module name (functions defined in a script's ``__main__`` are not).
    ``preload``: model structures each worker loads before its first task (default: the default one).
    """

    def __init__(self, workers: int | None = None, preload: tuple[ModelStructure, ...] = (ModelStructure(),)):
        self.workers = workers or os.cpu_count() or 1
        self.name = f"local ({self.workers} worker processes)"
        super().__init__(self.workers, mp_context=NoMainSpawnContext(), initializer=worker_start,
                         initargs=(os.getpid(), tuple(preload)))
        self._handoff_lock = threading.Lock()
        self._waiting: list[_Handoff] | None = []  # None once a worker is ready
        # Ctrl-C reaches every process of the terminal's group: workers are spawned with SIGINT ignored (they
        # inherit it, from their first instruction) and leave it to this process, which shuts the pool down
        # and prints the one line; a worker's own KeyboardInterrupt would print a traceback
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            for _ in range(self.workers):  # start every worker now: they import and load while the caller prepares
                super().submit(worker_ready).add_done_callback(self._worker_ready)
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)

    def submit(self, fn, /, *args, **kwargs) -> Future:
        with self._handoff_lock:
            if self._waiting is not None:
                task = _Handoff(fn, args, kwargs)
                self._waiting.append(task)
                return task
        return super().submit(fn, *args, **kwargs)

    def _worker_ready(self, _fut: Future) -> None:
        with self._handoff_lock:
            waiting, self._waiting = self._waiting, None
        for task in waiting or ():
            if task.claim():  # not started here: a worker runs it
                fn, args, kwargs = task._call
                try:
                    inner = super().submit(fn, *args, **kwargs)
                except RuntimeError as exc:  # shut down meanwhile
                    task.set_exception(exc)
                    continue
                inner.add_done_callback(lambda f, task=task: _copy_outcome(f, task))

    def close(self) -> None:
        with self._handoff_lock:
            waiting, self._waiting = self._waiting, None
        for task in waiting or ():
            if task.claim():
                task.cancel()
        self.shutdown(wait=True, cancel_futures=True)


def _copy_outcome(source: Future, target: Future) -> None:
    if source.cancelled():
        target.cancel()
    elif source.exception() is not None:
        target.set_exception(source.exception())
    else:
        target.set_result(source.result())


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
