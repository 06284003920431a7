"""Sets of designs across runs: the global Pareto front of a study (issue 11 item 3).

Each run keeps an archive of every non-dominated feasible design it saw. The study's **global
Pareto front** is the non-dominated set of the union of all its runs' archives, in f1..f5: the
headline counts are taken from it but one, the designs beating paper-x everywhere, counted in the
**everywhere front**, the same union of the runs' ``everywhere/`` files (a run's five-objective
archive can push them out). A design found by several runs (equal f1..f5) appears once, with the
runs that found it.

Pure pandas/numpy on frames already read: no I/O here. The test of "no worse than paper-x"
on the kernel's metrics, which the search uses, is ``study.search.pareto``.
"""

from __future__ import annotations

import moocore
import pandas as pd

from study.model.records import F_COLS
from study.search.pareto import EVERYWHERE, tie


def run_label(algorithm: str, seed: int) -> str:
    """How a run is named in ``found_by``: ``nsga2/3``."""
    return f"{algorithm}/{int(seed)}"


def global_front(archives: pd.DataFrame) -> pd.DataFrame:
    """The non-dominated set (in f1..f5) of the union of runs' archives.

    Parameters
    ----------
    archives : DataFrame
        Rows of every run's archive with columns ``algorithm``, ``seed``, f1..f5 and the rest.

    Returns
    -------
    DataFrame
        One row per distinct non-dominated objective vector, the first finder's row (runs in
        (algorithm, seed) order), with ``found_by`` (the runs that hold it, ``"nsga2/1 nsga3/4"``)
        and ``n_runs``; sorted by f1..f5.
    """
    if archives.empty:
        return archives.assign(found_by=pd.Series(dtype=str), n_runs=pd.Series(dtype=int))
    df = archives.copy()
    df["algorithm"] = df["algorithm"].astype(str)
    df["seed"] = df["seed"].astype(int)
    df = df.sort_values(["algorithm", "seed"], kind="stable").reset_index(drop=True)
    F = df[F_COLS].to_numpy(dtype=float)
    keep = moocore.is_nondominated(F, keep_weakly=True)  # duplicates of a front point all kept
    nd = df[keep].copy()
    nd["found_by"] = [run_label(a, s) for a, s in zip(nd["algorithm"], nd["seed"])]
    shared = nd.duplicated(F_COLS, keep=False).to_numpy()  # found more than once: few rows
    if shared.any():
        runs = nd[shared].groupby(F_COLS, sort=False)["found_by"]
        nd.loc[shared, "found_by"] = runs.transform(lambda r: " ".join(dict.fromkeys(r)))
    nd = nd[~nd.duplicated(F_COLS, keep="first")]
    nd["n_runs"] = nd["found_by"].str.count(" ") + 1
    return nd.sort_values(F_COLS, kind="stable").reset_index(drop=True)


def no_worse_everywhere(df: pd.DataFrame, ref: pd.Series | dict) -> pd.Series:
    """Rows no worse than ``ref`` (paper-x's row) in every metric of ``EVERYWHERE``, ties within
    the stated tolerances counting as no worse. [bool]"""
    ok = pd.Series(True, index=df.index)
    for col, (better, t, kind) in EVERYWHERE.items():
        v = df["vx_at_lowest_m_s"].abs() if col == "abs_vx_at_lowest_m_s" else df[col]
        r = abs(ref["vx_at_lowest_m_s"]) if col == "abs_vx_at_lowest_m_s" else ref[col]
        t = tie(r, t, kind)
        ok &= (v <= r + t) if better == "lower" else (v >= r - t)
    return ok
