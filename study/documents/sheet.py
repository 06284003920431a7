"""The workshop sheet of one design (``python -m study sheet``, ``make sheet``; issue 21).

Writes into one folder, all or nothing (a temporary folder beside it, renamed at the end)::

    mechanism.dxf   the mechanism to scale at the lowest point a and the receiving point c
                    (units mm; layers in ``study.figures.drawing``)
    mechanism.svg   the same drawing (the DXF rendered by ezdxf), 1:1 in mm
    sheet.md        one page: where the design came from, the 14 parameters as made beside
                    the exact ones, the made design's metrics and verdicts, the nearest
                    accepted rounding where plain rounding breaks acceptance, the pivots and
                    their height above the soil, the tolerances, the figures
    sheet.html      the same page, self-contained (figures as data URIs)
    sheet.json      every number of the page, for programs (the explorer, the tests)
    path.png, swing.png   the figures of the made design (sheet.md links them)

The design as made is re-evaluated by the reference model (``study.model.metrics.evaluate``)
with the study configuration: it is the one that will be built. The rounding and tolerance
searches are ``study.experiments.manufacture``'s.
"""

from __future__ import annotations

import base64
import html
import json
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from study import __version__
from study.documents.report import FIGURE_SAMPLES, cycle_curves, stage_points
from study.errors import InputError
from study.experiments.manufacture import (
    Rounding,
    Tolerances,
    find_tolerances,
    iso2768_class,
    iso2768_shares,
    round_design,
)
from study.figures import plots
from study.figures.drawing import LAYERS, Skeleton, mechanism_dxf, svg_text
from study.inputs.config import Config
from study.inputs.designs import parse_row_spec
from study.inputs.sheet_settings import SheetSettings
from study.model.columns import DRIVE_TORQUE_PEAK, F_COLUMNS, HOLE_WIDTH, SHAKING_FORCE_PEAK, heading, label
from study.model.kinematics import DESIGN_VARIABLES, crank_grid, solve
from study.model.metrics import Evaluation, evaluate, failure
from study.model.records import VERDICTS, columns, stage_windows_deg
from study.model.units import DESIGN_COLUMNS, from_core, to_core
from study.results.layout import check_output_dir
from study.results.store import strict_json, umask_mode

#: every file the sheet writes; a folder holding anything else is never overwritten
SHEET_FILES = ("mechanism.dxf", "mechanism.svg", "sheet.md", "sheet.html", "sheet.json", "path.png",
               "swing.png")  # fmt: skip
#: the two poses of the drawing: layer suffix -> the metric of its crank angle
POSES = {"POSE_A": "theta3_lowest", "POSE_C": "theta3_c"}
SYMBOLS = {"theta1": "θ1", "theta2": "θ2", "alpha": "α", "beta": "β", "gamma": "γ"}


@dataclass(frozen=True)
class Source:
    """Where a design came from: a short label and (key, value) lines of provenance."""

    label: str
    lines: list[tuple[str, str]] = field(default_factory=list)
    row: Any = None  #: the stored row (pandas Series) where the design came from one


#: the columns of a stored row that say where it came from
ROW_PROVENANCE = ("study", "algorithm", "seed", "found_by", "n_runs", "generation", "score", "reason")


def row_source(spec: str) -> Source:
    """The provenance of ``FILE.parquet:INDEX`` (the CLI has read the design already): the file,
    the row, and its study, run and reason columns where the file has them."""
    import pandas as pd

    path, k = parse_row_spec(spec)
    row = pd.read_parquet(path).iloc[k]
    lines = [("file", path), ("row", str(k))]
    lines += [(c, str(row[c])) for c in ROW_PROVENANCE if c in row.index]
    return Source(f"{Path(path).name}:{k}", lines, row)


def recommended_source(root: Path, name: str) -> Source:
    """The provenance of ``recommended`` (``data/recommended.parquet``: its study, runs and the
    reason of the choice) or ``recommended-STUDY`` (the default rule on that study's front)."""
    from study.results.layout import Layout
    from study.results.store import read_meta

    layout = Layout(root)
    if name != "recommended":
        study = name.removeprefix("recommended-")
        return Source(name, [("chosen", f"the default rule on the {study} study's global front"),
                             ("file", str(layout.study(study).front))])  # fmt: skip
    source = row_source(f"{layout.recommended}:0")
    meta = read_meta(layout.recommended)
    lines = [(k, v) for k, v in source.lines if k != "reason"]
    if "recommended" in meta:
        lines.append(("why", str(meta["recommended"])))
    return Source("recommended", lines, source.row)


# ---------------------------------------------------------------- the output folder


def check_sheet_dir(out: Path, overwrite: bool = False) -> Path:
    """Before any work: ``out`` is, or can become, a folder; if it exists it is empty, or with
    ``overwrite`` holds only the sheet's own files. InputError naming the folder otherwise."""
    out = Path(out)
    check_output_dir(out, "output folder")
    if out.is_dir():
        present = sorted(p.name for p in out.iterdir())
        if present and not overwrite:
            raise InputError(
                f"output folder {str(out)!r} is not empty (give --overwrite to replace the sheet)"
            )
        foreign = [n for n in present if n not in SHEET_FILES]
        if foreign:
            raise InputError(
                f"output folder {str(out)!r} holds files the sheet did not write ({', '.join(foreign[:3])}):"
                " not replaced"
            )
    return out


def _publish(tmp: Path, out: Path) -> None:
    """Move the finished temporary folder onto ``out`` (replacing a previous sheet)."""
    if out.exists():
        old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old."))
        os.replace(out, old / out.name)
        try:
            os.replace(tmp, out)
        except BaseException:
            os.replace(old / out.name, out)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, out)


# ---------------------------------------------------------------- the content


