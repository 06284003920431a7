"""The report (``make report`` -> reports/report.md and reports/figures/).

Reads only stored results (data/pareto, data/history, data/baseline, data/recommended.parquet,
data/sensitivity when present); the kinematics of a handful of designs are computed here to
draw them, nothing is optimised. Every number in the text and tables comes from those files
or from the model evaluated on a stored design.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from study.documents.compare_section import compare_section
from study.documents.kinetostatics_section import section as kinetostatics_section
from study.documents.markdown import img as _img
from study.documents.markdown import save_figure as _save
from study.documents.markdown import table as _table
from study.documents.spacing_section import section as spacing_section
from study.errors import InputError
from study.figures import plots
from study.inputs.config import Config, run_hash
from study.inputs.designs import design_deg_from_row, named_design_deg
from study.model.metrics import OBJECTIVES, Evaluation, Goals, evaluate
from study.model.records import F_COLS, cycle_columns, stage_windows_deg
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.decide import AchievementRule, default_recommendation
from study.results.layout import Layout, StudyFolder
from study.results.store import atomic_path, read_meta, read_table, write_text_atomic
from study.search.problem import paper_objectives

FIGURE_SAMPLES = 720  # crank samples for the drawings [-]


def cycle_curves(ev: Evaluation, n: int = 0) -> pd.DataFrame:
    """One design's cycle table (``study.model.records.cycle_columns``: ``crank_deg``,
    ``X_P_mm``, ``Y_P_mm``, ``theta10_deg``, ``psi_deg``, ``vx_m_s``, ``vy_m_s``, ``ax_m_s2``,
    ``ay_m_s2``) as a frame, with ``assemblable``: the data of the swing and velocity figures."""
    return pd.DataFrame({**cycle_columns(ev, n), "assemblable": bool(ev.assemblable[n])})


def _nearest_sample(ev: Evaluation, angle: float, n: int = 0) -> int:
    """The crank sample nearest to ``angle`` [rad], on the circle. [-]"""
    d = np.angle(np.exp(1j * (ev.kinematics.theta3[n] - angle)))
    return int(np.argmin(np.abs(d)))


def stage_points(ev: Evaluation, n: int = 0) -> dict[str, int]:
    """Sample indices of the cycle's named positions, in the order of the cycle from the
    receiving point: c (best receiving point), the planting stage's start, a (lowest), its
    end, b (highest), and the return half-way from b on to c; each the sample nearest the
    crank angle the metrics located it at. [-]"""
    m = ev.metrics
    th = ev.kinematics.theta3[n]
    c = float(m["theta3_c"][n])
    i_b = int(m["i_highest"][n])
    back = 0.5 * (th[i_b] + c + 2 * np.pi)
    return {
        "c, receiving": _nearest_sample(ev, c, n),
        "planting starts": _nearest_sample(ev, float(m["planting_lo"][n]), n),
        "a, lowest": int(m["i_lowest"][n]),
        "planting ends": _nearest_sample(ev, float(m["planting_hi"][n]), n),
        "b, highest": i_b,
        "return": _nearest_sample(ev, back, n),
    }


def planting_table(ev: Evaluation, n: int = 0, depth: float = 60.0) -> pd.DataFrame:
    """Design ``n`` around its lowest point a in human units: crank angle from a, swing angle,
    the absolute path relative to a (one revolution centred on a, the part within ``depth`` [mm]
    above a), and whether each sample lies in the planting window the metrics located. [deg, mm]"""
    k, m = ev.kinematics, ev.metrics
    a, lo, hi = (float(m[key][n]) for key in ("theta3_lowest", "planting_lo", "planting_hi"))
    curves = cycle_curves(ev, n)
    rel = np.angle(np.exp(1j * (k.theta3[n] - a)))  # crank angle from a, in (-pi, pi]
    order = np.argsort(rel)
    i_a = int(np.argmin(np.abs(rel)))
    wraps = (k.theta3[n] - a) - rel  # whole turns: X_P continues by one spacing per revolution
    X = k.X_P[n] - k.spacing * np.round(wraps / (2 * np.pi))
    t = pd.DataFrame(
        {
            "crank_from_lowest_deg": np.degrees(rel),
            "psi_deg": curves["psi_deg"].to_numpy(),
            "x_rel_mm": X - X[i_a],
            "y_rel_mm": k.Y_P[n] - float(m["Y_lowest"][n]),
            "planting": (rel >= lo - a - 1e-12) & (rel <= hi - a + 1e-12),
        }
    ).iloc[order]
    return t[t["y_rel_mm"] <= depth].reset_index(drop=True)


def design_figures(ev: Evaluation, out: Path, stem: str, label: str, gif: bool = True) -> dict[str, str]:
    """The paper's figure set (its Figs. 5-9 and an animation) for one evaluated design."""
    plots.use_style()
    curves = cycle_curves(ev, 0)
    where = stage_points(ev, 0)
    windows = stage_windows_deg(ev.metrics, 0)
    positions = {f"{name}, θ3 = {curves['crank_deg'].iloc[i]:.0f}°": i for name, i in where.items()}
    c = {"c": where["c, receiving"]}
    names = {
        "path": _save(
            plots.absolute_path(ev, title=f"Absolute path of P: {label}", points=c), out / f"{stem}_path.png"
        ),
        "cycle": _save(
            plots.cycle_diagram(ev, positions=positions, title=f"Cycle diagram: {label}"),
            out / f"{stem}_cycle.png",
        ),
        "swing": _save(
            plots.swing_angle(curves, title=f"Swing angle: {label}", windows=windows),
            out / f"{stem}_swing.png",
        ),
    }
    for direction in ("horizontal", "vertical"):
        fig = plots.velocity_acceleration(
            curves, direction, title=f"{direction.capitalize()} motion of P: {label}", windows=windows
        )
        names[direction] = _save(fig, out / f"{stem}_{direction}.png")
    if gif:
        path = out / f"{stem}_animation.gif"
        with atomic_path(path) as tmp:
            plots.animation(ev, tmp)
        names["animation"] = path.name
    return names


