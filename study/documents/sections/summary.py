"""The report's opening: its title and the study in numbers, every count from a named set of
stored designs: the global fronts and the everywhere fronts, each beside its spread over the runs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from study.documents.markdown import table as _table
from study.documents.report_data import Results, StudyResults
from study.model.records import F_COLS
from study.results.decide import AchievementRule
from study.search.indicators import hv_beyond_paper


def per_run(rows: pd.DataFrame, runs: list[tuple[str, int]], measure) -> list:
    """``measure`` of each run's rows of ``rows`` (one stored dataset of every run, with the
    columns ``algorithm`` and ``seed``), in the order of ``runs`` ((algorithm, seed) pairs); a run
    without a row (an empty file: no design of that kind found) is measured on no rows."""
    groups = {(str(a), int(s)): g for (a, s), g in rows.groupby(["algorithm", "seed"], sort=False)}
    return [measure(groups.get((str(a), int(s)), rows.iloc[:0])) for a, s in runs]


def median_range(values) -> tuple[float, float, float]:
    """The median, the smallest and the largest of ``values`` (NaN for none). [their unit]"""
    v = pd.Series(values, dtype=float)
    return (float(v.median()), float(v.min()), float(v.max())) if len(v) else (float("nan"),) * 3


def _verdict(rows: pd.DataFrame, name: str) -> pd.Series:
    return rows[name].astype(bool) if name in rows else pd.Series(False, index=rows.index)


def counts(front: pd.DataFrame) -> dict[str, int]:
    """The headline counts of a set of designs (each a number of rows of ``front``)."""
    dom, meet = _verdict(front, "dominates_paper"), _verdict(front, "meets_all_goals")
    acc, every = _verdict(front, "accepted"), _verdict(front, "beats_paper_everywhere")
    return {
        "designs": len(front),
        "better than paper-x in all five objectives": int(dom.sum()),
        "meeting all five goals": int(meet.sum()),
        "accepted": int(acc.sum()),
        "beating paper-x everywhere": int(every.sum()),
        "accepted and meeting all five goals": int((acc & meet).sum()),
        "beating paper-x everywhere and meeting all five goals": int((every & meet).sum()),
    }


#: the counts taken from the everywhere sets (the global one: ``everywhere_front/``; a run's:
#: its ``everywhere/`` file), the others from the global Pareto front and a run's archive
EVERYWHERE_COUNTS = ("beating paper-x everywhere", "beating paper-x everywhere and meeting all five goals")
#: the row of the global front's own designs beating paper-x everywhere
IN_FRONT = "beating paper-x everywhere, among the global front's designs"
#: the hypervolume's row
HV = "hypervolume beyond paper-x [-]"
#: the set each row counts in: (the study's, a run's)
SETS = {
    "front": ("global Pareto front", "its archive"),
    "everywhere": ("everywhere front", "its everywhere/ file"),
}


def _spread(values, fmt: str) -> str:
    med, lo, hi = median_range(values)
    return "-" if np.isnan(med) else f"{med:{fmt}} [{lo:{fmt}}, {hi:{fmt}}]"


def study_figures(st: StudyResults, f_paper: np.ndarray, ideal: np.ndarray) -> pd.DataFrame:
    """One study's headline figures: each count and the hypervolume beyond paper-x of its global
    set (``global``) beside the median and the range over its runs of the same figure of each
    run's own set (``per run``), and the sets (``counted in``).

    The counts of designs beating paper-x everywhere are taken from the everywhere sets (every
    run keeps them apart, since its five-objective archive can push them out): the everywhere
    front and each run's ``everywhere/`` file; the others, and the hypervolume
    (``study.search.indicators.hv_beyond_paper``, the box from paper-x to ``[history] ideal``),
    from the global Pareto front and each run's archive."""
    runs = st.run_keys
    front_counts = counts(st.front)
    every_counts = counts(st.everywhere_front)
    per_archive = per_run(st.archives, runs, counts)
    per_every = per_run(st.everywhere, runs, counts)
    rows = []
    for label in front_counts:
        kind = "everywhere" if label in EVERYWHERE_COUNTS else "front"
        whole, parts = (every_counts, per_every) if kind == "everywhere" else (front_counts, per_archive)
        rows.append((label, f"{whole[label]:d}", _spread([c[label] for c in parts], ".4g"), kind))
    label = "beating paper-x everywhere"
    rows.append(
        (IN_FRONT, f"{front_counts[label]:d}", _spread([c[label] for c in per_archive], ".4g"), "front")
    )
    hv = lambda rows: hv_beyond_paper(rows[F_COLS].to_numpy(dtype=float), f_paper, ideal)  # noqa: E731
    rows.append((HV, f"{hv(st.front):.4f}", _spread(per_run(st.archives, runs, hv), ".4f"), "front"))
    return pd.DataFrame(
        [(label, whole, spread, "; per run: ".join(SETS[kind])) for label, whole, spread, kind in rows],
        columns=["figure", "global", "per run", "counted in"],
    )


