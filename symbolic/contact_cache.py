"""A profile pair's contact tables on disk, beside the compiled libraries: computed once per machine.

The rigid geometry takes about two seconds, and every worker process of a run needs the tables (they are
part of the model's structure).  The key covers everything the tables depend on: both profiles' points, the
set-up and the pre-processor's settings; a file that does not read back whole is computed again.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import asdict

from . import contact_tables as ct
from .codegen.cache import cache_dir


def _key(pair: ct.WheelRail) -> str:
    settings = (ct.SOLVE_STEP_MM, ct.SAMPLE_MM, ct.SMOOTHING_MM, ct.FLANGE_ANGLE_DEG, ct.SEARCH_MM, ct.HOLD_MM,
                ct.TABLES, "v1")
    text = repr((pair.wheel.y_mm, pair.wheel.z_mm, pair.rail.y_mm, pair.rail.z_mm, pair.rail.inclination,
                 pair.setup, settings, pair.label))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def cached_tables(pair: ct.WheelRail) -> ct.ContactTables:
    """The tables of ``pair`` from the cache folder, or computed and stored there."""
    path = cache_dir() / "contact" / f"{_key(pair)}.json"
    try:
        data = json.loads(path.read_text())
        return ct.ContactTables(data["label"], tuple(data["y_m"]), tuple(tuple(r) for r in data["values"]),
                                data["clearance_m"], data["angle_at_centre_rad"], data["digest"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    tables = ct.contact_tables(pair)
    try:  # written whole or not at all: a reader never meets half a file
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            json.dump(asdict(tables), fh)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only cache: computed again next time
    return tables
