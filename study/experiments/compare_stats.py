"""The comparison's statistics (issue 30): pure functions of ``runs.parquet`` and of archives.

For every pair (default, other) of a study and every indicator of :data:`BETTER`:

- the two-sided Mann-Whitney U test (``scipy.stats.mannwhitneyu``, its default method: exact
  for small samples without ties, else the normal approximation with the tie correction);
- Holm's step-down correction of those p-values over all pairs (default, other) of the study
  for that indicator (one family per study and indicator, both defaults' pairs in it);
- the Vargha-Delaney A12 of the default over the other, P(X > Y) + P(X = Y) / 2;
- a verdict at ``alpha``: "better", "worse" (the default against the other, in the indicator's
  direction of better) or "no significant difference" (Holm-adjusted p >= alpha).

A missing value (an empty archive has no IGD+ and no closest_to_goals) counts as the worst
value of its indicator, never as a dropped run: a run that found no feasible design has lost.

Also here, because the report and any recomputation need the same numbers: the summary
(medians, quartiles and the tests per algorithm), IGD+ against the union of the runs' archives,
the hypervolume from the union's reference point (the engineering study's headline indicator)
and the empirical attainment functions of pairs of objectives (moocore). Everything here works
on stored runs and is outside a run's identity (``identity.COMPARE_CODE``): a change here runs
nothing again.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.config import COMPARE_DEFAULTS

#: the direction of "better" of each indicator the statistics test
BETTER = {
    "hv_beyond_paper": "larger",
    "hv_beyond_union_nadir": "larger",
    "igd_plus": "smaller",
    "closest_to_goals": "smaller",
}
ALPHA = 0.05  #: significance level of the verdicts, after Holm's correction [-]
VERDICTS = ("better", "worse", "no significant difference")


# ---------------------------------------------------------------- tests and effect sizes


def holm(p) -> np.ndarray:
    """Holm's step-down adjusted p-values, in the order given; NaN stays NaN and is not counted.

    With the m finite p-values sorted, p_(1) <= ... <= p_(m):
    adj_(i) = max_{j <= i} min(1, (m - j + 1) p_(j)).  (Holm 1979) [-]
    """
    p = np.asarray(p, dtype=float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    if np.any((p[ok] < 0) | (p[ok] > 1)):
        bad = p[ok][(p[ok] < 0) | (p[ok] > 1)][0]
        raise InputError(f"p-value {bad} must lie in [0, 1]")
    order = ok[np.argsort(p[ok], kind="stable")]
    m = len(order)
    stepped = np.minimum(1.0, (m - np.arange(m)) * p[order])
    out[order] = np.maximum.accumulate(stepped)
    return out


def a12(x, y) -> float:
    """Vargha-Delaney A12: P(X > Y) + P(X = Y) / 2 over all pairs of a value of ``x`` and one of
    ``y`` (ties count half); 0.5 no difference, 0.71 / 0.64 / 0.56 large / medium / small
    effects (Vargha and Delaney 2000). NaN for an empty sample. [-]"""
    x, y = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if not len(x) or not len(y):
        return float("nan")
    gt = (x[:, None] > y[None, :]).sum()
    eq = (x[:, None] == y[None, :]).sum()
    return float((gt + 0.5 * eq) / (len(x) * len(y)))


def mann_whitney_p(x, y) -> float:
    """Two-sided Mann-Whitney U p-value (scipy); 1 when every value of both samples is the same
    (no ranking at all), NaN for an empty sample. [-]"""
    from scipy.stats import mannwhitneyu

    x, y = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if not len(x) or not len(y):
        return float("nan")
    both = np.concatenate([x, y])
    if np.all(both == both[0]):
        return 1.0
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def worst_filled(values, better: str) -> np.ndarray:
    """The values with NaN replaced by the worst value there can be (+inf when smaller is better,
    -inf when larger is): a run without a value has lost on that indicator."""
    if better not in ("larger", "smaller"):
        raise InputError(f"better = {better!r} must be 'larger' or 'smaller'")
    v = np.asarray(values, dtype=float).copy()
    v[np.isnan(v)] = np.inf if better == "smaller" else -np.inf
    return v


def verdict(p_adjusted: float, a12_default: float, better: str, alpha: float = ALPHA) -> str:
    """The verdict of the default against the other: "better", "worse" or "no significant difference"."""
    if not np.isfinite(p_adjusted) or p_adjusted >= alpha or a12_default == 0.5:
        return VERDICTS[2]
    default_larger = a12_default > 0.5
    return VERDICTS[0] if default_larger == (better == "larger") else VERDICTS[1]


def pairwise(runs: pd.DataFrame, defaults, indicators=tuple(BETTER), alpha: float = ALPHA) -> pd.DataFrame:
    """One row per (study, indicator, default, other): medians, U test, Holm, A12 and verdict.

    ``a12`` is the default's A12 over the other (P(default > other) + ties / 2);
    ``a12_better`` the probability that the default is the better one (``a12`` where larger is
    better, 1 - ``a12`` where smaller is). ``p`` is the raw two-sided Mann-Whitney p-value,
    ``p_holm`` Holm's adjustment over the study's pairs of that indicator.
    """
    rows = []
    for study, s in runs.groupby("study", sort=False):
        algorithms = list(dict.fromkeys(s["algorithm"]))
        for ind in [i for i in indicators if i in s]:
            better = BETTER[ind]
            family = []
            for d in [d for d in defaults if d in algorithms]:
                x = worst_filled(s.loc[s["algorithm"] == d, ind], better)
                for o in [a for a in algorithms if a != d]:
                    y = worst_filled(s.loc[s["algorithm"] == o, ind], better)
                    a = a12(x, y)
                    family.append({
                        "study": study, "indicator": ind, "better": better, "default": d, "other": o,
                        "n_default": len(x), "n_other": len(y),
                        "median_default": float(np.median(x)), "median_other": float(np.median(y)),
                        "p": mann_whitney_p(x, y), "a12": a,
                        "a12_better": a if better == "larger" else 1.0 - a,
                    })  # fmt: skip
            if not family:
                continue
            adj = holm([r["p"] for r in family])
            for r, q in zip(family, adj):
                r["p_holm"] = float(q)
                r["verdict"] = verdict(q, r["a12"], better, alpha)
            rows += family
    cols = ["study", "indicator", "better", "default", "other", "n_default", "n_other", "median_default",
            "median_other", "p", "p_holm", "a12", "a12_better", "verdict"]  # fmt: skip
    return pd.DataFrame(rows, columns=cols)


#: the indicators of the summary's medians and quartiles
SUMMARY_INDICATORS = (
    "hv_beyond_paper", "hv_beyond_goals", "hv_beyond_union_nadir", "igd_plus", "closest_to_goals",
)  # fmt: skip


def statistics(runs: pd.DataFrame, indicators=SUMMARY_INDICATORS, defaults=COMPARE_DEFAULTS) -> pd.DataFrame:
    """Median, quartiles per (study, algorithm, indicator) over the runs with a value, and for the
    tested indicators (:data:`BETTER`) each algorithm against each default:

    - ``a_vs_<default>``: Vargha-Delaney A of the algorithm over the default (for IGD+ and
      closest_to_goals lower is better: A < 0.5 means the algorithm is better);
    - ``p_vs_<default>``: the two-sided Mann-Whitney U p-value (scipy);
    - ``p_holm_vs_<default>``: Holm's adjustment over the study's pairs of that indicator;
    - ``verdict_vs_<default>``: the default against the algorithm, "better", "worse" or "no
      significant difference" at 0.05 after Holm.

    A run without a value (IGD+ and closest_to_goals of an empty archive) counts as the worst in
    the tests (:func:`worst_filled`), not in the medians.
    """
    indicators = [i for i in indicators if i in runs]  # results written before an indicator existed
    pairs = pairwise(runs, defaults, [i for i in indicators if i in BETTER])
    pairs = pairs.set_index(["study", "indicator", "default", "other"])
    rows = []
    for (study, algorithm), g in runs.groupby(["study", "algorithm"], sort=False):
        for ind in indicators:
            x = g[ind].to_numpy(dtype=float)
            x = x[np.isfinite(x)]
            row = {
                "study": study,
                "algorithm": algorithm,
                "indicator": ind,
                "runs": len(x),
                "median": np.median(x) if len(x) else np.nan,
                "q25": np.quantile(x, 0.25) if len(x) else np.nan,
                "q75": np.quantile(x, 0.75) if len(x) else np.nan,
            }
            for d in defaults:
                key = d.replace("-", "_")
                if (study, ind, d, algorithm) in pairs.index:
                    pr = pairs.loc[(study, ind, d, algorithm)]
                    row[f"a_vs_{key}"] = 1.0 - pr["a12"]
                    row[f"p_vs_{key}"] = pr["p"]
                    row[f"p_holm_vs_{key}"] = pr["p_holm"]
                    row[f"verdict_vs_{key}"] = pr["verdict"]
                else:
                    y = runs.loc[(runs["study"] == study) & (runs["algorithm"] == d), ind].to_numpy(float)
                    row[f"a_vs_{key}"] = a12(x, y[np.isfinite(y)]) if algorithm != d else 0.5
                    row[f"p_vs_{key}"] = row[f"p_holm_vs_{key}"] = np.nan
                    row[f"verdict_vs_{key}"] = ""
            rows.append(row)
    out = pd.DataFrame(rows)
    out["iqr"] = out["q75"] - out["q25"]
    return out


# ---------------------------------------------------------------- the engineering headline


def union_nadir(archives, ideal, cap, margin: float = 0.1) -> np.ndarray:
    """The reference point of ``hv_beyond_union_nadir``: the componentwise worst value (nadir)
    of the non-dominated designs of the union of all archives (every run of the study), moved
    ``margin`` of its distance from ``ideal`` further out (the usual 1.1 of a normalised
    hypervolume: the designs that make the nadir have volume too, a hypervolume counts only
    designs strictly better than its reference), and capped at ``cap`` (``[history] nadir``) so
    that one far-out design cannot blow the box up. [mm, mm, mm, deg, deg] (5,)

    Why this point: every design of the union's front dominates it, so every run whose archive
    reaches that front has volume (in the engineering study few designs dominate paper-x, and
    ``hv_beyond_paper`` is 0 for most runs); it is the same point for every algorithm of the
    study. Its cost: it depends on the runs compared (as IGD+'s reference set does).
    """
    import moocore

    F = np.vstack([np.asarray(a, dtype=float).reshape(-1, 5) for a in archives] or [np.empty((0, 5))])
    cap, ideal = np.asarray(cap, dtype=float), np.asarray(ideal, dtype=float)
    if not len(F):
        return cap.copy()
    nadir = np.maximum(F[moocore.is_nondominated(F)].max(axis=0), ideal)
    return np.minimum(nadir + margin * (nadir - ideal), cap)


def hv_beyond_reference(F, reference, ideal) -> float:
    """Share of the box from ``reference`` to ``ideal`` the designs F dominate. [-] in [0, 1]"""
    from study.search.indicators import hv_in_box

    reference, ideal = np.asarray(reference, dtype=float), np.asarray(ideal, dtype=float)
    if np.any(reference <= ideal):  # a degenerate box (the union reaches the ideal corner)
        return float("nan")
    return hv_in_box(np.asarray(F, dtype=float).reshape(-1, 5), reference, ideal)


def add_igd_plus(runs: pd.DataFrame, archives: dict) -> pd.DataFrame:
    """IGD+ of every run against the non-dominated union of all runs' archives of its study, in
    the normalised box beyond paper-x (``study.search.indicators.igd_plus``); and
    ``hv_beyond_union_nadir``, the hypervolume in the box from the union's nadir (10 % beyond it,
    capped at ``[history] nadir``, :func:`union_nadir`) to the ideal corner: the indicator the
    engineering study's feasible designs reach (its headline)."""
    from study.search.indicators import igd_plus, igd_reference

    runs = runs.copy()
    runs["igd_plus"] = np.nan
    runs["hv_beyond_union_nadir"] = np.nan
    for study, g in runs.groupby("study"):
        f_paper, ideal = archives[study]["f_paper"], archives[study]["ideal"]
        parts = [archives[study]["F"][k] for k in g.index]
        union = np.vstack(parts or [np.empty((0, 5))])
        ref = igd_reference(union, f_paper, ideal)
        nadir = union_nadir(parts, ideal, archives[study]["nadir"])
        for k in g.index:
            runs.loc[k, "igd_plus"] = igd_plus(archives[study]["F"][k], ref, f_paper, ideal)
            runs.loc[k, "hv_beyond_union_nadir"] = hv_beyond_reference(archives[study]["F"][k], nadir, ideal)
        archives[study]["reference_size"] = len(ref)
        archives[study]["union_nadir"] = nadir.tolist()
    return runs


