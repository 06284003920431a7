"""Figures like the paper's, and views of the study. They draw; they compute nothing expensive.

Every function takes data that is already computed (an :class:`~study.model.metrics.Evaluation` of
one design, or a DataFrame read from Parquet), accepts an optional matplotlib ``Axes`` and returns
the figure. Units on every axis: mm, degrees, m/s, m/s^2. Call :func:`use_style` once for the
project's look (the report does). Importing this module leaves matplotlib's backend alone: the
command line and the report choose Agg, a notebook keeps its own.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from study.model.columns import DRIVE_TORQUE_PEAK, F_COLUMNS, HOLE_WIDTH, PIN_FORCE_PEAK, heading
from study.model.metrics import Evaluation, Goals

STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 130,
    "font.size": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    # every figure lays itself out (constrained layout); never call tight_layout on one as well:
    # matplotlib would switch the engine and warn "The figure layout has changed to tight"
    "figure.constrained_layout.use": True,
    "font.family": "DejaVu Sans",
}


def obj_labels(goals: Goals = Goals()) -> dict[str, str]:
    """Axis labels of f1..f5 with the goal values of ``goals`` (two lines: name, definition)."""
    deg = 180.0 / np.pi  # goal angles are stored in rad; the labels speak degrees
    definitions = (
        f"{goals.height:g} - H", f"d1 - {goals.lower_width:g}", f"{goals.upper_width:g} - d2",
        f"max θ10 - {goals.theta10_max * deg:.0f}", f"{goals.theta10_min * deg:.0f} - min θ10",
    )  # fmt: skip
    return {f: f"{heading(f)}\n{definition}" for f, definition in zip(F_COLUMNS, definitions)}


def use_style() -> None:
    """The project's one matplotlib style (fonts shipped with matplotlib: machine-independent)."""
    plt.rcParams.update(STYLE)


def _axes(ax, size=(5.5, 4.0)):
    if ax is None:
        fig, ax = plt.subplots(figsize=size)
        return fig, ax
    return ax.figure, ax


def _cycle(ev: Evaluation, n: int = 0):
    """One design's sampled cycle: crank [deg], X, Y [mm] (absolute), and its indices."""
    k = ev.kinematics
    return np.degrees(k.theta3[n]), k.X_P[n], k.Y_P[n]


def _not_assemblable(ax, ev: Evaluation, n: int = 0) -> bool:
    if ev.assemblable[n]:
        return False
    ax.text(
        0.5,
        0.5,
        "this design cannot be assembled over the whole cycle\n(a dyad reaches a dead point)",
        ha="center",
        va="center",
        transform=ax.transAxes,
        color="firebrick",
    )
    return True


