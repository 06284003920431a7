"""The report's spacing section (issue 20): which plant spacings a design serves, fixed and
re-tuned by the workshop's adjustment, and the multi-spacing study's answer.

The curves come from the model at each spacing (the rate kept): the hole width and |vx| at the
lowest point of the design as it is, and of the design re-tuned at that spacing
(``study.search.retune``, seeded); the ranges and counts from the stored rows
(``spacing_accepted_min_mm``, ``spacing_accepted_max_mm``), the multi-spacing study from
``DATA/spacing`` (``make spacing``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from study.documents.markdown import img as _img
from study.documents.markdown import save_figure as _save
from study.documents.markdown import table as _table
from study.figures import plots
from study.inputs.designs import design_deg_from_row, named_design_deg
from study.model.columns import COLUMNS, DRIVE_TORQUE_PEAK, HOLE_WIDTH
from study.model.records import F_COLS
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.layout import Layout
from study.search.retune import Adjustment, retune

#: the spacings of the curves [mm] (growers plant rapeseed at 200..300 mm)
CURVE_SPACINGS_MM = tuple(range(150, 401, 25))
#: the seed of the re-tuning searches behind the curves
SEED = 0


def curves(designs: dict[str, np.ndarray], cfg, spacings=CURVE_SPACINGS_MM) -> pd.DataFrame:
    """Hole width [mm] and |vx| at the lowest point [m/s] against the spacing [mm], per design
    (core units) fixed and re-tuned; with the verdict at each spacing (the re-tuned setting's
    place on the frame included, ``retune.Placement``) and the path's shifts on the frame.
    Columns ``design``, ``setting``, ``spacing_mm``, ``hole_width_max_mm``,
    ``abs_vx_at_lowest_m_s``, ``receiving_shift_mm``, ``receiving_turn_deg``, ``lowest_shift_mm``,
    ``accepted``."""
    from study.experiments.spacing import shift_columns
    from study.model.kernel import KERNEL_METRICS
    from study.search.retune import evaluate_at, position_of

    adjustment = Adjustment.of(cfg)
    rng = np.random.default_rng(SEED)
    rows = []
    for name, x in designs.items():
        own = position_of(cfg, x[None, :])[0]
        for s in spacings:
            at = cfg.at_spacing(s)
            for setting, xs in (("fixed", x), ("re-tuned", retune(cfg, x, s, adjustment, rng).x)):
                r = evaluate_at(at, xs[None, :], own)
                A = r.metrics
                rows.append({"design": name, "setting": setting, "spacing_mm": float(s),
                             HOLE_WIDTH: A[0, KERNEL_METRICS.index(COLUMNS[HOLE_WIDTH].core)],
                             "abs_vx_at_lowest_m_s": abs(A[0, KERNEL_METRICS.index("VX_lowest")]) * 1e-3,
                             "vx_limit_m_s": at.acceptance.vx_max_share * at.mechanism.v * 1e-3,
                             "hole_limit_mm": at.acceptance.hole_width_max,
                             **{k: float(v[0]) for k, v in shift_columns(r.shifts).items()},
                             "accepted": bool(np.all(np.nan_to_num(r.G, nan=1.0) <= 0))})  # fmt: skip
    return pd.DataFrame(rows)


def served(c: pd.DataFrame) -> pd.DataFrame:
    """Per design and setting, the curve's spacings where it is accepted. [mm]"""
    out = []
    for (name, setting), g in c.groupby(["design", "setting"], sort=False):
        ok = g.loc[g["accepted"], "spacing_mm"]
        out.append({"design": name, "setting": setting,
                    "accepted at [mm]": ", ".join(f"{v:g}" for v in ok) or "none"})  # fmt: skip
    return pd.DataFrame(out)


def widest(front: pd.DataFrame) -> pd.Series | None:
    """The accepted design of a front with the widest accepted spacing interval, or None."""
    if "spacing_accepted_min_mm" not in front:
        return None
    acc = front[front["accepted"]]
    if acc.empty:
        return None
    width = acc["spacing_accepted_max_mm"] - acc["spacing_accepted_min_mm"]
    return acc.loc[width.idxmax()]


