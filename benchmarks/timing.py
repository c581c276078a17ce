"""Shared by the benchmark scripts (run as `python benchmarks/bN_*.py`, so this folder is on the path)."""

from __future__ import annotations

import statistics
import time


def median_ms(fn, repeats: int):
    """(median wall time of ``fn()`` over ``repeats`` calls in ms, the last value it returned)."""
    times, value = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3, value
