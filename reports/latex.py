"""LaTeX/PDF reports from plain data.

The ``.tex`` is always written; the PDF needs pdflatex (latexmk when present).
Without TeX the result says why, and the ``.tex`` stays for later.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
            "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
            "<": r"\textless{}", ">": r"\textgreater{}", "|": r"\textbar{}"}
_UNICODE = {"β": r"$\beta$", "Δ": r"$\Delta$", "²": r"$^2$", "³": r"$^3$", "°": r"$^\circ$", "–": "--",
            "—": "---", "≥": r"$\geq$", "≤": r"$\leq$", "±": r"$\pm$", "·": r"$\cdot$", "μ": r"$\mu$",
            "σ": r"$\sigma$", "λ": r"$\lambda$", "θ": r"$\theta$", "ū": r"$\bar u$", "û": r"$\hat u$",
            "×": r"$\times$", "→": r"$\rightarrow$", "’": "'", "“": "``", "”": "''", "é": r"\'e",
            "á": r"\'a", "§": r"\S{}", "n̄": r"$\bar n$", "\u0304": ""}


def tex(text) -> str:
    """Escape a value for LaTeX text mode (ASCII specials and the few Unicode symbols used)."""
    s = str(text)
    s = "".join(_SPECIAL.get(ch, ch) for ch in s)
    for k, v in _UNICODE.items():
        s = s.replace(k, v)
    return re.sub(r"[^\x00-\x7f]", "?", s)


@dataclass
class Table:
    caption: str
    header: list[str]
    rows: list[list]
    align: str = ""
    highlight: list[bool] | None = None  # rows to mark (e.g. failing)


@dataclass
class Report:
    title: str
    subtitle: str = ""
    warnings: list[str] = field(default_factory=list)
    sections: list[tuple[str, list]] = field(default_factory=list)  # (heading, [str | Table | (figure, caption)])


def _table(t: Table) -> str:
    align = t.align or "l" * len(t.header)
    lines = [r"{\small", r"\begin{longtable}{" + align + "}", r"\caption{" + tex(t.caption) + r"}\\", r"\toprule",
             " & ".join(r"\textbf{" + tex(h) + "}" for h in t.header) + r" \\", r"\midrule", r"\endhead"]
    for i, row in enumerate(t.rows):
        cells = " & ".join(tex(c) for c in row)
        if t.highlight and t.highlight[i]:
            cells = r"\rowcolor{red!12}" + cells
        lines.append(cells + r" \\")
    lines += [r"\bottomrule", r"\end{longtable}}"]
    return "\n".join(lines)


def render(report: Report) -> str:
    parts = [r"""\documentclass[10pt,a4paper]{article}
\usepackage[T1]{fontenc}
\usepackage{mathptmx}
\usepackage[margin=2cm]{geometry}
\usepackage{graphicx}
\usepackage{booktabs}
\usepackage{longtable}
\usepackage[table]{xcolor}
\usepackage{float}
\setlength{\parindent}{0pt}
\setlength{\parskip}{4pt}
\begin{document}
""", r"\begin{center}{\LARGE " + tex(report.title) + r"}\\[4pt]{\large " + tex(report.subtitle) + r"}\end{center}"]
    if report.warnings:
        items = "\n".join(r"\item " + tex(w) for w in report.warnings)
        parts.append(r"""\begin{center}\fcolorbox{red!70!black}{red!6}{\begin{minipage}{0.94\textwidth}
\textbf{\color{red!60!black}Data provenance warning.} The results below rest on data that are not values
checked against EN~14067-6 or the TSI:
\begin{itemize}
""" + items + r"""
\end{itemize}
Replace these files with checked values before using the results for any real assessment.
\end{minipage}}\end{center}""")
    for heading, blocks in report.sections:
        parts.append(r"\section{" + tex(heading) + "}")
        for block in blocks:
            if isinstance(block, Table):
                parts.append(_table(block))
            elif isinstance(block, tuple):
                figure, caption = block
                parts.append(r"\begin{figure}[H]\centering\includegraphics[width=\textwidth]{" + Path(figure).name
                             + r"}\caption{" + tex(caption) + r"}\end{figure}")
            else:
                parts.append(tex(block) + "\n")
    parts.append(r"\end{document}")
    return "\n".join(parts)


@dataclass(frozen=True)
class ReportFiles:
    tex: Path
    pdf: Path | None
    reason: str | None = None  # why there is no PDF


def build(report: Report, directory: Path, stem: str = "report") -> ReportFiles:
    """Write ``stem.tex`` in ``directory`` (beside its figures) and compile it to ``stem.pdf``.

    Both are written under temporary names and renamed into place, so a
    reader (or a killed run) never sees a half-written report.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    for _, blocks in report.sections:  # the .tex and its figures stay together
        for block in blocks:
            if isinstance(block, tuple) and Path(block[0]).resolve().parent != directory.resolve():
                shutil.copy2(block[0], directory / Path(block[0]).name)
    tex_path = directory / f"{stem}.tex"
    job = f"{stem}.part"
    (directory / f"{job}.tex").write_text(render(report))
    os.replace(directory / f"{job}.tex", tex_path)
    pdflatex = shutil.which("pdflatex")
    if pdflatex is None:
        return ReportFiles(tex_path, None, "pdflatex not found (install a TeX Live subset: see README)")
    latexmk = shutil.which("latexmk")
    if latexmk:
        cmd = [[latexmk, "-pdf", "-interaction=nonstopmode", "-halt-on-error", f"-jobname={job}", tex_path.name]]
    else:  # two passes settle the longtable widths
        cmd = [[pdflatex, "-interaction=nonstopmode", "-halt-on-error", f"-jobname={job}", tex_path.name]] * 2
    for c in cmd:
        try:
            run = subprocess.run(c, cwd=directory, capture_output=True, text=True, timeout=300)
        except (OSError, subprocess.SubprocessError) as exc:
            return ReportFiles(tex_path, None, f"LaTeX could not run ({exc})")
        if run.returncode != 0:
            log = directory / f"{stem}.log"
            part_log = directory / f"{job}.log"
            text = part_log.read_text(errors="replace") if part_log.exists() else run.stdout
            log.write_text(text)
            _remove_partials(directory, job)
            errors = [line for line in text.splitlines() if line.startswith("!")]
            return ReportFiles(tex_path, None, f"LaTeX failed ({errors[0] if errors else 'see the log'}; {log})")
    part = directory / f"{job}.pdf"
    if not part.exists():
        return ReportFiles(tex_path, None, "no PDF produced")
    pdf = directory / f"{stem}.pdf"
    os.replace(part, pdf)
    _remove_partials(directory, job)
    return ReportFiles(tex_path, pdf, None)


def _remove_partials(directory: Path, job: str) -> None:
    for f in directory.glob(f"{job}.*"):
        f.unlink(missing_ok=True)
