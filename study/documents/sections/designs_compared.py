"""The report's "Designs compared": the paper's designs, the goal attainment baseline, each
study's recommended design and the recommendation side by side, with their verdicts.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from study.documents.markdown import table as _table
from study.documents.report_data import Results, design_core
from study.inputs.designs import named_design_deg
from study.model.columns import HOLE_WIDTH
from study.model.records import F_COLS
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.decide import default_recommendation

#: the comparison table's quantities besides the design and f1..f5
COMPARED = [
    "height_mm", "lower_width_mm", "top_width_mm", "theta10_min_deg", "theta10_max_deg",
    "crank_at_lowest_deg", "swing_planting_min_deg", "swing_planting_max_deg",
    "swing_receiving_min_deg", "swing_receiving_max_deg", "assemblable",
]  # fmt: skip


#: the acceptance rows of the comparison table (where the stored rows have them)
ACCEPTANCE_ROWS = [
    "swing_planting_range_deg", "swing_planting_abs_max_deg", HOLE_WIDTH, "vx_at_lowest_m_s",
    "min_transmission_DEF_deg", "min_transmission_GHC_deg", "accept_swing", "accept_hole", "accept_vx",
    "accept_transmission", "accept_height", "accepted", "dominates_paper", "meets_all_goals",
    "beats_paper_everywhere",
]  # fmt: skip


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """The paper's designs, the goal attainment baseline, each study's recommended design and the
    recommendation side by side, with the acceptance metrics and the verdicts; then the goal
    attainment runs."""
    from study.results.rows import design_frame

    base = res.base
    rows = [
        ("paper (rounded)", to_core(named_design_deg("paper"))),
        ("paper-x", to_core(named_design_deg("paper-x"))),
    ]
    best_base = base.loc[base["attain_factor"].idxmin()]
    rows.append((f"goal attainment ({best_base['method']})", design_core(best_base)))
    for name, st in res.studies.items():  # the default rule on each study's own front
        if st.front.empty:
            continue
        best = default_recommendation(st.front, res.cfg)["row"].iloc[0]
        rows.append((f"recommended, {name} study", design_core(best)))
    rows.append(("recommended", design_core(res.rec.iloc[0])))
    cols = design_frame(np.array([x for _, x in rows]), res.cfg, res.f_paper)
    keep = [c for c in [*DESIGN_COLUMNS, *F_COLS, *COMPARED, *ACCEPTANCE_ROWS] if c in cols]
    comp = cols[keep].astype(object).T
    comp.columns = [n for n, _ in rows]
    return [
        "## Designs compared",
        "",
        "Every value computed by the model from the design (the verdicts too: `accepted` against the"
        " limits of `[acceptance]`, `beats_paper_everywhere` against paper-x's own values).",
        "",
        _table(comp.reset_index().rename(columns={"index": "quantity"})),
        "",
        "Goal attainment (the paper's method from x0, solved again with scipy):",
        "",
        _table(base[["method", "attain_factor", "evaluations", "message", *F_COLS, "assemblable"]]),
        "",
    ]
