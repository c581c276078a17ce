"""The risk report's tables from plain rows."""

from __future__ import annotations

from crosswind.reports import risk_report


def test_the_report_table_of_a_long_line_keeps_the_worst_rows():
    rows = [{"from_km": i, "to_km": i + 1, "direction": "up", "speed_kmh": 300.0, "anc_ms2": 0.0, "curve": "straight",
             "bearing_deg": 0.0, "exposure": 1.0, "barrier": 1.0, "worst_sector_from_deg": 0.0,
             "worst_wind_angle_deg": 90.0, "worst_cwc_ms": 30.0, "p_per_passage": float(i),
             "p_per_passage_without_barrier": float(i), "exceedances_per_year": float(i), "unassessed_sectors": 0}
            for i in range(1000)]
    data = type("D", (), {"rows": rows, "compare": None})()
    table = risk_report.section_table(data)
    assert len(table.rows) == risk_report.MAX_SECTION_ROWS and "1000" in table.caption
    assert table.rows[0][0] == f"{1000 - risk_report.MAX_SECTION_ROWS}-{1001 - risk_report.MAX_SECTION_ROWS}"
