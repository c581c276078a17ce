"""The loop of an FMU's own process: simulations asked through a pipe, answered one by one.

It creates no process: the application layer's sandbox (``scenarios.execution.fmu_sandbox``) starts it in a
child and judges its silence (a hang) or death (a crash).  A failure the FMU reports is an answer (a FAILED
result from ``simulate_gust``), not the end of the loop.
"""

from __future__ import annotations

from ..batch import worker_start
from .gust import simulate_gust


def serve(conn, parent_pid: int) -> None:
    """Answer ``(vehicle, args)`` requests with ``simulate_gust(vehicle, *args)`` until None or the pipe ends."""
    worker_start(parent_pid)  # dies with the parent, ignores the terminal's Ctrl-C
    conn.send("ready")  # the time limit of a simulation starts after the process has started
    while True:
        try:
            request = conn.recv()
        except (EOFError, OSError):
            return
        if request is None:
            return
        vehicle, args = request
        conn.send(simulate_gust(vehicle, *args))
