"""Output folders: checked before any work starts, owned by one run at a time, written atomically.

A run takes an ``fcntl`` lock on ``OUT/.crosswind.lock`` for its whole
duration; a second run into the same folder stops at once with a one-line
error naming the holder.  The lock dies with its process (a kill frees it).
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from ..errors import UsageError

LOCK_NAME = ".crosswind.lock"


def check_output_dir(path: Path, what: str = "--out") -> Path:
    """The folder exists (or is created) and is writable; a UsageError otherwise."""
    path = Path(path)
    try:
        if path.exists() and not path.is_dir():
            raise UsageError(f"{what} {path} is an existing file, not a folder")
        path.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=path, prefix=".crosswind-probe-", delete=True)
        probe.close()
    except OSError as exc:
        raise UsageError(f"{what} {_short(path)} cannot be written ({exc.strerror or exc})") from None
    return path


def _short(path: Path) -> str:
    text = str(path)
    return text if len(text) <= 120 else f"{text[:60]}...{text[-40:]}"


@contextmanager
def claimed(path: Path, command: str):
    """Hold ``path`` for this run; refuses (UsageError) when another live run holds it."""
    path = check_output_dir(path)
    lock_path = path / LOCK_NAME
    try:
        fh = open(lock_path, "a+")
    except OSError as exc:
        raise UsageError(f"output folder {path}: cannot use its lock file {LOCK_NAME} ({exc.strerror or exc}); "
                         "remove it or choose another --out") from None
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.seek(0)
        holder = fh.read().strip() or "another crosswind run"
        fh.close()
        try:
            info = json.loads(holder)
            holder = f"pid {info['pid']} on {info['host']} ({info['command']}, since {info['since']})"
        except (ValueError, KeyError, TypeError):
            pass
        raise UsageError(f"output folder {path} is in use by {holder}; wait for it or choose another --out") from None
    try:
        fh.seek(0)
        fh.truncate()
        fh.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "command": command,
                             "since": time.strftime("%Y-%m-%d %H:%M:%S")}))
        fh.flush()
        yield path
    finally:
        try:
            fh.seek(0)
            fh.truncate()
        except OSError:
            pass
        fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
        fh.close()


def atomic_write_text(path: Path, text: str) -> Path:
    """Write to a temporary name in the same folder and rename: readers see the old or the new file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def command_line() -> str:
    return "crosswind " + " ".join(sys.argv[1:]) if sys.argv and sys.argv[0].endswith("crosswind") else " ".join(sys.argv)
