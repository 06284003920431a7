"""The report (``make report`` -> reports/report.md and reports/figures/).

Reads only stored results (data/pareto, data/history, data/baseline, data/recommended.parquet,
data/sensitivity when present); the kinematics of a handful of designs are computed here to
draw them, nothing is optimised. Every number in the text and tables comes from those files
or from the model evaluated on a stored design.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from . import plots
from .campaign import load_fronts, recommend
from .designs import DESIGN_COLUMNS, named_design_deg, to_core
from .files import read_meta, write_text_atomic
from .metrics import OBJECTIVES, Evaluation, evaluate
from .problem import paper_objectives

FIGURE_SAMPLES = 720  # crank samples for the drawings [-]
F_COLS = ["f1", "f2", "f3", "f4", "f5"]


def design_from_row(row: pd.Series) -> np.ndarray:
    """A design (core units) from a row with the design columns l1_mm .. gamma_deg."""
    return to_core(row[list(DESIGN_COLUMNS)].to_numpy(dtype=float))


#: line drawings that also get a vector copy (same name, .svg) for print
VECTOR_COPIES = ("_path", "_cycle", "loci")


def _save(fig, path: Path) -> str:
    """Save a figure atomically (PNG, and SVG for the line drawings); return the PNG's name.

    No software or date stamps and a fixed SVG id salt, so the files depend on the data only."""
    path.parent.mkdir(parents=True, exist_ok=True)
    targets = [(path, {"Software": None})]
    if path.stem.endswith(VECTOR_COPIES):
        targets.append((path.with_suffix(".svg"), {"Date": None, "Creator": None}))
    with plt.rc_context({"svg.hashsalt": "study"}):
        for target, meta in targets:
            tmp = target.with_name(f".{target.stem}.tmp{target.suffix}")
            fig.savefig(tmp, metadata=meta)
            tmp.replace(target)
    plt.close(fig)
    return path.name


def design_figures(ev: Evaluation, out: Path, stem: str, label: str, gif: bool = True) -> dict[str, str]:
    """The paper's figure set (its Figs. 5-9 and an animation) for one evaluated design."""
    plots.use_style()
    names = {
        "path": _save(
            plots.absolute_path(ev, title=f"Absolute path of P: {label}"), out / f"{stem}_path.png"
        ),
        "cycle": _save(plots.cycle_diagram(ev, title=f"Cycle diagram: {label}"), out / f"{stem}_cycle.png"),
        "swing": _save(plots.swing_angle(ev, title=f"Swing angle: {label}"), out / f"{stem}_swing.png"),
        "horizontal": _save(
            plots.velocity_acceleration(ev, "horizontal", title=f"Horizontal motion of P: {label}"),
            out / f"{stem}_horizontal.png",
        ),
        "vertical": _save(
            plots.velocity_acceleration(ev, "vertical", title=f"Vertical motion of P: {label}"),
            out / f"{stem}_vertical.png",
        ),
    }
    if gif:
        path = out / f"{stem}_animation.gif"
        tmp = path.with_name(f".{path.stem}.tmp.gif")
        plots.animation(ev, tmp)
        tmp.replace(path)
        names["animation"] = path.name
    return names