def _f(row) -> str:
    return ", ".join(f"{c} {row[c]:+.2f}" for c in F_COLS)


def section(res, fig_dir: Path, root: Path) -> list[str]:
    """The spacing section of the report. Long because it is the section's text, each paragraph
    beside the numbers it states; every number is computed here from the stored rows, the
    multi-spacing study's files and the model, none typed."""
    cfg = res.cfg
    s0 = cfg.mechanism.spacing
    adjustable = ", ".join(cfg["spacing"]["adjustable"])
    md = ["## Spacing: the plant spacings a design serves", ""]
    md += [
        f"Every design is judged at one operating point, {s0:.0f} mm between plants at"
        f" {cfg['mechanism']['crank_speed_r_min']:g} plants per minute. A transplanter sets its spacing"
        " s = 2 pi v / omega by the ratio between its ground wheel and the planting mechanism: the"
        " mechanism stays, the forward speed follows. At a fixed rate only the hole width, |vx| at"
        " the lowest point (and d1, d2: f2, f3) depend on the spacing; the swing, the transmission,"
        " the height and the drive do not. Each stored row carries the interval of spacings around"
        f" {s0:.0f} mm over which the design stays accepted (`spacing_accepted_min_mm`,"
        " `spacing_accepted_max_mm`, searched within 100..600 mm, each end located to 0.01 mm) and"
        " the spacing at which the duckbill stands still at the lowest point (`spacing_zero_speed_mm`)."
        f" Re-tuned: the adjustable parameters ({adjustable}; `[spacing] adjustable`) set anew for"
        " that spacing, the rest of the design unchanged: accepted first, then closest to the goals"
        " (ASF), never worse than the design's own setting (`python -m study retune`). A re-tuned"
        " setting is accepted only where the path stays where the frame holds things: the receiving"
        f" point c within {cfg['spacing']['receiving_shift_max_mm']:g} mm and the duckbill there within"
        f" {cfg['spacing']['receiving_turn_max_deg']:g}° of the design's own setting (the feeder), the"
        f" lowest point within {cfg['spacing']['lowest_shift_max_mm']:g} mm in height (the depth"
        " setting; `[spacing] receiving_shift_max_mm`, `receiving_turn_max_deg`, `lowest_shift_max_mm`).",
        "",
    ]
    rec = design_deg_from_row(res.rec.iloc[0], "the recommended design")
    designs = {"paper-x": to_core(named_design_deg("paper-x")), "recommended": to_core(rec)}
    folder = Layout(root).study("spacing")
    study_front = folder.load_front() if folder.front.exists() else None
    if study_front is not None and len(study_front) and study_front["accepted_at_every_spacing"].any():
        ok = study_front[study_front["accepted_at_every_spacing"]]
        best = ok.loc[ok["f1"].idxmin()]  # the tallest path, as the answer below names it
        designs["multi-spacing"] = to_core(np.array([best[c] for c in DESIGN_COLUMNS], dtype=float))
    c = curves(designs, cfg)
    fig = plots.spacing_curves(c)
    grid = served(c)
    md += ["### Hole width and horizontal speed against the spacing", "",
           _img(_save(fig, fig_dir / "spacing_curves.png"), "hole width and vx against spacing"), "",
           "Where each is accepted on this grid of spacings (the rate kept):", "",
           _table(grid), ""]  # fmt: skip
    rows = []
    ranges = {}
    for name, st in res.studies.items():
        f = st.front
        if "spacing_accepted_min_mm" not in f:
            continue
        acc = f[f["accepted"]]
        w = acc["spacing_accepted_max_mm"] - acc["spacing_accepted_min_mm"]
        ranges[name] = w
        wide = widest(f)
        span = "none" if wide is None else (
            f"{wide['spacing_accepted_min_mm']:.1f}..{wide['spacing_accepted_max_mm']:.1f}")  # fmt: skip
        rows.append({"study": name, "accepted designs": len(acc),
                     "median width [mm]": float(w.median()) if len(w) else np.nan,
                     "widest [mm]": float(w.max()) if len(w) else np.nan,
                     "widest from..to [mm]": span})  # fmt: skip
    if ranges:
        fig = plots.spacing_ranges(ranges)
        md += ["### The spacing ranges of the accepted designs (each study's global Pareto front)", "",
               _img(_save(fig, fig_dir / "spacing_ranges.png"), "spacing ranges"), "",
               _table(pd.DataFrame(rows)), ""]  # fmt: skip
    md += ["### The widest range one design serves", ""]
    fixed = [(name, widest(st.front)) for name, st in res.studies.items()]
    fixed = [(n, r) for n, r in fixed if r is not None]
    if fixed:
        name, r = max(fixed, key=lambda t: t[1]["spacing_accepted_max_mm"] - t[1]["spacing_accepted_min_mm"])
        md += [
            f"- **Fixed**: {r['spacing_accepted_max_mm'] - r['spacing_accepted_min_mm']:.1f} mm, from"
            f" {r['spacing_accepted_min_mm']:.1f} to {r['spacing_accepted_max_mm']:.1f} mm (a design of the"
            f" {name} study's global front; height {r['height_mm']:.0f} mm; {_f(r)}; paper-x serves"
            f" {_paper_range(cfg)})."
        ]
    else:
        md += ["- **Fixed**: no accepted design in the stored fronts."]
    md += _adjusted(study_front, folder, cfg, grid)
    md += ["", "(Fixed: over the accepted designs of every study's global front. With the adjustment:"
           " the multi-spacing study's global front, `make spacing`.)", ""]  # fmt: skip
    md += _reach(folder, cfg)
    return md


