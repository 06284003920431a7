"""The report's convergence section: hypervolume against evaluations, evaluations to the first
good design, the per-run table.
"""

from __future__ import annotations

from pathlib import Path

from study.documents.markdown import img as _img
from study.documents.markdown import save_figure as _save
from study.documents.markdown import table as _table
from study.documents.report_data import Results
from study.figures import plots

#: the per-run table of the convergence section
PER_RUN = [
    "algorithm", "seed", "evaluations", "wall_time_s", "front_size", "front_dominating_paper",
    "front_meeting_all_goals", "archive_size", "evaluations_to_first_dominating_paper",
    "evaluations_to_first_meeting_all_goals",
]  # fmt: skip


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """Hypervolume against evaluations, evaluations to the first good design, per-run table."""
    conv = _save(plots.convergence(res.paper.history), fig_dir / "convergence.png")
    first = _save(plots.evaluations_to_first(res.paper.runs), fig_dir / "evaluations_to_first.png")
    per_run = res.paper.runs[PER_RUN].sort_values(["algorithm", "seed"])
    return [
        "## Convergence",
        "",
        "The archive's hypervolume beyond paper-x (the share of the box from paper-x's f1..f5 to the"
        " ideal corner that the archive dominates, `study.search.indicators`) over each whole run, the DE"
        " phase included:",
        "",
        _img(conv, "hypervolume beyond paper-x against evaluations"),
        "",
        _img(first, "evaluations to the first design better than the paper's"),
        "",
        _table(per_run.astype(object).where(per_run.notna(), "never")),
        "",
    ]