def locus(ev: Evaluation, n: int = 0, ax=None, title: str | None = None, goals: Goals = Goals()):
    """One revolution of the absolute path with the rectangles W1 (the lower band of
    ``goals.lower_band``) and W2 (the top band of ``goals.upper_band``) and their widths d1, d2
    (paper Fig. 3). d1 and d2 are read from ``ev.metrics``."""
    fig, ax = _axes(ax, (3.6, 4.2))
    _, X, Y = _cycle(ev, n)
    ax.plot(X, Y, color="k", lw=1.2)
    m = ev.metrics
    for key, rect, band, sign, color, name, width in (
        ("i_lowest", "W1", goals.lower_band, +1, "tab:blue", "d1", m["d1"][n]),
        ("i_highest", "W2", goals.upper_band, -1, "tab:red", "d2", m["d2"][n]),
    ):
        y0 = Y[m[key][n]]
        lo, hi = m[f"{rect}_x"][n]
        ylo, yhi = sorted((y0, y0 + sign * band))
        label = f"{rect}: {name} = {width:.1f} mm"
        ax.add_patch(
            plt.Rectangle((lo, ylo), hi - lo, yhi - ylo, fill=False, ec=color, lw=1.0, ls="--", label=label)
        )
    ax.legend(loc="best", fontsize=7)  # the widths where they do not cover the path
    ax.set_xlabel("X_P [mm]")
    ax.set_ylabel("Y_P [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    if title:
        ax.set_title(title, fontsize=9)
    _not_assemblable(ax, ev, n)
    return fig


def loci(evs: list[tuple[Evaluation, str]], goals: Goals = Goals()):
    """Several designs' loci side by side (:func:`locus` each, with its title): paper Fig. 3's
    three loci of different quality."""
    fig, axes = plt.subplots(1, len(evs), figsize=(10, 4.2))
    for ax, (ev, title) in zip(np.atleast_1d(axes), evs):
        locus(ev, ax=ax, title=title, goals=goals)
    return fig


def absolute_path(
    ev: Evaluation,
    n: int = 0,
    cycles: int = 2,
    ax=None,
    title: str | None = None,
    points: dict[str, int] | None = None,
):
    """The absolute path of P over several cycles, height H and plant spacing dimensioned
    (paper Fig. 5).

    The lowest point a and the highest point b come from ``ev.metrics``; ``points`` adds more
    marked samples by name (the report adds c, the best receiving point). H is ``ev.metrics``'s
    and the spacing ``ev.kinematics.spacing``. [mm]
    """
    fig, ax = _axes(ax, (7.0, 3.6))
    crank, X, Y = _cycle(ev, n)
    s = ev.kinematics.spacing
    for c in range(cycles):
        ax.plot(X - c * s, Y, color="k", lw=1.1, label="path of P" if c == 0 else None)
    m = ev.metrics
    i_a, i_b = int(m["i_lowest"][n]), int(m["i_highest"][n])
    marks = {"a": i_a, "b": i_b, **(points or {})}
    colors = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:brown"]
    for (name, i), color in zip(marks.items(), colors):
        ax.plot(X[i], Y[i], "o", color=color, ms=5)
        ax.annotate(
            f"{name} ({crank[i]:.1f}°)", (X[i], Y[i]), xytext=(5, 5), textcoords="offset points", color=color
        )
    # height and spacing
    x_dim = X.max() + 0.15 * s
    arrow = {"arrowstyle": "<->", "lw": 0.8}
    ax.plot([x_dim + 20], [Y[i_a]], alpha=0)  # keep the dimension lines inside the data limits
    ax.annotate("", (x_dim, Y[i_a]), (x_dim, Y[i_b]), arrowprops=arrow, annotation_clip=False)
    ax.text(x_dim + 5, 0.5 * (Y[i_a] + Y[i_b]), f"H = {m['H'][n]:.1f} mm", va="center", rotation=90)
    y_dim = Y.min() - 25
    ax.plot([X[i_a]], [y_dim - 20], alpha=0)
    ax.annotate("", (X[i_a], y_dim), (X[i_a] - s, y_dim), arrowprops=arrow, annotation_clip=False)
    ax.text(X[i_a] - 0.5 * s, y_dim - 4, f"spacing = {s:.0f} mm", ha="center", va="top")
    ax.set_xlabel("X_P [mm] (machine travels towards -x)")
    ax.set_ylabel("Y_P [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper left")
    if title:
        ax.set_title(title, fontsize=9)
    _not_assemblable(ax, ev, n)
    return fig


LINKS = "AD BF DE DG EF GH CH GP"  # the links of the skeleton, by their end points


def cycle_diagram(
    ev: Evaluation,
    n: int = 0,
    positions: dict[str, int] | int = 6,
    title: str | None = None,
    ncols: int = 3,
):
    """The skeleton (frame A, B, C; cranks AD, BF; links DE-DG, EF, GH, rocker CH; duckbill GP)
    at a few positions of one cycle, one small panel each (paper Fig. 6), relative to the
    machine frame; the whole path of P in grey, points labelled in the first panel.

    ``positions`` is a mapping panel title -> crank sample index (the report passes the stage
    points c, a, b ...), or a number of equally spaced samples.
    """
    k = ev.kinematics
    if isinstance(positions, int):
        M = k.theta3.shape[1]
        picks = np.linspace(0, M, positions, endpoint=False).astype(int)
        positions = {f"θ3 = {np.degrees(k.theta3[n, i]):.0f}°": int(i) for i in picks}
    nrows = int(np.ceil(len(positions) / ncols))
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(2.6 * ncols, 2.7 * nrows + 0.3), sharex=True, sharey=True, squeeze=False
    )
    pts = {p: getattr(k, p)[n] for p in "DEFGHP"}
    frame = {"A": 0j, "B": k.B[n, 0], "C": k.C[n, 0]}  # fixed pivots
    pts.update({name: np.full_like(pts["D"], z) for name, z in frame.items()})
    for j, (ax, (label, i)) in enumerate(zip(axes.flat, positions.items())):
        ax.plot(pts["P"].real, pts["P"].imag, color="0.65", lw=0.8)
        for link in LINKS.split():
            p, q = pts[link[0]][i], pts[link[1]][i]
            ax.plot([p.real, q.real], [p.imag, q.imag], color="tab:blue" if link == "GP" else "k", lw=1.1)
        for name in "DEFGHP":
            z = pts[name][i]
            ax.plot(z.real, z.imag, "o", color="k", ms=2.5)
            if j == 0:
                ax.annotate(name, (z.real, z.imag), xytext=(3, 3), textcoords="offset points", fontsize=7)
        for name in "ABC":
            z = pts[name][i]
            ax.plot(z.real, z.imag, "k^", ms=5)
            if j == 0:
                ax.annotate(name, (z.real, z.imag), xytext=(3, -9), textcoords="offset points", fontsize=7)
        ax.set_title(label, fontsize=8)
        ax.set_aspect("equal", adjustable="box")
        ax.tick_params(labelsize=7)
    every = np.concatenate(list(pts.values()))
    pad = 0.06 * max(np.ptp(every.real), np.ptp(every.imag))
    axes.flat[0].set_xlim(every.real.min() - pad, every.real.max() + pad)
    axes.flat[0].set_ylim(every.imag.min() - pad, every.imag.max() + pad)
    for ax in list(axes.flat)[len(positions) :]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("x [mm]", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("y [mm]", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    _not_assemblable(axes.flat[0], ev, n)
    return fig


def _shade_stages(ax, windows: dict[str, tuple[float, float]]):
    """Shade the stage windows [deg] on a 0..360 crank axis; a window past 360 wraps to 0."""
    for name, color in (("planting", "tab:blue"), ("receiving", "tab:green")):
        lo, hi = windows[name]
        spans = [(lo, min(hi, 360.0))] + ([(0.0, hi - 360.0)] if hi > 360.0 else [])
        for k, (a, b) in enumerate(spans):
            ax.axvspan(a, b, color=color, alpha=0.12, label=f"{name} stage" if k == 0 else None)


def _not_assemblable_curves(ax, curves: pd.DataFrame) -> None:
    if not bool(curves["assemblable"].iloc[0]):
        text = "this design cannot be assembled over the whole cycle\n(a dyad reaches a dead point)"
        ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="firebrick")


def swing_angle(curves: pd.DataFrame, ax=None, title: str | None = None, windows: dict | None = None):
    """The duckbill's swing angle psi (column ``psi_deg``) against the crank angle
    (``crank_deg``), planting and receiving stages shaded (paper Fig. 7). [deg]

    ``curves`` is one design's cycle table (``study.model.records.cycle_columns``, as a frame:
    ``study.documents.sections.paper_figures.cycle_curves``).
    """
    fig, ax = _axes(ax, (5.5, 3.4))
    if windows:
        _shade_stages(ax, windows)
    ax.plot(curves["crank_deg"], curves["psi_deg"], color="k", lw=1.2, label="swing angle ψ")
    ax.set_xlabel("crank angle θ3 [deg]")
    ax.set_ylabel("swing angle ψ [deg]")
    ax.set_xlim(0, 360)
    ax.legend(loc="best", fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    _not_assemblable_curves(ax, curves)
    return fig


def velocity_acceleration(
    curves: pd.DataFrame,
    direction: str = "horizontal",
    ax=None,
    title: str | None = None,
    windows: dict | None = None,
):
    """Velocity [m/s] and acceleration [m/s^2] of P on the absolute path against the crank angle
    (paper Fig. 8 horizontal: columns ``vx_m_s``, ``ax_m_s2``; Fig. 9 vertical: ``vy_m_s``,
    ``ay_m_s2``), from one design's cycle table (``study.model.records.cycle_columns``)."""
    if direction not in ("horizontal", "vertical"):
        raise ValueError(f"direction must be 'horizontal' or 'vertical', got {direction!r}")
    fig, ax = _axes(ax, (5.5, 3.4))
    axis = "x" if direction == "horizontal" else "y"
    crank = curves["crank_deg"]
    if windows:
        _shade_stages(ax, windows)
    ax.plot(crank, curves[f"v{axis}_m_s"], color="tab:blue", lw=1.2, label=f"{direction} velocity")
    ax.set_ylabel(f"{direction} velocity [m/s]", color="tab:blue")
    ax2 = ax.twinx()
    ax2.grid(False)
    la = ax2.plot(
        crank, curves[f"a{axis}_m_s2"], color="tab:red", lw=1.0, ls="--", label=f"{direction} acceleration"
    )
    ax2.set_ylabel(f"{direction} acceleration [m/s²]", color="tab:red")
    ax.set_xlabel("crank angle θ3 [deg]")
    ax.set_xlim(0, 360)
    handles = ax.get_legend_handles_labels()[0] + la
    ax.legend(handles, [h.get_label() for h in handles], loc="upper right", fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    _not_assemblable_curves(ax, curves)
    return fig


def animation(ev: Evaluation, path, n: int = 0, frames: int = 36, fps: int = 12) -> None:
    """A GIF of the mechanism running through one cycle while the path of P is drawn."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    k = ev.kinematics
    M = k.theta3.shape[1]
    picks = np.linspace(0, M, frames, endpoint=False).astype(int)
    fig, ax = plt.subplots(figsize=(4.2, 5.0))
    pts = np.concatenate([k.P[n], k.D[n], k.E[n], k.F[n], k.G[n], k.H[n], k.B[n], k.C[n], [0j]])
    ax.set_xlim(pts.real.min() - 20, pts.real.max() + 20)
    ax.set_ylim(pts.imag.min() - 20, pts.imag.max() + 20)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    links = [ax.plot([], [], "o-", color=c, lw=1.5, ms=3)[0] for c in ["k"] * 8]
    trace = ax.plot([], [], color="tab:red", lw=1.0, label="path of P")[0]
    ax.legend(loc="lower right", fontsize=7)
    A, B, C = 0j, k.B[n, 0], k.C[n, 0]

    def draw(j):
        i = picks[j]
        D, E, F, G, H, P = (getattr(k, p)[n, i] for p in "DEFGHP")
        for line, (p, q) in zip(links, ((A, D), (B, F), (D, E), (D, G), (E, F), (G, H), (C, H), (G, P))):
            line.set_data([p.real, q.real], [p.imag, q.imag])
        trace.set_data(k.P[n, : i + 1].real, k.P[n, : i + 1].imag)
        ax.set_title(f"crank angle {np.degrees(k.theta3[n, i]):.0f}°", fontsize=9)
        return [*links, trace]

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps))
    plt.close(fig)


def pair_plot(front: pd.DataFrame, marks: pd.DataFrame | None = None, goals: Goals = Goals()):
    """f1..f5 over the combined front, coloured by algorithm; ``marks`` (rows with a ``label``
    column and f1..f5) drawn on top: the paper's design, the baseline, the recommended design.
    One legend, in the empty upper right of the corner plot; goals (f = 0) as thin lines."""
    import seaborn as sns

    cols = F_COLUMNS
    labels = obj_labels(goals)
    # seaborn lays its grid out itself (tight_layout, twice): its figure is made without the
    # style's constrained layout, which tight_layout would replace with a warning ("The figure
    # layout has changed to tight")
    with plt.rc_context({"figure.constrained_layout.use": False}):
        g = sns.pairplot(
            front,
            vars=cols,
            hue="algorithm",
            hue_order=sorted(front["algorithm"].unique()),
            corner=True,
            plot_kws={"s": 8, "alpha": 0.5},
            diag_kind="hist",
            height=1.8,
        )
    handles = list(g._legend_data.values())
    names = list(g._legend_data.keys())
    if g._legend is not None:
        g._legend.remove()
    for i in range(len(cols)):
        for j in range(i):
            g.axes[i, j].axvline(0, color="0.4", lw=0.5, ls=":")
            g.axes[i, j].axhline(0, color="0.4", lw=0.5, ls=":")
    if marks is not None:
        styles = ["*", "X", "P", "D"]
        for (_, row), marker in zip(marks.iterrows(), styles):
            for i, yi in enumerate(cols):
                for j, xj in enumerate(cols[:i]):
                    g.axes[i, j].scatter(row[xj], row[yi], marker=marker, s=60, color="k", zorder=3)
            handles.append(plt.Line2D([], [], marker=marker, color="k", ls="", ms=8))
            names.append(str(row["label"]))
    handles.append(plt.Line2D([], [], color="0.4", lw=0.5, ls=":"))
    names.append("goal (f = 0)")
    g.figure.legend(handles, names, loc="upper right", bbox_to_anchor=(0.95, 0.95), fontsize=8, frameon=False)
    for i, yi in enumerate(cols):
        for j, xj in enumerate(cols[: i + 1]):
            ax = g.axes[i, j]
            if ax is not None:
                ax.set_xlabel(labels[xj] if i == len(cols) - 1 else "", fontsize=8)
                ax.set_ylabel(labels[yi] if j == 0 else "", fontsize=8)
                ax.tick_params(labelsize=7)
    return g.figure


def parallel_coordinates(front: pd.DataFrame, columns: list[str], goals: dict[str, float] | None = None):
    """Parallel coordinates of the front, each axis scaled to its own range, the range printed
    at the axis' ends; goals drawn as black marks. The objectives f1..f5 and the design
    variables get a panel each (when both are given), so that every label has room."""
    objectives = [c for c in columns if c.startswith("f") and c[1:].isdigit()]
    groups = [g for g in (objectives, [c for c in columns if c not in objectives]) if g]
    widths = [max(len(g), 4) for g in groups]
    fig, axes = plt.subplots(
        1, len(groups), figsize=(10.0, 4.2), gridspec_kw={"width_ratios": widths}, squeeze=False
    )
    algos = sorted(front["algorithm"].unique())
    colors = dict(zip(algos, ["tab:blue", "tab:orange", "tab:green", "tab:purple"]))
    for ax, cols in zip(axes.flat, groups):
        data = front[cols].to_numpy(dtype=float)
        lo, hi = np.nanmin(data, axis=0), np.nanmax(data, axis=0)
        span = np.where(hi > lo, hi - lo, 1.0)
        norm = (data - lo) / span
        x = np.arange(len(cols))
        for algo in algos:
            rows = (front["algorithm"] == algo).to_numpy()
            ax.plot(x, norm[rows].T, color=colors[algo], alpha=0.3, lw=0.6)
        for j in x:
            ax.axvline(j, color="0.3", lw=0.6)
            ax.text(j, 1.02, f"{hi[j]:.3g}", ha="center", va="bottom", fontsize=6.5)
            ax.text(j, -0.02, f"{lo[j]:.3g}", ha="center", va="top", fontsize=6.5)
        if goals:
            for j, c in enumerate(cols):
                if c in goals:
                    ax.plot(j, (goals[c] - lo[j]) / span[j], "k_", ms=14, mew=2, zorder=3)
        ax.set_xticks(x)
        ax.set_xticklabels(cols, fontsize=7.5, rotation=45, ha="right", rotation_mode="anchor")
        ax.set_xlim(-0.5, len(cols) - 0.5)
        ax.set_ylim(-0.12, 1.12)
        ax.set_yticks([])
        ax.grid(False)
        ax.spines["left"].set_visible(False)
    handles = [plt.Line2D([], [], color=colors[a]) for a in algos]
    names = [str(a) for a in algos]
    if goals:
        handles.append(plt.Line2D([], [], color="k", marker="_", ls="", ms=10, mew=2))
        names.append("goal (f = 0)")
    fig.legend(handles, names, loc="outside upper center", ncol=len(names), fontsize=8)
    fig.supylabel("position within each column's range (its min and max printed) [-]", fontsize=8)
    return fig


def convergence(history: pd.DataFrame, ax=None, indicator: str = "hv_beyond_paper"):
    """An archive indicator (default: the hypervolume beyond paper-x, ``study.search.indicators``) against
    evaluations per algorithm over the whole run, the DE phase included: median and the spread
    (min..max) over seeds. Measured on each run's archive, so it never falls."""
    fig, ax = _axes(ax, (5.5, 3.6))
    history = history.dropna(subset=[indicator])
    for algo, h in history.groupby("algorithm"):
        grid = np.linspace(h["evaluations"].min(), h["evaluations"].max(), 100)
        curves = []
        for _, r in h.groupby("seed"):
            r = r.sort_values("evaluations")
            curves.append(np.interp(grid, r["evaluations"], r[indicator]))
        curves = np.array(curves)
        line = ax.plot(grid, np.median(curves, axis=0), label=f"{algo} (median of {len(curves)} seeds)")
        ax.fill_between(grid, curves.min(axis=0), curves.max(axis=0), color=line[0].get_color(), alpha=0.2)
    ax.set_xlabel("evaluations [-]")
    ax.set_ylabel(f"archive's {indicator} [-]")
    ax.legend(fontsize=7)
    return fig


def evaluations_to_first(runs: pd.DataFrame, ax=None):
    """Evaluations each run needed to find its first design better than the paper's in all five
    objectives and its first meeting all goals (missing: never found)."""
    fig, ax = _axes(ax, (5.5, 3.2))
    labels = [f"{a} {s}" for a, s in zip(runs["algorithm"], runs["seed"])]
    x = np.arange(len(runs))
    bars = (
        (-0.2, "evaluations_to_first_dominating_paper", "first better than the paper"),
        (0.2, "evaluations_to_first_meeting_all_goals", "first meeting all goals"),
    )
    for off, col, name in bars:
        vals = runs[col].astype(float).to_numpy()
        ax.bar(x + off, np.nan_to_num(vals, nan=0.0), width=0.4, label=name)
        for xi, v in zip(x, vals):
            if not np.isfinite(v):
                ax.text(xi + off, 0, "never", rotation=90, ha="center", va="bottom", fontsize=7)
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=45, ha="right", fontsize=7)
    ax.set_ylim(bottom=0)  # counts: no negative axis when no run found one
    ax.set_ylabel("evaluations [-]")
    ax.legend(fontsize=7)
    return fig


def tornado(local: pd.DataFrame, objectives: list[str], ax=None):
    """Normalised local sensitivities: the linearised change of each objective across each
    parameter's whole bound range, divided by the largest for that objective. [-]"""
    fig, ax = _axes(ax, (7.0, 4.6))
    params = local["parameter"].tolist()
    y = np.arange(len(params))
    h = 0.8 / len(objectives)
    for k, f in enumerate(objectives):
        v = local[f"range_{f}"].to_numpy(dtype=float)
        scale = np.nanmax(np.abs(v)) or 1.0
        ax.barh(y + (k - len(objectives) / 2) * h, v / scale, height=h, label=f)
    ax.set_yticks(y)
    ax.set_yticklabels(params, fontsize=7)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_xlabel("change across the bound range, normalised per objective [-]")
    ax.legend(fontsize=7, ncol=5, loc="lower right")
    return fig


def sweep_curves(sweeps: pd.DataFrame, objectives: list[str]):
    """f1..f5 against each swept parameter (one panel per parameter); goals (f = 0) dashed."""
    params = list(dict.fromkeys(sweeps["parameter"]))
    ncol = 5
    nrow = int(np.ceil(len(params) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(12, 2.3 * nrow), squeeze=False)
    for ax, p in zip(axes.flat, params):
        g = sweeps[sweeps["parameter"] == p]
        for f in objectives:
            ax.plot(g["value"], g[f], lw=1.0, label=f)
        ax.axhline(0, color="k", lw=0.6, ls="--")
        bad = g[~g["assemblable"]]
        if len(bad):
            ax.plot(
                bad["value"],
                np.zeros(len(bad)),
                "x",
                color="firebrick",
                ms=4,
                label="not assemblable",
            )
        ax.set_xlabel(p, fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(params) :]:
        ax.axis("off")
    axes.flat[0].set_ylabel("f [mm or deg]", fontsize=7)
    axes.flat[0].legend(fontsize=6)
    return fig


def tolerance_histograms(mc: pd.DataFrame, metrics: list[str]):
    """Histograms of metrics over the tolerance samples."""
    fig, axes = plt.subplots(1, len(metrics), figsize=(3 * len(metrics), 2.6), squeeze=False)
    for ax, m in zip(axes.flat, metrics):
        ax.hist(mc[m], bins=30, color="tab:blue", alpha=0.8)
        ax.set_xlabel(m, fontsize=8)
        ax.set_ylabel("samples [-]", fontsize=8)
    return fig


def sobol_bars(sb: pd.DataFrame):
    """Sobol first- and total-order indices with confidence intervals, one panel per output."""
    outs = list(dict.fromkeys(sb["output"]))
    fig, axes = plt.subplots(1, len(outs), figsize=(2.4 * len(outs), 4.2), sharey=True, squeeze=False)
    for ax, o in zip(axes.flat, outs):
        g = sb[sb["output"] == o]
        y = np.arange(len(g))
        ax.barh(y - 0.2, g["S1"], height=0.4, xerr=g["S1_conf"], label="first order", color="tab:blue")
        ax.barh(y + 0.2, g["ST"], height=0.4, xerr=g["ST_conf"], label="total order", color="tab:orange")
        ax.set_yticks(y)
        ax.set_yticklabels(g["parameter"], fontsize=7)
        ax.set_title(o, fontsize=8)
        ax.set_xlabel("index [-]", fontsize=7)
    axes.flat[0].legend(fontsize=6)
    return fig


def planting_stage(stages: dict[str, pd.DataFrame]):
    """The planting stage of several designs side by side (issue 11 item 7): the swing angle psi
    against the crank angle from each design's lowest point a (left), and the absolute path of P
    near a, relative to a (right), the planting stage drawn bold.

    ``stages`` maps a label to a table with ``crank_from_lowest_deg``, ``psi_deg``, ``x_rel_mm``,
    ``y_rel_mm`` and ``planting`` (bool: inside the design's planting window). [deg, mm]
    """
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.0))
    colors = ["k", "tab:red", "tab:blue", "tab:green"]
    for (label, t), color in zip(stages.items(), colors):
        p = t[t["planting"]]
        ax1.plot(p["crank_from_lowest_deg"], p["psi_deg"], color=color, lw=1.6, label=label)
        ax2.plot(t["x_rel_mm"], t["y_rel_mm"], color=color, lw=0.6, alpha=0.6)
        ax2.plot(p["x_rel_mm"], p["y_rel_mm"], color=color, lw=2.0, label=f"{label}: planting stage")
    for y in (-3.0, 3.0):
        ax1.axhline(y, color="grey", lw=0.6, ls=":")
    ax1.axvline(0.0, color="grey", lw=0.6)
    ax1.set_xlabel("crank angle from the lowest point a [deg]")
    ax1.set_ylabel("swing angle ψ [deg]")
    ax1.set_title("swing angle while planting", fontsize=9)
    ax1.legend(fontsize=7)
    ax2.set_xlabel("X_P - X_P(a) [mm]")
    ax2.set_ylabel("Y_P - Y_P(a) [mm]")
    ax2.set_title("path of the duckbill's tip near the lowest point", fontsize=9)
    ax2.set_ylim(bottom=-2.0)
    ax2.legend(fontsize=7, loc="upper right")
    return fig


def drive_torque(curves: pd.DataFrame, title: str = "drive torque", ax=None):
    """Drive torque T_AD + T_BF over the crank cycle, one line per planting rate.

    Parameters
    ----------
    curves : DataFrame
        ``rate_per_min``, ``crank_deg``, ``drive_torque_N_m``
        (``study.documents.sections.kinetostatics.curves``).
        [plants/min, deg, N m]
    """
    fig, ax = _axes(ax)
    for rate, c in curves.groupby("rate_per_min"):
        ax.plot(c["crank_deg"], c["drive_torque_N_m"], label=f"{rate:g} plants/min")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("crank angle theta3 [deg]")
    ax.set_ylabel("drive torque T_AD + T_BF [N m]")
    ax.set_xlim(0, 360)
    ax.set_title(title)
    ax.legend()
    return fig


def shaking_polar(curves: pd.DataFrame, title: str = "shaking force"):
    """The shaking force on the frame over the cycle as a polar curve (its tip traced in the
    plane, as balancing studies draw it), one curve per planting rate. [N]"""
    fig, ax = plt.subplots(figsize=(4.5, 4.5), subplot_kw={"projection": "polar"})
    for rate, c in curves.groupby("rate_per_min"):
        z = c["shaking_x_N"].to_numpy() + 1j * c["shaking_y_N"].to_numpy()
        ax.plot(np.append(np.angle(z), np.angle(z[0])), np.append(np.abs(z), np.abs(z[0])),
                label=f"{rate:g} plants/min")  # fmt: skip
    ax.set_title(f"{title} [N]")
    ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.15), fontsize="small")
    return fig