@dataclass(frozen=True)
class SheetData:
    """Everything the sheet shows, computed (``compute_sheet``)."""

    source: Source
    settings: SheetSettings
    rounding: Rounding
    evaluations: dict[str, dict]  #: "exact", "nearest", "made" -> human-unit columns of one design
    tolerances: Tolerances | None
    pivots: dict[str, tuple[float, float]]  #: A, B, C of the made design [mm]
    lowest_y: float  #: y of P's lowest point in the frame [mm]
    depths: tuple[float, float]  #: [acceptance] hole_depths_mm [mm]
    skeleton: Skeleton
    made_evaluation: Evaluation  #: the made design at FIGURE_SAMPLES, for the figures
    config_source: str
    dynamics: dict | None = None  #: masses and peak loads (``made_dynamics``), None without a mass model
    #: per spacing of ``[spacing] spacings_mm``, the made design re-tuned (``spacing_settings``)
    spacings: list[dict] = field(default_factory=list)
    #: the share of copies accepted under ISO 2768-1 class f and m (``manufacture.iso2768_shares``)
    iso2768: dict[str, float] = field(default_factory=dict)


def _one(ev: Evaluation, cfg: Config) -> dict:
    cols = columns(ev, cfg.acceptance)
    return {k: (bool(v[0]) if v.dtype == bool else float(v[0])) for k, v in cols.items()}


def _fmt_param(j: int, v: float) -> str:
    return f"{v:.1f} mm" if j < 9 else f"{v:.1f}°"


def compute_sheet(x_deg: np.ndarray, source: Source, cfg: Config, s: SheetSettings) -> SheetData:
    """Round the design, re-evaluate it, find its tolerances and lay out its drawing.

    Raises InputError when the design, or its rounding as made, cannot be assembled: a drawing
    of it would be meaningless.
    """
    x_deg = np.asarray(x_deg, dtype=float)
    exact = evaluate(to_core(x_deg), **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance)
    if not exact.assemblable[0]:
        raise InputError(f"design {source.label} cannot be assembled ({_failure(exact)}): no sheet for it")
    r = round_design(x_deg, cfg, s)
    evs = {"exact": exact}
    for key, x in (("nearest", r.nearest), ("made", r.made)):
        evs[key] = evaluate(to_core(x), **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance)
    if not evs["made"].assemblable[0]:
        raise InputError(
            f"design {source.label} rounded to {s.step_mm:g} mm / {s.step_deg:g}° cannot be assembled"
            f" ({_failure(evs['made'])}) and no floor/ceiling rounding is accepted: no sheet for it"
        )
    made = evs["made"]
    x_made = to_core(r.made)
    spacings = spacing_settings(x_made, cfg, s, source.row)
    served = served_settings(r.made, spacings)
    tol = find_tolerances(r.made, cfg, s, served) if r.made_accepted else None
    th = np.array([[float(made.metrics[key][0]) for key in POSES.values()]])
    poses = solve(x_made, th, cfg.mechanism)
    loop = solve(x_made, crank_grid(FIGURE_SAMPLES), cfg.mechanism)
    y_low = float(made.metrics["Y_lowest"][0])
    depths = tuple(float(d) for d in cfg.acceptance.hole_depths)
    params = [(SYMBOLS.get(n, n), _fmt_param(j, v)) for j, (n, v) in enumerate(zip(DESIGN_VARIABLES, r.made))]
    params.append(("l10", f"{cfg.mechanism.l10:.1f} mm (duckbill GP, fixed)"))
    adjustments = {
        f"{r['spacing_mm']:g} mm: " + ", ".join(f"{SYMBOLS.get(DESIGN_VARIABLES[DESIGN_COLUMNS.index(n)], n)}"
                                                f" {v:g}" for n, v in r["setting"].items()):
        {k: complex(*xy) for k, xy in r["pivots_mm"].items()}
        for r in spacings if r["served"]
    }  # fmt: skip
    sk = Skeleton.from_kinematics(
        poses, tuple(POSES), loop, {f"soil surface, planting depth {d:g} mm": y_low + d for d in depths},
        params, f"{source.label}: as made, steps {s.step_mm:g} mm / {s.step_deg:g}°", adjustments,
    )  # fmt: skip
    B, C = complex(poses.B[0, 0]), complex(poses.C[0, 0])
    return SheetData(
        source=source, settings=s, rounding=r, evaluations={k: _one(v, cfg) for k, v in evs.items()},
        tolerances=tol, pivots={"A": (0.0, 0.0), "B": (B.real, B.imag), "C": (C.real, C.imag)},
        lowest_y=y_low, depths=depths, skeleton=sk,
        made_evaluation=evaluate(x_made, **cfg.model, samples=FIGURE_SAMPLES, acceptance=cfg.acceptance),
        dynamics=made_dynamics(x_made, cfg), spacings=spacings,
        iso2768=iso2768_shares(r.made, cfg, s, served) if r.made_accepted else {},
        config_source=cfg.source or "(built in code)",
    )  # fmt: skip


#: the peak loads the sheet shows, from ``study.model.dynamics.cycle_metrics``: key -> label
#: (``study.model.columns.heading``)
LOAD_ROWS = {
    key: heading(key)
    for key in (
        DRIVE_TORQUE_PEAK, "drive_torque_rms_N_m", "crank_torque_peak_AD_N_m", "crank_torque_peak_BF_N_m",
        *(f"pin_force_peak_{p}_N" for p in "ABCDEFGH"), SHAKING_FORCE_PEAK, "drive_power_peak_W",
    )
}  # fmt: skip


