"""The screening section (Table 3 layout of the reference paper), from what the retained-set file records."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..latex import Table, tex


@dataclass(frozen=True)
class ScreeningSummary:
    """What a screening found, as its retained-set file records it."""

    rows: list[dict]  # rank, name, mu_star, mu, sigma, mu_star_conf
    retained: list[str]
    trajectories: int
    levels: int
    seed: int
    simulations: int
    no_equilibrium: int
    point: str  # the condition screened, in words
    source: str  # the file it was read from
    figure: Path | None = None


def screening_table_tex(rows: list[dict], retained: list[str]) -> str:
    """Table 3 layout of the reference paper: rank, variable, μ*, μ, σ; retained rows shaded."""
    lines = [r"\begin{tabular}{rlrrr}", r"\toprule", r"rank & variable & $\mu^*$ & $\mu$ & $\sigma$ \\", r"\midrule"]
    for r in rows:
        shade = r"\rowcolor{blue!10}" if r["name"] in retained else ""
        lines.append(f"{shade}{r['rank']} & {tex(r['name'])} & {r['mu_star']:.3g} & {r['mu']:.3g} & "
                     f"{r['sigma']:.3g} \\\\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def screening_section(s: ScreeningSummary) -> tuple[str, list]:
    blocks = [f"Morris one-at-a-time screening with r = {s.trajectories} trajectories and {s.levels} levels "
              f"({s.simulations} simulations, {s.no_equilibrium} of them without equilibrium under the mean wind, "
              f"valued 1.0), seed {s.seed}, on {s.point}. Read from {s.source}.",
              Table("Morris screening, ranked by μ* (Table 3 layout)", ["rank", "variable", "μ*", "μ", "σ", "retained"],
                    [[r["rank"], r["name"], f"{r['mu_star']:.4g}", f"{r['mu']:.4g}", f"{r['sigma']:.4g}",
                      "yes" if r["name"] in s.retained else "no"] for r in s.rows], "rlrrrl")]
    if s.figure is not None and Path(s.figure).exists():
        blocks.append((s.figure, "Morris μ* per candidate variable."))
    return "Screening", blocks
