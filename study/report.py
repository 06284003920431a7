"""The report (``make report`` -> reports/report.md and reports/figures/).

Reads only stored results (data/pareto, data/history, data/baseline, data/recommended.parquet,
data/sensitivity when present); the kinematics of a handful of designs are computed here to
draw them, nothing is optimised. Every number in the text and tables comes from those files
or from the model evaluated on a stored design.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from . import plots
from .campaign import load_fronts, recommend
from .designs import DESIGN_COLUMNS, design_deg_from_row, named_design_deg, to_core
from .files import atomic_path, read_meta, write_text_atomic
from .metrics import OBJECTIVES, Evaluation, Goals, Stages, evaluate, swing_angle
from .problem import paper_objectives

FIGURE_SAMPLES = 720  # crank samples for the drawings [-]
F_COLS = ["f1", "f2", "f3", "f4", "f5"]

#: line drawings that also get a vector copy (same name, .svg) for print
VECTOR_COPIES = ("_path", "_cycle", "loci")


def _save(fig, path: Path) -> str:
    """Save a figure atomically (PNG, and SVG for the line drawings); return the PNG's name.

    No software or date stamps and a fixed SVG id salt, so the files depend on the data only."""
    targets = [(path, {"Software": None})]
    if path.stem.endswith(VECTOR_COPIES):
        targets.append((path.with_suffix(".svg"), {"Date": None, "Creator": None}))
    with plt.rc_context({"svg.hashsalt": "study"}):
        for target, meta in targets:
            with atomic_path(target) as tmp:
                fig.savefig(tmp, metadata=meta)
    plt.close(fig)
    return path.name


def cycle_curves(ev: Evaluation, n: int = 0, stages: Stages = Stages()) -> pd.DataFrame:
    """One design's cycle as a table in human units: ``crank_deg``, ``x_mm``, ``y_mm`` (P on the
    absolute path), ``psi_deg`` (swing angle), ``vx_m_s``, ``vy_m_s``, ``ax_m_s2``, ``ay_m_s2``
    and ``assemblable``: the data of the swing and velocity figures."""
    k = ev.kinematics
    return pd.DataFrame(
        {
            "crank_deg": np.degrees(k.theta3[n]),
            "x_mm": k.X_P[n],
            "y_mm": k.Y_P[n],
            "psi_deg": np.degrees(swing_angle(k, stages)[n]),
            "vx_m_s": k.VX_P[n] * 1e-3,
            "vy_m_s": k.VY_P[n] * 1e-3,
            "ax_m_s2": k.aP.real[n] * 1e-3,
            "ay_m_s2": k.aP.imag[n] * 1e-3,
            "assemblable": bool(ev.assemblable[n]),
        }
    )


def _nearest_sample(ev: Evaluation, angle: float, n: int = 0) -> int:
    """The crank sample nearest to ``angle`` [rad], on the circle. [-]"""
    d = np.angle(np.exp(1j * (ev.kinematics.theta3[n] - angle)))
    return int(np.argmin(np.abs(d)))


def stage_points(ev: Evaluation, n: int = 0, stages: Stages = Stages()) -> dict[str, int]:
    """Sample indices of the cycle's named positions, in the order of the cycle from the
    receiving point: c (best receiving point), the planting stage's start, a (lowest), its
    end, b (highest), and the return half-way from b on to c. [-]"""
    m = ev.metrics
    th = ev.kinematics.theta3[n]
    i_b = int(m["i_highest"][n])
    back = 0.5 * (th[i_b] + stages.receiving_point + 2 * np.pi)
    return {
        "c, receiving": _nearest_sample(ev, stages.receiving_point, n),
        "planting starts": _nearest_sample(ev, stages.planting[0], n),
        "a, lowest": int(m["i_lowest"][n]),
        "planting ends": _nearest_sample(ev, stages.planting[1], n),
        "b, highest": i_b,
        "return": _nearest_sample(ev, back, n),
    }


def design_figures(
    ev: Evaluation, out: Path, stem: str, label: str, gif: bool = True, stages: Stages = Stages()
) -> dict[str, str]:
    """The paper's figure set (its Figs. 5-9 and an animation) for one evaluated design."""
    plots.use_style()
    curves = cycle_curves(ev, 0, stages)
    where = stage_points(ev, 0, stages)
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
            plots.swing_angle(curves, title=f"Swing angle: {label}", stages=stages), out / f"{stem}_swing.png"
        ),
    }
    for direction in ("horizontal", "vertical"):
        fig = plots.velocity_acceleration(
            curves, direction, title=f"{direction.capitalize()} motion of P: {label}", stages=stages
        )
        names[direction] = _save(fig, out / f"{stem}_{direction}.png")
    if gif:
        path = out / f"{stem}_animation.gif"
        with atomic_path(path) as tmp:
            plots.animation(ev, tmp)
        names["animation"] = path.name
    return names


