"""The report (``make report`` -> reports/report.md and reports/figures/).

Reads only stored results (data/pareto, data/history, data/baseline, data/recommended.parquet,
data/sensitivity when present); the kinematics of a handful of designs are computed here to
draw them, nothing is optimised. Every number in the text and tables comes from those files
or from the model evaluated on a stored design.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path

import numpy as np

from study.documents.report_data import load_results
from study.documents.sections import (
    compare,
    convergence,
    designs_compared,
    fronts,
    kinetostatics,
    paper_figures,
    questions,
    reproduction,
    sensitivity,
    spacing,
    summary,
)
from study.documents.sections.paper_figures import (  # noqa: F401  (the sheet imports them from here)
    FIGURE_SAMPLES,
    cycle_curves,
    design_figures,
    stage_points,
)
from study.figures import plots
from study.inputs.config import Config
from study.model.metrics import evaluate
from study.results.store import write_text_atomic

#: the report's sections in its order: name -> ``section(res, fig_dir, root)``
SECTIONS = {
    "summary": summary.section,
    "paper_figures": paper_figures.section,
    "fronts": fronts.section,
    "convergence": convergence.section,
    "designs_compared": designs_compared.section,
    "kinetostatics": kinetostatics.section,
    "spacing": spacing.section,
    "questions": questions.section,
    "compare": compare.section,
    "sensitivity": sensitivity.section,
    "reproduction": reproduction.section,
}
#: the sections drawn in the second process (:func:`_drawn_apart`); the others are drawn here
DRAWN_APART = ("paper_figures", "kinetostatics", "spacing")


def build_report(root: Path = Path("data"), out: Path = Path("reports"), cfg: Config | None = None) -> Path:
    """Build reports/report.md and its figures from the stored results, with the model of ``cfg``
    (the configuration the results were made with; checked). Every figure is closed once saved,
    so any matplotlib backend serves.

    The sections are drawn in two processes on a machine of two cores or more (drawing is most
    of the report's time and matplotlib uses one core): the paper's figures, the kinetostatics
    and the spacing sections in a second process (:func:`_drawn_apart`), the others here; each
    figure is one file and each section's text depends on the results only, so the report is the
    same either way.
    """
    from study.inputs.config import load_config

    cfg = cfg or load_config()
    plots.use_style()
    fig_dir = out / "figures"
    res = load_results(root, cfg)
    with _beside(_drawn_apart, root, out, cfg) as apart:
        here = {name: fn(res, fig_dir, root) for name, fn in SECTIONS.items() if name not in DRAWN_APART}
        drawn = apart.result()
    parts = {**here, **drawn}
    md = [line for name in SECTIONS for line in parts[name]]
    return write_text_atomic(out / "report.md", "\n".join(md))


def _drawn_apart(root: Path, out: Path, cfg: Config) -> dict[str, list[str]]:
    """The sections :func:`build_report` draws in its second process, from their own read of
    the stored results: the paper's figures, the kinetostatics and the spacing sections."""
    plots.use_style()
    res = load_results(root, cfg)
    fig_dir = out / "figures"
    return {name: SECTIONS[name](res, fig_dir, root) for name in DRAWN_APART}


@contextlib.contextmanager
def _beside(fn, *args) -> Iterator[Future]:
    """``fn(*args)`` in a second process (a fresh interpreter) while the block runs, as a
    future; with one core to run on, at once here. Should the block raise, the error shows once
    the second process has ended (the pool waits for it); an error there is raised by
    ``result()``, its type kept (an ``InputError`` stays one message)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if cores < 2:
        done: Future = Future()
        done.set_result(fn(*args))
        yield done
        return
    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as pool:
        yield pool.submit(fn, *args)


def single_design_report(x: np.ndarray, out: Path, label: str, cfg: Config | None = None) -> dict[str, str]:
    """The paper's figure set (items 2-7) for any single design into ``out``, with the model of
    ``cfg`` (default: the paper's)."""
    ev = evaluate(x, **(cfg.model if cfg is not None else {}), samples=FIGURE_SAMPLES)
    return design_figures(ev, Path(out), "design", label)
