"""Append-only JSON-lines logs: the source of truth of every long run (screening, stage 1, stage 2).

The first line records the key of the inputs the entries were computed from
(``{"crosswind_inputs": key}``), so a log can never pair one run's inputs
with another run's entries; every later line is one entry with an integer
``index``, appended and flushed the moment it is known.  Entries are written
from the records of ``results`` (anything with ``to_json``) or plain dicts and
read back as dicts; each optimiser turns them into its record type.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

HEADER = "crosswind_inputs"


class EvaluationLog:
    """Append-only JSON-lines log; a half-written last line (a kill) is ignored."""

    def __init__(self, path: Path, key: str | None = None):
        self.path = Path(path)
        self.key = key

    def _lines(self) -> list[str]:
        if not self.path.exists():
            return []
        return self.path.read_text(encoding="utf-8", errors="replace").splitlines(keepends=True)

    def stored_key(self) -> str | None:
        lines = self._lines()
        try:
            head = json.loads(lines[0]) if lines and lines[0].endswith("\n") else None
        except json.JSONDecodeError:
            return None
        return head.get(HEADER) if isinstance(head, dict) and isinstance(head.get(HEADER), str) else None

    def read(self) -> list[dict]:
        entries = []
        for n, line in enumerate(self._lines()):
            if not line.endswith("\n"):
                break  # a half-written last line: the run was killed while writing it
            try:
                entry = json.loads(line)
            except json.JSONDecodeError:
                break
            if n == 0 and isinstance(entry, dict) and HEADER in entry:
                continue
            if not isinstance(entry, dict) or not isinstance(entry.get("index"), int):
                break  # not one of our entries: keep what came before it
            entries.append(entry)
        return sorted(entries, key=lambda e: e["index"])

    def reset(self, keep: list) -> None:
        """Rewrite the log as the header and ``keep`` (atomically)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        head = json.dumps({HEADER: self.key}) + "\n" if self.key is not None else ""
        with tmp.open("w") as fh:
            fh.write(head + "".join(json.dumps(_json(e)) + "\n" for e in keep))
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.path)

    def append(self, entry) -> None:
        with self.path.open("a") as fh:
            fh.write(json.dumps(_json(entry)) + "\n")
            fh.flush()
            os.fsync(fh.fileno())


def _json(entry) -> dict:
    """A record's log line (``to_json``), or a dict as it is."""
    return entry.to_json() if hasattr(entry, "to_json") else entry
