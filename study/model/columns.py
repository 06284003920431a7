"""The one table of the stored columns: every column of a stored row, in the order the files hold
it, with its core key, its factor, its unit, its one human label and its description.

A stored row (``study.results.rows.design_frame``; the campaign adds the run and the global
front's columns) holds the design, f1..f5, g1..g4, the path and stage metrics, the dynamics, the
acceptance margins and verdicts, the spacing metrics and the comparisons with paper-x. Every
module that names a column takes it from here: :data:`COLUMNS` (by name), :func:`names` (a kind's
columns in order), :func:`label` and :func:`heading` (the words and the unit a table or an axis
shows), and the constants below for the columns that code reads by name. ``docs/results.md``'s
table of columns lists the same columns (tests/test_columns.py).

The core key is the name of the quantity in the model's dicts (``study.model.metrics.evaluate``'s
``metrics``, ``study.model.dynamics.cycle_metrics``, ``study.model.kernel.KERNEL_METRICS``); the
factor takes it from the core's units (mm, rad, mm/s; the dynamics in SI) to the column's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from study.model.units import DESIGN_COLUMNS

DEG = 180.0 / math.pi  #: rad -> deg
PER_MILLE = 1e-3  #: mm/s -> m/s, mm/s^2 -> m/s^2


@dataclass(frozen=True)
class Column:
    """One stored column."""

    name: str  #: the column's name in every file, record and table (units in the name)
    kind: str  #: its group (:data:`KINDS`): where in a row it comes from
    unit: str  #: the unit of its values in the files ("-": none, "bool": a verdict)
    label: str  #: the one human label (tables, axes, panels), without the unit
    description: str  #: what it is, in a sentence
    core: str | None = None  #: its key in the model's dicts (core units); None: not one of theirs
    factor: float = 1.0  #: core unit -> file unit
    at_depths: bool = False  #: taken over the planting depths (labels may name them)


#: the kinds of columns, in the order of a stored row
KINDS = (
    "design", "objective", "constraint", "metric", "derived", "flag", "dynamics", "margin", "verdict",
    "spacing", "comparison", "campaign",
)  # fmt: skip

_DESIGN_WORDS = {
    **{f"l{k}_mm": (f"link length l{k}", f"the length of link l{k}") for k in range(1, 10)},
    "theta1_deg": ("frame angle θ1", "the angle of the frame pivot B = l1 e(theta1)"),
    "theta2_deg": ("frame angle θ2", "the angle of the frame pivot C = l2 e(theta2)"),
    "alpha_deg": ("fixed link angle α", "the fixed angle of the rigid link DEG at D"),
    "beta_deg": ("fixed link angle β", "the fixed angle of the duckbill GP on GH"),
    "gamma_deg": ("crank phase γ", "the phase of the crank BF on the crank AD"),
}

#: drive loads that code reads by name (the search's, the report's and the acceptance's)
DRIVE_TORQUE_PEAK = "drive_torque_peak_N_m"
SHAKING_FORCE_PEAK = "shaking_force_peak_N"
PIN_FORCE_PEAK = "pin_force_peak_N"
#: the drive loads of "no worse than paper-x" and of the kernel (``kernel.DRIVE_METRICS``)
DRIVE_LOADS = (DRIVE_TORQUE_PEAK, SHAKING_FORCE_PEAK, PIN_FORCE_PEAK)
#: the hole width (the kernel's, over the planting depths)
HOLE_WIDTH = "hole_width_max_mm"

_PINS = "ABCDEFGH"


def _metric(name, unit, label, description, core, factor=1.0, at_depths=False) -> Column:
    return Column(name, "metric", unit, label, description, core, factor, at_depths)


def _dynamics(name, unit, label, description) -> Column:
    return Column(name, "dynamics", unit, label, description, core=name)


def _angle(name, label, description, core) -> Column:
    return _metric(name, "deg", label, description, core, DEG)


_TABLE: tuple[Column, ...] = (
    *(Column(n, "design", n.rsplit("_", 1)[1], *_DESIGN_WORDS[n]) for n in DESIGN_COLUMNS),
    Column("f1", "objective", "mm", "f1", "goal height - H (all goals minimised, goal 0)"),
    Column("f2", "objective", "mm", "f2", "d1 - goal lower width"),
    Column("f3", "objective", "mm", "f3", "goal top width - d2"),
    Column("f4", "objective", "deg", "f4", "max θ10 - goal largest θ10"),
    Column("f5", "objective", "deg", "f5", "goal smallest θ10 - min θ10"),
    *(
        Column(f"g{k}", "constraint", "-", f"g{k}", "dead-point constraint, <= 0 feasible")
        for k in range(1, 5)
    ),
    _metric("height_mm", "mm", "path height H", "the height of the path", "H"),
    _metric("lower_width_mm", "mm", "lower width d1", "the path's width in its lower 200 mm", "d1"),
    _metric("top_width_mm", "mm", "top width d2", "the path's width in its top 25 mm", "d2"),
    _angle(
        "theta10_min_deg", "smallest θ10", "the duckbill angle's smallest value over the cycle", "theta10_min"
    ),
    _angle(
        "theta10_max_deg", "largest θ10", "the duckbill angle's largest value over the cycle", "theta10_max"
    ),
    _angle(
        "crank_at_lowest_deg", "crank angle at the lowest point a", "the crank angle of a", "theta3_lowest"
    ),
    _angle(
        "crank_at_highest_deg", "crank angle at the highest point b", "the crank angle of b", "theta3_highest"
    ),
    _metric(
        "y_at_lowest_mm",
        "mm",
        "height of the lowest point a",
        "P's y at a, from the crank pivot A (the frame's height above the soil sets the planting depth"
        " from it)",
        "Y_lowest",
    ),
    _metric(
        "y_at_highest_mm",
        "mm",
        "height of the highest point b",
        "P's y at b, from the crank pivot A",
        "Y_highest",
    ),
    _angle("swing_at_lowest_deg", "swing ψ at a", "the swing angle psi at the lowest point", "psi_lowest"),
    _angle("swing_at_highest_deg", "swing ψ at b", "the swing angle psi at the highest point", "psi_highest"),
    _angle(
        "swing_planting_min_deg",
        "smallest swing ψ while planting",
        "psi's smallest value in the planting stage",
        "psi_planting_min",
    ),
    _angle(
        "swing_planting_max_deg",
        "largest swing ψ while planting",
        "psi's largest value in the planting stage",
        "psi_planting_max",
    ),
    _angle(
        "swing_receiving_min_deg",
        "smallest swing ψ while receiving",
        "psi's smallest value in the receiving stage",
        "psi_receiving_min",
    ),
    _angle(
        "swing_receiving_max_deg",
        "largest swing ψ while receiving",
        "psi's largest value in the receiving stage",
        "psi_receiving_max",
    ),
    _metric(
        "vx_at_lowest_m_s",
        "m/s",
        "horizontal velocity at a",
        "the velocity of P at the lowest point, x",
        "VX_lowest",
        PER_MILLE,
    ),
    _metric(
        "vy_at_lowest_m_s",
        "m/s",
        "vertical velocity at a",
        "the velocity of P at the lowest point, y (NaN where the loop does not close there)",
        "VY_lowest",
        PER_MILLE,
    ),
    _metric(
        "ax_at_lowest_m_s2",
        "m/s^2",
        "horizontal acceleration at a",
        "the acceleration of P at the lowest point, x (NaN where the loop does not close there)",
        "AX_lowest",
        PER_MILLE,
    ),
    _metric(
        "ay_at_lowest_m_s2",
        "m/s^2",
        "vertical acceleration at a",
        "the acceleration of P at the lowest point, y (NaN where the loop does not close there)",
        "AY_lowest",
        PER_MILLE,
    ),
    _angle(
        "mu_DEF_min_deg", "smallest μ of DEF", "the smallest transmission angle of the dyad DEF", "mu_DEF_min"
    ),
    _angle(
        "mu_DEF_max_deg", "largest μ of DEF", "the largest transmission angle of the dyad DEF", "mu_DEF_max"
    ),
    _angle(
        "mu_GHC_min_deg", "smallest μ of GHC", "the smallest transmission angle of the dyad GHC", "mu_GHC_min"
    ),
    _angle(
        "mu_GHC_max_deg", "largest μ of GHC", "the largest transmission angle of the dyad GHC", "mu_GHC_max"
    ),
    _angle(
        "crank_planting_start_deg",
        "start of the planting stage",
        "the crank angle where planting starts",
        "planting_lo",
    ),
    _angle(
        "crank_planting_end_deg",
        "end of the planting stage",
        "the crank angle where planting ends",
        "planting_hi",
    ),
    _angle(
        "crank_receiving_start_deg",
        "start of the receiving stage",
        "the crank angle where receiving starts",
        "receiving_lo",
    ),
    _angle(
        "crank_receiving_end_deg",
        "end of the receiving stage",
        "the crank angle where receiving ends",
        "receiving_hi",
    ),
    _angle("crank_at_c_deg", "crank angle at c", "the crank angle of the receiving point c", "theta3_c"),
    _angle(
        "swing_planting_range_deg",
        "swing range while planting",
        "psi over the design's own planting stage: max - min",
        "swing_planting_range",
    ),
    _angle(
        "swing_planting_abs_max_deg",
        "largest |ψ| while planting",
        "psi over the design's own planting stage: largest abs",
        "swing_planting_abs_max",
    ),
    _metric(
        HOLE_WIDTH,
        "mm",
        "largest hole width",
        "the largest distance between the entry and exit branches over the planting depths",
        "hole_width_max",
        at_depths=True,
    ),
    _angle(
        "min_transmission_DEF_deg",
        "smallest transmission angle at E",
        "min(mu, 180 - mu) of DEF over the cycle",
        "min_transmission_DEF",
    ),
    _angle(
        "min_transmission_GHC_deg",
        "smallest transmission angle at H",
        "min(mu, 180 - mu) of GHC over the cycle",
        "min_transmission_GHC",
    ),
    Column("theta10_range_deg", "derived", "deg", "θ10 range", "largest - smallest θ10 over the cycle"),
    Column("assemblable", "flag", "bool", "assemblable", "both dyads close over the whole cycle"),
    _dynamics(DRIVE_TORQUE_PEAK, "N m", "peak drive torque", "the largest |T_AD + T_BF| over a turn"),
    _dynamics("drive_torque_min_N_m", "N m", "smallest drive torque", "the smallest T_AD + T_BF over a turn"),
    _dynamics("drive_torque_max_N_m", "N m", "largest drive torque", "the largest T_AD + T_BF over a turn"),
    _dynamics(
        "drive_torque_rms_N_m", "N m", "drive torque, rms over a turn", "the rms of T_AD + T_BF over a turn"
    ),
    _dynamics(
        "drive_torque_reversals", "-", "sign changes of the drive torque per turn", "backlash in the coupling"
    ),
    _dynamics("crank_torque_peak_AD_N_m", "N m", "crank AD torque T_AD, peak", "the largest |T_AD|"),
    _dynamics("crank_torque_peak_BF_N_m", "N m", "crank BF torque T_BF, peak", "the largest |T_BF|"),
    _dynamics(PIN_FORCE_PEAK, "N", "largest pin force", "the largest pin force over all pins"),
    *(
        _dynamics(f"pin_force_peak_{p}_N", "N", f"pin {p}, peak force", f"the largest force on pin {p}")
        for p in _PINS
    ),
    _dynamics(
        SHAKING_FORCE_PEAK, "N", "peak shaking force", "the largest force on the frame beyond the weight"
    ),
    _dynamics(
        "shaking_moment_peak_N_m",
        "N m",
        "peak shaking moment",
        "the largest moment about A, with the drive's reaction",
    ),
    _dynamics("drive_power_peak_W", "W", "peak drive power", "the largest power the drive delivers"),
    _dynamics(
        "kinetic_energy_fluctuation_J",
        "J",
        "kinetic energy fluctuation over a turn",
        "max - min of the kinetic energy (what a flywheel absorbs)",
    ),
    *(
        Column(
            f"a_{n}",
            "margin",
            "-",
            f"margin: {w}",
            "graded acceptance margin (value - limit) / limit, <= 0 passes",
            at_depths=n == "hole",
        )
        for n, w in (
            ("swing_abs", "swing |ψ|"),
            ("swing_range", "swing range"),
            ("hole", "hole width"),
            ("vx", "horizontal velocity at a"),
            ("transmission", "transmission angles"),
            ("height", "path height"),
            ("drive", "peak drive torque"),
        )
    ),
    Column("accept_swing", "verdict", "bool", "swing while planting", "both swing limits of [acceptance]"),
    Column(
        "accept_hole", "verdict", "bool", "hole width", "the hole width limit of [acceptance]", at_depths=True
    ),
    Column(
        "accept_vx",
        "verdict",
        "bool",
        "horizontal velocity at the lowest point",
        "the horizontal velocity limit of [acceptance]",
    ),
    Column(
        "accept_transmission",
        "verdict",
        "bool",
        "transmission angles",
        "the transmission angle limit of [acceptance]",
    ),
    Column("accept_height", "verdict", "bool", "path height", "the path height limit of [acceptance]"),
    Column("accept_drive", "verdict", "bool", "peak drive torque", "the drive torque limit of [acceptance]"),
    Column("accepted", "verdict", "bool", "accepted", "every limit of [acceptance], and assemblable"),
    Column(
        "spacing_accepted_min_mm",
        "spacing",
        "mm",
        "smallest spacing still accepted (rate kept)",
        "the lower end of the interval of plant spacings around the configured one over which the design"
        " stays accepted (NaN where not accepted)",
    ),
    Column(
        "spacing_accepted_max_mm",
        "spacing",
        "mm",
        "largest spacing still accepted (rate kept)",
        "the upper end of that interval (NaN where not accepted)",
    ),
    Column(
        "spacing_zero_speed_mm",
        "spacing",
        "mm",
        "spacing at which vx at a vanishes",
        "2 pi dX/dtheta3 at the lowest point (NaN where not positive)",
    ),
    Column(
        "dominates_paper",
        "comparison",
        "bool",
        "dominates paper-x",
        "better than paper-x in all five objectives (feasible)",
    ),
    Column("meets_all_goals", "comparison", "bool", "meets all goals", "every f <= 0 (feasible)"),
    Column(
        "beats_paper_everywhere",
        "comparison",
        "bool",
        "beats paper-x everywhere",
        "dominates paper-x and is no worse in each acceptance metric and in the drive loads",
    ),
    Column("algorithm", "campaign", "-", "algorithm", "the run's algorithm (from the partition folders)"),
    Column("seed", "campaign", "-", "seed", "the run's seed (from the partition folders)"),
    Column("found_by", "campaign", "-", "found by", "(global front) the runs that hold the design"),
    Column("n_runs", "campaign", "-", "runs", "(global front) how many runs hold the design"),
    Column(
        "tolerance_share",
        "campaign",
        "-",
        "tolerance share",
        "share of the seeded tolerance copies that stay accepted ([robustness])",
    ),
)

#: every stored column by name, in the order of a stored row
COLUMNS: dict[str, Column] = {c.name: c for c in _TABLE}


def names(*kinds: str) -> tuple[str, ...]:
    """The columns of these kinds (:data:`KINDS`), in the order of a stored row."""
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"unknown column kinds {sorted(unknown)}; known: {', '.join(KINDS)}")
    return tuple(c.name for c in _TABLE if c.kind in kinds)


def depths_text(depths: tuple[float, float]) -> str:
    """Planting depths as a label names them: ``"60..100 mm"``. [mm]"""
    return f"{depths[0]:g}..{depths[1]:g} mm"


def label(name: str, depths: tuple[float, float] | None = None) -> str:
    """The column's label; with ``depths`` [mm], a column taken over the planting depths names
    them: ``"largest hole width (60..100 mm)"``."""
    c = COLUMNS[name]
    return f"{c.label} ({depths_text(depths)})" if depths is not None and c.at_depths else c.label


def heading(name: str, depths: tuple[float, float] | None = None) -> str:
    """The label with the unit, as a table's heading or an axis writes it: ``"path height H
    [mm]"`` (no unit for "-" and "bool")."""
    unit = COLUMNS[name].unit
    text = label(name, depths)
    return text if unit in ("-", "bool") else f"{text} [{unit}]"


#: the objective columns f1..f5 (a list, for pandas indexing)
F_COLUMNS = list(names("objective"))
#: the core metric key -> (column, factor core -> file unit) of the path and stage metrics
METRIC_COLUMNS: dict[str, tuple[str, float]] = {
    c.core: (c.name, c.factor) for c in _TABLE if c.kind == "metric"
}
#: the twenty dynamics columns (``study.model.dynamics.cycle_metrics``'s keys), in order
DYNAMICS_COLUMNS = names("dynamics")
#: the spacing columns (``study.model.kernel_spacing.SPACING_METRICS``), in order
SPACING_COLUMNS = names("spacing")
