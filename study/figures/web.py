"""Interactive figures of the design explorer, as plain Plotly figure dictionaries.

Like :mod:`study.figures.plots`, these functions draw data that is already computed (an
:class:`~study.model.metrics.Evaluation` of one design, or a front read from Parquet) and compute no
model quantity of their own: the metrics, the swing angle and the stage windows come from
:mod:`study.model.metrics`. They return plain dictionaries (``{"data": [...], "layout": {...}}``) rather
than ``plotly.graph_objects`` figures: validating graph objects costs tens of milliseconds per
figure, the dictionaries cost microseconds, and the explorer redraws on every change.

Units on every axis: mm, degrees, m/s, m/s^2.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from study.model.metrics import Evaluation, Goals
from study.model.records import cycle_columns, stage_windows_deg

#: Colours of the explorer's figures (the matplotlib tab10 ones the report uses).
BLUE, RED, GREEN, GREY = "#1f77b4", "#d62728", "#2ca02c", "#7f7f7f"
_FONT = {"family": "DejaVu Sans, Arial, sans-serif", "size": 12}


def _list(values, digits: int = 3) -> list:
    """Finite values rounded for the wire, None (a gap) where not finite. [unit of values]"""
    v = np.round(np.asarray(values, dtype=float), digits)
    finite = np.isfinite(v)
    if finite.all():
        return v.tolist()
    return np.where(finite, v, None).tolist()


def _layout(title: str, **kw) -> dict:
    out = {
        "title": {"text": title, "font": {"size": 13}, "x": 0.02},
        "font": _FONT,
        "margin": {"l": 60, "r": 20, "t": 40, "b": 50},
        "showlegend": True,
        "legend": {"orientation": "h", "y": -0.22},
        "plot_bgcolor": "white",
        "uirevision": "keep",  # keep the user's zoom across redraws
    }
    out.update(kw)
    return out


def _axis(title: str, **kw) -> dict:
    return {"title": {"text": title}, "gridcolor": "#e5e5e5", "zeroline": False, **kw}


def _not_assemblable_note(ev: Evaluation, n: int) -> list[dict]:
    if bool(ev.assemblable[n]):
        return []
    return [
        {
            "text": "not assemblable: a dyad reaches a dead point",
            "xref": "paper",
            "yref": "paper",
            "x": 0.5,
            "y": 1.0,
            "showarrow": False,
            "font": {"color": "firebrick"},
            "bgcolor": "rgba(255,255,255,0.8)",
        }
    ]


def stage_windows(ev: Evaluation, n: int = 0) -> dict[str, tuple[float, float]]:
    """The crank windows of the planting and receiving stages of design ``n``, as the model
    located them (``study.model.records.stage_windows_deg``), start and end in [0, 360). [deg]"""
    return {k: (lo, hi % 360.0) for k, (lo, hi) in stage_windows_deg(ev.metrics, n).items()}


def _stage_shapes(windows: dict[str, tuple[float, float]], yref: str = "y") -> list[dict]:
    """Shaded vertical bands of the stages on a 0..360 deg crank axis (a window may wrap)."""
    shapes = []
    for name, color in (("planting", BLUE), ("receiving", GREEN)):
        lo, hi = windows[name]
        spans = [(lo, hi)] if lo <= hi else [(lo, 360.0), (0.0, hi)]
        for a, b in spans:
            shapes.append(
                {
                    "type": "rect",
                    "xref": yref.replace("y", "x"),
                    "yref": f"{yref} domain",
                    "x0": a,
                    "x1": b,
                    "y0": 0,
                    "y1": 1,
                    "fillcolor": color,
                    "opacity": 0.12,
                    "line": {"width": 0},
                    "layer": "below",
                }
            )
    return shapes


def path_figure(ev: Evaluation, goals: Goals = Goals(), n: int = 0) -> dict:
    """The absolute path of P over three revolutions with the rectangles W1 (lower band) and W2
    (top band), their widths d1 and d2, the lowest and highest points a and b, and the height H
    (paper Fig. 3 and Fig. 5). [mm]"""
    k, m = ev.kinematics, ev.metrics
    X, Y = k.X_P[n], k.Y_P[n]
    s = k.spacing
    # revolutions -1, 0, 1 in time order; revolution r lies at X - r s (metrics.absolute_x)
    Xc = np.concatenate([X + s, X, X - s])
    Yc = np.concatenate([Y, Y, Y])
    i_a, i_b = int(m["i_lowest"][n]), int(m["i_highest"][n])
    crank = np.degrees(k.theta3[n])
    data = [
        {"type": "scatter", "mode": "lines", "x": _list(Xc, 2), "y": _list(Yc, 2), "name": "path of P",
         "line": {"color": "black", "width": 1.5}, "hoverinfo": "skip"},
        {"type": "scatter", "mode": "markers+text", "x": _list([X[i_a], X[i_b]], 2),
         "y": _list([Y[i_a], Y[i_b]], 2), "text": [f"a ({crank[i_a]:.0f}°)", f"b ({crank[i_b]:.0f}°)"],
         "textposition": "top right", "marker": {"color": [BLUE, RED], "size": 9}, "name": "a, b",
         "showlegend": False},
    ]  # fmt: skip
    shapes, notes = [], []
    for key, rect, band, sign, color, name, width in (
        ("i_lowest", "W1_x", goals.lower_band, +1, BLUE, "d1", "d1"),
        ("i_highest", "W2_x", goals.upper_band, -1, RED, "d2", "d2"),
    ):
        y0 = float(Y[int(m[key][n])])
        lo, hi = (float(v) for v in m[rect][n])
        ylo, yhi = sorted((y0, y0 + sign * band))
        if np.isfinite([lo, hi, ylo, yhi]).all():
            shapes.append(
                {"type": "rect", "x0": lo, "x1": hi, "y0": ylo, "y1": yhi,
                 "line": {"color": color, "dash": "dash", "width": 1.2}}
            )  # fmt: skip
            notes.append(
                {"x": hi, "y": yhi if sign > 0 else ylo, "text": f"{name} = {float(m[width][n]):.1f} mm",
                 "showarrow": False, "xanchor": "left", "yanchor": "bottom" if sign > 0 else "top",
                 "font": {"color": color}}
            )  # fmt: skip
    # the height H between a and b, dimensioned right of the path
    H = float(m["H"][n])
    x_dim = float(np.nanmax(Xc)) + 0.05 * s
    shapes.append(
        {"type": "line", "x0": x_dim, "x1": x_dim, "y0": float(Y[i_a]), "y1": float(Y[i_b]),
         "line": {"color": GREY, "width": 1}}
    )  # fmt: skip
    notes.append(
        {"x": x_dim, "y": 0.5 * float(Y[i_a] + Y[i_b]), "text": f"H = {H:.1f} mm", "showarrow": False,
         "textangle": -90, "xanchor": "left", "xshift": 4, "name": "height"}
    )  # fmt: skip
    layout = _layout(
        "Absolute path of P",
        xaxis=_axis("X_P [mm] (the machine travels towards -x)"),
        yaxis=_axis("Y_P [mm]", scaleanchor="x", scaleratio=1),
        shapes=shapes,
        annotations=notes + _not_assemblable_note(ev, n),
        showlegend=False,
    )
    return {"data": data, "layout": layout}


#: The links drawn, as chains of joints: crank AD, crank BF, the rigid link D-E-G (a triangle),
#: link EF, link GH, rocker CH, duckbill GP.
_CHAINS = ("AD", "BF", "DEGD", "EF", "GH", "CH", "GP")


def _skeletons(k, n: int, picks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Line segments of the linkage at the crank samples ``picks``, chains separated by gaps
    (NaN): arrays (len(picks), L) of x and y. [mm]"""
    at = {p: getattr(k, p)[n, picks] for p in "DEFGHP"}
    at["A"] = np.zeros(len(picks), dtype=complex)
    at["B"] = np.full(len(picks), k.B[n, 0])
    at["C"] = np.full(len(picks), k.C[n, 0])
    gap = np.full(len(picks), np.nan + 1j * np.nan)
    cols = []
    for chain in _CHAINS:
        cols += [at[p] for p in chain] + [gap]
    z = np.stack(cols, axis=1)
    return z.real, z.imag


