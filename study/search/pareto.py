"""\"No worse than paper-x\" in the acceptance metrics, the search's side: the tolerances
(``EVERYWHERE``), the test on the kernel's metrics and the graded margins the engineering study
searches with. ``study.results.fronts.no_worse_everywhere`` applies the same test to stored rows.
"""

from __future__ import annotations

import numpy as np

#: acceptance metrics of "no worse than paper-x", the direction that is better, and the tie within
#: which a design counts as no worse (issue 11 item 2: 0.1 deg, 0.01 mm, 0.001 m/s)
EVERYWHERE: dict[str, tuple[str, float]] = {
    "swing_planting_range_deg": ("lower", 0.1),
    "swing_planting_abs_max_deg": ("lower", 0.1),
    "hole_width_max_mm": ("lower", 0.01),
    "abs_vx_at_lowest_m_s": ("lower", 0.001),
    "min_transmission_DEF_deg": ("higher", 0.1),
    "min_transmission_GHC_deg": ("higher", 0.1),
}


#: the kernel's acceptance metrics (``study.model.kernel.KERNEL_METRICS``, core units) of each
#: EVERYWHERE column, and the factor from core units to the column's
KERNEL_COLUMNS = {
    "swing_planting_abs_max_deg": (0, 180.0 / np.pi),
    "swing_planting_range_deg": (1, 180.0 / np.pi),
    "hole_width_max_mm": (2, 1.0),
    "abs_vx_at_lowest_m_s": (3, 1e-3),
    "min_transmission_DEF_deg": (4, 180.0 / np.pi),
    "min_transmission_GHC_deg": (5, 180.0 / np.pi),
}


def no_worse_everywhere_core(A: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """:func:`no_worse_everywhere` on the kernel's acceptance metrics (N, 6) in core units, against
    paper-x's (6,): the same test, the same ties. [bool] (N,)"""
    ok = np.ones(len(A), dtype=bool)
    for col, (better, tie) in EVERYWHERE.items():
        k, factor = KERNEL_COLUMNS[col]
        v, r = A[:, k] * factor, ref[k] * factor
        if col == "abs_vx_at_lowest_m_s":
            v, r = np.abs(v), abs(r)
        ok &= (v <= r + tie) if better == "lower" else (v >= r - tie)
    return ok


def no_worse_margins(A: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """ "No worse than paper-x" as graded constraints on the kernel's acceptance metrics (N, 6),
    core units, against paper-x's (6,): (value - (paper-x's + tie)) / scale, reversed for the
    transmission angles, the scale paper-x's value (at least the tie). <= 0 holds exactly where
    :func:`no_worse_everywhere_core` does. [-] (N, 6)"""
    cols = []
    for col, (better, tie) in EVERYWHERE.items():
        k, factor = KERNEL_COLUMNS[col]
        v, r = A[:, k] * factor, ref[k] * factor
        if col == "abs_vx_at_lowest_m_s":
            v, r = np.abs(v), abs(r)
        scale = max(abs(r), tie, 1e-3)
        cols.append((v - r - tie) / scale if better == "lower" else (r - tie - v) / scale)
    return np.stack(cols, axis=1)