def rate_peaks(rates: pd.DataFrame):
    """Peak drive torque [N m], peak drive power [W] and largest pin force [N] against the
    planting rate [plants/min], one line per design
    (``study.documents.sections.kinetostatics.rate_table``)."""
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.6), layout="constrained")
    for ax, col in zip(axes, (DRIVE_TORQUE_PEAK, "drive_power_peak_W", PIN_FORCE_PEAK)):
        for name, r in rates.groupby("design", sort=False):
            ax.plot(r["rate_per_min"], r[col], marker="o", ms=3, label=name)
        ax.set_xlabel("planting rate [plants/min]")
        ax.set_ylabel(heading(col))
    axes[0].legend()
    return fig


def torque_tradeoff(front: pd.DataFrame, torque_paper: float, ax=None):
    """Path height against peak drive torque over a front's accepted designs, paper-x's torque
    marked. [N m, mm]"""
    fig, ax = _axes(ax)
    acc = front[front["accepted"]] if "accepted" in front else front
    ax.scatter(acc[DRIVE_TORQUE_PEAK], acc["height_mm"], s=3, alpha=0.3, color="C0",
               label="accepted designs")  # fmt: skip
    if "beats_paper_everywhere" in acc:
        best = acc[acc["beats_paper_everywhere"]]
        ax.scatter(best[DRIVE_TORQUE_PEAK], best["height_mm"], s=8, color="C3",
                   label="beat paper-x everywhere")  # fmt: skip
    ax.axvline(torque_paper, color="0.3", ls="--", lw=1.0, label="paper-x's peak")
    ax.set_xlabel(heading(DRIVE_TORQUE_PEAK))
    ax.set_ylabel(heading("height_mm"))
    ax.legend(fontsize="small")
    return fig


