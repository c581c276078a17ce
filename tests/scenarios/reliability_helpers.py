"""Shared pieces of the reliability tests: small run files, the CLI as a real process, process trees."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml
from crosswind.scenarios.inputs import DATA
from crosswind.scenarios.outputs.outdir import LOCK_NAME

TARGETS = DATA / "targets" / "tsi-hs-illustrative.yaml"
VEHICLE = DATA / "vehicles" / "hs-baseline.yaml"
WIND = DATA / "wind" / "en14067-6-reconstructed.yaml"
CLI = [sys.executable, "-m", "crosswind.scenarios.cli"]


def run_file(tmp_path: Path, conditions: list[dict], name: str = "small", vehicle: Path = VEHICLE) -> Path:
    grid = tmp_path / f"{name}-grid.yaml"
    grid.write_text(yaml.safe_dump({"name": f"{name}-grid", "provenance": {"source": "test subset of Table 1",
                                                                          "status": "published"},
                                    "conditions": conditions}))
    run = tmp_path / f"{name}.yaml"
    run.write_text(yaml.safe_dump({"name": name, "vehicle": str(vehicle), "wind": str(WIND), "grid": grid.name,
                                   "targets": str(TARGETS),
                                   "outputs": {"directory": str(tmp_path / "out"), "report": False}}))
    return run


def heavier_vehicle(tmp_path: Path, factor: float = 1.2) -> Path:
    data = yaml.safe_load(VEHICLE.read_text())
    data["name"] = "hs-heavier"
    data["car_body"]["mass_kg"] *= factor
    data["aerodynamics"] = str((VEHICLE.parent / data["aerodynamics"]).resolve())
    path = tmp_path / "heavier.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def crosswind(*args, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, timeout=timeout, **kwargs)


def start(*args, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([*CLI, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **kwargs)


def wait_for(condition, timeout: float = 120, what: str = "condition", proc: subprocess.Popen | None = None):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = condition()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"process ended ({proc.returncode}) before {what}: {proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def kill_when(proc: subprocess.Popen, condition, what: str) -> None:
    """SIGKILL ``proc`` as soon as ``condition()`` holds (a kill mid-run); never leaves it running."""
    try:
        wait_for(condition, what=what, proc=proc)
        os.kill(proc.pid, signal.SIGKILL)
        proc.communicate()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def lock_holder(folder: Path) -> dict | None:
    try:
        return json.loads((Path(folder) / LOCK_NAME).read_text())
    except (OSError, ValueError):
        return None


def descendants(pid: int) -> list[int]:
    """Every live process below ``pid`` (from /proc)."""
    parent_of = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
                parent_of[int(entry)] = int(fields[1])
            except (OSError, IndexError, ValueError):
                pass
    found, frontier = [], [pid]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent_of.items() if pp == p]
        found += kids
        frontier += kids
    return found


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie is gone for our purposes
    except OSError:
        return False


def wait_gone(pids: list[int], timeout: float = 15.0) -> list[int]:
    deadline = time.time() + timeout
    left = [p for p in pids if alive(p)]
    while left and time.time() < deadline:
        time.sleep(0.2)
        left = [p for p in left if alive(p)]
    return left


def one_line(stderr: str) -> str:
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one line on stderr, found {len(lines)}:\n{stderr}"
    assert "Traceback" not in stderr
    return lines[0]