def _rows(values: np.ndarray, digits: int = 2) -> list[list]:
    """Rows of a 2-D array for the wire, None where not finite. [unit of values]"""
    v = np.round(values, digits)
    return np.where(np.isfinite(v), v, None).tolist()


def mechanism_figure(ev: Evaluation, n: int = 0, step_deg: float = 5.0) -> dict:
    """The linkage in the machine frame at a crank angle the user moves with the figure's slider,
    or animates with its play button; the relative path of P behind it (paper Fig. 6).

    The frames are drawn once per design, so moving the crank angle needs no round trip to the
    server. [mm]
    """
    k = ev.kinematics
    M = k.theta3.shape[1]
    picks = np.unique(np.round(np.arange(0.0, 360.0, step_deg) / 360.0 * M).astype(int) % M)
    crank = np.degrees(k.theta3[n, picks])
    sx, sy = (_rows(a) for a in _skeletons(k, n, picks))
    joints = np.stack([getattr(k, p)[n, picks] for p in "DEFGHP"], axis=1)
    jx, jy = _rows(joints.real), _rows(joints.imag)
    frames, steps = [], []
    for j in range(len(picks)):
        name = f"{crank[j]:.0f}"
        frames.append(
            {"name": name, "traces": [1, 2], "data": [{"x": sx[j], "y": sy[j]}, {"x": jx[j], "y": jy[j]}]}
        )
        steps.append({"label": name, "method": "animate", "args": [[name], {
            "mode": "immediate", "frame": {"duration": 0, "redraw": False}, "transition": {"duration": 0},
        }]})  # fmt: skip
    B, C = k.B[n, 0], k.C[n, 0]
    data = [
        {"type": "scatter", "mode": "lines", "x": _list(k.P[n].real, 2), "y": _list(k.P[n].imag, 2),
         "name": "path of P (machine frame)", "line": {"color": GREY, "width": 1}, "hoverinfo": "skip"},
        {"type": "scatter", "mode": "lines", "x": sx[0], "y": sy[0], "name": "links",
         "line": {"color": BLUE, "width": 3}, "hoverinfo": "skip"},
        {"type": "scatter", "mode": "markers+text", "x": jx[0], "y": jy[0], "text": list("DEFGHP"),
         "textposition": "top right", "marker": {"color": "black", "size": 6}, "name": "joints"},
        {"type": "scatter", "mode": "markers+text", "x": [0.0, float(B.real), float(C.real)],
         "y": [0.0, float(B.imag), float(C.imag)], "text": ["A", "B", "C"], "textposition": "bottom right",
         "marker": {"symbol": "triangle-up", "color": "black", "size": 11}, "name": "frame pivots"},
    ]  # fmt: skip
    layout = _layout(
        "Mechanism in the machine frame",
        xaxis=_axis("x [mm]"),
        yaxis=_axis("y [mm]", scaleanchor="x", scaleratio=1),
        annotations=_not_assemblable_note(ev, n),
        showlegend=False,
        sliders=[{"active": 0, "steps": steps, "currentvalue": {"prefix": "crank angle θ3 = ", "suffix": "°"},
                  "pad": {"t": 60}, "len": 0.85, "x": 0.15}],  # below the x axis' title
        updatemenus=[{"type": "buttons", "showactive": False, "x": 0.0, "y": 0.0, "xanchor": "left",
                      "yanchor": "top", "pad": {"t": 65}, "buttons": [
                          {"label": "▶", "method": "animate", "args": [None, {
                              "frame": {"duration": 60, "redraw": False}, "fromcurrent": True,
                              "transition": {"duration": 0}, "mode": "immediate"}]},
                          {"label": "❚❚", "method": "animate", "args": [[None], {
                              "frame": {"duration": 0, "redraw": False}, "mode": "immediate"}]},
                      ]}],
        margin={"l": 60, "r": 20, "t": 40, "b": 110},
    )  # fmt: skip
    return {"data": data, "layout": layout, "frames": frames}


