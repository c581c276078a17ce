"""LaTeX: escaping of names, paths and units; a report compiles to a PDF written atomically."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from crosswind.reports.latex import Report, Table, build, render, tex


@pytest.mark.parametrize("raw,expected", [
    ("car_body.mass_kg", r"car\_body.mass\_kg"),
    ("/tmp/out dir/cwc_report 100%.pdf", r"/tmp/out dir/cwc\_report 100\%.pdf"),
    ("N.s/m", "N.s/m"),
    ("kg/m3 & m/s²", r"kg/m3 \& m/s$^2$"),
    ("#1 ~ ^ { } $ \\", r"\#1 \textasciitilde{} \textasciicircum{} \{ \} \$ \textbackslash{}"),
    ("β_w = 90°, ΔQ/Q0 ≥ 0.9", r"$\beta$\_w = 90$^\circ$, $\Delta$Q/Q0 $\geq$ 0.9"),
    ("μ*, σ, ±40 %", r"$\mu$*, $\sigma$, $\pm$40 \%"),
    ("an unlisted letter: ж", "an unlisted letter: ?"),
])
def test_escaping(raw, expected):
    assert tex(raw) == expected


def test_every_cell_and_caption_is_escaped():
    text = render(Report("T_1", "sub", ["a_b"], [("S&P", [Table("cap_1", ["h_1"], [["x_1"]])])]))
    for escaped in (r"T\_1", r"a\_b", r"S\&P", r"cap\_1", r"h\_1", r"x\_1"):
        assert escaped in text
    assert "Data provenance warning" in text


def test_a_report_with_awkward_names_compiles_and_leaves_no_partial_files(tmp_path):
    assert shutil.which("pdflatex"), "make test installs TeX Live; pdflatex must be on PATH"
    report = Report("Vehicle my_vehicle #2 (100% illustrative)", "run 'a&b'", ["coefficients: all values illustrative."],
                    [("Parameters", [Table("units", ["parameter", "unit"],
                                           [["primary.vertical_stiffness_per_bogie_n_m", "N/m"],
                                            ["aero.C_Mx[3]", "1"], ["env.air_density_kg_m3", "kg/m3"]])])])
    files = build(report, tmp_path / "out folder", "report")
    assert files.pdf is not None, files.reason
    assert files.pdf.name == "report.pdf" and files.tex.name == "report.tex"
    assert not list(files.pdf.parent.glob("*.part*"))
    text = subprocess.run(["pdftotext", str(files.pdf), "-"], capture_output=True, text=True, check=True).stdout
    assert "primary.vertical_stiffness_per_bogie_n_m" in text and "my_vehicle #2" in text


def test_without_latex_the_tex_is_still_written(tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    files = build(Report("t"), tmp_path, "r")
    assert files.pdf is None and "pdflatex not found" in files.reason and files.tex.exists()
