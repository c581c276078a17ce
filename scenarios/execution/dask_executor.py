"""A Dask cluster behind the standard ``concurrent.futures.Executor`` interface.

``submit`` returns plain ``concurrent.futures.Future`` objects.  A watcher
notices when every worker is gone: the run is told so (one line on stderr),
and if no worker comes back within ``wait_for_workers_s`` the pending
futures fail with ``ClusterLost`` — the caller stops with what it has, and
the results written so far stay resumable.  A scheduler that cannot be
reached at the start, or goes away, gives the same one-line error.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
import threading
import time
from concurrent.futures import Executor, Future

from crosswind.symbolic.batch import preload_models

from ..errors import UsageError


def check_address(address: str) -> tuple[str, int]:
    """(host, port) of a scheduler address such as tcp://host:8786 or host:8786; a UsageError otherwise."""
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port

    expected = "an address tcp://HOST:PORT (or tls://HOST:PORT, or HOST:PORT)"
    try:
        scheme, location = parse_address(address.strip())
        host, port = parse_host_port(location)
    except (ValueError, TypeError):
        raise UsageError(f"--dask: expected {expected}, found {address!r}") from None
    if scheme not in ("tcp", "tls") or not host:
        raise UsageError(f"--dask: expected {expected}, found {address!r}")
    if not isinstance(port, int) or not 0 < port < 65536:
        raise UsageError(f"--dask: expected a port within 1-65535, found {port} in {address!r}")
    return host, port


def _handshake(address: str, timeout_s: float) -> None:
    """Ask whatever listens at ``address`` who it is; a UsageError unless a Dask scheduler answers in time."""
    import asyncio

    from distributed.core import rpc

    async def identity():
        r = rpc(address, timeout=timeout_s)
        try:
            return await r.identity()
        finally:
            await r.close_rpc()

    try:
        info = asyncio.run(asyncio.wait_for(identity(), timeout_s))
    except Exception as exc:  # noqa: BLE001 - whatever went wrong, nothing there speaks Dask
        raise UsageError(f"--dask {address}: no Dask scheduler answers there within {timeout_s:g} s "
                         f"({type(exc).__name__})") from None
    if not isinstance(info, dict) or info.get("type") != "Scheduler":
        kind = info.get("type") if isinstance(info, dict) else type(info).__name__
        raise UsageError(f"--dask {address}: expected a Dask scheduler, found a {kind}")


def _preload(client) -> None:
    try:
        client.run(preload_models, parent_pid=os.getpid())
    except Exception:  # noqa: BLE001 - a worker that did not preload loads the model with its first task
        pass


class ClusterLost(RuntimeError):
    """The Dask scheduler or all of its workers went away; completed results are kept."""