def made_dynamics(x: np.ndarray, cfg: Config) -> dict:
    """Link masses and peak loads of one design (core units (1, 14) or (14,)) with the
    configuration's mass model (``study.model.dynamics``). [kg, N, N m, W]"""
    from study.model import dynamics

    mass = cfg.mass
    kin = solve(np.atleast_2d(x), crank_grid(cfg.samples), cfg.mechanism)
    masses = {name: float(np.ravel(b.mass)[0]) for name, b in dynamics.bodies(kin, mass).items()}
    metrics = dynamics.cycle_metrics(kin, mass)
    return {
        "mass_model": {f: getattr(mass, f) for f in mass.__dataclass_fields__},
        "masses_kg": masses,
        "loads": {key: float(metrics[key][0]) for key in LOAD_ROWS if key in metrics},
    }


def setting_design(x_made_deg: np.ndarray, setting: dict) -> np.ndarray:
    """The made design x_made_deg (14,) [mm, deg] set to ``setting`` (an adjustment table row's:
    variable column -> value [mm, deg]). (14,) [mm, deg]"""
    x = np.array(x_made_deg, dtype=float)
    for name, v in setting.items():
        x[DESIGN_COLUMNS.index(name)] = v
    return x


def served_settings(x_made_deg: np.ndarray, spacings: list[dict]) -> list[dict]:
    """The spacings of the adjustment table (:func:`spacing_settings`) the design serves, each
    with its made setting as a whole design: ``spacing_mm`` and ``x_deg`` (14,) [mm, deg], as
    ``manufacture.find_tolerances`` judges the copies at them."""
    return [{"spacing_mm": r["spacing_mm"], "x_deg": setting_design(x_made_deg, r["setting"])}
            for r in spacings if r["served"]]  # fmt: skip


#: the adjustment table walks at most this many check steps to each side of the configured spacing
MAX_WALK_STEPS = 20


def spacing_settings(x_made: np.ndarray, cfg: Config, s: SheetSettings, found=None) -> list[dict]:
    """The adjustment table of the design as made (core units (14,)): its setting of
    ``[spacing] adjustable`` at the sheet's steps for every ``[spacing] check_step_mm`` of the
    interval it serves (walked out from the configured spacing each way up to the first spacing
    it does not serve, which is listed too, at most ``MAX_WALK_STEPS`` steps and within
    ``kernel_spacing.SPACING_SEARCH_MM``) and for each spacing of ``[spacing] spacings_mm`` and
    of the grower's range (``range_mm`` every ``check_step_mm``); its verdict at each (the rate
    kept), in the order of the spacings.

    At each spacing the setting is ``spacing.made_setting``'s: the candidates are the setting as
    drawn and the settings on the sheet's steps near the model's re-tuned setting
    (``study.search.retune``, seed ``s.seed``) and near the setting the stored row ``found`` holds
    there (``spacing.found_setting``: the recommendation's made settings for a grower's range); of
    the accepted ones, the one that keeps the most manufactured copies accepted there, then the
    largest margin; where none is accepted, the rule of ``retune.rank_key``, so the answer is
    never worse than the drawn setting. Every setting is judged where its path is on
    the frame too (``retune.Placement``: the receiving point and the lowest point against the
    drawn setting's). At the configured spacing: as drawn. Per spacing: the setting [mm, deg],
    ``as_drawn``, accepted (every criterion and the place on the frame, by the reference model and
    the kernel alike), ``copies_share`` (on the walk: the share of the made design's copies,
    ``[robustness]`` tolerances, ``s.tolerance_samples`` of them seeded with ``s.seed``, accepted
    here and at every spacing served before it on the walk, which goes down first and then up,
    each with its setting plus the copy's own error in it: ``spacing.copies_accepted_at``),
    ``served`` (accepted, with ``copies_share`` at least ``[robustness] min_share``, in the
    connected interval of such spacings around the configured one: the design as made serves
    it, issue 27; the configured spacing wherever the made design is accepted, its copies' share
    shown), the shifts of c and of
    the lowest point (``receiving_shift_mm``, ``receiving_turn_deg``, ``lowest_shift_mm``), the
    pivots B and C of the setting [mm], hole width [mm], f1..f5."""
    from study.experiments.sensitivity import accepted_kernel, tolerance_errors
    from study.experiments.spacing import (
        copies_accepted_at,
        copies_of,
        found_setting,
        made_setting,
        shift_columns,
    )
    from study.model.kernel_spacing import SPACING_SEARCH_MM
    from study.search.retune import Adjustment, position_of, range_grid

    adj = Adjustment.of(cfg)
    rng = np.random.default_rng(s.seed)
    own = position_of(cfg, x_made[None, :])[0]
    s0, step = float(cfg.mechanism.spacing), float(cfg["spacing"]["check_step_mm"])

    def judge(spacing: float) -> dict:
        at = cfg.at_spacing(spacing)
        m = made_setting(cfg, x_made, spacing, s.steps, rng, own, found_setting(cfg, found, spacing))
        c = m["x_deg"]
        ev = _one(evaluate(to_core(c)[None, :], **at.model, samples=at.samples, acceptance=at.acceptance), at)
        pivots = {}
        for name, j in (("B", 0), ("C", 1)):  # l1, theta1 and l2, theta2 of the setting
            z = c[j] * np.exp(1j * np.radians(c[j + 9]))
            pivots[name] = [float(z.real), float(z.imag)]
        shifts = {k: float(v[0]) for k, v in shift_columns(m["shifts"][None, :]).items()}
        setting = {n: float(c[DESIGN_COLUMNS.index(n)]) for n in adj.names}
        return {"spacing_mm": float(spacing), "setting": setting,
                "as_drawn": m["as_drawn"], "accepted": ev["accepted"] and m["accepted"], "served": False,
                "copies_share": None,
                **shifts, "pivots_mm": pivots, HOLE_WIDTH: ev[HOLE_WIDTH],
                "f": [ev[f] for f in F_COLUMNS]}  # fmt: skip

    # the copies: the made design's at [robustness] tolerances, the sheet's count and seed
    copies = copies_of(cfg, from_core(x_made), tolerance_errors(cfg, s.tolerance_samples, s.seed))
    min_share = float(cfg["robustness"]["min_share"])
    rows = {s0: judge(s0)}
    # the copies accepted at every spacing served so far: the walk goes down, then up from where
    # the way down left them, so the copies kept at its last spacing are kept at every one served
    kept = accepted_kernel(copies[0], cfg)
    rows[s0]["served"], rows[s0]["copies_share"] = rows[s0]["accepted"], float(kept.mean())
    for direction in (-1.0, 1.0):
        serving = rows[s0]["accepted"]
        for k in range(1, MAX_WALK_STEPS + 1):
            spacing = round(s0 + direction * k * step, 6)
            if not serving or not SPACING_SEARCH_MM[0] <= spacing <= SPACING_SEARCH_MM[1]:
                break
            rows[spacing] = row = judge(spacing)
            x = setting_design(from_core(x_made), row["setting"])
            held = kept & copies_accepted_at(cfg, spacing, copies, x)
            row["copies_share"] = float(held.mean())
            serving = row["served"] = row["accepted"] and row["copies_share"] >= min_share
            kept = held if serving else kept
    for spacing in (*cfg["spacing"]["spacings_mm"], *range_grid(cfg)):
        if float(spacing) not in rows:
            rows[float(spacing)] = judge(float(spacing))
    return [rows[k] for k in sorted(rows)]


