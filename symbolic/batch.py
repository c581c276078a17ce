"""Running many independent tasks through any ``concurrent.futures.Executor``.

The physics and method layers take an executor as an argument — a
``ProcessPoolExecutor``, the project's local or serial executor, or
``dask.distributed.Client(...).get_executor()`` — and only ever call its
``submit``; the application layer decides which one.

An in-process executor should not run a task the moment it is submitted
(the caller would see no result until every task had run): it returns
``LazyFuture`` objects, which run when someone waits for them.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
import sys
import threading
import time
import types
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Executor, Future
from multiprocessing import popen_spawn_posix

from threadpoolctl import threadpool_limits

from .codegen import one_line_warnings
from .model import get_model
from .structure import ModelStructure


class LazyFuture(Future):
    """A future computed in the calling thread when it is first waited for."""

    def __init__(self, fn: Callable, args: tuple, kwargs: dict):
        super().__init__()
        self._call = (fn, args, kwargs)

    def run(self) -> None:
        if self._call is None or self.done():
            return
        fn, args, kwargs = self._call
        self._call = None
        try:
            self.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future, like any executor
            self.set_exception(exc)

    def result(self, timeout=None):
        self.run()
        return super().result(timeout)

    def exception(self, timeout=None):
        self.run()
        return super().exception(timeout)


class Completions:
    """Futures handed back as they finish, through one done-callback each.

    ``concurrent.futures.wait`` installs a waiter on every pending future at
    each call: waiting for 1 500 simulations one completion at a time cost
    O(n²) scans and was a visible share of the main process's CPU.  Here each
    completion costs O(1).  Lazy futures (the in-process executor) run one at
    a time, in submission order, when nothing else has finished.
    """

    def __init__(self, futures: Iterable[Future] = ()):
        self._queue: queue.SimpleQueue[Future] = queue.SimpleQueue()
        self._lazy: deque[LazyFuture] = deque()
        self._left = 0
        for fut in futures:
            self.add(fut)

    def add(self, fut: Future) -> None:
        self._left += 1
        if isinstance(fut, LazyFuture):
            self._lazy.append(fut)
        fut.add_done_callback(self._queue.put)  # called at once if it is already done

    def __len__(self) -> int:
        """Futures added and not yet taken."""
        return self._left

    def take(self, wait: bool) -> list[Future]:
        """Every future finished and not yet taken; with ``wait``, at least one while any is left."""
        out = self._drain()
        if not out and wait and self._left:
            while self._lazy and self._lazy[0].done():
                self._lazy.popleft()
            if self._lazy and self._queue.empty():
                self._lazy.popleft().run()  # its callback queues it
            out = [self._queue.get(), *self._drain()]
        self._left -= len(out)
        return out

    def _drain(self) -> list[Future]:
        out = []
        while True:
            try:
                out.append(self._queue.get_nowait())
            except queue.Empty:
                return out


def results_as_completed(executor: Executor, fn: Callable, items: Iterable) -> Iterator:
    """``fn(item)`` for every item, yielded in the order they finish."""
    pending = Completions(executor.submit(fn, item) for item in items)
    while pending:
        for fut in pending.take(wait=True):
            yield fut.result()


def _watch_parent(parent_pid: int) -> None:
    """In a worker: exit within a second of the parent process going away (a kill leaves no orphans)."""
    if os.getppid() != parent_pid:
        os._exit(1)

    def watch():
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="crosswind-parent-watch", daemon=True).start()


def worker_start(parent_pid: int, preload: tuple[ModelStructure, ...] = ()) -> None:
    """A local worker's initializer: watch the parent, load the model libraries the tasks will ask for.

    It lives here, not beside the executors, so a worker imports the physics only (the application
    layer's package would add seconds to every worker's start).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C for the whole run
    warnings.formatwarning = one_line_warnings  # a cache fallback says so in one line, as in the parent
    _watch_parent(parent_pid)
    preload_models(preload, parent_pid)


def preload_models(structures: tuple[ModelStructure, ...] = (ModelStructure(),), parent_pid: int | None = None
                   ) -> int:
    """Load the compiled models of ``structures`` in this process (a worker before its first task).

    In a worker process (not ``parent_pid``'s own: an in-process Dask cluster's workers are threads of the
    caller) it also limits BLAS to one thread for the worker's life: every core already runs a worker,
    and OpenBLAS's own threads then fight them (the turbulent field's small matrix products took 0.5 to
    12 ms each with the default threads on the 2-core machine, 0.7 ms with one).
    """
    if os.getpid() != parent_pid:
        threadpool_limits(limits=1, user_api="blas")
    for structure in structures:
        try:
            get_model(structure, "compiled")  # the key Simulator asks with (lru_cache tells them apart)
        except Exception:  # noqa: BLE001 - a task that needs this model reports the problem itself
            pass
    return os.getpid()


def worker_ready() -> int:
    """A no-op task that starts a worker (its process id)."""
    return os.getpid()


_MAIN_LOCK = threading.Lock()


class _NoMainPopen(popen_spawn_posix.Popen):
    """Spawn without asking the child to re-import the parent's ``__main__``.

    A spawned worker re-runs the parent's main module before its first task; for the command line
    that is the whole application (reports, optimisers, plotting), a second or more per worker.
    The tasks are importable by module name and need none of it.
    """

    def _launch(self, process_obj):
        with _MAIN_LOCK:
            main = sys.modules["__main__"]
            sys.modules["__main__"] = types.ModuleType("__main__")  # no file, no spec: nothing to re-import
            try:
                super()._launch(process_obj)
            finally:
                sys.modules["__main__"] = main


class _NoMainProcess(mp.get_context("spawn").Process):
    @staticmethod
    def _Popen(process_obj):
        return _NoMainPopen(process_obj)


class NoMainSpawnContext(type(mp.get_context("spawn"))):
    """The spawn context of the application's local pools.

    Defined in this module, not beside the executors: a worker unpickles its process object, and
    importing the application layer's package for it cost seconds per worker.
    """

    Process = _NoMainProcess