@dataclass(frozen=True)
class StudyResults:
    """One study's stored results: its global Pareto front and its runs."""

    name: str
    front: pd.DataFrame  #: the global Pareto front (non-dominated union of the runs' archives)
    summary: dict  #: the front file's metadata: counts, runs, the set it counts
    runs: pd.DataFrame  #: one row per run: the metadata of its front file
    history: pd.DataFrame


@dataclass(frozen=True)
class Results:
    """The stored results the report reads (read once, shared by every section)."""

    cfg: Config
    studies: dict[str, StudyResults]
    rec: pd.DataFrame
    rec_meta: dict
    base: pd.DataFrame

    @property
    def paper(self) -> StudyResults:
        return self.studies["paper"]

    @property
    def samples(self) -> int:
        """Crank samples of the campaign's problem. [-]"""
        return self.cfg.samples


def load_study(folder: StudyFolder, name: str) -> StudyResults:
    """A study's global front, run metadata and history; a damaged file is named."""
    runs = pd.DataFrame([read_meta(p) for p in folder.run_files("pareto")])
    return StudyResults(
        name=name,
        front=folder.load_front(),
        summary=read_meta(folder.front),
        runs=runs,
        history=folder.load_runs("history"),
    )


def load_results(root: Path, cfg: Config) -> Results:
    """Read every study's results, the recommendation and the baseline."""
    layout = Layout(root)
    studies = {s: load_study(layout.study(s), s) for s in cfg.campaign_studies}
    for st in studies.values():
        made = set(st.runs["config_hash"])
        want = {run_hash(cfg.for_study(st.name), a) for a in st.runs["algorithm"]}
        if not made <= want:
            raise InputError(
                f"the results in {layout.study(st.name).root} were made with another configuration than"
                f" {cfg.source or 'the default one'}: pass the --config they were made with"
            )
    return Results(
        cfg=cfg,
        studies=studies,
        rec=read_table(layout.recommended),
        rec_meta=read_meta(layout.recommended),
        base=read_table(layout.study("paper").baseline),
    )


def _design(row) -> np.ndarray:
    return to_core(design_deg_from_row(row))