def _failure(ev: Evaluation) -> str:
    f = failure(ev.kinematics, ev.g)[0]
    if f is None:
        return "a dead point between samples"
    at = f"at crank {f['crank_deg']:.0f}°" if f["crank_deg"] is not None else "between crank samples"
    return f"dyad {f['dyad']} cannot close {at}, over {f['share_of_cycle']:.0%} of the cycle"


# ---------------------------------------------------------------- the page as blocks

#: the criteria of the verdict columns, in words (``study.model.columns.label``)
CRITERIA = {verdict: label(verdict) for verdict in VERDICTS}
#: the metric rows: column (its label: ``study.model.columns.heading``, the hole width's with the
#: planting depths), limit or goal (from the configuration), format
METRIC_ROWS = [
    ("height_mm", "goal >= {height_mm}, limit <= {height_max_mm}", "{:.2f}"),
    ("lower_width_mm", "goal <= {lower_width_mm}", "{:.2f}"),
    ("top_width_mm", "goal >= {upper_width_mm}", "{:.2f}"),
    ("theta10_min_deg", "goal >= {theta10_min_deg}", "{:.2f}"),
    ("theta10_max_deg", "goal <= {theta10_max_deg}", "{:.2f}"),
    ("f1", "<= 0 meets the goal", "{:.3f}"),
    ("f2", "<= 0", "{:.3f}"),
    ("f3", "<= 0", "{:.3f}"),
    ("f4", "<= 0", "{:.3f}"),
    ("f5", "<= 0", "{:.3f}"),
    ("swing_planting_min_deg", "|ψ| <= {swing_abs_max_deg}", "{:.2f}"),
    ("swing_planting_max_deg", "|ψ| <= {swing_abs_max_deg}", "{:.2f}"),
    ("swing_planting_range_deg", "<= {swing_range_max_deg}", "{:.2f}"),
    (HOLE_WIDTH, "<= {hole_width_max_mm}", "{:.3f}"),
    ("vx_at_lowest_m_s", "|vx| <= {vx_limit:.3f}", "{:.4f}"),
    ("min_transmission_DEF_deg", ">= {min_transmission_deg}", "{:.3f}"),
    ("min_transmission_GHC_deg", ">= {min_transmission_deg}", "{:.3f}"),
    (DRIVE_TORQUE_PEAK, "<= {drive_limit:.2f}", "{:.2f}"),
    ("spacing_accepted_min_mm", "set to {spacing:.1f}", "{:.1f}"),
    ("spacing_accepted_max_mm", "set to {spacing:.1f}", "{:.1f}"),
    ("spacing_zero_speed_mm", "", "{:.1f}"),
]


#: constraint column -> what a workshop reads (``metrics.constraint_names``)
LIMITS = {
    "g1": "dead point DEF",
    "g2": "dead point DEF",
    "g3": "dead point GHC",
    "g4": "dead point GHC",
    "g5": "transmission angle (goal)",
    "a_swing_abs": "swing angle |ψ|",
    "a_swing_range": "swing range",
    "a_hole": "hole width",
    "a_vx": "speed at a",
    "a_transmission": "transmission angle",
    "a_height": "path height",
    "a_drive": "peak drive torque",
    "receiving_shift": "receiving point c moved",
    "receiving_turn": "duckbill at c turned",
    "lowest_shift": "lowest point moved",
}


def _limits(cfg) -> dict:
    """The configuration's goals and limits as the metric rows write them (the drive's resolved)."""
    a, g = cfg["acceptance"], cfg["goals"]
    d0, d1 = a["hole_depths_mm"]
    vx = a["vx_max_share_of_forward_speed"] * abs(cfg.mechanism.v * 1e-3)
    return {**a, **g, "d0": d0, "d1": d1, "vx_limit": vx, "drive_limit": cfg.acceptance.drive_torque_peak_max,
            "spacing": cfg.mechanism.spacing, "height_max_mm": cfg.acceptance.height_max}  # fmt: skip


def _broken(ev: dict) -> list[str]:
    return [CRITERIA[k] for k in VERDICTS if not ev.get(k, True)] + (
        [] if ev["assemblable"] else ["assembly"]
    )


def _verdict(ev: dict) -> str:
    if ev["accepted"]:
        return "accepted"
    return "not accepted: " + ", ".join(_broken(ev))