def figures_table(res: Results) -> pd.DataFrame:
    """Every study's headline figures side by side: per study its global set's figure and the
    median [min, max] over its runs, then the sets counted in (the same for every study)."""
    ideal = np.asarray(res.cfg["history"]["ideal"], dtype=float)
    table = None
    for name, st in res.studies.items():
        fig = study_figures(st, res.f_paper, ideal)
        n = len(st.run_keys)
        part = fig[["figure", "global", "per run"]].rename(
            columns={"global": f"{name} study", "per run": f"{name} study, {n} runs: median [min, max]"}
        )
        table = part if table is None else table.merge(part, on="figure", sort=False)
        sets = fig[["figure", "counted in"]]
    return table.merge(sets, on="figure", sort=False).rename(columns={"figure": "designs ..."})


def closest_to_goals_lines(res: Results) -> list[str]:
    """Per study, the accepted design of its global front closest to meeting all five goals by
    goal attainment along ``[hybrid] attainment_scales``: max_i f_i / s_i (<= 0 meets them all)."""
    scales = res.cfg["hybrid"].get("attainment_scales")
    if scales is None:
        return []
    s = np.asarray(scales, dtype=float)
    rule = AchievementRule(scales=tuple(s))  # goals f = 0: max_i f_i / s_i
    lines = []
    for name, st in res.studies.items():
        acc = st.front[st.front["accepted"]] if "accepted" in st.front else st.front.iloc[:0]
        if acc.empty:
            lines.append(f"- {name} study: no accepted design in its global Pareto front.")
            continue
        ranking = rule.do(acc[F_COLS].to_numpy(dtype=float))
        best = acc.iloc[int(ranking.order[0])]
        f = ", ".join(f"{best[c]:.2f}" for c in F_COLS)
        lines.append(
            f"- {name} study: the accepted design closest to meeting all five goals, by goal attainment"
            f" max_i f_i / s_i with s = {s.tolist()} (`[hybrid] attainment_scales`; <= 0 meets all"
            f" five): {ranking.score[0]:.3f}, f = ({f}), path height {best['height_mm']:.0f} mm."
        )
    return [*lines, ""]


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """The report's title and the study in numbers: every count and the hypervolume of a named
    set, for the study's global set beside the median and range over its runs."""
    f_paper = res.f_paper
    table = figures_table(res)
    lines = [
        "# Double five-bar planting mechanism: study report",
        "",
        f"Generated by `make report` from the stored results in `{Path(root).as_posix().rstrip('/')}/`"
        + (f" (configuration `{res.cfg.source}`)" if res.cfg.source else "")
        + "; every number is read from those files or computed by the model from a stored design.",
        "",
        "## The study in numbers",
        "",
        "Two studies share the five objectives f1..f5 of the paper: the **paper study** (its"
        " problem as stated: the dead-point constraints only) and the **engineering study** (the"
        " same, with the acceptance criteria as constraints of the search).",
        "",
        "Every figure below is given twice: for the study's global set, and as the median and the"
        " range [min, max] over its runs (each run one algorithm with one seed) of the same figure"
        " of the run's own set, so that the digits a seed decides stand apart from those that are a"
        " property of the problem. The sets (column *counted in*): a study's **global Pareto"
        " front**, the non-dominated set (in f1..f5) of the union of all its runs' archives, and a"
        " run's **archive**, every non-dominated feasible design it evaluated; the designs beating"
        " paper-x everywhere are counted where every run keeps them apart (its five-objective archive"
        " can push them out): a run's `everywhere/` file, non-dominated among themselves, and the"
        " study's **everywhere front**, the non-dominated union of those files. The hypervolume"
        " beyond paper-x is the share of the box from paper-x's f1..f5 to `[history] ideal` that the"
        " set dominates (`study.search.indicators`; 0: no design better than paper-x in all five).",
        "",
    ]
    for name, st in res.studies.items():
        runs = st.runs
        lines.append(
            f"- {name} study: {len(runs)} runs ({', '.join(sorted(runs['algorithm'].unique()))} x seeds"
            f" {sorted(runs['seed'].unique().tolist())}), {int(runs['evaluations'].sum()):,} evaluations;"
            f" archives {st.summary['archive_rows']:,} rows, global Pareto front {len(st.front):,} designs."
        )
    lines += [
        f"- The paper's design (paper-x) in this model, at the configured operating point:"
        f" f = ({', '.join(f'{v:.2f}' for v in f_paper)}).",
        "",
        _table(table),
        "",
        *closest_to_goals_lines(res),
        f"**Recommended design** ({res.rec_meta.get('recommended_study', 'paper')} study):"
        f" {res.rec_meta['recommended']}.",
        "",
    ]
    rec = res.rec.iloc[0]
    if "accepted" in res.rec and not bool(rec["accepted"]):
        lines += ["**No design of either study passes the acceptance criteria**: the recommended design"
                  " is the best of all designs by the rule above.", ""]  # fmt: skip
    if not bool(rec["meets_all_goals"]):
        lines += ["**No accepted design meeting all five goals was found**; the recommended design is"
                  " the accepted design closest to the goals by the rule above (see the open"
                  " questions below for the evidence).", ""]  # fmt: skip
    if not bool(rec["assemblable"]):
        lines += ["**The recommended design cannot be assembled.**", ""]
    return lines