def swing_figure(ev: Evaluation, n: int = 0) -> dict:
    """The duckbill's swing angle psi = theta10 - theta10(c) against the crank angle, with the
    planting and receiving stages shaded (paper Fig. 7). [deg]"""
    cycle = cycle_columns(ev, n)
    crank, psi = cycle["crank_deg"], cycle["psi_deg"]
    windows = stage_windows(ev, n)
    data = [
        {"type": "scatter", "mode": "lines", "x": _list(crank, 2), "y": _list(psi, 3),
         "name": "swing angle ψ", "line": {"color": "black", "width": 1.5}},
    ]  # fmt: skip
    notes = [
        {"x": 0.5 * (lo + hi) if lo <= hi else lo, "y": 1.0, "yref": "paper", "text": name,
         "showarrow": False, "font": {"color": color, "size": 10}, "yanchor": "bottom"}
        for (name, (lo, hi)), color in zip(windows.items(), (BLUE, GREEN))
    ]  # fmt: skip
    layout = _layout(
        "Swing angle of the duckbill",
        xaxis=_axis("crank angle θ3 [deg]", range=[0, 360], dtick=45),
        yaxis=_axis("swing angle ψ [deg]"),
        shapes=_stage_shapes(windows),
        annotations=notes + _not_assemblable_note(ev, n),
        showlegend=False,
    )
    return {"data": data, "layout": layout}


