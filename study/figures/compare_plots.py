"""The comparison's pictures (issues 12 and 30): attainment surfaces, EAF differences, anytime
curves, the hypervolume per run and its convergence.

Every function takes data already computed (``study.experiments.compare_stats``: attainment
surfaces and EAF differences from moocore, anytime curves from the runs' history) and returns
the figure; objectives on the axes in their units (f1, f2, f3 in mm; f4, f5 in deg).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

#: the objectives' axis labels [mm, mm, mm, deg, deg]
F_LABELS = ("f1 [mm]", "f2 [mm]", "f3 [mm]", "f4 [deg]", "f5 [deg]")


def _staircase(points: np.ndarray, upper: np.ndarray):
    """The x, y of a minimisation attainment surface's staircase, closed at ``upper``."""
    p = points[np.argsort(points[:, 0], kind="stable")]
    xs, ys = [p[0, 0]], [upper[1]]
    for k, (x, y) in enumerate(p):
        xs += [x, p[k + 1, 0] if k + 1 < len(p) else upper[0]]
        ys += [y, y]
    return xs, ys


def attainment_figure(surfaces: dict, pairs, box: dict, title: str = ""):
    """Median attainment surface of each algorithm, one panel per pair of objectives.

    Parameters
    ----------
    surfaces : dict
        ``{algorithm: {pair: array (K, 2)}}``, pair a tuple of 0-based objective indices.
        [objective units]
    pairs : sequence of (int, int)
    box : dict
        ``reference`` and ``ideal`` (5,) of the indicators' box: the panels' limits.
        [mm, mm, mm, deg, deg]
    """
    fig, axes = plt.subplots(
        1, len(pairs), figsize=(4.2 * len(pairs), 3.8), squeeze=False, layout="constrained"
    )
    ref, ideal = np.asarray(box["reference"], float), np.asarray(box["ideal"], float)
    for ax, (i, j) in zip(axes[0], pairs):
        for k, (name, by_pair) in enumerate(surfaces.items()):
            pts = np.asarray(by_pair.get((i, j), np.empty((0, 2))))
            if len(pts):
                xs, ys = _staircase(pts, ref[[i, j]])
                ax.plot(xs, ys, lw=2 if name.startswith("default") else 1, label=name, color=f"C{k % 10}")
        ax.set_xlim(ideal[i], ref[i])
        ax.set_ylim(ideal[j], ref[j])
        ax.set_xlabel(F_LABELS[i])
        ax.set_ylabel(F_LABELS[j])
    axes[0][0].legend(fontsize=6)
    fig.suptitle(title or "median attainment surfaces (50 % of the runs attain the region below)")
    return fig


def eafdiff_figure(diffs: dict, pairs, box: dict, names: tuple[str, str], title: str = ""):
    """EAF differences of two algorithms, one panel per pair of objectives: each rectangle
    coloured by (runs of a - runs of b attaining it) / runs, red where a attains it more often.

    ``diffs`` is ``{pair: array (R, 5)}`` of ``compare_stats.eaf_difference`` (x1, y1, x2, y2,
    difference in [-1, 1]); unbounded rectangles are clipped at the box."""
    from matplotlib.colors import Normalize
    from matplotlib.patches import Rectangle

    fig, axes = plt.subplots(
        1, len(pairs), figsize=(4.2 * len(pairs), 3.8), squeeze=False, layout="constrained"
    )
    ref, ideal = np.asarray(box["reference"], float), np.asarray(box["ideal"], float)
    norm, cmap = Normalize(-1, 1), plt.get_cmap("RdBu_r")
    for ax, (i, j) in zip(axes[0], pairs):
        drawn = 0
        for x1, y1, x2, y2, d in np.asarray(diffs.get((i, j), np.empty((0, 5)))):
            if d == 0:
                continue
            x2, y2 = min(x2, ref[i]), min(y2, ref[j])
            if x2 > x1 and y2 > y1:
                ax.add_patch(Rectangle((x1, y1), x2 - x1, y2 - y1, color=cmap(norm(d)), lw=0))
                drawn += 1
        if not drawn:  # an empty panel is an answer, not a missing picture
            ax.text(0.5, 0.5, "no difference in this box", transform=ax.transAxes, ha="center", va="center")
        ax.set_xlim(ideal[i], ref[i])
        ax.set_ylim(ideal[j], ref[j])
        ax.set_xlabel(F_LABELS[i])
        ax.set_ylabel(F_LABELS[j])
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=axes[0].tolist(), label=f"share of runs: {names[0]} minus {names[1]}")
    fig.suptitle(title or f"EAF difference {names[0]} - {names[1]} (red: {names[0]} attains more often)")
    return fig