# ---------------------------------------------------------------- empirical attainment functions


def pair_sets(archives, pair: tuple[int, int], reference, ideal) -> tuple[np.ndarray, np.ndarray]:
    """Each run's archive projected onto objectives ``pair`` (0-based), clipped at ``ideal``,
    kept where it lies below ``reference`` in both (the face of the indicators' box), and filtered
    to its non-dominated points: the points and their set index (one set per run, 1-based as
    moocore numbers them). [objective units] (N, 2), (N,)"""
    import moocore

    i, j = pair
    pts, sets = [], []
    for k, F in enumerate(archives, start=1):
        F = np.asarray(F, dtype=float).reshape(-1, 5)
        P = np.maximum(F[:, [i, j]], np.asarray(ideal, dtype=float)[[i, j]])
        P = P[np.all(P < np.asarray(reference, dtype=float)[[i, j]], axis=1)]
        if len(P):
            P = P[moocore.is_nondominated(P)]
            pts.append(P)
            sets.append(np.full(len(P), k))
    if not pts:
        return np.empty((0, 2)), np.empty(0, dtype=int)
    return np.vstack(pts), np.concatenate(sets)


def _renumbered(sets) -> np.ndarray:
    """Set indices 1..k in their order (moocore numbers the sets it is given)."""
    return np.unique(np.asarray(sets), return_inverse=True)[1].ravel() + 1


