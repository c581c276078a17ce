"""The evaluation interface accepts any standard executor; local workers never outlive their parent."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from crosswind.optimise.evaluation import Evaluator
from crosswind.scenarios.execution.executors import LocalExecutor, SerialExecutor


@pytest.fixture(scope="module")
def evaluation_setup(calibration):
    space = calibration.space.with_active(["C_Mx", "M_c"])
    units = [space.nominal_unit(), np.array([0.8, 0.3])]
    return space, calibration.calibration_points[:3], units


def _evaluate(calibration, evaluation_setup, executor):
    space, points, units = evaluation_setup
    ev = Evaluator(space, calibration.scenario.env, calibration.scenario.wind, points, executor,
                   calibration.scenario.settings)
    return np.array([e.y for e in ev.evaluate(units)])


def test_the_evaluation_interface_takes_any_standard_executor(calibration, evaluation_setup):
    from distributed import Client, LocalCluster

    serial = _evaluate(calibration, evaluation_setup, SerialExecutor())
    assert serial.shape == (2, 3) and np.all(np.isfinite(serial)) and np.all(serial > 0.5)
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:
        assert np.array_equal(_evaluate(calibration, evaluation_setup, pool), serial)
    local = LocalExecutor(2)
    try:
        assert np.array_equal(_evaluate(calibration, evaluation_setup, local), serial)
    finally:
        local.close()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        assert np.array_equal(_evaluate(calibration, evaluation_setup, client.get_executor()), serial)


def test_serial_results_arrive_one_by_one(calibration, evaluation_setup):
    space, points, units = evaluation_setup
    ev = Evaluator(space, calibration.scenario.env, calibration.scenario.wind, points, SerialExecutor(),
                   calibration.scenario.settings)
    stream = ev.evaluate_as_completed(units)
    first = next(stream)
    assert ev.simulations == 6 and first[0] in (0, 1)  # submitted, but only the first design point run so far
    assert len(list(stream)) == 1


WORKERS_SCRIPT = textwrap.dedent("""
    import sys, time
    from crosswind.scenarios.execution.executors import LocalExecutor
    ex = LocalExecutor(2)
    futures = [ex.submit(time.sleep, 0.01) for _ in range(4)]
    [f.result() for f in futures]
    print(" ".join(str(pid) for pid in ex._processes), flush=True)
    time.sleep(60)
""")


def test_local_workers_exit_when_their_parent_is_killed():
    with subprocess.Popen([sys.executable, "-c", WORKERS_SCRIPT], stdout=subprocess.PIPE, text=True) as parent:
        workers = [int(p) for p in parent.stdout.readline().split()]
        assert len(workers) >= 2
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
    deadline = time.time() + 10
    alive = workers
    while alive and time.time() < deadline:
        time.sleep(0.2)
        alive = [p for p in alive if _alive(p)]
    assert not alive, f"orphaned workers {alive}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is gone for our purposes
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] != "Z"
    except OSError:
        return False


def test_tasks_run_here_until_a_worker_is_ready_then_in_the_workers():
    ex = LocalExecutor(2)
    try:
        assert ex.submit(os.getpid).result() == os.getpid()  # waited for at once: run in this process
        deadline = time.time() + 120
        pid = os.getpid()
        while pid == os.getpid() and time.time() < deadline:
            time.sleep(0.05)
            pid = ex.submit(os.getpid).result()
        assert pid != os.getpid()  # once a worker is ready, tasks go to the pool
        results = [f.result() for f in [ex.submit(abs, -k) for k in range(20)]]
        assert results == list(range(20))
    finally:
        ex.close()