def anytime_figure(curves: pd.DataFrame, indicator: str = "hv_beyond_paper", title: str = ""):
    """Anytime curves: the median over the seeds against evaluations, one line per algorithm,
    the interquartile band shaded (``compare_stats.anytime``'s columns)."""
    fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    for k, (name, g) in enumerate(curves.groupby("algorithm", sort=False)):
        color = f"C{k % 10}"
        ax.plot(
            g["evaluations"], g["median"], color=color, label=name, lw=2 if name.startswith("default") else 1
        )
        ax.fill_between(g["evaluations"], g["q25"], g["q75"], color=color, alpha=0.15, lw=0)
    ax.set_xlabel("evaluations [-]")
    ax.set_ylabel(f"archive {indicator} [-]")
    ax.set_title(title or f"{indicator} against evaluations: median and interquartile band over the seeds")
    ax.legend(fontsize=6, ncol=3)
    return fig


def plot_hv_boxes(runs: pd.DataFrame, study: str, algorithms, ax=None):
    """Box plot of hv_beyond_paper per algorithm over the seeds, points overlaid, the algorithms
    in the order of ``algorithms``. Returns the figure."""
    r = runs[runs["study"] == study]
    algs = [a for a in algorithms if a in set(r["algorithm"])]
    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    else:
        fig = ax.figure
    data = [r.loc[r["algorithm"] == a, "hv_beyond_paper"].to_numpy() for a in algs]
    ax.boxplot(data, showfliers=False)
    for k, d in enumerate(data):
        ax.plot(np.full(len(d), k + 1) + np.linspace(-0.1, 0.1, len(d)), d, "o", ms=3, color="k", alpha=0.6)
    ax.set_xticks(range(1, len(algs) + 1), algs, rotation=30, ha="right")
    ax.set_ylabel("hv_beyond_paper [-] (share of the box paper-x .. ideal)")
    ax.set_title(f"{study}: archive hypervolume beyond paper-x per run, equal budget")
    return fig


def plot_convergence(history: pd.DataFrame, study: str, algorithms, defaults=(), ax=None):
    """The archive's hv_beyond_paper over evaluations, median over seeds per algorithm in the
    order of ``algorithms``, the ``defaults`` drawn bold (never falls within a run: it is
    measured on the archive). Returns the figure."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    else:
        fig = ax.figure
    h = history[history["study"] == study] if len(history) else history
    for a in [a for a in algorithms if len(h) and a in set(h["algorithm"]) and a != "goal-attainment"]:
        g = h[h["algorithm"] == a]
        grid = np.linspace(0, g["evaluations"].max(), 60)
        curves = []
        for _, run in g.groupby("seed"):
            run = run.sort_values("evaluations")
            idx = np.searchsorted(run["evaluations"].to_numpy(), grid, side="right") - 1
            vals = np.where(idx >= 0, run["hv_beyond_paper"].to_numpy()[np.maximum(idx, 0)], 0.0)
            curves.append(vals)
        ax.plot(grid, np.median(curves, axis=0), label=a, lw=2 if a in defaults else 1)
    ax.set_xlabel("evaluations [-]")
    ax.set_ylabel("archive hv_beyond_paper [-]")
    ax.set_title(f"{study}: convergence on the archive (median over seeds)")
    ax.legend(fontsize=7, ncol=2)
    return fig