def _reach(folder, cfg) -> list[str]:
    """Which adjustment buys the range (issue 27 item 2): per adjustment set of ``[spacing]
    adjustment_sets`` the widest interval one mechanism serves, what stops it, what it costs,
    from the multi-spacing study's ``reach/reach.parquet``."""
    step = cfg["spacing"]["check_step_mm"]
    head = ["### Which adjustment buys the range", ""]
    if not folder.reach.exists():
        return [*head, "Not yet searched: `make spacing`, then `make report`.", ""]
    r = pd.read_parquet(folder.reach)
    rows = []
    for _, a in r.iterrows():
        served = "none" if a["served_min_mm"] != a["served_min_mm"] else (
            f"{a['served_min_mm']:g}..{a['served_max_mm']:g}")  # fmt: skip
        cost = "" if served == "none" else (f"{_f(a)}; drive {a[DRIVE_TORQUE_PEAK]:.2f} N m")
        rows.append({"adjustment": a["adjustment"].replace("+", ", "), "served [mm]": served,
                     "stopped below by": a["stopped_below"] or "-",
                     "stopped above by": a["stopped_above"] or "-",
                     "its design at the configured spacing": cost or "-",
                     "evaluations": f"{int(a['evaluations']):,}"})  # fmt: skip
    any_range = bool(r["serves_200_to_300"].any())
    answer = (f"{', '.join(r.loc[r['serves_200_to_300'], 'adjustment'])} serves 200..300 mm" if any_range
              else "no adjustment set serves 200..300 mm")  # fmt: skip
    return [*head,
            "For each adjustment a workshop can build (`[spacing] adjustment_sets`), a search aimed at"
            " it grows the interval of spacings one mechanism serves (every criterion and the path in"
            f" place at each spacing, checked every {step:g} mm; one setting per spacing), each step a"
            f" multi-spacing DE started from the step before: {_reach_search(folder.reach, cfg)}."
            f" **Answer: {answer}.** What stops each side is the least violating design's"
            " worst criterion at the first spacing it fails. Each interval is a lower bound: its"
            f" design is accepted at every {step:g} mm of it, but a search of this budget does not show"
            " that no design serves more, and another seed moves the intervals (decisions, \"Which"
            " adjustment buys the range\", measures by how much). A search from the crank's serving"
            " designs toward less crank travel, and what the search box (`[bounds]`) costs re-phasing,"
            " run outside `make all` (`tools/crank_span.py`; decisions, \"From the adjustable crank"
            " toward the cheap adjustments\" and the two sections after it: with pivot B or C beyond"
            " the paper's bounds, re-phasing alone serves 200..300 mm, and the engineering study asked"
            " for that range recommends such a design as made).", "",
            _table(pd.DataFrame(rows)), ""]  # fmt: skip


