"""The report's reproduction of the paper: the reproduction table beside the report."""

from __future__ import annotations

from pathlib import Path

from study.documents.report_data import Results


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """The reproduction table (``reproduction.md`` beside the report, the folder above
    ``fig_dir``, written first when missing)."""
    out = fig_dir.parent
    reproduction = out / "reproduction.md"
    if not reproduction.exists():
        from study.documents.reproduce import write_reproduction

        write_reproduction(reproduction)
    return ["## Reproduction of the paper", "", reproduction.read_text().split("\n", 1)[1]]