def blocks(d: SheetData, cfg: Config) -> list[tuple]:
    """The page as a list of blocks: ("h1"|"h2"|"p", text), ("table", header, rows),
    ("img", file name, alt text). Markdown and HTML are written from the same list.

    Long because it is the sheet's page in order (provenance, dimensions, metrics, rounding,
    pivots, tolerances, loads, figures); every block is one paragraph of the workshop's page
    beside the numbers it shows.
    """
    s, r, ev = d.settings, d.rounding, d.evaluations
    out: list[tuple] = [("h1", f"Workshop sheet: {d.source.label}")]
    prov = [*d.source.lines, ("configuration", d.config_source), ("model", f"study {__version__}"),
            ("crank samples", f"{cfg.samples} per revolution")]  # fmt: skip
    out.append(("table", ["where the design came from", ""], [[k, v] for k, v in prov]))
    # the verdict first
    made_words = (
        f"The design as made (every length rounded to {s.step_mm:g} mm, every angle to {s.step_deg:g}°)"
        f" is **{_verdict(ev['made'])}** (the exact design: {_verdict(ev['exact'])})."
    )
    out.append(("p", made_words))
    if r.made_accepted and not r.changed:
        same = np.array_equal(r.nearest, r.exact)
        out.append(("p", "The exact design is on the steps already: it is made as given." if same else
                    "Rounding each parameter to its nearest step keeps the largest margin to the limits"
                    f" ({r.margin:.1%} of a limit for the tightest criterion) of the {r.candidates:,}"
                    " floor/ceiling choices; that is what is made."))  # fmt: skip
    else:
        broken = ", ".join(_broken(ev["nearest"])) or "none"
        if r.made_accepted:
            changes = "; ".join(f"{DESIGN_VARIABLES[j]} {r.nearest[j]:g} → {r.made[j]:g}" for j in r.changed)
            near = ("accepted" if r.nearest_accepted else "not accepted") + f", criteria broken: {broken}"
            out.append(("p", (
                f"Of the {r.candidates:,} floor/ceiling choices ({r.accepted_candidates:,} of them accepted),"
                f" the one made keeps the largest margin to the limits: its tightest criterion"
                f" {r.margin:.1%} of its limit inside it, the nearest rounding's {r.nearest_margin:.1%}"
                f" ({near})."
                f" It changes {len(r.changed)} parameter(s) from the nearest rounding: {changes}"
                f" ({r.rule}: {r.asf:.4g})."
            )))  # fmt: skip
        else:
            out.append(("p", (
                f"Rounding to the nearest step breaks acceptance ({broken}), and none of the"
                f" {r.candidates:,} floor/ceiling choices is accepted: the nearest rounding is drawn, and"
                " no tolerance can keep it accepted."
            )))  # fmt: skip
    # the parameters
    out.append(("h2", "The 14 parameters as made"))
    rows = []
    for j, name in enumerate(DESIGN_VARIABLES):
        unit = "mm" if j < 9 else "deg"
        change = r.made[j] - r.exact[j]
        rows.append([SYMBOLS.get(name, name), unit, f"{r.exact[j]:.4f}", f"{r.nearest[j]:.1f}",
                     f"**{r.made[j]:.1f}**", f"{change:+.4f}"])  # fmt: skip
    rows.append(["l10", "mm", f"{cfg.mechanism.l10:.4f}", "", f"**{cfg.mechanism.l10:.1f}**", "fixed"])
    out.append(("table", ["parameter", "unit", "exact", "nearest step", "as made", "made - exact"], rows))
    # metrics
    out.append(("h2", "Metrics and verdicts (re-evaluated for the design as made)"))
    lim = _limits(cfg)
    keys = ["exact"] + ([] if not r.changed else ["nearest"]) + ["made"]
    names = {"exact": "exact", "nearest": "nearest step", "made": "as made"}
    head = ["quantity", "goal or limit", *(names[k] for k in keys), "made - exact"]
    rows = []
    for col, rule, fmt in METRIC_ROWS:
        diff = ("{:+" + fmt[2:]).format(ev["made"][col] - ev["exact"][col])
        text = heading(col, (lim["d0"], lim["d1"]))
        rows.append([text, rule.format(**lim), *(fmt.format(ev[k][col]) for k in keys), diff])
    for verdict, words in CRITERIA.items():
        rows.append([f"verdict: {words}", "", *("pass" if ev[k][verdict] else "**fails**" for k in keys), ""])
    values = ["**yes**" if ev[k]["accepted"] else "**no**" for k in keys]
    rows.append(["**accepted**", "all of them, assemblable", *values, ""])
    out.append(("table", head, rows))
    # pivots and the soil
    out.append(("h2", "Pivots on the frame and their height above the soil"))
    out.append(("p", (
        "Frame coordinates of the design as made: origin the crank pivot A, x against the machine's"
        " travel (the machine moves towards -x), y up. [mm] The lowest point of P is at the planting"
        f" depth below the soil surface; P's lowest point is at y = {d.lowest_y:.2f} mm."
    )))  # fmt: skip
    heights = [(dep, -(d.lowest_y + dep)) for dep in d.depths]
    head = ["pivot", "x [mm]", "y [mm]"] + [f"above soil, depth {dep:g} mm [mm]" for dep, _ in heights]
    rows = [[name, f"{x:.2f}", f"{y:.2f}", *(f"{y + h:.1f}" for _, h in heights)] for name, (x, y) in
            d.pivots.items()]  # fmt: skip
    out.append(("table", head, rows))
    a_lo, a_hi = heights[-1][1], heights[0][1]
    B, C = (complex(*d.pivots[k]) for k in "BC")
    out.append(("p", (
        f"Mount the crank pivot A {a_lo:.1f} .. {a_hi:.1f} mm above the soil surface for planting depths"
        f" of {d.depths[1]:g} .. {d.depths[0]:g} mm. The frame plate ABC: AB = l1, AC = l2 and"
        f" BC = {abs(B - C):.2f} mm."
    )))  # fmt: skip
    # tolerances
    out.append(
        (
            "h2",
            f"Tolerances for {d.tolerances.min_share if d.tolerances else s.min_share:.0%} accepted copies",
        )
    )
    out += _tolerance_blocks(d)
    # loads and adjustments
    out.append(("h2", "Masses, loads and adjustments"))
    out += _load_blocks(d, cfg)
    # drawing and figures
    out.append(("h2", "Drawing"))
    layers = ", ".join(LAYERS)
    out.append(("p", (
        "mechanism.dxf (units mm) and mechanism.svg (the same drawing, 1:1): the mechanism at the lowest"
        " point a (solid, layers *_POSE_A) and at the receiving point c (dashed, layers *_POSE_C), the"
        f" path of P relative to the frame and the soil surfaces. DXF layers: {layers}."
    )))  # fmt: skip
    out.append(("img", "mechanism.svg", "the mechanism as made, to scale"))
    out.append(("h2", "Path and swing angle of the design as made"))
    out.append(("img", "path.png", "absolute path of P"))
    out.append(("img", "swing.png", "swing angle of the duckbill"))
    return out


