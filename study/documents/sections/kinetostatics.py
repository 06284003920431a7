"""The report's kinetostatics section (issue 19): what it takes to drive paper-x and the recommended
design, at every planting rate, what a newton-metre buys on the engineering front, and how the
comparison with paper-x moves with the mass assumptions.

The curves come from the reference kinetostatics (``study.model.dynamics``), their gravity and
inertia parts solved once and combined for each rate; the front's numbers from its stored rows
and, for the other mass models, from the compiled dynamics (``study.model.kernel_dynamics``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd

from study.documents.markdown import img as _img
from study.documents.markdown import save_figure as _save
from study.documents.markdown import table as _table
from study.figures import plots
from study.inputs.designs import design_deg_from_row, named_design_deg
from study.model.columns import DRIVE_LOADS, DRIVE_TORQUE_PEAK, PIN_FORCE_PEAK
from study.model.dynamics import MassModel, cycle_metrics, kinetostatics
from study.model.kernel_dynamics import DYNAMICS_METRICS, dynamics_metrics
from study.model.kinematics import crank_grid, solve
from study.model.records import F_COLS
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.fronts import no_worse_everywhere

#: planting rates of the rate table and figure [plants/min] (one plant per crank turn)
RATES = tuple(range(30, 121, 10))
#: the rates of the torque curves [plants/min]
CURVE_RATES = (60, 120)
#: the mass models the comparison with paper-x is repeated with (issue 19 item 6)
MASS_VARIANTS = {
    "planting unit 0.75 kg": {"planting_unit_mass_kg": 0.75},
    "planting unit 3 kg": {"planting_unit_mass_kg": 3.0},
    "linear density halved": {"link_mass_kg_per_m": 0.59},
    "linear density doubled": {"link_mass_kg_per_m": 2.36},
}
#: the drive's criteria of "no worse than paper-x"
DRIVE_COLUMNS = DRIVE_LOADS


def _omega(rate: float) -> float:
    """Crank speed of a planting rate. [plants/min] -> [rad/s]"""
    return 2.0 * np.pi * rate / 60.0


def curves(x_deg: np.ndarray, cfg, rates=CURVE_RATES, samples: int = 360) -> pd.DataFrame:
    """Drive torque and shaking force of one design over the crank cycle at each rate.

    Columns ``rate_per_min``, ``crank_deg``, ``drive_torque_N_m``, ``shaking_x_N``,
    ``shaking_y_N``. [plants/min, deg, N m, N]
    """
    kin = solve(to_core(x_deg)[None, :], crank_grid(samples), cfg.mechanism)
    ks = kinetostatics(kin, cfg.mass)
    parts = []
    for rate in rates:
        loads = ks.at_speed(_omega(rate))
        shaking = ks.shaking_force(loads)[0]
        parts.append(pd.DataFrame({
            "rate_per_min": rate, "crank_deg": np.degrees(kin.theta3[0]),
            "drive_torque_N_m": loads.drive_torque[0],
            "shaking_x_N": shaking.real, "shaking_y_N": shaking.imag,
        }))  # fmt: skip
    return pd.concat(parts, ignore_index=True)


def rate_table(x_deg: np.ndarray, cfg, rates=RATES, samples: int = 360) -> pd.DataFrame:
    """Peak drive torque [N m], peak drive power [W] and largest pin force [N] of one design at
    each planting rate (the spacing kept), from its gravity and inertia parts solved once."""
    kin = solve(to_core(x_deg)[None, :], crank_grid(samples), cfg.mechanism)
    rows = []
    for rate in rates:
        m = cycle_metrics(kin, cfg.mass, omega=_omega(rate))
        rows.append({"rate_per_min": rate, **{k: float(m[k][0]) for k in
                     (DRIVE_TORQUE_PEAK, "drive_power_peak_W", PIN_FORCE_PEAK)}})  # fmt: skip
    return pd.DataFrame(rows)


def peaks(designs: dict[str, np.ndarray], cfg) -> pd.DataFrame:
    """The dynamics metrics of named designs at the operating point, one column per design."""
    x = to_core(np.array(list(designs.values())))
    m = cycle_metrics(solve(x, crank_grid(cfg.samples), cfg.mechanism), cfg.mass)
    return pd.DataFrame(
        {"quantity": list(m), **{name: [m[k][i] for k in m] for i, name in enumerate(designs)}}
    )


def tradeoff(front: pd.DataFrame, torque_paper: float, accepted_only: bool = True) -> pd.DataFrame:
    """What a newton-metre buys: a front's designs (its accepted ones, or all) by peak drive torque
    relative to paper-x's, the best of each objective and the tallest path in each band.
    [-, mm, deg]"""
    acc = front[front["accepted"]] if accepted_only and "accepted" in front else front
    if acc.empty or DRIVE_TORQUE_PEAK not in acc:
        return pd.DataFrame()
    ratio = acc[DRIVE_TORQUE_PEAK] / torque_paper
    edges = [0.0, 0.5, 0.75, 0.9, 1.0, 1.25, 1.5, 2.0, 3.0, np.inf]
    band = pd.cut(ratio, edges, right=True)
    rows = []
    for b, group in acc.groupby(band, observed=True):
        rows.append({"torque / paper-x": f"{b.left:g}..{b.right:g}", "designs": len(group),
                     **{f"best {f}": group[f].min() for f in F_COLS},
                     "tallest path_mm": group["height_mm"].max()})  # fmt: skip
    return pd.DataFrame(rows)


def everywhere_under(front: pd.DataFrame, cfg, mass: MassModel) -> int:
    """How many designs of ``front`` beat paper-x everywhere under another mass model: better in
    f1..f5 and no worse in every criterion (``study.results.fronts.no_worse_everywhere``), the
    drive's three recomputed with ``mass`` for the designs and for paper-x (the path's do not
    depend on it). [-]"""
    cand = front[front["dominates_paper"]].copy() if "dominates_paper" in front else front.iloc[:0]
    if cand.empty:
        return 0
    x = to_core(cand[list(DESIGN_COLUMNS)].to_numpy(dtype=float))
    x_paper = to_core(named_design_deg("paper-x"))[None, :]
    D = dynamics_metrics(np.vstack([x_paper, x]), cfg.mechanism, mass, cfg.samples)
    ref = _paper_row(cfg).copy()
    for col in DRIVE_COLUMNS:
        k = DYNAMICS_METRICS.index(col)
        cand[col], ref[col] = D[1:, k], D[0, k]
    return int(no_worse_everywhere(cand, ref).sum())


def _paper_row(cfg) -> pd.Series:
    from study.results.rows import reference_row

    return reference_row(cfg)


def section(res, fig_dir: Path, root: Path) -> list[str]:
    """The kinetostatics section of the report. Long because it is the section's text, each
    paragraph beside the numbers it states; every number is computed here from the stored rows
    and the model, none typed."""
    cfg = res.cfg
    rec_x = design_deg_from_row(res.rec.iloc[0], "the recommended design")
    designs = {"paper-x": named_design_deg("paper-x"), "recommended": rec_x}
    md = ["## What it takes to drive it: kinetostatics", ""]
    md += [
        "The paper gives no masses; this model assumes them (`[dynamics]`): every moving link a"
        f" uniform bar of {cfg.mass.link_mass_kg_per_m:g} kg/m between its joint centres, a"
        f" {cfg.mass.planting_unit_mass_kg:g} kg planting unit {cfg.mass.planting_unit_offset_mm:g} mm"
        f" from G on GP, gravity {cfg.mass.gravity_m_s2:g} m/s^2 along -y, both cranks turned at"
        " the same constant speed by an ideal 1:1 drive (a chain's pull on the bearings is not"
        " modelled). Torques, pin forces and the shaking come from Newton-Euler solved one Assur"
        " group at a time on the closed-form accelerations.",
        "",
    ]
    table = peaks(designs, cfg)
    md += ["### Peaks at the operating point", "", _table(table), ""]
    fig_names = []
    for name, x in designs.items():
        c = curves(x, cfg)
        fig = plots.drive_torque(c, title=f"drive torque: {name}")
        fig_names.append(_save(fig, fig_dir / f"drive_torque_{name}.png"))
        fig = plots.shaking_polar(c, title=f"shaking force: {name}")
        fig_names.append(_save(fig, fig_dir / f"shaking_{name}.png"))
    md += ["### Over the cycle, at 60 and 120 plants per minute", ""]
    md += [" ".join(_img(n, n.removesuffix(".png").replace("_", " ")) for n in fig_names), ""]
    rates = pd.concat([rate_table(x, cfg).assign(design=name) for name, x in designs.items()])
    fig = plots.rate_peaks(rates)
    md += [
        "### Against the planting rate (spacing kept)",
        "",
        _img(_save(fig, fig_dir / "drive_rates.png"), "rates"),
        "",
    ]
    md += [_table(rates.pivot_table(index="rate_per_min", columns="design",
                                    values=DRIVE_TORQUE_PEAK).reset_index()), ""]  # fmt: skip
    md += _counts(res)
    eng = res.studies.get("engineering")
    torque_paper = float(table.set_index("quantity").loc[DRIVE_TORQUE_PEAK, "paper-x"])
    if eng is not None and len(eng.front):
        md += ["### What a newton-metre buys", "",
               "The engineering study's global front (its accepted designs: the drive's limit caps them at"
               " paper-x's torque), and the paper study's, which searches without it (all its designs),"
               " by peak drive torque relative to paper-x's:", ""]  # fmt: skip
        t = tradeoff(eng.front, torque_paper)
        md += ["Engineering study:", "", _table(t) if len(t) else "No accepted design.", ""]
        t = tradeoff(res.paper.front, torque_paper, accepted_only=False)
        md += ["Paper study:", "", _table(t) if len(t) else "No design.", ""]
        fig = plots.torque_tradeoff(eng.front, torque_paper)
        md += [_img(_save(fig, fig_dir / "torque_tradeoff.png"), "trade-off"), ""]
        md += ["### The comparison with paper-x under other mass assumptions", ""]
        masses = {"as configured": cfg.mass}
        masses.update({label: dataclasses.replace(cfg.mass, **ch) for label, ch in MASS_VARIANTS.items()})
        rows = [
            {"mass model": label, "beat paper-x everywhere": everywhere_under(eng.front, cfg, mass)}
            for label, mass in masses.items()
        ]
        md += [
            "Designs of the engineering study's global front that beat paper-x everywhere (path and"
            " drive, ties 1 %) when the dynamics of the candidates and of paper-x are computed again"
            " with another mass model (the path criteria do not depend on it):",
            "",
            _table(pd.DataFrame(rows)),
            "",
        ]
    return md


def _counts(res) -> list[str]:
    """Each study's counts with the drive's verdicts, from its global front file."""
    rows = []
    for name, st in res.studies.items():
        f = st.front
        rows.append({
            "study": name, "front designs": len(f), "accepted (drive included)": int(f["accepted"].sum()),
            "dominate paper-x": int(f["dominates_paper"].sum()),
            "beat paper-x everywhere (drive included)": int(f["beats_paper_everywhere"].sum()),
        })  # fmt: skip
    return ["### The studies' counts with the drive's verdicts (each study's global Pareto front)", "",
            _table(pd.DataFrame(rows)), ""]  # fmt: skip
