"""Executors for batches: local worker processes (default), a Dask cluster, or serial.

Lower layers only see ``imap_unordered(fn, items)``; choosing and creating the
pool or cluster happens here, in the application layer.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed


class SerialExecutor:
    name = "serial"

    def imap_unordered(self, fn: Callable, items: Iterable) -> Iterator:
        for item in items:
            yield fn(item)

    def close(self):
        pass


class LocalExecutor:
    """Worker processes on this machine (spawned: CasADi and fork do not mix well)."""

    def __init__(self, workers: int | None = None):
        import multiprocessing as mp

        self.workers = workers or os.cpu_count() or 1
        self.name = f"local ({self.workers} worker processes)"
        self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"))

    def imap_unordered(self, fn: Callable, items: Iterable) -> Iterator:
        futures = [self._pool.submit(fn, item) for item in items]
        for fut in as_completed(futures):
            yield fut.result()

    def close(self):
        self._pool.shutdown(cancel_futures=True)


class DaskExecutor:
    """A dask.distributed cluster given by its scheduler address (or an existing Client)."""

    def __init__(self, address_or_client):
        from distributed import Client

        self._own = not isinstance(address_or_client, Client)
        self.client = Client(address_or_client) if self._own else address_or_client
        self.name = f"dask ({self.client.scheduler.address})"

    def imap_unordered(self, fn: Callable, items: Iterable) -> Iterator:
        from distributed import as_completed as dask_completed

        futures = self.client.map(fn, list(items), pure=False)
        for fut in dask_completed(futures):
            yield fut.result()

    def close(self):
        if self._own:
            self.client.close()


def make_executor(workers: int | None = None, dask_address: str | None = None):
    if dask_address:
        return DaskExecutor(dask_address)
    if workers == 1:
        return SerialExecutor()
    return LocalExecutor(workers)