def counts(front: pd.DataFrame) -> dict[str, int]:
    """The headline counts of a set of designs (each a number of rows of ``front``)."""
    col = lambda name: front[name] if name in front else pd.Series(False, index=front.index)  # noqa: E731
    dom, meet = col("dominates_paper"), col("meets_all_goals")
    acc, every = col("accepted"), col("beats_paper_everywhere")
    return {
        "designs": len(front),
        "better than paper-x in all five objectives": int(dom.sum()),
        "meeting all five goals": int(meet.sum()),
        "accepted": int(acc.sum()),
        "beating paper-x everywhere": int(every.sum()),
        "accepted and meeting all five goals": int((acc & meet).sum()),
        "beating paper-x everywhere and meeting all five goals": int((every & meet).sum()),
    }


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


def summary_section(res: Results, f_paper: np.ndarray) -> list[str]:
    """The report's title and the study in numbers, every count from the global fronts."""
    table = (
        pd.DataFrame({f"{name} study": counts(st.front) for name, st in res.studies.items()})
        .rename_axis("global Pareto front: designs ...")
        .reset_index()
    )
    lines = [
        "# Double five-bar planting mechanism: study report",
        "",
        "Generated by `make report` from the stored results in `data/`; every number is read from"
        " those files or computed by the model from a stored design.",
        "",
        "## The study in numbers",
        "",
        "Two studies share the five objectives f1..f5 of the paper: the **paper study** (its"
        " problem as stated: the dead-point constraints only) and the **engineering study** (the"
        " same, with the acceptance criteria as constraints of the search). Every count below is"
        " taken from a study's **global Pareto front**: the non-dominated set (in f1..f5) of the"
        " union of all its runs' archives.",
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


def paper_figures_section(res: Results, fig_dir: Path, goals: Goals) -> list[str]:
    """The paper's figures (Figs. 3, 5-9 and an animation) for paper-x and the recommended design.

    Long because it lists the paper's figures one after another, each drawn and captioned beside
    its paper figure number; the drawing is in study.figures.
    """
    ev_paper = evaluate(to_core(named_design_deg("paper-x")), **res.cfg.model, samples=FIGURE_SAMPLES)
    ev_rec = evaluate(_design(res.rec.iloc[0]), **res.cfg.model, samples=FIGURE_SAMPLES)
    figs = {
        "paper": design_figures(ev_paper, fig_dir, "paper", "paper-x"),
        "recommended": design_figures(ev_rec, fig_dir, "recommended", "recommended design"),
    }
    # three loci of different quality (paper Fig. 3): worst, middle and best d1 of the front
    order = res.paper.front.sort_values("f2")
    picks = [order.iloc[-1], order.iloc[len(order) // 2], order.iloc[0]]
    fig, axes = plt.subplots(1, 3, figsize=(10, 4.2))
    for ax, row, name in zip(axes, picks, ("I", "II", "III")):
        ev = evaluate(_design(row), **res.cfg.model, samples=FIGURE_SAMPLES)
        plots.locus(ev, ax=ax, title=f"locus {name} ({row['algorithm']} seed {row['seed']})", goals=goals)
    loci = _save(fig, fig_dir / "loci.png")
    stage_fig = _save(
        plots.planting_stage({"paper-x": planting_table(ev_paper), "recommended": planting_table(ev_rec)}),
        fig_dir / "planting_stage.png",
    )
    md = [
        "## The planting stage: paper-x and the recommended design",
        "",
        "The seedling must stay upright while the duckbill plants it: the swing angle over each"
        " design's own planting stage (crank a - 12 .. a + 6 deg around its lowest point a; the"
        " dotted lines are the +-3 deg acceptance limit), and the path of the duckbill's tip near a"
        " (bold: the planting stage).",
        "",
        _img(stage_fig, "swing angle and path while planting"),
        "",
        "## The paper's figures, for the paper's design and the recommended design",
        "",
        "### Loci of different quality (Fig. 3)",
        "",
        _img(loci, "three loci with W1 and W2"),
        "",
    ]
    for key, title in (
        ("path", "Absolute path (Fig. 5)"),
        ("cycle", "Cycle diagram (Fig. 6)"),
        ("swing", "Swing angle (Fig. 7)"),
        ("horizontal", "Horizontal velocity and acceleration (Fig. 8)"),
        ("vertical", "Vertical velocity and acceleration (Fig. 9)"),
        ("animation", "Animation"),
    ):
        md += [f"### {title}", ""]
        if key == "cycle":  # six panels each: one above the other, at full width
            md += [
                _img(figs["paper"][key], "paper-x cycle"),
                "",
                _img(figs["recommended"][key], "recommended cycle"),
                "",
            ]
            continue
        md += [
            "| paper-x | recommended |",
            "|---|---|",
            f"| {_img(figs['paper'][key], 'paper-x ' + key)}"
            f" | {_img(figs['recommended'][key], 'recommended ' + key)} |",
            "",
        ]
    return md


#: most designs of a front drawn in the pair plot and the parallel coordinates
DRAWN = 3000


def drawn_subset(front: pd.DataFrame, n: int = DRAWN) -> tuple[pd.DataFrame, str]:
    """The designs of a front that a figure draws, and a sentence saying which: all of them, or
    the ``n`` best by the ASF to the goals with each objective scaled by its spread over the
    front (``decide.AchievementRule()``: the part of the front near the goals)."""
    if len(front) <= n:
        return front, f"all {len(front):,} designs of the global Pareto front"
    order = AchievementRule().do(front[F_COLS].to_numpy(dtype=float)).order[:n]
    return front.iloc[np.sort(order)], (
        f"the {n:,} of its {len(front):,} designs with the smallest achievement-scalarising value to"
        " the goals (the part nearest the goals)"
    )


def front_section(res: Results, f_paper: np.ndarray, fig_dir: Path, goals: Goals) -> list[str]:
    """The pair plot and the parallel coordinates of each study's global Pareto front."""
    base = res.base
    md = ["## The Pareto fronts", ""]
    for name, st in res.studies.items():
        marks = pd.DataFrame(
            [
                dict(zip(F_COLS, f_paper), label="paper-x"),
                dict(zip(F_COLS, base.loc[base["attain_factor"].idxmin(), F_COLS]), label="goal attainment"),
                dict(zip(F_COLS, res.rec.iloc[0][F_COLS]), label="recommended"),
            ]
        )
        if st.front.empty:
            md += [
                f"### The {name} study's global Pareto front",
                "",
                "It is empty: no run found a feasible design.",
                "",
            ]
            continue
        shown, which = drawn_subset(st.front)
        pair = _save(plots.pair_plot(shown, marks, goals=goals), fig_dir / f"pairs_{name}.png")
        par = _save(
            plots.parallel_coordinates(
                shown, F_COLS + list(DESIGN_COLUMNS), goals=dict.fromkeys(F_COLS, 0.0)
            ),
            fig_dir / f"parallel_{name}.png",
        )
        md += [
            f"### The {name} study's global Pareto front",
            "",
            f"Drawn: {which}; colour: the algorithm of the first run that found each design.",
            "",
            _img(pair, f"pair plot of f1..f5, {name} study"),
            "",
            _img(par, f"parallel coordinates, {name} study"),
            "",
        ]
    return md


#: the per-run table of the convergence section
PER_RUN = [
    "algorithm", "seed", "evaluations", "wall_time_s", "front_size", "front_dominating_paper",
    "front_meeting_all_goals", "archive_size", "evaluations_to_first_dominating_paper",
    "evaluations_to_first_meeting_all_goals",
]  # fmt: skip


def convergence_section(res: Results, fig_dir: Path) -> list[str]:
    """Hypervolume against evaluations, evaluations to the first good design, per-run table."""
    conv = _save(plots.convergence(res.paper.history), fig_dir / "convergence.png")
    first = _save(plots.evaluations_to_first(res.paper.runs), fig_dir / "evaluations_to_first.png")
    per_run = res.paper.runs[PER_RUN].sort_values(["algorithm", "seed"])
    return [
        "## Convergence",
        "",
        "The archive's hypervolume beyond paper-x (the share of the box from paper-x's f1..f5 to the"
        " ideal corner that the archive dominates, `study.search.indicators`) over each whole run, the DE"
        " phase included:",
        "",
        _img(conv, "hypervolume beyond paper-x against evaluations"),
        "",
        _img(first, "evaluations to the first design better than the paper's"),
        "",
        _table(per_run.astype(object).where(per_run.notna(), "never")),
        "",
    ]


#: the comparison table's quantities besides the design and f1..f5
COMPARED = [
    "height_mm", "lower_width_mm", "top_width_mm", "theta10_min_deg", "theta10_max_deg",
    "crank_at_lowest_deg", "swing_planting_min_deg", "swing_planting_max_deg",
    "swing_receiving_min_deg", "swing_receiving_max_deg", "assemblable",
]  # fmt: skip


#: the acceptance rows of the comparison table (where the stored rows have them)
ACCEPTANCE_ROWS = [
    "swing_planting_range_deg", "swing_planting_abs_max_deg", "hole_width_max_mm", "vx_at_lowest_m_s",
    "min_transmission_DEF_deg", "min_transmission_GHC_deg", "accept_swing", "accept_hole", "accept_vx",
    "accept_transmission", "accept_height", "accepted", "dominates_paper", "meets_all_goals",
    "beats_paper_everywhere",
]  # fmt: skip


def comparison_section(res: Results) -> list[str]:
    """The paper's designs, the goal attainment baseline, each study's recommended design and the
    recommendation side by side, with the acceptance metrics and the verdicts; then the goal
    attainment runs."""
    from study.results.rows import design_frame

    base = res.base
    rows = [
        ("paper (rounded)", to_core(named_design_deg("paper"))),
        ("paper-x", to_core(named_design_deg("paper-x"))),
    ]
    best_base = base.loc[base["attain_factor"].idxmin()]
    rows.append((f"goal attainment ({best_base['method']})", _design(best_base)))
    for name, st in res.studies.items():  # the default rule on each study's own front
        if st.front.empty:
            continue
        best = default_recommendation(st.front, res.cfg)["row"].iloc[0]
        rows.append((f"recommended, {name} study", _design(best)))
    rows.append(("recommended", _design(res.rec.iloc[0])))
    f_paper = paper_objectives(res.samples, res.cfg.mechanism, res.cfg.goals)
    cols = design_frame(np.array([x for _, x in rows]), res.cfg, f_paper)
    keep = [c for c in [*DESIGN_COLUMNS, *F_COLS, *COMPARED, *ACCEPTANCE_ROWS] if c in cols]
    comp = cols[keep].astype(object).T
    comp.columns = [n for n, _ in rows]
    return [
        "## Designs compared",
        "",
        "Every value computed by the model from the design (the verdicts too: `accepted` against the"
        " limits of `[acceptance]`, `beats_paper_everywhere` against paper-x's own values).",
        "",
        _table(comp.reset_index().rename(columns={"index": "quantity"})),
        "",
        "Goal attainment (the paper's method from x0, solved again with scipy):",
        "",
        _table(base[["method", "attain_factor", "evaluations", "message", *F_COLS, "assemblable"]]),
        "",
    ]


def questions_section(root: Path) -> list[str]:
    """The open questions of issue 11, answered from ``make questions`` (when it was run)."""
    from study.experiments.questions import summary_lines

    path = Layout(root).questions
    head = ["## The open questions: an accepted design that meets all five goals?", ""]
    if not path.exists():
        return head + ["Not searched yet: run `make questions` (a few minutes), then `make report`.", ""]
    df = read_table(path)
    return head + summary_lines(df, read_meta(path)) + [""]


def reproduction_section(out: Path) -> list[str]:
    """The reproduction table (``reproduction.md`` in ``out``, written first when missing)."""
    reproduction = out / "reproduction.md"
    if not reproduction.exists():
        from study.documents.reproduce import write_reproduction

        write_reproduction(reproduction)
    return ["## Reproduction of the paper", "", reproduction.read_text().split("\n", 1)[1]]


def build_report(root: Path = Path("data"), out: Path = Path("reports"), cfg: Config | None = None) -> Path:
    """Build reports/report.md and its figures from the stored results, with the model of ``cfg``
    (the configuration the results were made with; checked). Every figure is closed once saved,
    so any matplotlib backend serves.

    The sections are drawn in two processes on a machine of two cores or more (drawing is most
    of the report's time and matplotlib uses one core): the paper's figures, the kinetostatics
    and the spacing sections in a second process (:func:`_drawn_apart`), the others here; each
    figure is one file and each section's text depends on the results only, so the report is the
    same either way.
    """
    from study.inputs.config import load_config

    cfg = cfg or load_config()
    goals = cfg.goals
    plots.use_style()
    fig_dir = out / "figures"
    res = load_results(root, cfg)
    f_paper = paper_objectives(res.samples, cfg.mechanism, cfg.goals)
    with _beside(_drawn_apart, root, out, cfg) as apart:
        summary = summary_section(res, f_paper)
        fronts = front_section(res, f_paper, fig_dir, goals)
        fronts += convergence_section(res, fig_dir)
        fronts += comparison_section(res)
        closing = questions_section(root)
        closing += compare_section(root, fig_dir)
        closing += sensitivity_section(root, fig_dir)
        closing += reproduction_section(out)
        drawn = apart.result()
    md = summary + drawn["paper_figures"] + fronts + drawn["kinetostatics"] + drawn["spacing"] + closing
    return write_text_atomic(out / "report.md", "\n".join(md))


def _drawn_apart(root: Path, out: Path, cfg: Config) -> dict[str, list[str]]:
    """The sections :func:`build_report` draws in its second process, from their own read of
    the stored results: the paper's figures, the kinetostatics and the spacing sections."""
    plots.use_style()
    res = load_results(root, cfg)
    fig_dir = out / "figures"
    return {
        "paper_figures": paper_figures_section(res, fig_dir, cfg.goals),
        "kinetostatics": kinetostatics_section(res, fig_dir),
        "spacing": spacing_section(res, fig_dir, root),
    }


@contextlib.contextmanager
def _beside(fn, *args) -> Iterator[Future]:
    """``fn(*args)`` in a second process (a fresh interpreter) while the block runs, as a
    future; with one core to run on, at once here. Should the block raise, the error shows once
    the second process has ended (the pool waits for it); an error there is raised by
    ``result()``, its type kept (an ``InputError`` stays one message)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if cores < 2:
        done: Future = Future()
        done.set_result(fn(*args))
        yield done
        return
    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as pool:
        yield pool.submit(fn, *args)


def sensitivity_section(root: Path, fig_dir: Path) -> list[str]:
    """Sweep, rounding, tolerance and Sobol tables and figures of every stored baseline
    (``make sensitivity``); a pointer to that target when none is stored.

    Long because it is the section's text for every stored baseline: the sweep, rounding,
    tolerance and Sobol tables, each beside the sentence that reads it; the numbers come from
    the sensitivity files.
    """
    if not (root / "sensitivity").exists():
        return ["## Sensitivity", "", "Not built yet: run `make sensitivity`.", ""]
    from study.experiments.sensitivity import METRICS, SOBOL_SHRINK, intervals, local_table

    base = root / "sensitivity"
    md = ["## Sensitivity and tolerances", ""]
    rnd = pd.read_parquet(base / "rounding.parquet")
    md += [
        "### Rounding: the paper's published design against its vector X",
        "",
        _table(rnd[rnd["quantity"].isin(METRICS + ["lower_width_mm"])].drop_duplicates("quantity")),
        "",
    ]
    for path in sorted((base / "sweeps").glob("baseline=*/sweeps.parquet")):
        name = path.parent.name.split("=", 1)[1]
        meta = read_meta(path)
        s = meta["settings"]
        sw = pd.read_parquet(path)
        center = sw[(sw["span"] == "local")].groupby("parameter", sort=False).nth(s["points"] // 2)
        base_row = center.iloc[0].copy()
        for p in DESIGN_COLUMNS:
            base_row[p] = meta["design_deg"][DESIGN_COLUMNS.index(p)]
        loc = local_table(sw, s["points"])
        itv = intervals(sw, base_row)
        md += [
            f"### Baseline `{name}`",
            "",
            f"One-at-a-time sweeps over +-{s['span']:.0%} of each bound range ({s['points']} points);"
            " `d_` columns are derivatives of each objective and main metric at the baseline per mm"
            " or per deg, `range_` columns the"
            " linearised change across the parameter's whole bound range (for ranking).",
            "",
            _table(loc[["parameter"] + [f"d_{m}" for m in METRICS] + [f"range_{m}" for m in OBJECTIVES]]),
            "",
            "Intervals (over the whole bound range) in which the design stays assemblable and keeps"
            " each goal it meets at the baseline (NaN: not met at the baseline value):",
            "",
            _table(itv),
            "",
        ]
        fig = plots.tornado(loc, OBJECTIVES)
        md += [f"![tornado {name}](figures/{_save(fig, fig_dir / f'tornado_{name}.png')})", ""]
        fig = plots.sweep_curves(sw[sw["span"] == "local"], OBJECTIVES)
        md += [f"![sweeps {name}](figures/{_save(fig, fig_dir / f'sweeps_{name}.png')})", ""]
        mc_path = base / "montecarlo" / f"baseline={name}" / "montecarlo.parquet"
        mc = pd.read_parquet(mc_path)
        mmeta = read_meta(mc_path)["settings"]
        share = {
            "assemblable": mc["assemblable"].mean(),
            **({"accepted": mc["accepted"].mean()} if "accepted" in mc else {}),
            **{f"meets {f}": mc[f"meets_{f}"].mean() for f in OBJECTIVES},
        }
        stats = (
            mc[["height_mm", "lower_width_mm", "top_width_mm", "theta10_range_deg"]]
            .describe(percentiles=[0.05, 0.5, 0.95])
            .T
        )
        md += [
            f"Monte Carlo over tolerances ({mmeta['distribution']}, +-{mmeta['tol_mm']} mm,"
            f" +-{mmeta['tol_deg']} deg, {len(mc)} samples, seed {mmeta['seed']}):",
            "",
            _table(stats.reset_index().rename(columns={"index": "metric"})),
            "",
            _table(pd.DataFrame([share])),
            "",
        ]
        fig = plots.tolerance_histograms(
            mc, ["height_mm", "lower_width_mm", "top_width_mm", "theta10_range_deg"]
        )
        md += [f"![tolerances {name}](figures/{_save(fig, fig_dir / f'tolerance_{name}.png')})", ""]
        sb = pd.read_parquet(base / "sobol" / f"baseline={name}" / "sobol.parquet")
        if sb.empty:
            md += ["No Sobol indices: the design cannot be assembled, so no box around it can.", ""]
            continue
        cell = sb.assign(cell=[f"{st:.3f} ± {c:.3f}" for st, c in zip(sb["ST"], sb["ST_conf"])])
        wide = cell.pivot_table(
            index="parameter", columns="output", values="cell", aggfunc="first", sort=False
        )
        md += [
            f"Sobol total-order indices with their 95 % confidence intervals (SALib, Saltelli sampling,"
            f" {int(sb['n_samples'].iloc[0])} samples) over the box +-{sb['box_span'].iloc[0]:.2%} of each"
            " bound range around the design: the largest box (from"
            f" +-{s['span']:.0%}, shrunk by {SOBOL_SHRINK}) in which every sample can be assembled,"
            " since Saltelli's estimator needs a mechanism at every sample point:",
            "",
            _table(wide.reset_index()),
            "",
        ]
        fig = plots.sobol_bars(sb)
        md += [f"![sobol {name}](figures/{_save(fig, fig_dir / f'sobol_{name}.png')})", ""]
        plt.close("all")
    return md


def single_design_report(x: np.ndarray, out: Path, label: str, cfg: Config | None = None) -> dict[str, str]:
    """The paper's figure set (items 2-7) for any single design into ``out``, with the model of
    ``cfg`` (default: the paper's)."""
    ev = evaluate(x, **(cfg.model if cfg is not None else {}), samples=FIGURE_SAMPLES)
    return design_figures(ev, Path(out), "design", label)