def _reach_search(path, cfg) -> str:
    """How the reach search grew, from its file's metadata: the order (within the range it fills
    first where it has one and the configured spacing is in it), the seed and the budget."""
    from study.results.store import read_meta

    meta = read_meta(path)
    first, s0 = meta.get("first_mm"), float(cfg.mechanism.spacing)
    order = "below the configured spacing first, then above, in turn"
    if first and first[0] <= s0 <= first[1]:
        order = (f"within {first[0]:g}..{first[1]:g} mm (where growers plant rapeseed) first, below the"
                 " configured spacing first and then above, then beyond on each side not yet"
                 " closed")  # fmt: skip
    r = meta.get("settings", {}).get("reach")
    if not r:
        return order
    n = r.get("retries", 0)
    tries = "once more, longer" if n == 1 else f"{n} more times, each longer"
    again = f"; a step no design serves is tried {tries}" if n else ""
    return (f"{order} (seed {r['seed']}; {r['pop_size']} designs x {r['n_gen']} generations per direction and"
            f" step{again})")  # fmt: skip


def _paper_range(cfg) -> str:
    from study.results.rows import reference_row

    r = reference_row(cfg)
    return f"{r['spacing_accepted_min_mm']:.1f}..{r['spacing_accepted_max_mm']:.1f} mm"


def _adjusted(front, folder, cfg, grid: pd.DataFrame) -> list[str]:
    """The multi-spacing study's answer: its designs accepted at every spacing of the list, or
    how close its runs came; where it has not been run, what the re-tuned designs of the grid
    (``grid``: :func:`served`) serve."""
    spacings = ", ".join(f"{s:g}" for s in cfg["spacing"]["spacings_mm"])
    if front is None:
        retuned = grid[grid["setting"] == "re-tuned"]
        each = "; ".join(f"{r['design']} at {r['accepted at [mm]']} mm" if r["accepted at [mm]"] != "none"
                         else f"{r['design']} at none" for _, r in retuned.iterrows())  # fmt: skip
        return [f"- **With the adjustment**: re-tuned for each spacing of the grid above, {each}. The"
                f" multi-spacing study (one mechanism searched to be accepted at every spacing of"
                f" {spacings} mm) has not been run: `make spacing` (part of `make all`), then"
                " `make report`."]  # fmt: skip
    ok = front[front["accepted_at_every_spacing"]] if len(front) else front
    if len(ok):
        best = ok.loc[(ok["f1"]).idxmin()]
        return [f"- **With the adjustment**: {len(ok)} designs of the multi-spacing study's global front"
                f" are accepted at every spacing of {spacings} mm, each with its own setting per spacing;"
                f" the tallest path among them: height {best['height_mm']:.0f} mm, {_f(best)} (at the"
                " configured spacing)."]  # fmt: skip
    closest = pd.read_parquet(folder.closest)
    c = closest.loc[closest["violation"].idxmin()]
    stops = "; ".join(
        f"at {col.removeprefix('accepted_at_')} mm {c['worst_at_' + col.removeprefix('accepted_at_')]}"
        f" (violation {c['violation_at_' + col.removeprefix('accepted_at_')]:.3f})"
        for col in closest.columns if col.startswith("accepted_at_") and col != "accepted_at_every_spacing"
        and not c[col]
    )  # fmt: skip
    return [f"- **With the adjustment**: no design accepted at every spacing of {spacings} mm in"
            f" {len(closest)} runs x {int(c['evaluations']):,} evaluations from random starts. The closest"
            f" (total violation {c['violation']:.3f}) fails {stops}; it presses against:"
            f" {c['pressed_bounds'] or 'no bound'}."]  # fmt: skip
