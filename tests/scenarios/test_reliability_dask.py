"""`--dask` against a real ``distributed.LocalCluster`` on loopback: bad addresses, lost workers, lost scheduler.

The cluster runs its workers as threads of this test process (processes=False,
tcp on 127.0.0.1); the ``crosswind`` run is a separate process connected to it.
"""

from __future__ import annotations

import socket
import threading
import time

import pytest
from crosswind.scenarios.errors import UsageError
from crosswind.scenarios.execution.dask_executor import DaskExecutor
from crosswind.scenarios.outputs.results import read_results

from .reliability_helpers import crosswind, one_line, run_file, start, wait_for

SIX = [{"anc_ms2": 0.0, "wind_angle_deg": 90, "marks": {s: "V" for s in (160, 200, 250, 300, 330, 350)}},
       {"anc_ms2": 0.5, "wind_angle_deg": 90, "marks": {s: "V" for s in (250, 270, 290, 300, 330, 350)}}]
N = 12


@pytest.fixture
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                      dashboard_address=":0") as c:
        yield c


@pytest.fixture
def silent_listener():
    """A loopback port that accepts connections and never says anything (not a Dask scheduler)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted, stop = [], threading.Event()

    def serve():
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                accepted.append(server.accept()[0])
            except OSError:
                pass

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    stop.set()
    thread.join()
    for c in accepted:
        c.close()
    server.close()


def _closed_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.mark.parametrize("address,words", [
    ("not an address", "expected an address tcp://HOST:PORT"),
    ("", "expected an address"),
    ("127.0.0.1", "expected an address"),
    ("foo://127.0.0.1:8786", "expected an address"),
    ("tcp://127.0.0.1:99999", "port within 1-65535"),
    ("tcp://127.0.0.1:{closed}", "cannot reach a Dask scheduler"),
    ("tcp://[::1]:{closed}", "cannot reach a Dask scheduler"),
])
def test_malformed_or_unreachable_addresses_are_one_usage_error_within_seconds(address, words):
    address = address.format(closed=_closed_port())
    t0 = time.monotonic()
    with pytest.raises(UsageError, match=words) as err:
        DaskExecutor.connect(address, timeout_s=2.0)
    assert time.monotonic() - t0 < 10.0
    assert "\n" not in str(err.value)


def test_a_port_that_does_not_speak_dask_is_refused_and_the_cli_exits_2(silent_listener, tmp_path):
    t0 = time.monotonic()
    with pytest.raises(UsageError, match="no Dask scheduler answers"):
        DaskExecutor.connect(silent_listener, timeout_s=2.0)
    assert time.monotonic() - t0 < 10.0
    r = crosswind("cwc", "--out", tmp_path, "--dask", silent_listener, timeout=90)
    assert r.returncode == 2 and "no Dask scheduler answers" in one_line(r.stderr)
    assert not (tmp_path / "cwc.csv").exists()


def test_when_every_worker_is_lost_the_run_waits_then_stops_with_its_rows_resumable(cluster, tmp_path):
    run = run_file(tmp_path, SIX, "lost")
    out = tmp_path / "lost-out"
    proc = start("cwc", run, "--out", out, "--dask", cluster.scheduler_address, "--dask-wait-s", "2", "--no-report")
    try:
        wait_for(lambda: len(read_results(out / "cwc.csv")) >= 1, what="a first row", proc=proc)
        t_lost = time.monotonic()
        cluster.scale(0)  # every worker goes away
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    waited = time.monotonic() - t_lost
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert "Traceback" not in err
    kept = read_results(out / "cwc.csv")
    if len(kept) == N:  # the worker finished everything before it went: nothing to test, but nothing lost
        assert proc.returncode == 0
        pytest.skip("the cluster finished every point before it was lost")
    assert proc.returncode == 1, err
    assert any("every Dask worker is gone" in line and "2 s" in line for line in lines), err
    assert "no Dask worker for 2 s" in lines[-1] and "--resume" in lines[-1]
    assert 2.0 <= waited < 60.0
    # the rows written so far are complete and resumable; resume computes only the rest
    resumed = crosswind("cwc", run, "--out", out, "--workers", "1", "--no-report", "--resume", "--json", timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    after = read_results(out / "cwc.csv")
    assert len(after) == N and all(after[k].cwc_ms == p.cwc_ms for k, p in kept.items())
    assert f'"computed": {N - len(kept)}' in resumed.stdout


def test_a_lost_scheduler_ends_with_one_line_and_the_rows_kept(tmp_path):
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                           dashboard_address=":0")
    run = run_file(tmp_path, SIX, "gone")
    out = tmp_path / "gone-out"
    proc = start("cwc", run, "--out", out, "--dask", cluster.scheduler_address, "--dask-wait-s", "2", "--no-report")
    try:
        wait_for(lambda: len(read_results(out / "cwc.csv")) >= 1, what="a first row", proc=proc)
        cluster.close()  # scheduler and workers go away
        _, err = proc.communicate(timeout=120)
    finally:
        cluster.close()
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    kept = read_results(out / "cwc.csv")
    assert "Traceback" not in err
    if len(kept) == N:
        assert proc.returncode == 0
        pytest.skip("the cluster finished every point before it was lost")
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert proc.returncode == 1, err
    assert "Dask scheduler" in lines[-1] and "went away" in lines[-1] and "--resume" in lines[-1], err
    assert len(lines) <= 2, err  # at most the notice that the workers are gone, then the error
    assert len(kept) >= 1
