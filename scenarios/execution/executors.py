"""Executors for batches: local worker processes (default), a Dask cluster, or in-process.

Every batch API of the lower layers accepts any ``concurrent.futures.Executor``
and only calls ``submit``; choosing and creating the pool or cluster happens
here, in the application layer.  Local workers watch their parent and exit
by themselves when it dies (SIGKILL included), so a killed run leaves no
orphans behind.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from crosswind.symbolic.batch import LazyFuture


class SerialExecutor(Executor):
    """Runs tasks in this process, one at a time, as their results are waited for (tests, one worker)."""

    name = "serial (this process)"

    def submit(self, fn, /, *args, **kwargs) -> Future:
        return LazyFuture(fn, args, kwargs)


def _watch_parent(parent_pid: int) -> None:
    """In a worker: exit within a second of the parent process going away (a kill leaves no orphans).

    Ctrl-C reaches every process of the terminal's group: the workers leave it to the parent, which shuts
    the pool down and prints the one line (a worker's own KeyboardInterrupt would print a traceback).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() != parent_pid:
        os._exit(1)

    def watch():
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="crosswind-parent-watch", daemon=True).start()


class LocalExecutor(ProcessPoolExecutor):
    """Worker processes on this machine (spawned: CasADi and fork do not mix well)."""

    def __init__(self, workers: int | None = None):
        import multiprocessing as mp

        self.workers = workers or os.cpu_count() or 1
        self.name = f"local ({self.workers} worker processes)"
        super().__init__(self.workers, mp_context=mp.get_context("spawn"), initializer=_watch_parent,
                         initargs=(os.getpid(),))

    def close(self) -> None:
        self.shutdown(wait=True, cancel_futures=True)


def make_executor(workers: int | None = None, dask_address: str | None = None, **dask_options) -> Executor:
    """The executor the command line asks for: Dask at an address, one in-process worker, or local processes."""
    if dask_address is not None:
        from ..execution.dask_executor import DaskExecutor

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