class DaskExecutor(Executor):
    def __init__(self, client, own: bool = False, wait_for_workers_s: float = 60.0, poll_s: float = 1.0):
        self.client = client
        self._own = own
        self.wait_for_workers_s = wait_for_workers_s
        self._poll_s = poll_s
        self._pending: set[tuple[Future, object]] = set()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._lost: str | None = None
        address = getattr(getattr(client, "scheduler", None), "address", "?")
        self.name = f"dask ({address})"
        self._watcher = threading.Thread(target=self._watch, name="crosswind-dask-watch", daemon=True)
        self._watcher.start()

    @classmethod
    def connect(cls, address: str, timeout_s: float = 5.0, wait_for_workers_s: float = 60.0,
                poll_s: float = 1.0) -> DaskExecutor:
        """Connect to a scheduler; a malformed or unreachable address is a UsageError within ``timeout_s``."""
        from distributed import Client

        host, port = check_address(address)
        # the run reports a lost scheduler or worker in one line of its own; distributed's log would add tracebacks
        for name in ["distributed", *[n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]]:
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        try:  # a plain TCP probe first: a Client that cannot connect lingers and complains at exit
            socket.create_connection((host, port), timeout=timeout_s).close()
        except OSError as exc:
            raise UsageError(f"--dask {address}: cannot reach a Dask scheduler there within {timeout_s:g} s "
                             f"({exc.strerror or type(exc).__name__})") from None
        _handshake(address, timeout_s)
        try:
            client = Client(address, timeout=f"{timeout_s}s", set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            first = str(exc).splitlines()[0][:120] if str(exc) else "no answer"
            raise UsageError(f"--dask {address}: no Dask scheduler answers there within {timeout_s:g} s "
                             f"({type(exc).__name__}: {first})") from None
        # every worker there now loads the model once, before its first task (best effort, in the background)
        threading.Thread(target=_preload, args=(client,), name="crosswind-dask-preload", daemon=True).start()
        return cls(client, own=True, wait_for_workers_s=wait_for_workers_s, poll_s=poll_s)

    # ---------------------------------------------------------------- Executor
    def submit(self, fn, /, *args, **kwargs) -> Future:
        if self._lost:
            raise ClusterLost(self._lost)
        out: Future = Future()
        try:
            dask_future = self.client.submit(fn, *args, pure=False, **kwargs)
        except Exception as exc:  # noqa: BLE001 - a closed client or scheduler: reported as a lost cluster
            raise ClusterLost(f"the Dask scheduler is gone ({type(exc).__name__})") from None
        entry = (out, dask_future)
        with self._lock:
            self._pending.add(entry)
        dask_future.add_done_callback(lambda f, entry=entry: self._done(entry))
        return out

    def _done(self, entry) -> None:
        out, dask_future = entry
        with self._lock:
            if entry not in self._pending:
                return
            self._pending.discard(entry)
        if out.done():
            return
        try:
            if dask_future.status == "finished":
                out.set_result(dask_future.result())
            elif dask_future.status == "cancelled":
                out.set_exception(ClusterLost(self._lost or self._cancelled_why()))
            else:
                out.set_exception(dask_future.exception())
        except Exception as exc:  # noqa: BLE001 - whatever the scheduler connection says, it is a lost cluster
            # which of the scheduler's words arrives first is a race (a cancelled future, a closed comm): one message
            out.set_exception(ClusterLost(self._lost or f"the Dask scheduler or its workers went away "
                                                        f"({type(exc).__name__})"))

    def _cancelled_why(self) -> str:
        if getattr(self.client, "status", "running") != "running":
            return f"the Dask scheduler {self.name[6:-1]} went away"
        return "the Dask scheduler cancelled a task (its workers or the scheduler were lost)"

    def _fail_all(self, message: str) -> None:
        self._lost = message
        with self._lock:
            pending, self._pending = list(self._pending), set()
        for out, dask_future in pending:
            if not out.done():
                out.set_exception(ClusterLost(message))
            try:
                dask_future.cancel()
            except Exception:  # noqa: BLE001 - the scheduler may be gone already
                pass

    def _workers(self) -> int | None:
        try:
            return len(self.client.scheduler_info().get("workers", {}))
        except Exception:  # noqa: BLE001 - no answer from the scheduler
            return None

    def _watch(self) -> None:
        since = None
        while not self._stop.wait(self._poll_s):
            if not self._pending:
                since = None
                continue
            n = self._workers()
            if n is None and getattr(self.client, "status", "running") in ("closed", "closing"):
                self._fail_all(f"the Dask scheduler {self.name[6:-1]} went away")
                continue
            if n == 0:
                if since is None:
                    since = time.monotonic()
                    print(f"crosswind: every Dask worker is gone; waiting up to {self.wait_for_workers_s:g} s "
                          "for one to come back", file=sys.stderr)
                elif time.monotonic() - since > self.wait_for_workers_s:
                    self._fail_all(f"no Dask worker for {self.wait_for_workers_s:g} s")
            else:
                since = None

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._stop.set()
        if cancel_futures:
            self._fail_all("the run stopped")
        if self._own:
            try:
                self.client.close(timeout=5)
            except Exception:  # noqa: BLE001 - closing a dead connection is not an error
                pass

    def close(self) -> None:
        self.shutdown(wait=True, cancel_futures=True)
