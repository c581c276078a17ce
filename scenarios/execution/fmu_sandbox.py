"""Where an FMU's code runs: its own child process, never the process that holds the results (issue 26).

Loading an FMU runs its native code, like any shared library.  Each simulation is sent to a long-lived child
(one per process and time limit, shared by the process's sandboxes; the FMU is unpacked and loaded once per
child); a simulation that does not answer within the time limit (a hang) or whose child dies (a segfault, an
abort) is one FAILED result with the reason, and the next simulation starts a new child.  The sandbox pickles
as its settings only, so a CWC job sent to workers takes it along and each worker process gets its own child.
"""

from __future__ import annotations

import dataclasses
import math
import os
import signal
import threading

from crosswind.symbolic.batch import NoMainSpawnContext
from crosswind.symbolic.fmi.gust import failed
from crosswind.symbolic.fmi.serve import serve
from crosswind.symbolic.simulate import GustResult

#: wall-clock seconds one simulation (settling and gust) may take before its process is stopped
DEFAULT_TIME_LIMIT_S = 300.0
#: wall-clock seconds a new FMU process may take to start (imports), before any simulation is timed
START_LIMIT_S = 120.0


def _death(code: int | None) -> str:
    if code is not None and code < 0:
        try:
            return f"signal {-code}, {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


class _Child:
    """One FMU process and its pipe, shared by every sandbox of this process with the same time limit."""

    def __init__(self):
        self.process = None
        self.conn = None
        self.lock = threading.Lock()

    def connection(self):
        if self.process is None or not self.process.is_alive():
            self.close()
            ctx = NoMainSpawnContext()
            parent, child = ctx.Pipe()
            self.process = ctx.Process(target=serve, args=(child, os.getpid()), daemon=True, name="crosswind-fmu")
            self.process.start()
            child.close()
            self.conn = parent
            if not parent.poll(START_LIMIT_S) or parent.recv() != "ready":
                raise OSError(f"the FMU process did not start within {START_LIMIT_S:g} s")
        return self.conn

    def close(self) -> None:
        if self.process is not None:
            if self.process.is_alive():
                self.process.kill()
            self.process.join(5)
        if self.conn is not None:
            self.conn.close()
        self.process = self.conn = None


#: this process's FMU children by time limit: a CWC job arrives at a worker as a fresh unpickled sandbox per
#: point, and a child per point would pay its start (imports, unpacking, the static wheel load) every point
_CHILDREN: dict[tuple[int, float], _Child] = {}


class FmuSandbox:
    """Runs ``simulate_gust`` in a child process with a per-simulation time limit."""

    def __init__(self, time_limit_s: float = DEFAULT_TIME_LIMIT_S):
        self.time_limit_s = float(time_limit_s)

    def __getstate__(self) -> dict:
        return {"time_limit_s": self.time_limit_s}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["time_limit_s"])

    @property
    def _child(self) -> _Child:
        return _CHILDREN.setdefault((os.getpid(), self.time_limit_s), _Child())

    def close(self) -> None:
        """Stop the child (if any); the next simulation starts another."""
        self._child.close()

    def __call__(self, vehicle, env, wind, op, gust_peak_ms, *args) -> GustResult:
        vehicle = dataclasses.replace(vehicle, runner=None)
        child = self._child
        with child.lock:
            try:
                conn = child.connection()
                conn.send((vehicle, (env, wind, op, gust_peak_ms, *args)))
                if conn.poll(self.time_limit_s):
                    return conn.recv()
                why = (f"no result within the time limit of {self.time_limit_s:g} s per simulation (the FMU hangs "
                       "or is far too slow); its process was stopped")
            except (EOFError, OSError):
                child.process.join(5)
                why = f"the FMU's process died during the simulation ({_death(child.process.exitcode)})"
            child.close()
        mean = wind.mean_wind_ms(gust_peak_ms) if math.isfinite(gust_peak_ms) else math.nan
        return failed(gust_peak_ms, mean, why, f"fmu {vehicle.kind}")
