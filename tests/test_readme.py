"""The README's sample outputs are what this build prints (issue 27, item 6): each is parsed from the README's
text and produced again here, so a change of the numbers fails until the README says it.  Everything else the
README used to state (the C example's output and its measured agreement among them) lives in the documentation,
whose pages compute it when they are built (``make docs``; ``tests/test_docs.py`` checks the README's commands are
among the commands the build runs)."""

from __future__ import annotations

import re
from pathlib import Path

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def _quoted(pattern: str) -> str:
    found = re.findall(pattern, README)
    assert len(found) == 1, (pattern, found)
    return found[0]


def test_the_python_sample_and_the_table_size_are_what_the_api_gives(scenario):
    import crosswind as cw

    run = cw.simulate(scenario, speed_kmh=300, wind_angle_deg=90, gust_peak_ms=30.0)
    comment = _quoted(r"print\(run.max_dq_q0, run.bogie, run.t_max_s\)\s+# about (\S+), (\d) \(front\), (\S+) s")
    assert (f"{run.max_dq_q0:.2f}", str(run.bogie), f"{run.t_max_s:.1f}") == comment  # to the digits quoted
    points = len(cw.cwc_table(scenario, points="all").points)
    assert f"({points} points)" in README and f"{points}-point" in README


def test_the_figure_the_readme_shows_is_there():
    figure = _quoted(r"!\[[^\]]*\]\(([^)]+\.png)\)")
    assert (Path(__file__).resolve().parent.parent / figure).is_file(), figure
