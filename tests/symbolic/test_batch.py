"""Completions: futures handed back as they finish, lazy ones run one at a time in submission order."""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import pytest
from crosswind.symbolic.batch import Completions, LazyFuture, results_as_completed


def test_futures_come_back_in_the_order_they_finish():
    gates = [threading.Event() for _ in range(3)]
    with ThreadPoolExecutor(3) as pool:
        futures = [pool.submit(lambda k=k: (gates[k].wait(10), k)[1]) for k in range(3)]
        pending = Completions(futures)
        assert len(pending) == 3 and pending.take(wait=False) == []
        order = []
        for k in (2, 0, 1):
            gates[k].set()
            order += [f.result() for f in pending.take(wait=True)]
        assert order == [2, 0, 1] and len(pending) == 0 and pending.take(wait=True) == []


def test_lazy_futures_run_one_at_a_time_in_submission_order_and_keep_their_exceptions():
    ran = []

    def task(k):
        ran.append(k)
        if k == 1:
            raise ValueError("no equilibrium")
        return k

    lazies = [LazyFuture(task, (k,), {}) for k in range(3)]
    pending = Completions(lazies)
    assert pending.take(wait=False) == [] and ran == []  # nothing runs until someone waits
    first = pending.take(wait=True)
    assert ran == [0] and [f.result() for f in first] == [0]
    second = pending.take(wait=True)
    with pytest.raises(ValueError, match="no equilibrium"):
        second[0].result()
    assert [f.result() for f in pending.take(wait=True)] == [2] and ran == [0, 1, 2] and not pending


def test_a_future_done_before_it_is_added_is_ready_at_once():
    with ThreadPoolExecutor(1) as pool:
        done = pool.submit(lambda: 7)
        done.result()
        pending = Completions([done])
        assert [f.result() for f in pending.take(wait=False)] == [7]
    assert sorted(results_as_completed(ThreadPoolExecutor(2), lambda x: x * x, range(5))) == [0, 1, 4, 9, 16]