def _load_blocks(d: SheetData, cfg: Config) -> list[tuple]:
    m = cfg.settings["mechanism"]
    point = (
        f"one operating point: {m['forward_speed_m_s']:g} m/s, {m['crank_speed_r_min']:g} r/min,"
        f" plant spacing {cfg.mechanism.spacing:.0f} mm"
    )
    adjust = f"The loads at {point}; they do not depend on the spacing at this rate."
    if d.dynamics is None:
        words = (
            "Link masses, peak pin forces and the drive torque: not in this model version (no mass model)."
        )
        return [("p", f"{words} {adjust}")]
    dyn = d.dynamics
    model = ", ".join(f"{k} = {v:g}" for k, v in dyn["mass_model"].items())
    words = (
        f"From the model's mass model (study.model.dynamics: {model}), at the operating point, for the"
        " design as made. Moving bodies and their masses:"
    )
    out = [("p", words)]
    out.append(("table", ["body", "mass [kg]"], [[k, f"{v:.3f}"] for k, v in dyn["masses_kg"].items()]))
    rows = [[LOAD_ROWS[k], f"{v:.1f}"] for k, v in dyn["loads"].items()]
    out.append(("table", ["peak load over a turn", "value"], rows))
    out.append(("p", adjust))
    return out + _spacing_blocks(d, cfg)


def _spacing_blocks(d: SheetData, cfg: Config) -> list[tuple]:
    """The adjustment table: the spacings the design as made serves, and its setting for each."""
    e = d.evaluations["made"]
    names = list(cfg["spacing"]["adjustable"])
    served = [r["spacing_mm"] for r in d.spacings if r["served"]]
    step = cfg["spacing"]["check_step_mm"]
    reach = (f"With its adjustment it serves {min(served):g} to {max(served):g} mm, every {step:g} mm checked"
             " (the table walks out from the configured spacing to the first spacing it does not serve, and"
             " lists the spacings of `[spacing] spacings_mm`; each setting's pivots are on the drawing's"
             " layer ADJUSTMENT)." if served else "It serves no spacing with its adjustment.")  # fmt: skip
    words = (
        f"As made and set as drawn, the design is accepted from {e['spacing_accepted_min_mm']:.1f} to"
        f" {e['spacing_accepted_max_mm']:.1f} mm plant spacing at {cfg['mechanism']['crank_speed_r_min']:g}"
        " plants per minute (the duckbill stands still at the lowest point at"
        f" {e['spacing_zero_speed_mm']:.1f} mm). For another spacing, set {', '.join(names)} as below"
        f" (re-tuned by the model, at the sheet's steps, seed {d.settings.seed}; the rest of the"
        ' mechanism unchanged; "as drawn" where no setting does better). A setting is accepted only'
        " where it keeps the receiving point c within"
        f" {cfg['spacing']['receiving_shift_max_mm']:g} mm and the duckbill there within"
        f" {cfg['spacing']['receiving_turn_max_deg']:g}° of the drawn setting's (the feeder), and the"
        f" lowest point within {cfg['spacing']['lowest_shift_max_mm']:g} mm in height (the depth setting)."
        f" Another spacing is served as made where it is accepted and at least"
        f" {cfg['robustness']['min_share']:.0%} of {d.settings.tolerance_samples:,} copies of the made design"
        f" (every length within ±{cfg['robustness']['length_tolerance_mm']:g} mm, every angle within"
        f" ±{cfg['robustness']['angle_tolerance_deg']:g}°, seed {d.settings.seed}; each with its setting plus"
        " the copy's own error in it) stay accepted there and at every spacing served before it (copies"
        " kept; the walk goes down first, then up, so the copies kept at its last spacing are kept at"
        " every one served); the configured spacing is served wherever the made design is accepted."
        f" {reach}"
    )
    rows = [[f"{r['spacing_mm']:g}" + (" (as drawn)" if r["as_drawn"] else ""),
             *(f"{r['setting'][n]:.1f}" for n in names),
             "**yes**" if r["accepted"] else "**no**",
             "" if r["copies_share"] is None else f"{r['copies_share']:.1%}", "yes" if r["served"] else "no",
             f"{r['receiving_shift_mm']:.1f}",
             f"{r['receiving_turn_deg']:.1f}", f"{r['lowest_shift_mm']:.1f}", f"{r[HOLE_WIDTH]:.2f}",
             ", ".join(f"{v:+.1f}" for v in r["f"])] for r in d.spacings]  # fmt: skip
    head = ["spacing [mm]", *names, "accepted", "copies kept", "served", "c moved [mm]",
            "duckbill at c turned [°]", "lowest point moved [mm]", "hole width [mm]", "f1..f5"]  # fmt: skip
    return [("h2", "Plant spacings"), ("p", words), ("table", head, rows)]


