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

from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait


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


def first_completed(pending: set[Future]) -> tuple[set[Future], set[Future]]:
    """(done, not done) like ``wait(..., FIRST_COMPLETED)``, running one lazy future when nothing else is done."""
    done = {f for f in pending if f.done()}
    if not done:
        lazy = next((f for f in pending if isinstance(f, LazyFuture)), None)
        if lazy is not None:
            lazy.run()
            done = {lazy}
        else:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
    return done, pending - done


def results_as_completed(executor: Executor, fn: Callable, items: Iterable) -> Iterator:
    """``fn(item)`` for every item, yielded in the order they finish."""
    pending = {executor.submit(fn, item) for item in items}
    while pending:
        done, pending = first_completed(pending)
        for fut in done:
            yield fut.result()