def velocity_figure(ev: Evaluation, n: int = 0) -> dict:
    """Horizontal and vertical velocity (top) and acceleration (bottom) of P on the absolute path
    against the crank angle, stages shaded (paper Fig. 8, 9). [m/s], [m/s^2]"""
    cycle = cycle_columns(ev, n)
    crank = _list(cycle["crank_deg"], 2)
    windows = stage_windows(ev, n)
    data = []
    for name, values, axis, color, dash in (
        ("horizontal velocity", cycle["vx_m_s"], "y", BLUE, "solid"),
        ("vertical velocity", cycle["vy_m_s"], "y", RED, "solid"),
        ("horizontal acceleration", cycle["ax_m_s2"], "y2", BLUE, "dot"),
        ("vertical acceleration", cycle["ay_m_s2"], "y2", RED, "dot"),
    ):
        data.append(
            {"type": "scatter", "mode": "lines", "x": crank, "y": _list(values, 4), "name": name,
             "yaxis": axis, "xaxis": "x" if axis == "y" else "x2", "line": {"color": color, "dash": dash}}
        )  # fmt: skip
    layout = _layout(
        "Velocity and acceleration of P (absolute)",
        xaxis=_axis("", range=[0, 360], dtick=45, anchor="y", matches="x2", showticklabels=False),
        xaxis2=_axis("crank angle θ3 [deg]", range=[0, 360], dtick=45, anchor="y2"),
        yaxis=_axis("velocity [m/s]", domain=[0.55, 1.0]),
        yaxis2=_axis("acceleration [m/s²]", domain=[0.0, 0.45]),
        shapes=_stage_shapes(windows, "y") + _stage_shapes(windows, "y2"),
        annotations=_not_assemblable_note(ev, n),
        legend={"orientation": "h", "y": -0.25},
    )
    return {"data": data, "layout": layout}


def front_parcoords(df: pd.DataFrame, dims: list[tuple[str, str]], colour: str = "f1") -> dict:
    """Parallel coordinates of a front's designs: one axis per column of ``dims``
    ((column, label) pairs), brushed by dragging along an axis. [units in the labels]"""
    dimensions = []
    for col, label in dims:
        v = df[col].to_numpy(dtype=float)
        dimensions.append({"label": label, "values": _list(v, 4)})
    line = {"color": _list(df[colour].to_numpy(dtype=float), 4), "colorscale": "Viridis", "showscale": True,
            "colorbar": {"title": {"text": colour}}}  # fmt: skip
    data = [{"type": "parcoords", "dimensions": dimensions, "line": line}]
    layout = {"font": _FONT, "margin": {"l": 60, "r": 60, "t": 60, "b": 30}, "uirevision": "keep"}
    return {"data": data, "layout": layout}