def _tolerance_blocks(d: SheetData) -> list[tuple]:
    t = d.tolerances
    if t is None:
        return [("p", "The design as made is not accepted: no tolerance keeps it accepted.")]
    out = [("p", (
        f"From {t.samples:,} manufactured copies (seed {t.seed}; each dimension's error uniform within"
        " ±tolerance), evaluated with the compiled kernel; the same copies at every trial tolerance"
        f" (common random numbers). Each tolerance is located by bisection on the share to"
        f" {t.resolution[0]:g} mm / {t.resolution[-1]:g}°: the share is >= {t.min_share:.0%} at the stated"
        " tolerance and below it one resolution step further. All together: every dimension made to one"
        f" common factor k = {t.factor:.3f} times its one-at-a-time tolerance keeps"
        f" {t.share_together:.1%} of the copies accepted ({t.share_together_above:.1%} at k + 0.001)."
        + _served_words(t.served_mm)
    ))]  # fmt: skip
    rows = []
    order = np.argsort(t.one_at_a_time / np.where(t.resolution > 0, t.resolution, 1.0), kind="stable")
    for j in order:
        unit = "mm" if j < 9 else "deg"
        one = f"± {t.one_at_a_time[j]:.3f}" + (" (or more: the search's cap)" if t.capped[j] else "")
        above = "" if t.capped[j] else f"{t.share_above[j]:.1%}"
        rows.append([SYMBOLS.get(DESIGN_VARIABLES[j], DESIGN_VARIABLES[j]), unit, f"{t.design[j]:.1f}", one,
                     f"{t.share[j]:.1%}", above, _limit_words(t, j),
                     f"± {t.together[j]:.3f}"])  # fmt: skip
    out.append(("table", ["dimension", "unit", "as made", "one at a time", "share accepted", "one step wider",
                          "limited by", "all together"], rows))  # fmt: skip
    j = int(order[0])
    out.append(("p", (
        f"The tightest: {DESIGN_VARIABLES[j]} ± {t.one_at_a_time[j]:.3f} {'mm' if j < 9 else 'deg'} alone,"
        f" ± {t.together[j]:.3f} with all others made to tolerance too."
    )))  # fmt: skip
    out.append(("p", _iso_words(d.iso2768, d.settings.min_share)))
    return out


def _served_words(served_mm: tuple[float, ...]) -> str:
    """What a copy is judged at: the configured spacing, or every spacing the design serves."""
    if len(served_mm) < 2:
        return ""
    return (f" A copy counts as accepted only where it is accepted at every spacing the design serves"
            f" ({', '.join(f'{v:g}' for v in served_mm)} mm), each with its setting from the table of plant"
            " spacings plus the copy's own error in the adjusted dimensions, its path in place on the frame"
            " against the copy's own (the shares below and the ISO 2768 shares alike).")  # fmt: skip


def _limit_words(t: Tolerances, j: int) -> str:
    """The constraint dimension j's tolerance is limited by, and where it is not the configured
    spacing, the spacing at which the copies fail it."""
    name = LIMITS.get(t.limited_by[j], t.limited_by[j])
    at = t.limited_at_mm[j] if j < len(t.limited_at_mm) else float("nan")
    if name and len(t.served_mm) > 1 and np.isfinite(at):
        return f"{name} at {at:g} mm"
    return name


def _iso_words(shares: dict[str, float], min_share: float) -> str:
    """The general tolerance class of ISO 2768-1 the design as made survives, or that it needs
    tighter ones (the table above)."""
    held = iso2768_class(shares, min_share)
    said = (f"Under ISO 2768-1 general tolerances (lengths by nominal size, angles by the shorter leg),"
            f" {shares.get('f', 0.0):.1%} of the copies stay accepted with class f (fine) and"
            f" {shares.get('m', 0.0):.1%} with class m (medium): ")  # fmt: skip
    if held:
        return said + f"make it to ISO 2768-{held} (at least {min_share:.0%} accepted)."
    return said + (f"neither keeps {min_share:.0%} accepted; it needs the tolerances of the table above,"
                   " tighter than ISO 2768-f, written on the drawing.")  # fmt: skip


# ---------------------------------------------------------------- writing


def _markdown(bl: list[tuple]) -> str:
    lines: list[str] = []
    for b in bl:
        kind = b[0]
        if kind == "h1":
            lines += [f"# {b[1]}", ""]
        elif kind == "h2":
            lines += [f"## {b[1]}", ""]
        elif kind == "p":
            lines += [b[1], ""]
        elif kind == "table":
            head, rows = b[1], b[2]
            lines.append("| " + " | ".join(head) + " |")
            lines.append("|" + "|".join("---" for _ in head) + "|")
            lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
            lines.append("")
        elif kind == "img":
            lines += [f"![{b[2]}]({b[1]})", ""]
    return "\n".join(lines)


def _inline(text: str) -> str:
    """HTML of a text with **bold** spans."""
    parts = html.escape(text).split("**")
    return "".join(f"<b>{p}</b>" if k % 2 else p for k, p in enumerate(parts))


MIME = {".png": "image/png", ".svg": "image/svg+xml"}
CSS = """
body { font-family: "DejaVu Sans", Arial, sans-serif; max-width: 60em; margin: 1.5em auto; padding: 0 1em;
       color: #111; font-size: 14px; }
h1 { font-size: 1.5em; border-bottom: 2px solid #333; } h2 { font-size: 1.15em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; } td, th { border: 1px solid #bbb; padding: 2px 8px; }
th { background: #eee; text-align: left; } td { font-variant-numeric: tabular-nums; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.4em 0; }
@media print { body { max-width: none; } h2 { break-after: avoid; } img { break-inside: avoid; } }
"""


