"""Reproduction of the paper's reported figures (``make reproduce`` -> reports/reproduction.md).

For the published design ``paper`` and the optimiser's vector ``paper-x`` every figure of
``data/paper_reported.toml`` is set beside this model's value and the relative difference. Every
disagreement beyond 5 % gets an explanation whose numbers are computed here, never typed.

The stages are the paper's fixed windows (``Stages.paper_fixed()``: planting at crank 99..117,
c at 9, receiving at 0..18 deg). Both definitions of the path metrics are shown (``Goals.bands``):
the paper's, over whole crank samples at one per degree ("sampled", the columns the differences
and notes refer to), and the continuous one the study uses ("continuous"), so the reader sees
which of the paper's figures the sampled definition explains.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from study.inputs.designs import named_design_deg, paper_reported
from study.model.hole import hole_width_at_depth
from study.model.kinematics import Mechanism, crank_grid, solve
from study.model.metrics import DEG, Goals, Stages, crank_window, evaluate, swing_angle
from study.model.records import columns, cycle_columns, depths_label
from study.model.units import to_core
from study.results.store import write_text_atomic

DESIGNS = ("paper", "paper-x")
#: sample counts: the paper's 1 deg grid, and a fine grid for sub-millimetre hole widths
SAMPLES, FINE_SAMPLES = 360, 36000
TOLERANCE = 0.05
#: figures that depend on the time scale (crank speed and forward speed)
RATE_KEYS = (
    "vx_at_99_m_s", "vx_at_117_m_s", "ax_at_99_m_s2", "ax_at_117_m_s2", "vx_at_lowest_m_s",
    "vy_at_lowest_m_s", "ay_at_lowest_m_s2", "vy_receiving_min_m_s", "vy_receiving_max_m_s",
)  # fmt: skip


def model_values(
    x_deg: np.ndarray, mechanism: Mechanism = Mechanism(), bands: str = "sampled"
) -> dict[str, float]:
    """This model's counterpart of every key of ``paper_reported.toml`` for one design, with
    the path metrics of definition ``bands`` ("sampled": the paper's; "continuous")."""
    rep = paper_reported()
    x = to_core(x_deg)[None, :]
    ev = evaluate(x, mechanism, goals=Goals(bands=bands), samples=SAMPLES, stages=Stages.paper_fixed())
    cols = {k: float(v[0]) for k, v in columns(ev).items()}
    kin = ev.kinematics
    th = kin.theta3[0]
    out = {k: cols[k] for k in (
        "height_mm", "lower_width_mm", "top_width_mm", "crank_at_lowest_deg",
        "crank_at_highest_deg", "swing_at_lowest_deg", "swing_at_highest_deg",
        "swing_planting_min_deg", "swing_planting_max_deg", "swing_receiving_min_deg",
        "swing_receiving_max_deg", "vx_at_lowest_m_s", "vy_at_lowest_m_s",
    )}  # fmt: skip
    out["spacing_mm"] = mechanism.spacing
    out["ay_at_lowest_m_s2"] = cols["ay_at_lowest_m_s2"]
    i99, i117 = (int(round(a * SAMPLES / 360.0)) for a in (99, 117))
    cycle = cycle_columns(ev)
    out["vx_at_99_m_s"] = float(cycle["vx_m_s"][i99])
    out["vx_at_117_m_s"] = float(cycle["vx_m_s"][i117])
    out["ax_at_99_m_s2"] = float(cycle["ax_m_s2"][i99])
    out["ax_at_117_m_s2"] = float(cycle["ax_m_s2"][i117])
    inside = crank_window(th, (0.0, 18.0 * DEG))
    out["vy_receiving_min_m_s"] = float(cycle["vy_m_s"][inside].min())
    out["vy_receiving_max_m_s"] = float(cycle["vy_m_s"][inside].max())
    widths = hole_widths(x, mechanism, rep["hole"]["depth_min_mm"], rep["hole"]["depth_max_mm"])
    out["hole_width_min_mm"] = float(np.nanmin(widths[1]))
    out["hole_width_max_mm"] = float(np.nanmax(widths[1]))
    photo = rep["photography"]
    k = photo["S1_mm"] / (photo["S1_mm"] + photo["S2_mm"])
    out["photo_spacing_mm"] = photo["spacing_read_mm"] * k
    out["photo_height_mm"] = photo["height_read_mm"] * k
    return out


def hole_widths(x, mechanism, depth_min, depth_max, samples=FINE_SAMPLES, step=0.5):
    """Entry-exit distance over planting depths depth_min..depth_max. [mm] -> (depths, widths)"""
    kin = solve(x, crank_grid(samples), mechanism)
    depths = np.arange(depth_min, depth_max + 1e-9, step)
    return depths, np.array([hole_width_at_depth(kin, h)[0] for h in depths])


def _rel(model: float, paper: float) -> float:
    return (model - paper) / abs(paper) if paper != 0 else float("nan")


def _fmt(v: float) -> str:
    return f"{v:.4g}" if np.isfinite(v) else "-"


def reproduction() -> tuple[list[dict], dict[str, str]]:
    """Rows of the reproduction table and the explanations keyed by figure key."""
    figures = paper_reported()["figure"]
    values = {n: model_values(named_design_deg(n)) for n in DESIGNS}
    continuous = {n: model_values(named_design_deg(n), bands="continuous") for n in DESIGNS}
    fast = Mechanism(omega=4.0 * np.pi, v=600.0)
    values_fast = {n: model_values(named_design_deg(n), fast) for n in DESIGNS}
    rows = []
    for fig in figures:
        key, paper = fig["key"], float(fig["value"])
        row = {"key": key, "section": fig["section"], "reported": paper}
        for n in DESIGNS:
            row[n] = values[n][key]
            row[f"{n}_rel"] = _rel(values[n][key], paper)
            row[f"{n}_continuous"] = continuous[n][key]
            row[f"{n}_continuous_rel"] = _rel(continuous[n][key], paper)
            row[f"{n}_fast"] = values_fast[n][key] if key in RATE_KEYS else float("nan")
        rows.append(row)
    return rows, _explanations(rows, values)


def _explanations(rows: list[dict], values: dict) -> dict[str, str]:
    """Explanations for every figure off by more than 5 % (or not 0 where the paper says 0).

    Long because it is a table of text: one explanation per reported quantity where this model
    and the paper differ, each with its evidence.
    """
    rep = paper_reported()
    out: dict[str, str] = {}
    px = values["paper-x"]
    for row in rows:
        key = row["key"]
        rel = row["paper-x_rel"]
        off = (abs(rel) > TOLERANCE) if np.isfinite(rel) else abs(row["paper-x"]) > 0.5
        if not off:
            continue
        if key in RATE_KEYS:
            f_rel = _rel(row["paper-x_fast"], row["reported"])
            out[key] = (
                f"Time scale. At the stated 60 r/min and 0.3 m/s this model gives {_fmt(row['paper-x'])};"
                f" with the crank at 120 r/min and the machine at 0.6 m/s (the same path, spacing"
                f" 300 mm, traced twice as fast) it gives {_fmt(row['paper-x_fast'])}"
                f" ({f_rel:+.1%} from the paper). Accelerations scale with the square of the crank"
                f" speed, velocities with it; see the column 'paper-x at 120 r/min'."
            )
            if key == "vy_at_lowest_m_s":
                out[key] += (
                    " The vertical velocity at the lowest point is near zero and changes sign"
                    " there, so it depends on which sample is called lowest: the model's values"
                    " one sample either side are"
                    f" {_fmt(_vy_fast_neighbour(-1))} and {_fmt(_vy_fast_neighbour(+1))} m/s"
                    " at 120 r/min."
                )
        elif key == "swing_at_lowest_deg":
            zero = _swing_zero_in_planting()
            out[key] = (
                "Definition. The swing angle here is theta10 - theta10(c), 0 at the best"
                " receiving point c (crank 9 deg) as the paper states; the paper also puts 0 at the"
                " lowest point a (111 deg), which would need theta10(a) = theta10(c). In this model"
                f" theta10(a) - theta10(c) = {_fmt(row['paper-x'])} deg, and within the planting stage"
                f" the swing angle is 0 at crank {zero:.1f} deg, the middle of 99..117 deg. With"
                f" that reference the planting range is {_fmt(px['swing_planting_min_deg'])}.."
                f"{_fmt(px['swing_planting_max_deg'])} deg (paper -2.3..2.3)."
            )
        elif key.startswith("hole_width"):
            x = to_core(named_design_deg("paper-x"))[None, :]
            d, w = hole_widths(x, Mechanism(), rep["hole"]["depth_min_mm"], rep["hole"]["depth_max_mm"])
            coarse = np.isclose(d % 10.0, 0.0)
            out[key] = (
                "The entry and exit branches of paper-x's path cross each other at a depth of"
                f" {d[np.nanargmin(w)]:.1f} mm, where their distance is 0; over depths"
                f" {depths_label((rep['hole']['depth_min_mm'], rep['hole']['depth_max_mm']))} it"
                f" runs {_fmt(np.nanmin(w))}..{_fmt(np.nanmax(w))} mm (fine grid of {FINE_SAMPLES}"
                " crank samples). At the depths 60, 70, 80, 90, 100 mm it is "
                + ", ".join(_fmt(v) for v in w[coarse])
                + " mm: the paper's 0.15..0.91 mm looks like such a coarse set of depths. Both are"
                " sub-millimetre differences of two nearly equal positions, sensitive to the"
                " design's rounding (rounded design: "
                f"{_fmt(values['paper']['hole_width_min_mm'])}.."
                f"{_fmt(values['paper']['hole_width_max_mm'])} mm)."
            )
        elif key == "swing_receiving_min_deg":
            span = px["swing_receiving_max_deg"] - px["swing_receiving_min_deg"]
            out[key] = (
                "Not explained. The model's swing range over the receiving stage spans"
                f" {span:.2f} deg against the paper's 4.6 deg (-2.4..2.2), so no choice of the"
                " swing angle's reference removes the difference; the upper end agrees"
                f" ({_fmt(px['swing_receiving_max_deg'])} deg against 2.2)."
            )
        elif key == "photo_height_mm":
            photo = rep["photography"]
            back = row["reported"] * (photo["S1_mm"] + photo["S2_mm"]) / photo["S1_mm"]
            out[key] = (
                "Arithmetic slip in the paper. Its own correction l_MN = l_RT S1 / (S1 + S2) with"
                f" S1 = {photo['S1_mm']:.0f} mm, S2 = {photo['S2_mm']:.0f} mm turns the read"
                f" {photo['height_read_mm']:.0f} mm into {_fmt(row['paper-x'])} mm, not"
                f" {row['reported']} mm ({row['reported']} mm would need a reading of {back:.1f} mm);"
                f" the spacing, corrected the same way, agrees ({_fmt(px['photo_spacing_mm'])} mm)."
                f" The corrected {_fmt(row['paper-x'])} mm is within"
                f" {abs(_rel(row['paper-x'], px['height_mm'])):.1%} of the model's height"
                f" {_fmt(px['height_mm'])} mm."
            )
        else:
            out[key] = "Not explained: the model and the paper disagree here."
    for row in rows:
        rel = row["paper_rel"]
        if row["key"] not in out and np.isfinite(rel) and abs(rel) > TOLERANCE:
            out[row["key"]] = (
                f"Rounding (design `paper` only): the rounded design gives {_fmt(row['paper'])},"
                f" {rel:+.1%} from the paper, while its unrounded vector X (`paper-x`) gives"
                f" {_fmt(row['paper-x'])}, {row['paper-x_rel']:+.1%}: the paper's figures are those"
                " of X, and rounding X to the published design moves them."
            )
    return out


def _vy_fast_neighbour(offset: int) -> float:
    """Vertical velocity of paper-x one sample from its lowest point, at 120 r/min. [m/s]"""
    fast = Mechanism(omega=4.0 * np.pi, v=600.0)
    x = to_core(named_design_deg("paper-x"))[None, :]
    ev = evaluate(x, fast, goals=Goals(bands="sampled"), samples=SAMPLES)
    i = int(ev.metrics["i_lowest"][0])
    return float(ev.kinematics.VY_P[0, (i + offset) % SAMPLES] * 1e-3)


def _swing_zero_in_planting() -> float:
    """Crank angle in the planting stage where paper-x's swing angle crosses 0. [deg]"""
    kin = solve(to_core(named_design_deg("paper-x")), crank_grid(FINE_SAMPLES))
    fixed = Stages.paper_fixed()
    psi = swing_angle(kin, fixed)[0]
    win = fixed.windows(np.zeros(1))
    planting = crank_window(kin.theta3, (win["planting_lo"][0], win["planting_hi"][0]))[0]
    k = int(np.argmin(np.where(planting, np.abs(psi), np.inf)))
    return float(np.degrees(kin.theta3[0, k]))


#: half of the last printed digit of the paper's vector X (section 3.4): 0.1 mm, 0.001 rad
X_HALF_DIGIT = np.array([0.05] * 9 + [0.0005] * 5)
PRECISION_SAMPLES, PRECISION_SEED = 20_000, 0


def printing_precision(goals: Goals = Goals()) -> list[dict]:
    """How far H, d1, d2 and theta10's range can move while X stays what the paper printed.

    X is printed to 0.1 mm and 0.001 rad; every vector within half a digit of it is the paper's
    X as far as the text can tell. Uniform samples in that box (seeded) give the range of each
    figure with the paper's (sampled) definition, to compare with the paper's rounded value.
    """
    x = to_core(named_design_deg("paper-x"))
    rng = np.random.default_rng(PRECISION_SEED)
    X = x + rng.uniform(-1.0, 1.0, (PRECISION_SAMPLES, 14)) * X_HALF_DIGIT
    sampled = dataclasses.replace(goals, bands="sampled")
    F = np.vstack(
        [
            evaluate(X[k : k + 2000], goals=sampled, samples=SAMPLES, stages=None).f
            for k in range(0, len(X), 2000)
        ]
    )
    reported = {f["key"]: f["value"] for f in paper_reported()["figure"]}
    rows = []
    for key, values in (
        ("height_mm", goals.height - F[:, 0]),  # f1 = height - H
        ("lower_width_mm", F[:, 1] + goals.lower_width),  # f2 = d1 - lower_width
        ("top_width_mm", goals.upper_width - F[:, 2]),  # f3 = upper_width - d2
    ):
        rows.append(
            {
                "key": key,
                "reported": reported[key],
                "min": float(values.min()),
                "max": float(values.max()),
                "at_x": _at_x(key, x),
            }
        )
    return rows


def _at_x(key: str, x: np.ndarray) -> float:
    from study.model.records import columns

    ev = evaluate(x[None, :], goals=Goals(bands="sampled"), samples=SAMPLES, stages=None)
    return float(columns(ev)[key][0])


def render(rows: list[dict], notes: dict[str, str]) -> str:
    """The reproduction table as Markdown."""
    lines = [
        "# Reproduction of the paper's reported figures",
        "",
        "Generated by `make reproduce` (`python -m study reproduce`) from `data/designs.toml` and",
        "`data/paper_reported.toml`; every number below is computed, none typed.",
        f"Model: 60 r/min, 0.3 m/s, l10 = 300 mm, {SAMPLES} crank samples"
        f" (hole widths on {FINE_SAMPLES}). `paper` is the rounded design of sections 4 and 6,"
        " `paper-x` the optimiser's vector X of section 3.4. Relative difference ="
        " (model - paper) / |paper|.",
        "",
        "Two definitions of the path metrics: *sampled* is the paper's (extreme points, band ends"
        " j1, j2, k1, k2 and stage windows on whole crank samples, one per degree); *continuous* is"
        " the study's default (located between the samples on the closed form, independent of the"
        " sampling). The relative differences and the notes below refer to the sampled columns; where"
        " the two columns differ, the paper's figure is a property of its one-degree sampling.",
        "",
        "| figure | reported | section | paper sampled | rel. | paper continuous | paper-x sampled | rel. |"
        " paper-x continuous | rel. | paper-x at 120 r/min | note |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        note = "see below" if r["key"] in notes else ""
        lines.append(
            f"| `{r['key']}` | {r['reported']:g} | {r['section']} | {_fmt(r['paper'])} |"
            f" {_pct(r['paper_rel'])} | {_fmt(r['paper_continuous'])} | {_fmt(r['paper-x'])} |"
            f" {_pct(r['paper-x_rel'])} | {_fmt(r['paper-x_continuous'])} |"
            f" {_pct(r['paper-x_continuous_rel'])} | {_fmt(r['paper-x_fast'])} | {note} |"
        )
    lines += ["", "## Differences beyond 5 %, explained", ""]
    for key, text in notes.items():
        lines.append(f"- `{key}`: {text}")
    lines += [
        "",
        "## The printing precision of X",
        "",
        "The paper prints X to 0.1 mm and 0.001 rad. Over every vector within half a digit of the"
        f" printed X ({PRECISION_SAMPLES:,} uniform samples, seed {PRECISION_SEED}) the figures range:",
        "",
        "| figure | reported | model at printed X | min | max | reported value inside |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for r in printing_precision():
        inside = r["min"] <= r["reported"] <= r["max"]
        lines.append(
            f"| `{r['key']}` | {r['reported']:g} | {_fmt(r['at_x'])} | {_fmt(r['min'])} | {_fmt(r['max'])}"
            f" | {'yes' if inside else 'no'} |"
        )
    lines.append("")
    return "\n".join(lines)


def _pct(rel: float) -> str:
    return f"{rel:+.1%}" if np.isfinite(rel) else "-"


def write_reproduction(path: str | os.PathLike = "reports/reproduction.md") -> Path:
    """Compute the reproduction table and write it atomically. Returns the path."""
    rows, notes = reproduction()
    return write_text_atomic(Path(path), render(rows, notes))
