"""The report's open questions (issues 11 and 20), answered from ``make questions`` when it was run."""

from __future__ import annotations

from pathlib import Path

from study.documents.report_data import Results
from study.results.layout import Layout
from study.results.store import read_meta, read_table


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """The open questions of issue 11, answered from ``make questions`` (when it was run)."""
    from study.experiments.questions import summary_lines

    path = Layout(root).questions
    head = ["## The open questions: an accepted design that meets all five goals?", ""]
    if not path.exists():
        return head + ["Not searched yet: run `make questions` (a few minutes), then `make report`.", ""]
    df = read_table(path)
    return head + summary_lines(df, read_meta(path)) + [""]
