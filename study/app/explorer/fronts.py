"""The stored fronts the front view shows: read, the subset drawn, brushing and the table rows.

The fronts are the results folder's (:mod:`study.results.store` reads them); nothing here
evaluates a design.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.model.columns import HOLE_WIDTH, heading
from study.model.metrics import OBJECTIVES
from study.model.units import DESIGN_COLUMNS
from study.results.store import read_table

#: Largest number of front designs drawn in the front view (see :func:`front_subset`).
FRONT_LIMIT = 2000

#: Axes of the parallel coordinates beyond f1..f5, where the front has them (labelled with
#: :func:`study.model.columns.heading`).
EXTRA_AXES = (
    "height_mm", "swing_planting_range_deg", HOLE_WIDTH, "vx_at_lowest_m_s", "min_transmission_DEF_deg",
    "min_transmission_GHC_deg",
)  # fmt: skip

#: Columns of the front table beyond the row number and f1..f5, where the front has them.
EXTRA_TABLE_COLUMNS = (
    "height_mm", "lower_width_mm", "top_width_mm", "accepted", "beats_paper_everywhere",
    "dominates_paper", "meets_all_goals", "algorithm", "seed", "found_by",
)  # fmt: skip


@dataclass(frozen=True)
class Front:
    """One study's Pareto front as read from its results folder."""

    name: str  #: label of the study [-]
    path: Path  #: the dataset read [-]
    frame: pd.DataFrame  #: every design of the front, f1..f5 and the design columns [mm, deg]


def front_paths(root: Path) -> list[tuple[str, Path]]:
    """The stored front of each study under ``root``, as (label, dataset folder): ``front/``
    (else the per-run fronts ``pareto/``) for the paper's problem and ``engineering/front/`` (else
    ``engineering/pareto/``) for the constrained study; a study without either is left out."""
    out = []
    for name, base in (("paper's problem", root), ("engineering study", root / "engineering")):
        for sub in ("front", "pareto"):
            path = base / sub
            if path.is_dir() and any(path.rglob("*.parquet")):
                out.append((name, path))
                break
    return out


def explorer_fronts(root: Path) -> list[Front]:
    """The global Pareto front of each study under ``root``, read (:func:`front_paths` says
    which); an unreadable one, or one without the design and objective columns, raises
    InputError naming it."""
    out = []
    for name, path in front_paths(root):
        df = read_table(path)  # names an unreadable file (InputError), no traceback
        missing = [c for c in (*DESIGN_COLUMNS, *OBJECTIVES) if c not in df.columns]
        if missing:
            raise InputError(f"the front {path} lacks the columns {', '.join(missing)}")
        out.append(Front(name, path, df.reset_index(drop=True)))
    return out


def front_subset(df: pd.DataFrame, limit: int = FRONT_LIMIT) -> pd.DataFrame:
    """The designs of a front that the front view draws, at most ``limit`` of them.

    Rule: where the front has the ``accepted`` column, accepted designs come first; then the
    designs in the order of their worst goal value max(f1..f5) (mm or deg, the goals are 0), the
    smallest first; the first ``limit`` rows are drawn. The index keeps each row's position in
    the whole front.
    """
    key = df[list(OBJECTIVES)].max(axis=1)
    order = pd.DataFrame({"key": key})
    if "accepted" in df.columns:
        order["rejected"] = ~df["accepted"].astype(bool)
        order = order.sort_values(["rejected", "key"], kind="stable")
    else:
        order = order.sort_values("key", kind="stable")
    return df.loc[order.index[:limit]]


def front_summary(front: Front, drawn: pd.DataFrame) -> str:
    """The line above the parallel coordinates: the front's size, how many are drawn, by which
    rule (:func:`front_subset`)."""
    rule = (
        "accepted first, then by the worst goal value max(f1..f5)"
        if "accepted" in drawn
        else "by the worst goal value max(f1..f5), smallest first"
    )
    text = f"{front.name} ({front.path}): {len(front.frame):,} designs in the front; drawn: {len(drawn):,}"
    return text + (f" ({rule})" if len(drawn) < len(front.frame) else "")


def front_axes(df: pd.DataFrame) -> list[tuple[str, str]]:
    """The axes of the parallel coordinates: f1..f5, then :data:`EXTRA_AXES` the front has."""
    return [(f, f) for f in OBJECTIVES] + [(c, heading(c)) for c in EXTRA_AXES if c in df.columns]


def table_columns(df: pd.DataFrame) -> list[str]:
    """The columns of the front table: the row, f1..f5, then :data:`EXTRA_TABLE_COLUMNS` the
    front has."""
    return ["row", *OBJECTIVES] + [c for c in EXTRA_TABLE_COLUMNS if c in df.columns]


def table_rows(df: pd.DataFrame) -> list[dict]:
    """Rows of the front table: numbers to 3 decimals, flags as yes/no, gaps as None; ``id`` and
    ``row`` are the row's position in the whole front."""
    cols = table_columns(df)[1:]
    out = pd.DataFrame({"id": df.index.astype(int), "row": df.index.astype(int)}, index=df.index)
    for c in cols:
        v = df[c]
        if pd.api.types.is_bool_dtype(v):
            out[c] = np.where(v, "yes", "no")
        elif pd.api.types.is_float_dtype(v):
            out[c] = v.round(3)
        elif pd.api.types.is_integer_dtype(v):
            out[c] = v
        else:
            out[c] = v.astype(str)
    return out.astype(object).where(out.notna(), None).to_dict("records")


def brushed(df: pd.DataFrame, axes: list[tuple[str, str]], brush: dict) -> pd.DataFrame:
    """Rows of ``df`` inside every brushed range (``brush``: axis index -> list of [lo, hi])."""
    keep = np.ones(len(df), dtype=bool)
    for k, ranges in brush.items():
        col = axes[int(k)][0]
        v = df[col].to_numpy(dtype=float)
        inside = np.zeros(len(df), dtype=bool)
        for lo, hi in ranges:
            inside |= (v >= lo) & (v <= hi)
        keep &= inside
    return df[keep]


def update_brush(brush: dict, restyle) -> dict:
    """Fold one parcoords ``restyleData`` event into ``brush`` (axis index -> ranges)."""
    brush = dict(brush or {})
    if not restyle or not isinstance(restyle[0], dict):
        return brush
    for key, value in restyle[0].items():
        if not key.startswith("dimensions[") or not key.endswith("].constraintrange"):
            continue
        k = key[len("dimensions[") : -len("].constraintrange")]
        rng = (
            value[0]
            if isinstance(value, list) and value and (value[0] is None or isinstance(value[0], list))
            else value
        )
        if rng and isinstance(rng[0], (int, float)):
            rng = [rng]
        if not rng:
            brush.pop(k, None)
        else:
            brush[k] = [[float(a), float(b)] for a, b in rng]
    return brush


def brush_summary(axes: list[tuple[str, str]], brush: dict, shown: int, drawn: int) -> str:
    """The line above the table: how many of the drawn designs it lists, and the brushed ranges."""
    ranges = "; ".join(
        f"{axes[int(k)][1]} in " + " or ".join(f"{lo:.4g}..{hi:.4g}" for lo, hi in r)
        for k, r in sorted(brush.items())
    )
    text = f"{shown:,} of the {drawn:,} drawn designs in the table"
    return text + (f" (brushed: {ranges})" if brush else " (nothing brushed)")
