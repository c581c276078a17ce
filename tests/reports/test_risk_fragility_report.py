"""The fragility section of the risk report lists section-directions more than a factor 10 apart, with the reason."""

from __future__ import annotations

from types import SimpleNamespace

from crosswind.reports.latex import Table
from crosswind.reports.risk_report import fragility_listed


def _row(km, p_gust, p_frag, reason="the median shift"):
    return {"from_km": km, "to_km": km + 1, "direction": "up", "p_per_passage": p_gust,
            "p_per_passage_fragility": p_frag, "fragility_reason": reason}


def test_only_rows_more_than_a_factor_10_apart_are_listed_with_their_reason():
    rows = [_row(0, 1e-6, 9e-6), _row(1, 1e-6, 1.1e-5, "spread"), _row(2, 1e-6, 0.9e-7, "record length"),
            _row(3, 0.0, 0.0), _row(4, 0.0, 1e-9, "gust factor zero")]
    d = SimpleNamespace(rows=rows, fragility=SimpleNamespace(listed_factor=10.0))
    table = fragility_listed(d)
    assert isinstance(table, Table)
    assert [r[0] for r in table.rows] == ["1-2", "2-3", "4-5"]
    assert [r[-1] for r in table.rows] == ["spread", "record length", "gust factor zero"]


def test_nothing_far_apart_says_so():
    d = SimpleNamespace(rows=[_row(0, 1e-6, 2e-6)], fragility=SimpleNamespace(listed_factor=10.0))
    assert "No section-direction" in fragility_listed(d)
