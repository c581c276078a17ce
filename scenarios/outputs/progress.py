"""Progress bars on stderr for long batches (off for --json and when stderr is not a terminal)."""

from __future__ import annotations

import sys

from tqdm import tqdm


def progress_bar(total: int, enabled: bool, what: str = "CWC points", unit: str = "point"):
    return tqdm(total=total, disable=not enabled, unit=unit, file=sys.stderr, desc=what, dynamic_ncols=True)