def drive_torque_figure(curves: pd.DataFrame, windows: dict[str, tuple[float, float]] | None = None) -> dict:
    """The drive torque T_AD + T_BF against the crank angle, one line per planting rate of
    ``curves`` (``study.documents.sections.kinetostatics.curves``: ``rate_per_min``,
    ``crank_deg``, ``drive_torque_N_m``), its peak |T| marked, the stages shaded where ``windows``
    (:func:`stage_windows`) are given. [deg, N m]"""
    data, notes = [], []
    for (rate, part), color in zip(curves.groupby("rate_per_min", sort=True), (BLUE, RED, GREEN, GREY)):
        torque = part["drive_torque_N_m"].to_numpy(dtype=float)
        crank = part["crank_deg"].to_numpy(dtype=float)
        data.append(
            {"type": "scatter", "mode": "lines", "x": _list(crank, 2), "y": _list(torque, 4),
             "name": f"{rate:g} plants/min", "line": {"color": color, "width": 1.5}}
        )  # fmt: skip
        if np.isfinite(torque).any():
            i = int(np.nanargmax(np.abs(torque)))
            notes.append(
                {"x": float(crank[i]), "y": float(torque[i]), "text": f"peak |T| = {abs(torque[i]):.2f} N m",
                 "showarrow": True, "arrowhead": 2, "ax": 40, "ay": -25, "font": {"color": color}}
            )  # fmt: skip
    layout = _layout(
        "Drive torque T_AD + T_BF",
        xaxis=_axis("crank angle θ3 [deg]", range=[0, 360], dtick=45),
        yaxis=_axis("drive torque T_AD + T_BF [N m]", zeroline=True, zerolinecolor=GREY),
        shapes=_stage_shapes(windows) if windows else [],
        annotations=notes,
        showlegend=True,
    )
    return {"data": data, "layout": layout}


def shaking_force_figure(curves: pd.DataFrame) -> dict:
    """The tip of the shaking force on the frame (F_A + F_B + F_C less the weight) over one turn
    as a polar plot, one closed curve per planting rate of ``curves``
    (``study.documents.sections.kinetostatics.curves``: ``shaking_x_N``, ``shaking_y_N``); the
    crank angle on hover. Direction 0° along +x, counter-clockwise. [N, deg]"""
    data = []
    for (rate, part), color in zip(curves.groupby("rate_per_min", sort=True), (BLUE, RED, GREEN, GREY)):
        F = part["shaking_x_N"].to_numpy(dtype=float) + 1j * part["shaking_y_N"].to_numpy(dtype=float)
        F = np.append(F, F[:1])  # closed over the turn
        crank = np.append(part["crank_deg"].to_numpy(dtype=float), part["crank_deg"].iloc[0])
        data.append(
            {"type": "scatterpolar", "mode": "lines", "r": _list(np.abs(F), 3),
             "theta": _list(np.degrees(np.angle(F)), 2), "customdata": _list(crank, 1),
             "hovertemplate": "|F| = %{r:.1f} N at %{theta:.0f}°<br>crank θ3 = %{customdata}°",
             "name": f"{rate:g} plants/min", "line": {"color": color, "width": 1.5}}
        )  # fmt: skip
    layout = _layout(
        "Shaking force on the frame: tip of the vector, |F| [N]",
        polar={"angularaxis": {"direction": "counterclockwise", "rotation": 0, "dtick": 45},
               "radialaxis": {"angle": 90, "tickfont": {"size": 9}}},
        showlegend=True,
    )  # fmt: skip
    return {"data": data, "layout": layout}
