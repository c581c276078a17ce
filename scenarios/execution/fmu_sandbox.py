"""Where an FMU's code runs: its own child process, never the process that holds the results (issue 26).

Loading an FMU runs its native code, like any shared library.  Each simulation is sent to a long-lived child
(the FMU is unpacked and loaded once per child); a simulation that does not answer within the time limit
(a hang) or whose child dies (a segfault, an abort) is one FAILED result with the reason, and the next
simulation starts a new child.  The sandbox pickles as its settings only, so a CWC job sent to workers
takes it along and each worker process gets its own child.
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


class FmuSandbox:
    """Runs ``simulate_gust`` in a child process with a per-simulation time limit."""

    def __init__(self, time_limit_s: float = DEFAULT_TIME_LIMIT_S):
        self.time_limit_s = float(time_limit_s)
        self._process = None
        self._conn = None
        self._lock = threading.Lock()

    def __getstate__(self) -> dict:
        return {"time_limit_s": self.time_limit_s}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["time_limit_s"])

    def _child(self):
        if self._process is None or not self._process.is_alive():
            self.close()
            ctx = NoMainSpawnContext()
            parent, child = ctx.Pipe()
            self._process = ctx.Process(target=serve, args=(child, os.getpid()), daemon=True,
                                        name="crosswind-fmu")
            self._process.start()
            child.close()
            self._conn = parent
            if not parent.poll(START_LIMIT_S) or parent.recv() != "ready":
                raise OSError(f"the FMU process did not start within {START_LIMIT_S:g} s")
        return self._conn

    def close(self) -> None:
        """Stop the child (if any); the next simulation starts another."""
        if self._process is not None:
            if self._process.is_alive():
                self._process.kill()
            self._process.join(5)
        if self._conn is not None:
            self._conn.close()
        self._process = self._conn = None

    def __call__(self, vehicle, env, wind, op, gust_peak_ms, *args) -> GustResult:
        vehicle = dataclasses.replace(vehicle, runner=None)
        with self._lock:
            try:
                conn = self._child()
                conn.send((vehicle, (env, wind, op, gust_peak_ms, *args)))
                if conn.poll(self.time_limit_s):
                    return conn.recv()
                why = (f"no result within the time limit of {self.time_limit_s:g} s per simulation (the FMU hangs "
                       "or is far too slow); its process was stopped")
            except (EOFError, OSError):
                self._process.join(5)
                why = f"the FMU's process died during the simulation ({_death(self._process.exitcode)})"
            self.close()
        mean = wind.mean_wind_ms(gust_peak_ms) if math.isfinite(gust_peak_ms) else math.nan
        return failed(gust_peak_ms, mean, why, f"fmu {vehicle.kind}")