def attainment_surface(points, sets, n_runs: int, percentile: float = 50.0) -> np.ndarray:
    """The ``percentile`` summary attainment surface of ``n_runs`` runs (moocore.eaf): the points
    attained by at least ceil(percentile / 100 * n_runs) of them (50: the median surface). A run
    without a point in the box counts among the ``n_runs`` (it attains nothing). (K, 2)"""
    import moocore

    if not len(points) or n_runs < 1:
        return np.empty((0, 2))
    sets = _renumbered(sets)
    present = int(sets.max())
    k = max(1, int(np.ceil(percentile / 100.0 * n_runs - 1e-9)))
    if k > present:
        return np.empty((0, 2))
    out = moocore.eaf(np.asarray(points, dtype=float), sets)
    count = np.rint(out[:, -1] * present / 100.0).astype(int)
    return out[count == k, :-1]


def eaf_difference(a_points, a_sets, b_points, b_sets, n_runs: int) -> np.ndarray:
    """EAF differences of two algorithms' runs (moocore.eafdiff, rectangles): each row x1, y1, x2,
    y2 and the number of runs of a minus runs of b that attain the rectangle, divided by
    ``n_runs`` (positive: a attains it more often), in [-1, 1]. (R, 5)"""
    import moocore

    if not len(a_points) or not len(b_points):
        return np.empty((0, 5))
    A = np.column_stack([a_points, _renumbered(a_sets)])
    B = np.column_stack([b_points, _renumbered(b_sets)])
    corner = np.unique(np.concatenate([A[:, :2], B[:, :2]]), axis=0)
    if len(corner) == 1:  # every run attains one point (the box's ideal corner where a pair lies
        # beyond its face): one rectangle from it, its runs of a minus runs of b (moocore 0.3.2
        # fails to shape its answer here)
        out = np.array([[*corner[0], np.inf, np.inf, float(A[:, -1].max() - B[:, -1].max())]])
    else:
        out = np.asarray(moocore.eafdiff(A, B, rectangles=True), dtype=float)
    out[:, -1] = out[:, -1] / n_runs
    return out


