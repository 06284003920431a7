"""The report's sections, one module each, in the order of the report: ``summary``,
``paper_figures``, ``fronts``, ``convergence``, ``designs_compared``, ``kinetostatics``,
``spacing``, ``questions``, ``compare``, ``sensitivity``, ``reproduction``.

Each module exposes ``section(res, fig_dir, root) -> list[str]``: the section's Markdown lines,
from the stored results ``res`` (``study.documents.report_data.Results``) and the files under
``root``, its figures saved into ``fig_dir`` (``reports/figures``; the report itself is written
beside it). The assembler, ``study.documents.report.build_report``, joins them.
"""
