"""The report's sensitivity section: sweeps, rounding, tolerances and Sobol indices of every
stored baseline (``make sensitivity``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from study.documents.markdown import save_figure as _save
from study.documents.markdown import table as _table
from study.documents.report_data import Results
from study.figures import plots
from study.model.metrics import OBJECTIVES
from study.model.units import DESIGN_COLUMNS
from study.results.store import read_meta


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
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
        loc = local_table(sw, s["points"], meta.get("bounds_deg"))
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
