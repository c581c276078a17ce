"""Running many independent tasks through any ``concurrent.futures.Executor``.

The physics and method layers take an executor as an argument — a
``ProcessPoolExecutor``, the project's local or serial executor, or
``dask.distributed.Client(...).get_executor()`` — and only ever call its
``submit``; the application layer decides which one.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait


def results_as_completed(executor: Executor, fn: Callable, items: Iterable) -> Iterator:
    """``fn(item)`` for every item, yielded in the order they finish."""
    pending = {executor.submit(fn, item) for item in items}
    yield from drain(pending)


def drain(pending: set[Future]) -> Iterator:
    """Results of ``pending`` futures as they finish (the set is emptied)."""
    while pending:
        done, _ = wait(pending, return_when=FIRST_COMPLETED)
        for fut in done:
            pending.discard(fut)
            yield fut.result()
