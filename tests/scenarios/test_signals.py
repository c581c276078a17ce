"""Ctrl-C and SIGTERM at any moment: one line from the main process, nothing from the workers (issue 17)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "crosswind.scenarios.cli"]


def _start(args: list[str], tmp_path: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONWARNINGS="default")
    return subprocess.Popen([*CLI, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=tmp_path, start_new_session=True)  # its own group: the "terminal" we signal


def _rows(csv: Path) -> int:
    try:
        return sum(1 for line in csv.read_text().splitlines() if line and line[0].isdigit())
    except OSError:
        return 0


def _wait_for_rows(csv: Path, child: subprocess.Popen, n: int = 1, timeout_s: float = 240.0) -> None:
    t0 = time.time()
    while _rows(csv) < n:
        assert child.poll() is None, child.communicate()
        assert time.time() - t0 < timeout_s, "no CWC row appeared"
        time.sleep(0.1)


@pytest.mark.parametrize("sig,code,word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_while_workers_simulate_is_one_line(sig, code, word, tmp_path):
    out = tmp_path / "run"
    child = _start(["cwc", "--workers", "2", "--out", str(out), "--no-report"], tmp_path)
    _wait_for_rows(out / "cwc.csv", child)
    # Ctrl-C goes to the whole group (as a terminal sends it); SIGTERM to the main process only
    if sig == signal.SIGINT:
        os.killpg(child.pid, sig)
    else:
        child.send_signal(sig)
    stdout, stderr = child.communicate(timeout=120)
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert child.returncode == code, stderr
    assert len(lines) == 1 and word in lines[0] and "--resume continues" in lines[0], lines
    assert "Traceback" not in stderr and "leaked" not in stderr


def test_ctrl_c_while_importing_is_one_line(tmp_path):
    for delay_s in (0.3, 0.6, 1.0):  # a loaded machine may still be in the interpreter's own start at 0.3 s
        child = _start(["simulate", "--speed-kmh", "300", "--wind-angle-deg", "90", "--gust-peak-ms", "30"], tmp_path)
        time.sleep(delay_s)  # the numerical stack is being imported
        os.killpg(child.pid, signal.SIGINT)
        _, stderr = child.communicate(timeout=60)
        if "Fatal Python error" not in stderr:  # Python's start (site), before any code of crosswind ran
            break
    lines = [line for line in stderr.splitlines() if line.strip()]
    if child.returncode == 0:  # the machine was fast enough to finish first: nothing to check
        pytest.skip("the command finished before the signal")
    assert child.returncode == 130 and len(lines) == 1 and "interrupted" in lines[0], stderr
    assert "--resume" not in lines[0]  # simulate has no --resume: none is offered


def test_ctrl_c_while_the_fmu_is_compiled_is_an_interrupt_not_a_failure(tmp_path):
    child = _start(["export", "fmu", "--out", str(tmp_path / "v.fmu")], tmp_path)
    t0 = time.time()
    while not subprocess.run(["pgrep", "-g", str(child.pid), "cc1"], capture_output=True).stdout:
        if child.poll() is not None or time.time() - t0 > 120:
            child.communicate()
            pytest.skip("the compiler was not seen running")
        time.sleep(0.05)
    os.killpg(child.pid, signal.SIGINT)
    _, stderr = child.communicate(timeout=120)
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert child.returncode == 130 and len(lines) == 1 and "interrupted" in lines[0], stderr
    assert not (tmp_path / "v.fmu").exists()
