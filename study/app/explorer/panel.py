"""The design view's metrics panel: the tables of one record (:func:`study.model.records.records`).

Each value cell has the id ``m-KEY`` (``m-f1``, ``m-height_mm``, ``m-accept_swing``,
``m-accepted``), which the browser tests read.
"""

from __future__ import annotations

import math

from study.model.columns import (
    DRIVE_TORQUE_PEAK,
    DYNAMICS_COLUMNS,
    HOLE_WIDTH,
    PIN_FORCE_PEAK,
    SPACING_COLUMNS,
    label,
)
from study.model.metrics import OBJECTIVES, Acceptance, Goals

#: Metrics of the record shown in the design view, in order (their labels:
#: :func:`study.model.columns.label`, the hole width's naming the planting depths).
SHOWN_METRICS = (
    "height_mm", "lower_width_mm", "top_width_mm", "theta10_min_deg", "theta10_max_deg",
    "crank_at_lowest_deg", "crank_at_highest_deg", "swing_planting_min_deg", "swing_planting_max_deg",
    "swing_receiving_min_deg", "swing_receiving_max_deg", "vx_at_lowest_m_s", "vy_at_lowest_m_s",
    "min_transmission_DEF_deg", "min_transmission_GHC_deg", "swing_planting_range_deg",
    "swing_planting_abs_max_deg", HOLE_WIDTH, *SPACING_COLUMNS,
)  # fmt: skip

#: The acceptance verdicts of a record (:data:`study.model.records.VERDICTS`, one row each) as
#: the panel shows them: (verdict key, the record's metrics behind it); the verdict's label from
#: :func:`study.model.columns.label` (the drive's with its limit).
VERDICT_ROWS = (
    ("accept_swing", ("swing_planting_range_deg", "swing_planting_abs_max_deg")),
    ("accept_hole", (HOLE_WIDTH,)),
    ("accept_vx", ("vx_at_lowest_m_s",)),
    ("accept_transmission", ("min_transmission_DEF_deg", "min_transmission_GHC_deg")),
    ("accept_height", ("height_mm",)),
    ("accept_drive", (DRIVE_TORQUE_PEAK,)),
)

#: The dynamics metrics of a record (``study.model.dynamics.cycle_metrics``, the twenty of
#: ``study.model.kernel_dynamics.DYNAMICS_METRICS``) as the drive's table shows them, in order
#: (their labels: :func:`study.model.columns.label`); the peak force of each pin A..H goes on one
#: row (:data:`PIN_KEYS`).
DRIVE_METRICS = tuple(
    name for name in DYNAMICS_COLUMNS if not (name.startswith("pin_force_peak_") and name != PIN_FORCE_PEAK)
)
#: The record keys of the pins' peak forces, A..H. [N]
PIN_KEYS = tuple(f"pin_force_peak_{p}_N" for p in "ABCDEFGH")

#: Shown instead of the acceptance table when a record has no verdicts: the model computes them
#: only with stage windows (``evaluate(..., stages=None)`` skips the stage metrics).
NO_VERDICTS = "acceptance criteria: not in this record (evaluated without stage windows)"


def number_text(v, digits: int = 2) -> str:
    """A value to ``digits`` decimals (a value that rounds to zero as 0, without a sign); ``-``
    for a gap (None or not finite)."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    text = f"{v:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def unit_of(key: str) -> str:
    """The unit a record key's suffix names (``_mm``: mm, ``_deg``: °, ``_m_s``: m/s, ...)."""
    units = (("_mm", "mm"), ("_deg", "°"), ("_m_s2", "m/s²"), ("_m_s", "m/s"), ("_N_m", "N m"), ("_N", "N"),
             ("_W", "W"), ("_J", "J"))  # fmt: skip
    for suffix, unit in units:
        if key.endswith(suffix):
            return unit
    return ""


def metrics_panel(
    rec: dict,
    goals: Goals = Goals(),
    hole_depths: tuple[float, float] | None = None,
    rate: float | None = None,
    drive_limit: float | None = None,
    spacing: float | None = None,
) -> list:
    """The design view's tables of one record: f1..f5 against their goals, the path and stage
    metrics, the acceptance criteria as pass/fail where the record has them, g1..g4, and the
    drive's loads where the record has its dynamics.

    ``hole_depths`` are the planting depths [mm] the record's hole width was taken over, for the
    labels; None: those :func:`study.model.metrics.evaluate` takes without limits
    (``Acceptance().hole_depths``). ``rate`` [plants/min], ``drive_limit`` (the acceptance's
    peak drive torque [N m]) and ``spacing`` (the plant spacing the record is taken at [mm]:
    the hole width and vx at a, hence their verdicts, depend on it) go into the labels where
    given. The spacing metrics (``study.model.kernel_spacing.SPACING_METRICS``: the accepted
    interval around the spacing, ``-`` where the design is not accepted at it, and the
    zero-speed spacing) are rows of the metrics table. [units in the cells]
    """
    from dash import html

    depths = Acceptance().hole_depths if hole_depths is None else hole_depths
    words = {"depths": depths, "limit": "", "at": ""}
    if spacing is not None and math.isfinite(spacing):
        words["at"] = f" at {spacing:g} mm spacing"
    if drive_limit is not None and math.isfinite(drive_limit):
        words["limit"] = f" ≤ {drive_limit:.2f} N m"
    tables = [
        html.Table(_objective_rows(rec, goals), className="tbl"),
        html.Table(_metric_rows(rec, depths), className="tbl"),
        html.Div([_acceptance_table(rec, words), _constraints_line(rec)]),
    ]
    if DRIVE_TORQUE_PEAK in rec:
        tables.append(_drive_table(rec, rate))
    return tables


