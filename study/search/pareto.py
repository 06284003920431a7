"""\"No worse than paper-x\" in the acceptance metrics, the search's side: the tolerances
(``EVERYWHERE``), the test on the kernel's metrics and the graded margins the engineering study
searches with. ``study.results.fronts.no_worse_everywhere`` applies the same test to stored rows.
"""

from __future__ import annotations

import numpy as np

from study.inputs.config import DRIVE_TIE
from study.model.columns import COLUMNS, DRIVE_LOADS, HOLE_WIDTH
from study.model.kernel import KERNEL_METRICS

#: the column of "no worse than paper-x" that is the absolute value of a stored one
ABS_VX = "abs_vx_at_lowest_m_s"


#: the metrics of "no worse than paper-x": column -> (the direction that is better, the tie within
#: which a design counts as no worse, and whether the tie is absolute or relative to paper-x's
#: value). The path's acceptance metrics (issue 11 item 2: 0.1 deg, 0.01 mm, 0.001 m/s) and the
#: drive's: peak drive torque, peak shaking force, largest pin force (issue 19 item 4: 1 %)
EVERYWHERE: dict[str, tuple[str, float, str]] = {
    "swing_planting_range_deg": ("lower", 0.1, "absolute"),
    "swing_planting_abs_max_deg": ("lower", 0.1, "absolute"),
    HOLE_WIDTH: ("lower", 0.01, "absolute"),
    ABS_VX: ("lower", 0.001, "absolute"),
    "min_transmission_DEF_deg": ("higher", 0.1, "absolute"),
    "min_transmission_GHC_deg": ("higher", 0.1, "absolute"),
    **{name: ("lower", DRIVE_TIE, "relative") for name in DRIVE_LOADS},
}


def tie(value: float, tie: float, kind: str) -> float:
    """The tie of one criterion around paper-x's ``value``, in the criterion's unit."""
    return tie * abs(value) if kind == "relative" else tie


def _kernel_column(col: str) -> tuple[int, float]:
    """The position in ``study.model.kernel.KERNEL_METRICS`` of an EVERYWHERE column's metric (by
    its core key in ``study.model.columns``) and the factor from the kernel's units to the
    column's."""
    c = COLUMNS[col.removeprefix("abs_")]
    return KERNEL_METRICS.index(c.core), c.factor


#: the kernel's acceptance metrics (``study.model.kernel.KERNEL_METRICS``, core units; the drive's
#: in SI) of each EVERYWHERE column, and the factor from the kernel's units to the column's
KERNEL_COLUMNS: dict[str, tuple[int, float]] = {col: _kernel_column(col) for col in EVERYWHERE}


def _values(A: np.ndarray, ref: np.ndarray, col: str) -> tuple[np.ndarray, float]:
    k, factor = KERNEL_COLUMNS[col]
    v, r = A[:, k] * factor, ref[k] * factor
    return (np.abs(v), abs(r)) if col == ABS_VX else (v, r)


def no_worse_everywhere_core(A: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """``study.results.fronts.no_worse_everywhere`` on the kernel's acceptance metrics (N, 9)
    against paper-x's (9,): the same test, the same ties; nan (not computed) is not no worse.
    [bool] (N,)"""
    ok = np.ones(len(A), dtype=bool)
    for col, (better, t, kind) in EVERYWHERE.items():
        v, r = _values(A, ref, col)
        t = tie(r, t, kind)
        ok &= (v <= r + t) if better == "lower" else (v >= r - t)
    return ok


def no_worse_margins(A: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """ "No worse than paper-x" as graded constraints on the kernel's acceptance metrics (N, 9)
    against paper-x's (9,): (value - (paper-x's + tie)) / scale, reversed for the transmission
    angles, the scale paper-x's value (at least the tie). <= 0 holds exactly where
    :func:`no_worse_everywhere_core` does; 1 (a fixed violation) where a metric is nan (the
    dynamics of a design that cannot be assembled at every sample), so that a search's constraint
    violation stays finite while the dead-point constraints lead it back. [-] (N, 9)"""
    cols = []
    for col, (better, t, kind) in EVERYWHERE.items():
        v, r = _values(A, ref, col)
        t = tie(r, t, kind)
        scale = max(abs(r), t, 1e-3)
        margin = (v - r - t) / scale if better == "lower" else (r - t - v) / scale
        cols.append(np.where(np.isnan(v), 1.0, margin))
    return np.stack(cols, axis=1)