# ---------------------------------------------------------------- anytime curves


def anytime(history: pd.DataFrame, indicator: str = "hv_beyond_paper", n_points: int = 60) -> pd.DataFrame:
    """Quality against evaluations over the seeds, per (study, algorithm): on a grid of
    ``n_points`` evaluations up to the algorithm's largest, each run's last recorded value at or
    before it (0 before its first record: the archive is empty), then the median and the
    quartiles over the runs. Columns study, algorithm, evaluations, median, q25, q75, runs."""
    rows = []
    if not len(history) or indicator not in history:
        return pd.DataFrame(columns=["study", "algorithm", "evaluations", "median", "q25", "q75", "runs"])
    for (study, algorithm), g in history.groupby(["study", "algorithm"], sort=False):
        grid = np.linspace(0, g["evaluations"].max(), n_points)
        curves = []
        for _, run in g.groupby("seed"):
            run = run.sort_values("evaluations", kind="stable")
            idx = np.searchsorted(run["evaluations"].to_numpy(), grid, side="right") - 1
            values = run[indicator].to_numpy(dtype=float)
            curves.append(np.where(idx >= 0, values[np.maximum(idx, 0)], 0.0))
        c = np.array(curves)
        q25, med, q75 = np.quantile(c, [0.25, 0.5, 0.75], axis=0)
        rows += [
            {"study": study, "algorithm": algorithm, "evaluations": e, "median": m, "q25": a, "q75": b,
             "runs": len(c)}
            for e, m, a, b in zip(grid, med, q25, q75)
        ]  # fmt: skip
    return pd.DataFrame(rows)
