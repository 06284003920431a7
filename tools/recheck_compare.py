"""Recompute the comparison's statistics from ``runs.parquet`` alone, independently of
``study.experiments.compare_stats``, and check them against the stored ``pairs.parquet``.

Usage: ``python tools/recheck_compare.py [DATA/compare]`` (default ``data/compare``); exit 1 when
a value disagrees.

Independent of the package's code: the Mann-Whitney U p-value from the rank sum with the normal
approximation, its tie correction and continuity correction written out here (what
``scipy.stats.mannwhitneyu`` does for samples above 8 or with ties; exact for smaller samples
without ties, then scipy's exact distribution is used), Holm's correction by its definition in a
loop, Vargha-Delaney A12 from the rank sum (A12 = (R1 / m - (m + 1) / 2) / n), and a missing
value counted as the worst of its indicator. Only ``scipy.stats.rankdata`` and the normal
distribution come from scipy.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu, norm, rankdata

BETTER = {"hv_beyond_paper": "larger", "hv_beyond_union_nadir": "larger", "igd_plus": "smaller",
          "closest_to_goals": "smaller"}  # fmt: skip


def filled(v: pd.Series, better: str) -> np.ndarray:
    x = v.to_numpy(dtype=float).copy()
    x[np.isnan(x)] = math.inf if better == "smaller" else -math.inf
    return x


def u_test(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(two-sided p, A12 of x over y) from the ranks of the pooled sample."""
    m, n = len(x), len(y)
    both = np.concatenate([x, y])
    finite = np.where(np.isfinite(both), both, np.sign(both) * 1e300)  # inf ranks as the extreme
    r = rankdata(finite)
    r1 = r[:m].sum()
    a12 = (r1 / m - (m + 1) / 2) / n
    if np.all(finite == finite[0]):
        return 1.0, a12
    u1 = r1 - m * (m + 1) / 2
    _, counts = np.unique(finite, return_counts=True)
    ties = (counts > 1).any()
    if max(m, n) <= 8 and not ties:  # scipy's exact branch
        return float(mannwhitneyu(x, y, method="exact").pvalue), a12
    N = m + n
    sigma = math.sqrt(m * n / 12 * ((N + 1) - ((counts**3 - counts).sum()) / (N * (N - 1))))
    u = max(u1, m * n - u1)
    z = (u - m * n / 2 - 0.5) / sigma
    return float(min(1.0, 2 * norm.sf(z))), a12


def holm(p: list[float]) -> list[float]:
    order = sorted(range(len(p)), key=lambda i: p[i])
    out, running = [0.0] * len(p), 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (len(p) - k) * p[i]))
        out[i] = running
    return out


def main(folder: Path) -> int:
    runs = pd.read_parquet(folder / "runs.parquet")
    stored = pd.read_parquet(folder / "pairs.parquet").set_index(["study", "indicator", "default", "other"])
    bad, checked = 0, 0
    # Holm's families: per (study, indicator), both defaults' pairs in one
    for (study, ind), fam in stored.groupby(level=["study", "indicator"], sort=False):
        s = runs[runs["study"] == study]
        keys, ps, effects = [], [], []
        for key in fam.index:
            _, _, d, o = key
            x = filled(s.loc[s["algorithm"] == d, ind], BETTER[ind])
            y = filled(s.loc[s["algorithm"] == o, ind], BETTER[ind])
            p, a = u_test(x, y)
            keys.append(key), ps.append(p), effects.append(a)
        for key, p, q, a in zip(keys, ps, holm(ps), effects):
            row = stored.loc[key]
            checked += 1
            values = (("p", p, row["p"]), ("p_holm", q, row["p_holm"]), ("a12", a, row["a12"]))
            for name, mine, theirs in values:
                if not math.isclose(mine, theirs, rel_tol=1e-9, abs_tol=1e-12):
                    bad += 1
                    print(f"{'/'.join(map(str, key))}: {name} recomputed {mine:.6g}, stored {theirs:.6g}")
    print(f"{checked} pairs rechecked from {folder / 'runs.parquet'}: {bad} disagreements")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "data/compare")))