def spacing_curves(curves: pd.DataFrame):
    """Hole width [mm] and |vx| at the lowest point [m/s] against the plant spacing [mm], one
    colour per design, solid fixed and dashed re-tuned, the limits marked
    (``study.documents.sections.spacing.curves``)."""
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 3.8), layout="constrained")
    for k, (name, g) in enumerate(curves.groupby("design", sort=False)):
        for setting, ls in (("fixed", "-"), ("re-tuned", "--")):
            r = g[g["setting"] == setting]
            label = f"{name}, {setting}"
            axes[0].plot(r["spacing_mm"], r[HOLE_WIDTH], ls=ls, color=f"C{k}", marker="o", ms=3,
                         label=label)  # fmt: skip
            axes[1].plot(r["spacing_mm"], r["abs_vx_at_lowest_m_s"], ls=ls, color=f"C{k}", marker="o", ms=3,
                         label=label)  # fmt: skip
    first = curves[curves["design"] == curves["design"].iloc[0]]
    first = first[first["setting"] == "fixed"]
    axes[1].plot(first["spacing_mm"], first["vx_limit_m_s"], color="0.3", ls=":", lw=1.0, label="limit")
    axes[0].plot(first["spacing_mm"], first["hole_limit_mm"], color="0.3", ls=":", lw=1.0, label="limit")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("plant spacing [mm]")
    axes[0].set_ylabel(heading(HOLE_WIDTH))
    axes[1].set_xlabel("plant spacing [mm]")
    axes[1].set_ylabel("|vx| at the lowest point [m/s]")
    axes[0].legend(fontsize="small")
    return fig


def spacing_ranges(widths: dict[str, pd.Series]):
    """Histogram of the widths of the accepted spacing intervals [mm], one per study."""
    fig, ax = _axes(None)
    for name, w in widths.items():
        if len(w):
            ax.hist(w, bins=40, alpha=0.5, label=f"{name} study")
    ax.set_xlabel("width of the accepted spacing interval [mm]")
    ax.set_ylabel("accepted designs")
    if any(len(w) for w in widths.values()):
        ax.legend(fontsize="small")
    return fig
