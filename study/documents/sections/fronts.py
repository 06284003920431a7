"""The report's Pareto fronts: the pair plot and the parallel coordinates of each study's global
Pareto front.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from study.documents.markdown import img as _img
from study.documents.markdown import save_figure as _save
from study.documents.report_data import Results
from study.figures import plots
from study.model.records import F_COLS
from study.model.units import DESIGN_COLUMNS
from study.results.decide import AchievementRule

#: most designs of a front drawn in the pair plot and the parallel coordinates
DRAWN = 3000


def drawn_subset(front: pd.DataFrame, n: int = DRAWN) -> tuple[pd.DataFrame, str]:
    """The designs of a front that a figure draws, and a sentence saying which: all of them, or
    the ``n`` best by the ASF to the goals with each objective scaled by its spread over the
    front (``decide.AchievementRule()``: the part of the front near the goals)."""
    if len(front) <= n:
        return front, f"all {len(front):,} designs of the global Pareto front"
    order = AchievementRule().do(front[F_COLS].to_numpy(dtype=float)).order[:n]
    return front.iloc[np.sort(order)], (
        f"the {n:,} of its {len(front):,} designs with the smallest achievement-scalarising value to"
        " the goals (the part nearest the goals)"
    )


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """The pair plot and the parallel coordinates of each study's global Pareto front."""
    f_paper, goals = res.f_paper, res.cfg.goals
    base = res.base
    md = ["## The Pareto fronts", ""]
    for name, st in res.studies.items():
        marks = pd.DataFrame(
            [
                dict(zip(F_COLS, f_paper), label="paper-x"),
                dict(zip(F_COLS, base.loc[base["attain_factor"].idxmin(), F_COLS]), label="goal attainment"),
                dict(zip(F_COLS, res.rec.iloc[0][F_COLS]), label="recommended"),
            ]
        )
        if st.front.empty:
            md += [
                f"### The {name} study's global Pareto front",
                "",
                "It is empty: no run found a feasible design.",
                "",
            ]
            continue
        shown, which = drawn_subset(st.front)
        pair = _save(plots.pair_plot(shown, marks, goals=goals), fig_dir / f"pairs_{name}.png")
        par = _save(
            plots.parallel_coordinates(
                shown, F_COLS + list(DESIGN_COLUMNS), goals=dict.fromkeys(F_COLS, 0.0)
            ),
            fig_dir / f"parallel_{name}.png",
        )
        md += [
            f"### The {name} study's global Pareto front",
            "",
            f"Drawn: {which}; colour: the algorithm of the first run that found each design.",
            "",
            _img(pair, f"pair plot of f1..f5, {name} study"),
            "",
            _img(par, f"parallel coordinates, {name} study"),
            "",
        ]
    return md
