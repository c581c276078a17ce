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

import queue
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Executor, Future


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