def _table(df: pd.DataFrame, floatfmt: str = "{:.4g}") -> str:
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for _, r in df.iterrows():
        cells = [floatfmt.format(v) if isinstance(v, (float, np.floating)) else str(v) for v in r]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _img(name: str, alt: str) -> str:
    return f"![{alt}](figures/{name})"


@dataclass(frozen=True)
class Results:
    """The stored results the report reads (read once, shared by every section)."""

    fronts: pd.DataFrame
    rec: pd.DataFrame
    rec_meta: dict
    base: pd.DataFrame
    history: pd.DataFrame
    runs: pd.DataFrame

    @property
    def samples(self) -> int:
        """Crank samples of the campaign's problem. [-]"""
        return int(self.runs["config"].iloc[0]["problem"]["samples"])


def load_results(root: Path) -> Results:
    """Read the fronts, the recommendation, the baseline, the history and the run metadata."""
    history = pd.read_parquet(root / "history")
    history["algorithm"] = history["algorithm"].astype(str)
    runs = pd.DataFrame(
        [read_meta(p) for p in sorted((root / "pareto").glob("algorithm=*/seed=*/front.parquet"))]
    )
    return Results(
        fronts=load_fronts(root),
        rec=pd.read_parquet(root / "recommended.parquet"),
        rec_meta=read_meta(root / "recommended.parquet"),
        base=pd.read_parquet(root / "baseline" / "goal_attainment.parquet"),
        history=history,
        runs=runs,
    )


def _design(row) -> np.ndarray:
    return to_core(design_deg_from_row(row))


def summary_section(res: Results, f_paper: np.ndarray) -> list[str]:
    """The report's title and the study in numbers."""
    runs, fronts = res.runs, res.fronts
    dom = int(fronts["dominates_paper"].sum())
    meet = int(fronts["meets_all_goals"].sum())
    no_goal_note = (
        ""
        if meet
        else (
            "\n**No design of the combined front meets all five goals**; the recommended design is the"
            " best compromise by the rule below.\n"
        )
    )
    rec_unassemblable = (
        "" if bool(res.rec["assemblable"].iloc[0]) else "\n**The recommended design cannot be assembled.**\n"
    )
    return [
        "# Double five-bar planting mechanism: study report",
        "",
        "Generated by `make report` from the stored results in `data/`; every number is read from"
        " those files or computed by the model from a stored design.",
        "",
        "## The study in numbers",
        "",
        f"- {len(runs)} runs ({', '.join(sorted(runs['algorithm'].unique()))} x seeds"
        f" {sorted(runs['seed'].unique().tolist())}), {int(runs['evaluations'].sum()):,} evaluations in all.",
        f"- Combined final fronts: {len(fronts)} designs; {dom} are better than the paper's design"
        " in all five"
        f" objectives; {meet} meet all five goals (every f <= 0).",
        "- Archives (every non-dominated feasible design a run saw):"
        f" {int(runs['archive_size'].sum()):,} designs,"
        f" {int(runs['archive_dominating_paper'].sum())} better than the paper's,"
        f" {int(runs['archive_meeting_all_goals'].sum())} meeting all goals.",
        f"- The paper's design (paper-x) in this model: f = ({', '.join(f'{v:.2f}' for v in f_paper)}).",
        f"- Recommended design: {res.rec_meta['recommended']}.",
        no_goal_note + rec_unassemblable,
    ]