def _table(df: pd.DataFrame, floatfmt: str = "{:.4g}") -> str:
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for _, r in df.iterrows():
        cells = [floatfmt.format(v) if isinstance(v, (float, np.floating)) else str(v) for v in r]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def build_report(root: Path = Path("data"), out: Path = Path("reports")) -> Path:
    """Build reports/report.md and its figures from the stored results."""
    from .summary import columns

    plots.use_style()
    fig_dir = out / "figures"
    fronts = load_fronts(root)
    rec = pd.read_parquet(root / "recommended.parquet")
    rec_meta = read_meta(root / "recommended.parquet")
    base = pd.read_parquet(root / "baseline" / "goal_attainment.parquet")
    history = pd.read_parquet(root / "history")
    history["algorithm"] = history["algorithm"].astype(str)
    runs = pd.DataFrame(
        [read_meta(p) for p in sorted((root / "pareto").glob("algorithm=*/seed=*/front.parquet"))]
    )
    samples = int(runs["config"].iloc[0]["problem"]["samples"])
    f_paper = paper_objectives(samples)

    # designs to draw: the paper's vector X and the recommended design
    x_paper = to_core(named_design_deg("paper-x"))
    x_rec = design_from_row(rec.iloc[0])
    ev_paper = evaluate(x_paper, samples=FIGURE_SAMPLES)
    ev_rec = evaluate(x_rec, samples=FIGURE_SAMPLES)
    figs = {
        "paper": design_figures(ev_paper, fig_dir, "paper", "paper-x"),
        "recommended": design_figures(ev_rec, fig_dir, "recommended", "recommended design"),
    }

    # three loci of different quality (paper Fig. 3): worst, middle and best d1 of the front
    order = fronts.sort_values("f2")
    picks = [order.iloc[-1], order.iloc[len(order) // 2], order.iloc[0]]
    fig, axes = plt.subplots(1, 3, figsize=(10, 4.2))
    for ax, row, name in zip(axes, picks, ("I", "II", "III")):
        ev = evaluate(design_from_row(row), samples=FIGURE_SAMPLES)
        plots.locus(ev, ax=ax, title=f"locus {name} ({row['algorithm']} seed {row['seed']})")
    loci = _save(fig, fig_dir / "loci.png")

    # views of the study
    marks = pd.DataFrame(
        [
            dict(zip(F_COLS, f_paper), label="paper-x"),
            dict(
                zip(F_COLS, base.loc[base["attain_factor"].idxmin(), F_COLS]), label="goal attainment (scipy)"
            ),
            dict(zip(F_COLS, rec.iloc[0][F_COLS]), label="recommended"),
        ]
    )
    pair = _save(plots.pair_plot(fronts, marks), fig_dir / "pairs.png")
    par = _save(
        plots.parallel_coordinates(fronts, F_COLS + list(DESIGN_COLUMNS), goals=dict.fromkeys(F_COLS, 0.0)),
        fig_dir / "parallel.png",
    )
    conv = _save(plots.convergence(history), fig_dir / "convergence.png")
    first = _save(plots.evaluations_to_first(runs), fig_dir / "evaluations_to_first.png")

    # comparison table
    rows = [("paper (rounded)", to_core(named_design_deg("paper"))), ("paper-x", x_paper)]
    best_base = base.loc[base["attain_factor"].idxmin()]
    rows.append((f"goal attainment ({best_base['method']})", design_from_row(best_base)))
    for algo in sorted(fronts["algorithm"].unique()):  # the recommendation rule, per algorithm
        best = recommend(fronts[fronts["algorithm"] == algo])["row"].iloc[0]
        rows.append((f"best {algo}", design_from_row(best)))
    rows.append(("recommended", x_rec))
    ev_all = evaluate(np.array([x for _, x in rows]), samples=samples)
    cols = columns(ev_all)
    keep = (
        list(DESIGN_COLUMNS)
        + F_COLS
        + [
            "height_mm",
            "lower_width_mm",
            "top_width_mm",
            "theta10_min_deg",
            "theta10_max_deg",
            "crank_at_lowest_deg",
            "swing_planting_min_deg",
            "swing_planting_max_deg",
            "swing_receiving_min_deg",
            "swing_receiving_max_deg",
            "assemblable",
        ]
    )
    comp = pd.DataFrame({"design": [n for n, _ in rows], **{c: cols[c] for c in keep}})
    comp_t = comp.set_index("design").T.reset_index().rename(columns={"index": "quantity"})

    n_runs = len(runs)
    dom = int(fronts["dominates_paper"].sum())
    meet = int(fronts["meets_all_goals"].sum())
    archive_dom = int(runs["archive_dominating_paper"].sum())
    archive_meet = int(runs["archive_meeting_all_goals"].sum())
    per_run = runs[
        [
            "algorithm",
            "seed",
            "evaluations",
            "wall_time_s",
            "front_size",
            "front_dominating_paper",
            "front_meeting_all_goals",
            "archive_size",
            "evaluations_to_first_dominating_paper",
            "evaluations_to_first_meeting_all_goals",
        ]
    ].sort_values(["algorithm", "seed"])

    reproduction = out / "reproduction.md"
    if not reproduction.exists():
        from .reproduce import write_reproduction

        write_reproduction(reproduction)
    repro_text = reproduction.read_text().split("\n", 1)[1]

    def img(name, alt):
        return f"![{alt}](figures/{name})"

    no_goal_note = (
        ""
        if meet
        else (
            "\n**No design of the combined front meets all five goals**; the recommended design is the"
            " best compromise by the rule below.\n"
        )
    )
    rec_unassemblable = (
        "" if bool(rec["assemblable"].iloc[0]) else "\n**The recommended design cannot be assembled.**\n"
    )
    md = [
        "# Double five-bar planting mechanism: study report",
        "",
        "Generated by `make report` from the stored results in `data/`; every number is read from"
        " those files or computed by the model from a stored design.",
        "",
        "## The study in numbers",
        "",
        f"- {n_runs} runs ({', '.join(sorted(runs['algorithm'].unique()))} x seeds"
        f" {sorted(runs['seed'].unique().tolist())}), {int(runs['evaluations'].sum()):,} evaluations in all.",
        f"- Combined final fronts: {len(fronts)} designs; {dom} are better than the paper's design"
        " in all five"
        f" objectives; {meet} meet all five goals (every f <= 0).",
        "- Archives (every non-dominated feasible design a run saw):"
        f" {int(runs['archive_size'].sum()):,} designs,"
        f" {archive_dom} better than the paper's, {archive_meet} meeting all goals.",
        f"- The paper's design (paper-x) in this model: f = ({', '.join(f'{v:.2f}' for v in f_paper)}).",
        f"- Recommended design: {rec_meta['recommended']}.",
        no_goal_note + rec_unassemblable,
        "## The paper's figures, for the paper's design and the recommended design",
        "",
        "### Loci of different quality (Fig. 3)",
        "",
        img(loci, "three loci with W1 and W2"),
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
        md += [
            f"### {title}",
            "",
            "| paper-x | recommended |",
            "|---|---|",
            f"| {img(figs['paper'][key], 'paper-x ' + key)}"
            f" | {img(figs['recommended'][key], 'recommended ' + key)} |",
            "",
        ]
    md += [
        "## The front",
        "",
        img(pair, "pair plot of f1..f5"),
        "",
        img(par, "parallel coordinates"),
        "",
        "## Convergence",
        "",
        img(conv, "hypervolume against evaluations"),
        "",
        img(first, "evaluations to the first design better than the paper's"),
        "",
        _table(per_run.astype(object).where(per_run.notna(), "never")),
        "",
        "## Designs compared",
        "",
        _table(comp_t),
        "",
        "Goal attainment (the paper's method from x0, solved again with scipy):",
        "",
        _table(base[["method", "attain_factor", "evaluations", "message", *F_COLS, "assemblable"]]),
        "",
    ]
    sens = sensitivity_section(root, fig_dir)
    md += sens
    md += ["## Reproduction of the paper", "", repro_text]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(md))
    return path


def sensitivity_section(root: Path, fig_dir: Path) -> list[str]:
    """Sweep, rounding, tolerance and Sobol tables and figures of every stored baseline
    (``make sensitivity``); a pointer to that target when none is stored."""
    if not (root / "sensitivity").exists():
        return ["## Sensitivity", "", "Not built yet: run `make sensitivity`.", ""]
    from .sensitivity import METRICS, intervals, local_table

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
        na = sb["non_assemblable_share"].iloc[0]
        wide = sb.pivot_table(index="parameter", columns="output", values="ST", sort=False).reset_index()
        md += [
            f"Sobol total-order indices over the +-{s['span']:.0%} box"
            f" ({int(sb['n_samples'].iloc[0])} samples;"
            f" {na:.1%} of them cannot be assembled: their f are the continued model's, and the"
            " column `assemblable` gives the indices of the assemblability indicator):",
            "",
            _table(wide),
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
