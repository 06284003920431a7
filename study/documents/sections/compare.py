"""The report's section on the algorithm comparison (``data/compare``, issue 12 item 5).

Reads what ``python -m study compare`` wrote; computes nothing but the table, the figures and an
interpretation worded from the numbers. ``section(res, fig_dir, root)`` returns the section's
Markdown lines (empty when no comparison has been run); the figures are drawn by
``study.figures.compare_plots``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from study.inputs.config import (
    COMPARE_ABLATIONS,
    COMPARE_ALGORITHMS,
    COMPARE_DEFAULTS,
    COMPARE_LIBRARY,
    COMPARE_PEERS,
)
from study.model.columns import F_COLUMNS

#: the headline indicator of each study: the engineering study's feasible designs rarely
#: dominate paper-x (hv_beyond_paper is 0 for most of its runs), the union's nadir they reach
HEADLINE = {"paper": "hv_beyond_paper", "engineering": "hv_beyond_union_nadir"}
#: the pairs of objectives that trade off most (0-based): f1-f3, f2-f3, f4-f5
EAF_PAIRS = ((0, 2), (1, 2), (3, 4))


def _load(root: Path):
    from study.results.store import read_meta, read_table

    path = Path(root) / "compare" / "runs.parquet"
    if not path.exists():
        return None
    runs = read_table(path)
    summary = read_table(Path(root) / "compare" / "summary.parquet")
    from study.results.layout import Layout

    hist_path = Layout(root).compare_history
    history = read_table(hist_path) if hist_path.exists() else pd.DataFrame()
    pairs_path = Path(root) / "compare" / "pairs.parquet"
    pairs = read_table(pairs_path) if pairs_path.exists() else pd.DataFrame()
    return runs, summary, history, read_meta(path), pairs


def _fmt(v: float, digits: int = 2) -> str:
    if v is None or not np.isfinite(v):
        return "-"
    if v == 0:
        return "0"
    return f"{v:.{digits}e}" if abs(v) < 1e-2 or abs(v) >= 1e4 else f"{v:.{digits + 1}g}"


def comparison_table(runs: pd.DataFrame, summary: pd.DataFrame, study: str) -> list[str]:
    """Markdown table of one study: per algorithm runs, evaluations, medians [IQR], A and p."""
    s = summary[summary["study"] == study].set_index(["algorithm", "indicator"])
    r = runs[runs["study"] == study]
    head = (
        "| algorithm | runs | evaluations (median) | hv_beyond_paper median [IQR] | hv_beyond_goals median"
        " | IGD+ median | closest to the goals median | better than paper-x (median) | meeting all goals"
        " (median) | A vs default-nsga2 (p before Holm) | A vs default-nsga3 (p before Holm) |"
    )
    lines = [head, "|" + "---|" * head.count(" | ") + "---|"]
    for a in [a for a in COMPARE_ALGORITHMS if a in set(r["algorithm"])]:
        g = r[r["algorithm"] == a]
        hv = s.loc[(a, "hv_beyond_paper")]
        cells = [
            a,
            str(len(g)),
            f"{int(np.median(g['evaluations'])):,}",
            f"{_fmt(hv['median'])} [{_fmt(hv['q25'])}, {_fmt(hv['q75'])}]",
            _fmt(s.loc[(a, "hv_beyond_goals"), "median"]),
            _fmt(s.loc[(a, "igd_plus"), "median"]),
            _fmt(s.loc[(a, "closest_to_goals"), "median"]) if (a, "closest_to_goals") in s.index else "-",
            f"{np.median(g['n_dominating_paper']):.0f}",
            f"{np.median(g['n_meeting_all_goals']):.0f}",
        ]
        for d in COMPARE_DEFAULTS:
            key = d.replace("-", "_")
            cells.append("-" if a == d else f"{hv[f'a_vs_{key}']:.2f} ({_fmt(hv[f'p_vs_{key}'], 1)})")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def interpretation(runs: pd.DataFrame, study: str, summary: pd.DataFrame | None = None) -> list[str]:
    """Sentences worded from the numbers: the ranking by median hv_beyond_paper, whether each
    default beats every library algorithm, and whether the NSGA generations add to the DE phase."""
    r = runs[runs["study"] == study]
    med = r.groupby("algorithm")["hv_beyond_paper"].median()
    out = []
    best = med.idxmax()
    out.append(f"Highest median hv_beyond_paper: {best} ({_fmt(med[best])}).")
    libs = [a for a in (*COMPARE_LIBRARY, *COMPARE_PEERS) if a in med]
    for d in COMPARE_DEFAULTS:
        if d not in med or not libs:
            continue
        lib_best = max(libs, key=lambda a: med[a])
        verdict = "higher than" if med[d] > med[lib_best] else "NOT higher than"
        out.append(
            f"{d}: median {_fmt(med[d])}, {verdict} every plain library algorithm"
            f" (best of them {lib_best}, {_fmt(med[lib_best])})."
        )
        if summary is not None:  # the verdicts after Holm's correction, as the table of tests
            s = summary[(summary["study"] == study) & (summary["indicator"] == "hv_beyond_paper")]
            verdict = s.set_index("algorithm")[f"verdict_vs_{d.replace('-', '_')}"]
            said = {v: ", ".join(a for a in libs if verdict.get(a) == v) or "none"
                    for v in ("better", "worse", "no significant difference")}  # fmt: skip
            out.append(
                f"{d} against the library algorithms on hv_beyond_paper (Mann-Whitney U, Holm's"
                f" correction, 0.05): better than {said['better']}; worse than {said['worse']};"
                f" no significant difference: {said['no significant difference']}."
            )
        if "de-phase" in med:
            rel = "above" if med[d] > med["de-phase"] else "not above"
            out.append(f"{d} is {rel} the DE phase alone on the whole budget ({_fmt(med['de-phase'])}).")
        if "closest_to_goals" in r and libs:
            close = r.groupby("algorithm")["closest_to_goals"].median()
            lib_close = min(libs, key=lambda a: close[a] if np.isfinite(close[a]) else np.inf)
            rel = "closer" if close[d] < close[lib_close] else "NOT closer"
            out.append(
                f"{d}: its best design comes to max_i f_i / s_i = {_fmt(close[d])} of meeting all five"
                f" goals (median), {rel} than every plain library algorithm (best of them {lib_close},"
                f" {_fmt(close[lib_close])})."
            )
        g = r[r["algorithm"] == d]
        if "hv_beyond_paper_de_end" in g and g["hv_beyond_paper_de_end"].notna().all():
            grew = int((g["hv_beyond_paper"] > g["hv_beyond_paper_de_end"]).sum())
            out.append(
                f"{d}: in {grew} of {len(g)} runs the archive's hv_beyond_paper at the end is larger"
                " than at the end of the DE phase (median"
                f" {_fmt(g['hv_beyond_paper_de_end'].median())} -> {_fmt(g['hv_beyond_paper'].median())})."
            )
    return out


def summary_lines(root: Path) -> list[str]:
    """Short plain-text summary for the command line: median hv_beyond_paper per algorithm."""
    loaded = _load(root)
    if loaded is None:
        return []
    runs = loaded[0]
    lines = []
    for study, g in runs.groupby("study", sort=False):
        med = g.groupby("algorithm")["hv_beyond_paper"].median()
        cnt = g.groupby("algorithm")["n_dominating_paper"].median()
        lines.append(f"{study}: median hv_beyond_paper (median designs better than paper-x)")
        for a in [a for a in COMPARE_ALGORITHMS if a in med]:
            lines.append(f"  {a:16s} {_fmt(med[a]):>10s}  ({cnt[a]:.0f})")
        lines += ["  " + s for s in interpretation(runs, study)]
    return lines


def section(res, fig_dir: Path, root: Path) -> list[str]:
    """The report section "Algorithm comparison": settings, one table and box plot per study,
    the convergence figure and the interpretation. Empty when ``root/compare`` does not exist.

    Long because it is the section's text: each paragraph sits beside the numbers it states,
    read from the comparison's files; cut up, the reader would chase one table across helpers.
    """
    import matplotlib.pyplot as plt

    from study.figures.compare_plots import plot_convergence, plot_hv_boxes
    from study.results.store import atomic_path

    loaded = _load(root)
    if loaded is None:
        return []
    runs, summary, history, meta, pairs = loaded
    s = meta["settings"]
    fig_dir = Path(fig_dir)
    lines = [
        "## Algorithm comparison (equal budgets)",
        "",
        f"Every algorithm ran on the same problem (`make_problem`, compressed objectives) with a budget of"
        f" {s['budget']:,} evaluations per run (pymoo stops at the end of the generation that reaches it;"
        f" the table gives what was spent), seeds {', '.join(map(str, s['seeds']))}."
        + "".join(
            f" In the {st} study the budget was {t['budget']:,} evaluations"
            + (
                f", the default method's DE phase {t['de_share']:.0%} of it."
                if "de_share" in t
                else " (the study's own run budget and split)."
            )
            for st, t in s.get("per_study", {}).items()
            if "budget" in t
        )
        + (
            f" In the {', '.join(others)} study the default method gave its DE phase"
            f" {s['de_share']:.0%} of the budget."
            if s.get("de_share") is not None
            and (others := [st for st in s["studies"] if st not in s.get("per_study", {})])
            else ""
        )
        + "".join(f" {a} had {v:,} evaluations." for a, v in s.get("budgets", {}).items())
        + " goal-attainment is the paper's method (SLSQP then COBYLA, f4 and f5 in rad, weights 0.2), seed 0"
        " from x0, the other seeds from random designs; it stops when its solvers converge.",
        "",
        "Indicators on each run's archive (every non-dominated feasible design it evaluated):"
        " `hv_beyond_paper` is the share of the box from paper-x's f1..f5 to the ideal corner"
        f" {meta['box'][next(iter(meta['box']))]['ideal']} (objectives clipped there) that the archive"
        " dominates; `hv_beyond_goals` the same for the box from f = 0; IGD+ is measured in the box beyond"
        " paper-x against the non-dominated union of all runs' archives. A is Vargha-Delaney's A of the"
        " algorithm's hv_beyond_paper over the default's (0.5 equal, below 0.29 a large effect in the"
        " default's favour), p the two-sided Mann-Whitney U p-value.",
        f"The comparison took {meta['wall_time_s'] / 60:.1f} min on {meta['workers']} workers.",
        "",
    ]
    for study in dict.fromkeys(runs["study"]):
        lines += [f"### Study `{study}`", ""]
        lines += comparison_table(runs, summary, study) + [""]
        for name, fn, args in (
            (f"compare_hv_{study}.png", plot_hv_boxes, (runs, study, COMPARE_ALGORITHMS)),
            (f"compare_convergence_{study}.png", plot_convergence, (history, study, COMPARE_ALGORITHMS,
                                                                    COMPARE_DEFAULTS)),
        ):  # fmt: skip
            fig = fn(*args)
            with atomic_path(fig_dir / name) as tmp:
                fig.savefig(tmp, dpi=120)
            plt.close(fig)
            lines += [f"![{name}]({fig_dir.name}/{name})", ""]
        lines += ["- " + t for t in interpretation(runs, study, summary)] + [""]
        if len(pairs):
            lines += verdict_lines(pairs, study) + [""]
        lines += _pictures(root, runs, history, meta, study, fig_dir)
    return lines


def verdict_table(pairs: pd.DataFrame, study: str, default: str = "default-nsga2") -> list[str]:
    """Markdown table of one study: for each other algorithm and each tested indicator, the
    default's verdict with the Holm-adjusted p and the default's A12 (of being the better)."""
    p = pairs[(pairs["study"] == study) & (pairs["default"] == default)]
    if not len(p):
        return []
    inds = list(dict.fromkeys(p["indicator"]))
    head = "| against | " + " | ".join(f"{i} ({p.loc[p['indicator'] == i, 'better'].iloc[0]} is better)"
                                        for i in inds) + " |"  # fmt: skip
    lines = [head, "|---|" + "---|" * len(inds)]
    for other in dict.fromkeys(p["other"]):
        cells = [other]
        for i in inds:
            r = p[(p["other"] == other) & (p["indicator"] == i)].iloc[0]
            cells.append(f"{r['verdict']} (p_Holm {_fmt(r['p_holm'], 1)}, A12 {r['a12_better']:.2f})")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def verdict_lines(pairs: pd.DataFrame, study: str) -> list[str]:
    """The verdicts of the default method in one study, worded from the Holm-corrected tests:
    whether it is significantly better than every peer on the headline indicator, and for each
    ablation variant whether removing that part is significantly worse."""
    lines = [
        "Tests of the default method (Mann-Whitney U, two-sided, Holm's correction over the study's"
        " pairs per indicator, alpha 0.05; A12 the probability that the default's run is the better"
        " one, ties half):",
        "",
    ]
    lines += verdict_table(pairs, study) + [""]
    head = HEADLINE.get(study, "hv_beyond_paper")
    p = pairs[
        (pairs["study"] == study) & (pairs["default"] == "default-nsga2") & (pairs["indicator"] == head)
    ]
    peers = p[p["other"].isin((*COMPARE_LIBRARY, *COMPARE_PEERS))]
    if len(peers):
        not_better = peers.loc[peers["verdict"] != "better", "other"].tolist()
        lines.append(
            f"- On {head}, default-nsga2 is significantly better than every peer."
            if not not_better
            else f"- On {head}, default-nsga2 is NOT significantly better than: {', '.join(not_better)}."
        )
    abl = p[p["other"].isin(COMPARE_ABLATIONS)]
    for _, r in abl.iterrows():
        earns = "earns its place (removing it is significantly worse)" if r["verdict"] == "better" else (
            "is not shown to matter (no significant difference)" if r["verdict"] != "worse"
            else "costs (removing it is significantly better)")  # fmt: skip
        lines.append(f"- {r['other']}: the part it removes {earns} on {head}, p_Holm {_fmt(r['p_holm'], 1)}.")
    return lines


def _pictures(root: Path, runs: pd.DataFrame, history: pd.DataFrame, meta: dict, study: str, fig_dir: Path):
    """The study's anytime curves, median attainment surfaces and the EAF difference of
    default-nsga2 against the best peer (by the median of the headline indicator)."""
    import matplotlib.pyplot as plt

    from study.experiments import compare_stats as cs
    from study.figures.compare_plots import anytime_figure, attainment_figure, eafdiff_figure
    from study.results.layout import Layout
    from study.results.store import atomic_path, read_table

    r = runs[runs["study"] == study]
    head = HEADLINE.get(study, "hv_beyond_paper")
    box = dict(meta["box"][study])
    if study != "paper" and meta.get("union_nadir", {}).get(study):
        box["reference"] = meta["union_nadir"][study]  # the box the engineering headline uses
    archives = {}
    for a, g in r.groupby("algorithm", sort=False):
        if a == "goal-attainment":
            continue
        archives[a] = [
            read_table(Layout(root).compare_archive(study, a, s))[F_COLUMNS].to_numpy() for s in g["seed"]
        ]
    figures = []
    if len(history):
        curves = cs.anytime(history[history["study"] == study], "hv_beyond_paper")
        title = f"{study}: archive hv_beyond_paper against evaluations (median, interquartile band)"
        figures.append((f"compare_anytime_{study}.png", anytime_figure(curves, "hv_beyond_paper", title)))
    shown = [a for a in archives if a in COMPARE_DEFAULTS or a in COMPARE_LIBRARY or a in COMPARE_PEERS]
    surfaces = {a: {pair: cs.attainment_surface(*cs.pair_sets(archives[a], pair, box["reference"],
                                                              box["ideal"]), n_runs=len(archives[a]))
                    for pair in EAF_PAIRS} for a in shown}  # fmt: skip
    if surfaces:
        figures.append((f"compare_eaf_{study}.png", attainment_figure(surfaces, EAF_PAIRS, box)))
    med = r.groupby("algorithm")[head].median()
    peers = [a for a in shown if a not in COMPARE_DEFAULTS and a in med and np.isfinite(med[a])]
    if "default-nsga2" in archives and peers:
        best = max(peers, key=lambda a: med[a])
        n = max(len(archives["default-nsga2"]), len(archives[best]))
        diffs = {}
        for pair in EAF_PAIRS:
            a_pts, a_sets = cs.pair_sets(archives["default-nsga2"], pair, box["reference"], box["ideal"])
            b_pts, b_sets = cs.pair_sets(archives[best], pair, box["reference"], box["ideal"])
            diffs[pair] = cs.eaf_difference(a_pts, a_sets, b_pts, b_sets, n_runs=n)
        figures.append(
            (f"compare_eafdiff_{study}.png", eafdiff_figure(diffs, EAF_PAIRS, box, ("default-nsga2", best)))
        )
    lines = []
    for name, fig in figures:
        with atomic_path(fig_dir / name) as tmp:
            fig.savefig(tmp, dpi=120)
        plt.close(fig)
        lines += [f"![{name}]({fig_dir.name}/{name})", ""]
    return lines