def paper_figures_section(res: Results, fig_dir: Path, goals: Goals, stages: Stages) -> list[str]:
    """The paper's figures (Figs. 3, 5-9 and an animation) for paper-x and the recommended design."""
    ev_paper = evaluate(
        to_core(named_design_deg("paper-x")), samples=FIGURE_SAMPLES, goals=goals, stages=stages
    )
    ev_rec = evaluate(_design(res.rec.iloc[0]), samples=FIGURE_SAMPLES, goals=goals, stages=stages)
    figs = {
        "paper": design_figures(ev_paper, fig_dir, "paper", "paper-x", stages=stages),
        "recommended": design_figures(ev_rec, fig_dir, "recommended", "recommended design", stages=stages),
    }
    # three loci of different quality (paper Fig. 3): worst, middle and best d1 of the front
    order = res.fronts.sort_values("f2")
    picks = [order.iloc[-1], order.iloc[len(order) // 2], order.iloc[0]]
    fig, axes = plt.subplots(1, 3, figsize=(10, 4.2))
    for ax, row, name in zip(axes, picks, ("I", "II", "III")):
        ev = evaluate(_design(row), samples=FIGURE_SAMPLES, goals=goals, stages=stages)
        plots.locus(ev, ax=ax, title=f"locus {name} ({row['algorithm']} seed {row['seed']})", goals=goals)
    loci = _save(fig, fig_dir / "loci.png")
    md = [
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


def front_section(res: Results, f_paper: np.ndarray, fig_dir: Path, goals: Goals) -> list[str]:
    """The pair plot and the parallel coordinates of the combined front."""
    base = res.base
    marks = pd.DataFrame(
        [
            dict(zip(F_COLS, f_paper), label="paper-x"),
            dict(
                zip(F_COLS, base.loc[base["attain_factor"].idxmin(), F_COLS]), label="goal attainment (scipy)"
            ),
            dict(zip(F_COLS, res.rec.iloc[0][F_COLS]), label="recommended"),
        ]
    )
    pair = _save(plots.pair_plot(res.fronts, marks, goals=goals), fig_dir / "pairs.png")
    columns = F_COLS + list(DESIGN_COLUMNS)
    par = _save(
        plots.parallel_coordinates(res.fronts, columns, goals=dict.fromkeys(F_COLS, 0.0)),
        fig_dir / "parallel.png",
    )
    return ["## The front", "", _img(pair, "pair plot of f1..f5"), "", _img(par, "parallel coordinates"), ""]


#: the per-run table of the convergence section
PER_RUN = [
    "algorithm", "seed", "evaluations", "wall_time_s", "front_size", "front_dominating_paper",
    "front_meeting_all_goals", "archive_size", "evaluations_to_first_dominating_paper",
    "evaluations_to_first_meeting_all_goals",
]  # fmt: skip


def convergence_section(res: Results, fig_dir: Path) -> list[str]:
    """Hypervolume against evaluations, evaluations to the first good design, per-run table."""
    conv = _save(plots.convergence(res.history), fig_dir / "convergence.png")
    first = _save(plots.evaluations_to_first(res.runs), fig_dir / "evaluations_to_first.png")
    per_run = res.runs[PER_RUN].sort_values(["algorithm", "seed"])
    return [
        "## Convergence",
        "",
        _img(conv, "hypervolume against evaluations"),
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


def comparison_section(res: Results, goals: Goals, stages: Stages) -> list[str]:
    """The paper's designs, the goal attainment baseline, each algorithm's best and the
    recommended design side by side; then the goal attainment runs."""
    from .summary import columns

    base, fronts = res.base, res.fronts
    rows = [
        ("paper (rounded)", to_core(named_design_deg("paper"))),
        ("paper-x", to_core(named_design_deg("paper-x"))),
    ]
    best_base = base.loc[base["attain_factor"].idxmin()]
    rows.append((f"goal attainment ({best_base['method']})", _design(best_base)))
    for algo in sorted(fronts["algorithm"].unique()):  # the recommendation rule, per algorithm
        best = recommend(fronts[fronts["algorithm"] == algo])["row"].iloc[0]
        rows.append((f"best {algo}", _design(best)))
    rows.append(("recommended", _design(res.rec.iloc[0])))
    cols = columns(evaluate(np.array([x for _, x in rows]), samples=res.samples, goals=goals, stages=stages))
    keep = list(DESIGN_COLUMNS) + F_COLS + COMPARED
    comp = pd.DataFrame({"design": [n for n, _ in rows], **{c: cols[c] for c in keep}})
    comp_t = comp.set_index("design").T.reset_index().rename(columns={"index": "quantity"})
    return [
        "## Designs compared",
        "",
        _table(comp_t),
        "",
        "Goal attainment (the paper's method from x0, solved again with scipy):",
        "",
        _table(base[["method", "attain_factor", "evaluations", "message", *F_COLS, "assemblable"]]),
        "",
    ]


def reproduction_section(out: Path) -> list[str]:
    """The reproduction table (``reproduction.md`` in ``out``, written first when missing)."""
    reproduction = out / "reproduction.md"
    if not reproduction.exists():
        from .reproduce import write_reproduction

        write_reproduction(reproduction)
    return ["## Reproduction of the paper", "", reproduction.read_text().split("\n", 1)[1]]


def build_report(
    root: Path = Path("data"), out: Path = Path("reports"), goals: Goals = Goals(), stages: Stages = Stages()
) -> Path:
    """Build reports/report.md and its figures from the stored results, one section after
    another. Every figure is closed once saved, so any matplotlib backend serves."""
    plots.use_style()
    fig_dir = out / "figures"
    res = load_results(root)
    f_paper = paper_objectives(res.samples)
    md = summary_section(res, f_paper)
    md += paper_figures_section(res, fig_dir, goals, stages)
    md += front_section(res, f_paper, fig_dir, goals)
    md += convergence_section(res, fig_dir)
    md += comparison_section(res, goals, stages)
    md += sensitivity_section(root, fig_dir)
    md += reproduction_section(out)
    return write_text_atomic(out / "report.md", "\n".join(md))


def sensitivity_section(root: Path, fig_dir: Path) -> list[str]:
    """Sweep, rounding, tolerance and Sobol tables and figures of every stored baseline
    (``make sensitivity``); a pointer to that target when none is stored."""
    if not (root / "sensitivity").exists():
        return ["## Sensitivity", "", "Not built yet: run `make sensitivity`.", ""]
    from .sensitivity import METRICS, SOBOL_SHRINK, intervals, local_table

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


def single_design_report(x: np.ndarray, out: Path, label: str) -> dict[str, str]:
    """The paper's figure set (items 2-7) for any single design into ``out``."""
    ev = evaluate(x, samples=FIGURE_SAMPLES)
    return design_figures(ev, Path(out), "design", label)