def _objective_rows(rec: dict, goals: Goals) -> list:
    from dash import html

    defs = (
        f"{goals.height:g} - H", f"d1 - {goals.lower_width:g}", f"{goals.upper_width:g} - d2",
        f"max θ10 - {math.degrees(goals.theta10_max):g}",
        f"{math.degrees(goals.theta10_min):g} - min θ10",
    )  # fmt: skip
    units = ("mm", "mm", "mm", "°", "°")
    rows = [html.Tr([html.Th("objective"), html.Th("value"), html.Th("goal"), html.Th("")])]
    for k, name in enumerate(OBJECTIVES):
        v = rec["f"][k]
        ok = v <= 0
        rows.append(
            html.Tr(
                [
                    html.Td(f"{name} = {defs[k]}"),
                    html.Td(f"{number_text(v)} {units[k]}", id=f"m-{name}", className="num"),
                    html.Td("≤ 0"),
                    html.Td("meets" if ok else "misses", className="pass" if ok else "fail"),
                ]
            )
        )
    return rows


def _metric_rows(rec: dict, depths: tuple[float, float]) -> list:
    from dash import html

    rows = [html.Tr([html.Th("quantity"), html.Th("value")])]
    for key in SHOWN_METRICS:
        if key in rec:
            digits = 3 if key.endswith("_m_s") else 2
            value = f"{number_text(rec[key], digits)} {unit_of(key)}"
            cell = html.Td(value, id=f"m-{key}", className="num")
            rows.append(html.Tr([html.Td(label(key, depths)), cell]))
    return rows


def _acceptance_table(rec: dict, words: dict):
    """The verdicts with their metrics and the overall one (``m-accepted``); without verdicts in
    the record, :data:`NO_VERDICTS`."""
    from dash import html

    rows = []
    for flag, keys in VERDICT_ROWS:
        if flag in rec:
            vals = ", ".join(f"{number_text(rec[k], 3)} {unit_of(k)}" for k in keys if k in rec)
            ok = bool(rec[flag])
            verdict = html.Td("pass" if ok else "fail", id=f"m-{flag}", className="pass" if ok else "fail")
            text = label(flag, words["depths"]) + (words["limit"] if DRIVE_TORQUE_PEAK in keys else "")
            rows.append(html.Tr([html.Td(text), html.Td(vals, className="num"), verdict]))
    if not rows:
        return html.Div(NO_VERDICTS, className="label")
    ok = bool(rec.get("accepted", all(rec[f] for f, _ in VERDICT_ROWS if f in rec)))
    overall = html.Th(
        "accepted" if ok else "not accepted", id="m-accepted", className="pass" if ok else "fail"
    )
    head = html.Tr([html.Th(f"acceptance{words['at']}"), html.Th("value"), overall])
    return html.Table([head, *rows], className="tbl")


def _drive_table(rec: dict, rate: float | None):
    """The dynamics metrics of the record (:data:`DRIVE_METRICS`, the pins' peaks on one row),
    headed by the planting rate they are taken at. [N, N m, W, J]"""
    from dash import html

    at = "" if rate is None else f" at {rate:g} plants/min"
    rows = [html.Tr([html.Th(f"drive{at}"), html.Th("value")])]
    for key in DRIVE_METRICS:
        if key in rec:
            digits = 0 if key == "drive_torque_reversals" else 2
            text = f"{number_text(rec[key], digits)} {unit_of(key)}".strip()
            cell = html.Td(text, id=f"m-{key}", className="num")
            rows.append(html.Tr([html.Td(label(key)), cell]))
    pins = [html.Span(f"{k[15]} {number_text(rec[k], 1)}  ", id=f"m-{k}") for k in PIN_KEYS if k in rec]
    if pins:
        rows.append(html.Tr([html.Td("peak force of each pin [N]"), html.Td(pins, className="num")]))
    return html.Table(rows, className="tbl", id="drive-table")


def _constraints_line(rec: dict):
    from dash import html

    g_text = ", ".join(f"g{k + 1} = {v:.3f}" for k, v in enumerate(rec["g"]))
    return html.Div(f"dead-point constraints (≤ 0 assembles): {g_text}", className="label")
