"""The report's planting stage and the paper's figures (Figs. 3, 5-9 and an animation) for paper-x
and the recommended design; the figure set of one design (also ``python -m study report
--design``) and the cycle data it is drawn from.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from study.documents.markdown import img as _img
from study.documents.markdown import save_figure as _save
from study.documents.report_data import Results, design_core
from study.figures import plots
from study.inputs.designs import named_design_deg
from study.model.metrics import Evaluation, evaluate
from study.model.records import cycle_columns, stage_windows_deg
from study.model.units import to_core
from study.results.store import atomic_path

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


def section(res: Results, fig_dir: Path, root: Path) -> list[str]:
    """The paper's figures (Figs. 3, 5-9 and an animation) for paper-x and the recommended design.

    Long because it lists the paper's figures one after another, each drawn and captioned beside
    its paper figure number; the drawing is in study.figures.
    """
    goals = res.cfg.goals
    ev_paper = evaluate(to_core(named_design_deg("paper-x")), **res.cfg.model, samples=FIGURE_SAMPLES)
    ev_rec = evaluate(design_core(res.rec.iloc[0]), **res.cfg.model, samples=FIGURE_SAMPLES)
    figs = {
        "paper": design_figures(ev_paper, fig_dir, "paper", "paper-x"),
        "recommended": design_figures(ev_rec, fig_dir, "recommended", "recommended design"),
    }
    # three loci of different quality (paper Fig. 3): worst, middle and best d1 of the front
    order = res.paper.front.sort_values("f2")
    picks = [order.iloc[-1], order.iloc[len(order) // 2], order.iloc[0]]
    loci = _save(
        plots.loci(
            [
                (evaluate(design_core(row), **res.cfg.model, samples=FIGURE_SAMPLES),
                 f"locus {name} ({row['algorithm']} seed {row['seed']})")
                for row, name in zip(picks, ("I", "II", "III"))
            ],
            goals=goals,
        ),
        fig_dir / "loci.png",
    )  # fmt: skip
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