def _html(bl: list[tuple], folder: Path, title: str) -> str:
    body: list[str] = []
    for b in bl:
        kind = b[0]
        if kind in ("h1", "h2"):
            body.append(f"<{kind}>{_inline(b[1])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{_inline(b[1])}</p>")
        elif kind == "table":
            head = "".join(f"<th>{_inline(h)}</th>" for h in b[1])
            rows = "".join(
                "<tr>" + "".join(f"<td>{_inline(str(c))}</td>" for c in row) + "</tr>" for row in b[2]
            )
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif kind == "img":
            path = folder / b[1]
            data = base64.b64encode(path.read_bytes()).decode("ascii")
            body.append(f'<img src="data:{MIME[path.suffix]};base64,{data}" alt="{html.escape(b[2])}">')
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{CSS}</style></head>\n<body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )


def _save_png(fig, path: Path) -> None:
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def sheet_json(d: SheetData) -> dict:
    """Every number of the sheet as plain data."""
    r, t = d.rounding, d.tolerances
    out = {
        "source": {"label": d.source.label, **dict(d.source.lines)},
        "configuration": d.config_source,
        "settings": {k: getattr(d.settings, k) for k in d.settings.__dataclass_fields__},
        "design": {
            col: {"exact": float(r.exact[j]), "nearest": float(r.nearest[j]), "made": float(r.made[j])}
            for j, col in enumerate(DESIGN_COLUMNS)
        },
        "nearest_accepted": r.nearest_accepted,
        "made_accepted": r.made_accepted,
        "changed_from_nearest": [DESIGN_COLUMNS[j] for j in r.changed],
        "rounding_candidates": r.candidates,
        "rounding_candidates_accepted": r.accepted_candidates,
        "made_margin": r.margin,
        "iso2768_share": d.iso2768,
        "iso2768_class": iso2768_class(d.iso2768, d.settings.min_share),
        "nearest_margin": r.nearest_margin,
        "made_asf": r.asf,
        "evaluations": d.evaluations,
        "pivots_mm": {k: list(v) for k, v in d.pivots.items()},
        "lowest_y_mm": d.lowest_y,
        "height_of_A_above_soil_mm": {f"{dep:g}": -(d.lowest_y + dep) for dep in d.depths},
        "poses_crank_deg": d.skeleton.cranks_deg,
        "dynamics": d.dynamics,
        "spacings": d.spacings,
    }
    if t is not None:
        out["tolerances"] = {
            "samples": t.samples, "seed": t.seed, "min_share": t.min_share, "factor": t.factor,
            "share_together": t.share_together, "share_together_above": t.share_together_above,
            "served_mm": list(t.served_mm),
            "dimensions": {
                col: {"one_at_a_time": float(t.one_at_a_time[j]), "share": float(t.share[j]),
                      "share_above": None if t.capped[j] else float(t.share_above[j]),
                      "capped": bool(t.capped[j]), "together": float(t.together[j]),
                      "limited_by": t.limited_by[j],
                      "limited_at_mm": None if t.capped[j] else float(t.limited_at_mm[j]),
                      "resolution": float(t.resolution[j])}
                for j, col in enumerate(DESIGN_COLUMNS)
            },
        }  # fmt: skip
    return out


def write_sheet(
    x_deg: np.ndarray, source: Source, cfg: Config, s: SheetSettings, out: Path, overwrite: bool = False
) -> list[Path]:
    """Compute the sheet of one design and write it into ``out``, all or nothing.

    Parameters
    ----------
    x_deg : (14,)
        The design. [mm, deg]
    source : Source
        Where it came from (printed on the sheet).
    cfg : Config
        The study configuration (model, acceptance limits, crank samples).
    s : SheetSettings
        Steps, tolerance Monte Carlo.
    out : Path
        The folder; it must not exist, be empty, or (``overwrite``) hold only a previous sheet.

    Returns
    -------
    list of Path
        The files written.
    """
    out = check_sheet_dir(Path(out), overwrite)
    d = compute_sheet(x_deg, source, cfg, s)  # InputError here leaves nothing behind
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.tmp."))
    tmp.chmod(umask_mode(0o777))  # mkdtemp's folder is private; the sheet's is an ordinary one
    try:
        doc = mechanism_dxf(d.skeleton)
        doc.saveas(tmp / "mechanism.dxf")
        (tmp / "mechanism.svg").write_text(svg_text(doc), encoding="utf-8")
        plots.use_style()
        ev = d.made_evaluation
        curves = cycle_curves(ev, 0)
        c = {"c": stage_points(ev, 0)["c, receiving"]}
        windows = stage_windows_deg(ev.metrics, 0)
        title = f"{source.label} as made"
        _save_png(plots.absolute_path(ev, title=f"Absolute path of P: {title}", points=c), tmp / "path.png")
        _save_png(
            plots.swing_angle(curves, title=f"Swing angle: {title}", windows=windows), tmp / "swing.png"
        )
        bl = blocks(d, cfg)
        (tmp / "sheet.md").write_text(_markdown(bl), encoding="utf-8")
        (tmp / "sheet.html").write_text(_html(bl, tmp, f"Workshop sheet: {source.label}"), encoding="utf-8")
        (tmp / "sheet.json").write_text(json.dumps(strict_json(sheet_json(d)), indent=2, ensure_ascii=False,
                                                   allow_nan=False) + "\n", encoding="utf-8")  # fmt: skip
        _publish(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [out / name for name in SHEET_FILES]


def sheet_archive(x_deg: np.ndarray, source: Source, cfg: Config, s: SheetSettings) -> bytes:
    """The sheet of one design as a zip archive of the files of :func:`write_sheet` (for a
    download, as the explorer offers): written into a temporary folder and zipped. [bytes]"""
    import io
    import zipfile

    with tempfile.TemporaryDirectory(prefix="study-sheet-") as folder:
        paths = write_sheet(x_deg, source, cfg, s, Path(folder) / "sheet")
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as z:
            for path in paths:
                z.write(path, path.name)
    return buffer.getvalue()
