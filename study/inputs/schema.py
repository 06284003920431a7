"""The schema of the study configuration: the sections a file may have, the keys of each, their
units and defaults (``data/study.toml`` states every default; :mod:`study.inputs.loading` reads a
file, :mod:`study.inputs.validation` checks it against this).

The model sections (``[mechanism]``, ``[goals]``, ``[stages]``, ``[acceptance]``, ``[dynamics]``)
set the fields of the model objects: :data:`MODEL_KEYS` maps each file key to its field and unit,
and their defaults are the default model objects' fields read in the file's units
(:data:`MODEL_DEFAULTS`), so that the paper's values are defined once, in ``study.model``. Every
other key is one :class:`Key` of :data:`DECLARED` (unit, rule, default), the ``[sheet]`` keys
one field each of ``SheetSettings``; each also says what the key means and where its default
comes from (``comment``, ``source``). :data:`KEYS`, :data:`KEY_UNITS`, :data:`RULES` and
docs/configuration.md's tables (``tools/configuration_tables.py``) are read off these
declarations.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from study.inputs.keys import declared
from study.inputs.sheet_settings import SheetSettings
from study.model.dynamics import MassModel
from study.model.kinematics import Mechanism
from study.model.metrics import DEG, Acceptance, Goals, Stages
from study.model.rules import NON_NEGATIVE, POSITIVE, Rule
from study.model.units import DESIGN_COLUMNS

__all__ = [
    "UNITS",
    "MODEL_KEYS",
    "DRIVE_LIMIT_KEY",
    "DRIVE_LIMIT_DEFAULT",
    "DRIVE_TIE",
    "SPACING_KEY",
    "SPEED_KEY",
    "SPACING_DEFAULTS",
    "OPTIONAL_KEYS",
    "HEIGHT_LIMIT_KEY",
    "HEIGHT_FACTOR_KEY",
    "HEIGHT_FACTOR_DEFAULT",
    "BOUNDS_SECTION",
    "ROBUSTNESS_DEFAULTS",
    "MODEL_DEFAULTS",
    "STUDIES",
    "SPACING_STUDY",
    "CAMPAIGN_STUDIES",
    "DEFAULT_STUDIES",
    "ALGORITHMS",
    "VARIANTS",
    "COMPARE_DEFAULTS",
    "COMPARE_LIBRARY",
    "COMPARE_PEERS",
    "COMPARE_ABLATIONS",
    "COMPARE_ENGINEERING_ONLY",
    "COMPARE_AT_TPE_BUDGET",
    "COMPARE_ALGORITHMS",
    "COMPARE_STUDY_KEYS",
    "Key",
    "DECLARED",
    "declaration",
    "KEYS",
    "SECTIONS",
    "PER_OBJECTIVE",
    "KEY_UNITS",
    "NOT_SHIPPED",
    "POSITIVE",
    "NON_NEGATIVE",
    "RULES",
]


def _deg(angle: float) -> float:
    """An angle of the core [rad] as the file writes it [deg], rounded to 1e-9 deg so that the
    default 30 deg reads 30.0 and not 29.999999999999996."""
    return round(angle / DEG, 9)


#: unit of a file's value -> (to the model object's unit, back to the file's)
UNITS: dict[str, tuple[Any, Any]] = {
    "mm": (float, float),
    "-": (float, float),
    "sign": (int, int),
    "name": (str, str),
    "m/s": (lambda v: 1000.0 * float(v), lambda v: v / 1000.0),  # core: mm/s
    "r/min": (lambda v: 2.0 * math.pi * (float(v) / 60.0), lambda w: w / (2.0 * math.pi) * 60.0),  # rad/s
    "deg": (lambda v: float(v) * DEG, _deg),
    "mm pair": (lambda v: (float(v[0]), float(v[1])), list),
    "deg pair": (lambda v: (float(v[0]) * DEG, float(v[1]) * DEG), lambda t: [_deg(t[0]), _deg(t[1])]),
    "anchor": (lambda v: None if v == "lowest" else float(v) * DEG,
               lambda a: "lowest" if a is None else _deg(a)),
    # the mass model's SI units: the core keeps them as they are
    **{unit: (float, float) for unit in ("kg", "kg/m", "kg m^2", "m/s^2", "N")},
}  # fmt: skip
#: the unit a reader sees of a key whose conversion unit (``UNITS``) is not one: "-" for a sign or
#: a name, a pair's element unit
SHOWN_UNIT = {"sign": "-", "name": "-", "mm pair": "mm", "deg pair": "deg", "anchor": "- or deg"}


@dataclass(frozen=True)
class Key:
    """A key of the file, declared once: the unit a file writes its value in ("-": none), its own
    :class:`Rule` (None: free, the rule of the model field it sets, or its section's check in
    ``study.inputs.validation`` says what it may be, as for a rule between keys), its default
    where the code holds one (None: ``data/study.toml`` states it, or the default model object's
    field), and what docs/configuration.md says of it: its meaning (``comment``), where it comes
    from (``source``: the paper's section, practice, a decision) and a ``note`` on its default
    (shown after the value, or alone where there is none). ``field``: the model object's field it
    sets (a key of ``MODEL_KEYS`` or ``OPTIONAL_KEYS``; its ``unit`` is then the conversion's, one
    of :data:`UNITS`); ``table``: the key is a sub-table (``[compare.engineering]``). ``KEYS``,
    ``KEY_UNITS``, ``RULES``, the defaults below and docs/configuration.md's tables
    (``tools/configuration_tables.py``) are read off these declarations."""

    unit: str = "-"
    rule: Rule | None = None
    default: Any = None
    comment: str = ""
    source: str = ""
    note: str = ""
    field: str | None = None
    table: bool = False


def _set(field: str, unit: str, comment: str, source: str, note: str = "") -> Key:
    """The key of a model section that sets ``field`` of its model object, in ``unit``."""
    return Key(unit, comment=comment, source=source, note=note, field=field)


#: the model sections: file key -> the field of the model object it sets, the unit of the file's
#: value, what it means (docs/configuration.md's tables)
MODEL_KEYS: dict[str, tuple[type, dict[str, Key]]] = {
    "mechanism": (
        Mechanism,
        {
            "forward_speed_m_s": _set("v", "m/s", "v, the machine's forward speed", "3.1"),
            "crank_speed_r_min": _set("omega", "r/min", "omega, the speed of both cranks", "3.1"),
            "duckbill_length_mm": _set("l10", "mm", "l10 = GP, the duckbill's length", "3.1"),
            "sigma_E": _set(
                "sigma_E",
                "sign",
                "assembly mode of dyad DEF: -1, E on the right of the directed line D->F",
                "2 (the paper's figures)",
            ),
            "sigma_H": _set(
                "sigma_H",
                "sign",
                "assembly mode of dyad GHC: +1, H on the left of the directed line G->C",
                "2 (the paper's figures)",
            ),
        },
    ),
    "goals": (
        Goals,
        {
            "height_mm": _set("height", "mm", "f1 = height_mm - H", "3.2"),
            "lower_band_mm": _set(
                "lower_band", "mm", "d1 is the width of the path's lower part of this height (W1)", "3.2"
            ),
            "lower_width_mm": _set("lower_width", "mm", "f2 = d1 - lower_width_mm", "3.2"),
            "upper_band_mm": _set(
                "upper_band", "mm", "d2 is the width of the path's top part of this height (W2)", "3.2"
            ),
            "upper_width_mm": _set("upper_width", "mm", "f3 = upper_width_mm - d2", "3.2"),
            "theta10_min_deg": _set("theta10_min", "deg", "f5 = theta10_min_deg - min theta10", "3.2"),
            "theta10_max_deg": _set("theta10_max", "deg", "f4 = max theta10 - theta10_max_deg", "3.2"),
            "bands": _set(
                "bands",
                "name",
                '"continuous": the band edges located between crank samples; "sampled": '
                "the paper's band ends j1, j2, k1, k2 as sample indices",
                "[decision](decisions.md#continuous-path-metrics)",
            ),
        },
    ),
    "acceptance": (
        Acceptance,
        {
            "swing_abs_max_deg": _set(
                "swing_abs_max",
                "deg",
                "largest abs(psi) over the planting stage: the seedling stays upright",
                "4 (paper-x -2.3..2.4 deg), practice",
            ),
            "swing_range_max_deg": _set(
                "swing_range_max", "deg", "largest max - min of psi over the planting stage", "4, practice"
            ),
            "hole_width_max_mm": _set(
                "hole_width_max",
                "mm",
                "largest distance between the entry and exit branches of the path",
                "4 (the paper reports 0.15..0.91 mm), practice",
            ),
            "hole_depths_mm": _set(
                "hole_depths",
                "mm pair",
                "the planting depths, [from, to] above the lowest point, over which the hole width is taken",
                "4",
            ),
            "vx_max_share_of_forward_speed": _set(
                "vx_max_share",
                "-",
                "largest abs(VX_P) at the lowest point as a share of v (zero-speed planting)",
                "4 (the paper quotes 0.04 m/s), practice",
                "1/6: 0.05 m/s at 0.3 m/s",
            ),
            "min_transmission_deg": _set(
                "min_transmission",
                "deg",
                "smallest min(mu, 180 - mu) of each dyad over the cycle",
                "practice (40 is the common rule; paper-x has 30.0 at E)",
            ),
            "height_max_mm": _set(
                "height_max",
                "mm",
                "the height limit stated in mm instead (a file gives one of "
                "the two; stated, it stays when the goal changes)",
                "practice",
                "from the factor",
            ),
        },
    ),
    "stages": (
        Stages,
        {
            "anchor": _set(
                "anchor",
                "anchor",
                '"lowest": each design\'s own lowest point a; a crank angle (111: '
                "paper-x's lowest point) gives the paper's fixed windows for every design",
                "4, [decision](decisions.md#each-design-its-own-stages)",
            ),
            "planting_deg": _set(
                "planting", "deg pair", "the planting stage, [from, to] around the anchor", "4"
            ),
            "receiving_point_deg": _set(
                "receiving_point",
                "deg",
                "the best receiving point c, as an offset from the anchor; psi(c) = 0",
                "4",
            ),
            "receiving_deg": _set("receiving", "deg pair", "the receiving stage, [from, to] around c", "4"),
        },
    ),
    "dynamics": (
        MassModel,
        {
            "link_mass_kg_per_m": _set(
                "link_mass_kg_per_m",
                "kg/m",
                "linear density of every link",
                "practice",
                "25 x 6 mm steel flat bar, 7,850 kg/m^3",
            ),
            "planting_unit_mass_kg": _set(
                "planting_unit_mass_kg",
                "kg",
                "the duckbill and its opening parts, a lumped mass on GP",
                "practice",
            ),
            "planting_unit_offset_mm": _set(
                "planting_unit_offset_mm", "mm", "its centre from G towards P, 0..l10", "practice"
            ),
            "planting_unit_inertia_kg_m2": _set(
                "planting_unit_inertia_kg_m2",
                "kg m^2",
                "its moment of inertia about its own centre",
                "practice",
            ),
            "gravity_m_s2": _set(
                "gravity_m_s2",
                "m/s^2",
                "gravity along -y of the machine frame (y up); 0 switches it off",
                "-",
            ),
            "soil_force_N": _set(
                "soil_force_N",
                "N",
                "a vertical reaction of the soil on P while P is below the surface, positive up",
                "-",
                "none",
            ),
            "soil_depth_mm": _set(
                "soil_depth_mm",
                "mm",
                "the soil surface this far above the lowest sampled point of P (with a soil force)",
                "-",
                "the middle of 60..100 mm",
            ),
        },
    ),
}
#: the acceptance limit of the peak drive torque (issue 19): a number [N m], or "paper-x" for
#: paper-x's own peak at the configured operating point and mass model (the machine the paper
#: built drives paper-x); resolved when the configuration is built
DRIVE_LIMIT_KEY, DRIVE_LIMIT_DEFAULT = "drive_torque_peak_max_N_m", "paper-x"
#: the tie of the drive's loads against paper-x's, relative: "paper-x" as the drive's limit is
#: paper-x's own peak plus this share (paper-x as printed, rounded, peaks 13.37 N m against its
#: exact 13.35), and "no worse than paper-x" in the loads (``search.pareto.EVERYWHERE``) uses it
#: too (issue 19 item 4, issue 27 item 4) [-]
DRIVE_TIE = 0.01
#: the operating point by its plant spacing (issue 20): ``[mechanism] plant_spacing_mm`` [mm]
#: instead of ``forward_speed_m_s`` (one of the two), with the crank speed the planting rate (one
#: plant per turn); normalised to the forward speed v = s n / 60,000 [m/s] before anything
#: is built or hashed, so two files stating the same point are the same configuration
SPACING_KEY, SPEED_KEY = "plant_spacing_mm", "forward_speed_m_s"
#: the height limit of ``[acceptance]``: a factor of the height goal (``[goals] height_mm``), so
#: that it follows the goal, or stated in mm; the absolute limit wins where a table has both (a
#: file may state only one of the two). 1.5 x 300 mm = 450 mm, ``Acceptance().height_max`` [-]
HEIGHT_LIMIT_KEY, HEIGHT_FACTOR_KEY, HEIGHT_FACTOR_DEFAULT = "height_max_mm", "height_max_factor", 1.5
#: ``[bounds]``: a design variable's search interval [lower, upper] in the file's units (mm, deg),
#: keyed by its column (``l1_mm`` .. ``gamma_deg``); a variable left out keeps the default bounds,
#: :func:`study.inputs.designs.bounds_deg` (the paper's, section 3.4)
BOUNDS_SECTION = "bounds"


def _integer(least: int) -> Rule:
    return Rule(kind="integer", low=least)


#: the objectives' units, of a key with one value per objective f1..f5
PER_OBJECTIVE = "mm, mm, mm, deg, deg"
_FRACTION = Rule(low=0, high=1, high_open=True, reason="must lie in [0, 1)")

#: the sources the declarations below share
_IN_PLACE = "[decision](decisions.md#settings-keep-the-path-in-place)"
_RANGE = "[decision](decisions.md#which-adjustment-buys-the-range)"
_HYBRID = "[decision](decisions.md#the-hybrid-de-phase)"
_EVERYWHERE = "[decision](decisions.md#the-everywhere-phase)"
_ATTAINMENT = "[decision](decisions.md#the-goal-attainment-phase)"
_REFPOINTS = "[decision](decisions.md#reference-point-variants)"
_BUDGETS = "[decision](decisions.md#the-comparisons-budgets)"
_ROBUST = "[decision](decisions.md#the-recommendation-stays-accepted-when-manufactured)"
_BOX = "[decision](decisions.md#indicators-of-the-region-that-matters)"
#: every key that is not one of ``MODEL_KEYS``, by section: the model sections' further keys (an
#: alternative to a field's key, an optional one that sets a field only where a file states it,
#: a limit resolved when the configuration is built) and the keys of the other sections, the
#: sheet's aside (declared on ``SheetSettings``' fields). A new key of these sections is one
#: entry here.
DECLARED: dict[str, dict[str, Key]] = {
    "mechanism": {
        SPACING_KEY: Key(
            "mm",
            POSITIVE,
            comment="s, the plant spacing, instead of forward_speed_m_s "
            "(one of the two): the operating point by its spacing, see below",
            source="3.1",
            note="absent: forward_speed_m_s",
        )
    },
    "goals": {
        "min_transmission_deg": Key(
            "deg",
            field="min_transmission",
            source="practice",
            note="absent",
            comment="optional constraint g5: smallest min(mu, 180 - mu) of both dyads; absent, no g5",
        )
    },
    "acceptance": {
        HEIGHT_FACTOR_KEY: Key(
            "-",
            Rule(low=1, reason="must be a number >= 1 (the limit x the height goal)"),
            HEIGHT_FACTOR_DEFAULT,
            source="practice",
            note="450 mm at the paper's 300 mm goal",
            comment="largest path height H as a multiple of `[goals] height_mm`: the limit "
            "follows the goal (a 250 mm goal gives 375 mm); a taller path means a larger, "
            "faster mechanism for no gain in planting",
        ),
        DRIVE_LIMIT_KEY: Key(
            "N m",
            default=DRIVE_LIMIT_DEFAULT,
            source="[decision](decisions.md#the-drive-is-charged)",
            note="13.35 N m at the paper's point, and the 1 % tie",
            comment="largest peak drive torque abs(T_AD + T_BF) over a turn: a number, or "
            '`"paper-x"`, paper-x\'s own peak at this operating point and mass model (the '
            "machine the paper built drives paper-x) with a 1 % tie",
        ),
    },
    # the tolerance Monte Carlo of the recommendation (issue 11; ``study.experiments.sensitivity``
    # and ``study.results.decide``)
    "robustness": {
        "length_tolerance_mm": Key(
            "mm",
            NON_NEGATIVE,
            0.1,
            "every length of a manufactured copy within +- this (uniform)",
            "practice",
        ),
        "angle_tolerance_deg": Key(
            "deg", NON_NEGATIVE, 0.1, "every angle of a copy within +- this (uniform)", "practice"
        ),
        "samples": Key("-", _integer(1), 64, "copies per design, the same errors for every design", _ROBUST),
        "seed": Key("-", _integer(0), 0, "seed of the copies' errors", "-"),
        "max_designs": Key(
            "-",
            _integer(1),
            2000,
            "at most this many accepted designs of a front, those the default rule ranks first, are checked",
            _ROBUST,
        ),
        "min_share": Key(
            "-",
            Rule(low=0, high=1, low_open=True, reason="must lie in (0, 1]"),
            0.95,
            "the default rule keeps designs accepted in at least this share of the copies",
            "practice",
        ),
    },
    # the workshop's adjustments that re-tune a design for other spacings (issue 20)
    "spacing": {
        "adjustable": Key(
            default=["gamma_deg", "theta1_deg"],
            source="[decision](decisions.md#spacings)",
            comment="the design variables a workshop changes without new parts: re-phase the "
            "cranks, turn pivot B about A (the cranks' centre distance stays: a gear coupling "
            "still meshes)",
        ),
        "gamma_step_deg": Key(
            "deg",
            Rule(low=0, high=360, high_open=True, reason="must be a number >= 0 (0: any angle)"),
            0.0,
            "a coupling that re-phases only in steps of 360 / z: its step; 0 = any angle",
            "-",
        ),
        "spacings_mm": Key(
            "mm",
            default=[200.0, 250.0, 300.0],
            source="Trans. CSAM 2019 (rapeseed 200..300 mm)",
            comment="the spacings re-tuned for (`python -m study retune`) and served by the "
            "multi-spacing study (`make spacing`)",
        ),
        # where the path stays on the frame at every other setting (issue 27): the receiving
        # point c (P there, frame coordinates), the duckbill's angle there, the lowest point's
        # height
        "receiving_shift_max_mm": Key(
            "mm",
            POSITIVE,
            5.0,
            "a setting for another spacing keeps P at the "
            "receiving point c (frame coordinates) within this of where the design's "
            "own setting has it: the feeder's handover",
            _IN_PLACE,
        ),
        "receiving_turn_max_deg": Key(
            "deg", POSITIVE, 3.0, "and theta10 at c within this of the own setting's", _IN_PLACE
        ),
        "lowest_shift_max_mm": Key(
            "mm",
            POSITIVE,
            20.0,
            "and the lowest point's height within this of the own "
            "setting's: what the frame's depth setting takes up",
            _IN_PLACE,
        ),
        # which adjustment buys a range of spacings (issue 27 item 2): the candidate adjustments
        # a workshop can build, and the step every interval of spacings is checked at
        "adjustment_sets": Key(
            default=[
                ["gamma_deg"],
                ["gamma_deg", "theta1_deg"],
                ["gamma_deg", "theta1_deg", "l1_mm"],
                ["gamma_deg", "l3_mm"],
            ],
            source=_RANGE,
            comment="the adjustments a workshop can build, each searched (`make spacing`) for the "
            "widest interval of spacings one mechanism serves: re-phasing; and pivot B turned about A; "
            "B anywhere (a chain with a tensioner); an adjustable crank",
        ),
        "check_step_mm": Key(
            "mm", POSITIVE, 10.0, "every interval of spacings is checked at this step", _RANGE
        ),
        # a grower's range of spacings the recommendation must serve (issue 27 item 3)
        "range_mm": Key(
            "mm",
            default=[300.0, 300.0],
            source="[decision](decisions.md#the-engineering-study-asks-a-growers-range)",
            comment="a grower's range of spacings `[from, to]` (within 100..600, holding the "
            "configured spacing): the engineering study searches for designs that serve every "
            "`check_step_mm` of it (one setting of `adjustable` per spacing as extra variables, a "
            "constraint charged last), and the recommendation serves it with made settings, or the "
            "campaign says none does",
        ),
    },
    "problem": {
        "samples": Key(
            "-", _integer(8), comment="crank samples per revolution", source="3.2 (one sample per degree)"
        ),
        "compress": Key(
            PER_OBJECTIVE,
            comment="c of c asinh(f / c) per objective (f1..f5); without the key the "
            "algorithms see the raw f",
            source="[decision](decisions.md#compressed-objectives)",
        ),
    },
    "campaign": {
        "studies": Key(
            comment='"paper" (the problem as stated: `data/`) and "engineering" (the acceptance '
            'criteria as graded constraints: `data/engineering/`), at least one of them; "spacing" '
            "too runs the multi-spacing study after them (`data/spacing/`, as `make spacing`)",
            source="[decision](decisions.md#an-engineering-study-beside-the-paper-study)",
        ),
        "algorithms": Key(comment='"nsga2", "nsga3"', source="-"),
        "seeds": Key(
            comment="one run per algorithm and seed", source="[decision](decisions.md#the-campaigns-budget)"
        ),
        "aspiration": Key(
            PER_OBJECTIVE,
            comment="a reference point beyond the goals (f = 0) in every objective",
            source=_REFPOINTS,
        ),
        "beyond_paper": Key(
            PER_OBJECTIVE,
            comment="a margin below the paper's own f1..f5 (paper-x evaluated by "
            "this model): the second reference point",
            source=_REFPOINTS,
        ),
    },
    "hybrid": {
        "directions_partitions": Key(
            "-",
            _integer(1),
            comment="Das-Dennis partitions of the directions w in 5-D (2: 15 directions)",
            source=_HYBRID,
        ),
        "direction_floor": Key(
            "-", _FRACTION, comment="w = floor + (1 - floor) direction, so no weight is zero", source=_HYBRID
        ),
        "pop_size": Key("-", _integer(1), comment="DE population per direction", source=_HYBRID),
        "n_gen": Key("-", _integer(0), comment="DE generations per direction", source=_HYBRID),
        "scales": Key(PER_OBJECTIVE, comment="s of the ASF max_i f_i / (w_i s_i)", source=_HYBRID),
        "everywhere_n_gen": Key(
            "-",
            _integer(0),
            comment="engineering study: generations of the second DE phase, "
            "aimed at designs that beat paper-x everywhere",
            source=_EVERYWHERE,
        ),
        "everywhere_partitions": Key(
            "-",
            _integer(1),
            comment="engineering study: Das-Dennis partitions of its directions (1: 5 directions)",
            source=_EVERYWHERE,
        ),
        "attainment_n_gen": Key(
            "-",
            _integer(0),
            comment="engineering study: generations of the third DE phase, "
            "along the goal-attainment direction",
            source=_ATTAINMENT,
        ),
        "attainment_populations": Key(
            "-",
            _integer(0),
            comment="engineering study: independent populations of that phase",
            source=_ATTAINMENT,
        ),
        "attainment_scales": Key(
            PER_OBJECTIVE, comment="the goal-attainment direction max_i f_i / s_i", source=_ATTAINMENT
        ),
        "start_from_archive": Key(
            comment="engineering study: the NSGA's initial population takes the run's own "
            "archive designs better than paper-x, not random designs",
            source="[decision](decisions.md#engineering-runs-start-from-their-archive)",
        ),
    },
    "nsga2": {
        "variant": Key(
            comment='"plain" (NSGA-II) or "reference-point" (R-NSGA-II aimed at the two reference points)',
            source=_REFPOINTS,
        ),
        "epsilon": Key("mm or deg", POSITIVE, comment="R-NSGA-II: clustering radius", source="pymoo"),
        "normalization": Key(
            comment='R-NSGA-II: "no", distances in the objectives\' own units', source="pymoo"
        ),
        "pop_size": Key("-", _integer(1), comment="population", source="pymoo"),
        "n_gen": Key(
            "-", _integer(0), comment="generations", source="[decision](decisions.md#the-campaigns-budget)"
        ),
    },
    "nsga3": {
        "variant": Key(
            comment='"plain" (NSGA-III) or "reference-point" (R-NSGA-III aimed at the two reference points)',
            source=_REFPOINTS,
        ),
        "n_partitions": Key(
            "-",
            _integer(1),
            comment="NSGA-III: Das-Dennis partitions (4: 70 directions in 5-D)",
            source="pymoo",
        ),
        "mu": Key(
            "-",
            POSITIVE,
            comment="R-NSGA-III: shrinkage of the directions around each reference point",
            source="pymoo",
        ),
        "pop_size": Key(
            "-", _integer(1), comment="population (R-NSGA-III: 2 points x 70 directions + 5)", source="pymoo"
        ),
        "n_gen": Key(
            "-", _integer(0), comment="generations", source="[decision](decisions.md#the-campaigns-budget)"
        ),
    },
    "history": {
        "every": Key("-", _integer(1), comment="record convergence every this many generations", source="-"),
        "ideal": Key(
            PER_OBJECTIVE,
            comment="fixed normalisation of the hypervolume: f_i maps to (f_i - ideal_i) / "
            "(nadir_i - ideal_i); also the corner of `hv_beyond_paper`",
            source=_BOX,
        ),
        "nadir": Key(
            PER_OBJECTIVE,
            comment="the other end of that normalisation; the reference point is 1.1 in every coordinate",
            source=_BOX,
        ),
    },
    "baseline": {
        "weights": Key(comment="fgoalattain's weights, goal 0", source="3.4"),
        "maxiter": Key(
            "-", _integer(1), comment="SLSQP iterations (COBYLA: 20 times as many function calls)", source="-"
        ),
    },
    # the algorithm comparison; ``paper`` and ``engineering`` are a study's own table
    # (``COMPARE_STUDY_KEYS``)
    "compare": {
        "seeds": Key(
            comment="the seeds of every algorithm (goal-attainment also from x0, as seed 0)",
            source="[decision](decisions.md#the-study-method-against-plain-library-algorithms)",
        ),
        "budget": Key("-", _integer(1), comment="evaluations per run, the paper study", source=_BUDGETS),
        "algorithms": Key(
            comment="the algorithms compared: the defaults, pymoo's, the peers (`opt-nsga2`, "
            "`opt-tpe`, `jmetal-nsga2`), the ablations",
            source="[comparison](comparison.md)",
            note="every one of `schema.COMPARE_ALGORITHMS`",
        ),
        "budgets": Key(
            table=True,
            source=_BUDGETS,
            comment="`NAME = evaluations`: an algorithm's own budget: "
            "SMS-EMOA's exact 5-D hypervolume contributions are too slow for the common one; Optuna's "
            "TPE is made for expensive evaluations (the default method also runs at its budget, "
            "`default-nsga2-tpe-budget`)",
        ),
        "every": Key(
            "-",
            _integer(1),
            comment="record each run archive's indicators every this many generations",
            source="-",
        ),
        "goal_attainment_maxiter": Key(
            "-", _integer(1), comment="SLSQP iterations of the goal-attainment runs", source="-"
        ),
        "studies": Key(comment="the studies compared", source="-", note="`[campaign] studies`"),
        "de_share": Key(
            "-",
            Rule(low=0, high=1, low_open=True, high_open=True, reason="must lie between 0 and 1"),
            comment="the default method's DE phase share of the budget",
            source=_BUDGETS,
        ),
        "paper": Key(
            table=True,
            source="-",
            note="the values above",
            comment="`budget`, `de_share`, `seeds` of the paper study (absent: the values above; "
            "`de_share` absent: the study's own split)",
        ),
        "engineering": Key(
            table=True,
            source=_BUDGETS,
            comment="`budget`, `de_share`, `seeds`: the engineering "
            "study's own run budget, split and seeds (absent: the values above; `de_share` "
            "absent: the study's own split)",
        ),
    },
}
#: keys of the model sections a file may leave out without a default (absent: not used), each
#: setting a field of its model object
OPTIONAL_KEYS: dict[str, dict[str, Key]] = {
    section: optional
    for section, keys in DECLARED.items()
    if (optional := {k: v for k, v in keys.items() if v.field})
}


def _code_defaults(section: str) -> dict[str, Any]:
    """A section's defaults that the code holds (``DECLARED``), as the file writes them."""
    return {k: key.default for k, key in DECLARED[section].items() if key.default is not None}


#: ``[spacing]``'s defaults (issue 20, 27)
SPACING_DEFAULTS: dict[str, Any] = _code_defaults("spacing")
#: ``[robustness]``'s defaults: the one place of them, as the file writes them
ROBUSTNESS_DEFAULTS: dict[str, Any] = _code_defaults("robustness")


def _file_defaults(section: str) -> dict[str, Any]:
    """A model section's defaults as the file writes them: the default model object's fields
    (the paper's values, defined once, in ``study.model``) in the file's units."""
    cls, keys = MODEL_KEYS[section]
    default = cls()
    return {key: UNITS[k.unit][1](getattr(default, k.field)) for key, k in keys.items()}


#: the defaults of the model sections and [robustness] (a key a file or a table built in code
#: leaves out takes these): the paper's values of sections 3.1, 3.2 and 4, and the practical
#: limits and robustness check of issue 11
MODEL_DEFAULTS: dict[str, dict[str, Any]] = {
    "mechanism": _file_defaults("mechanism"),
    "goals": _file_defaults("goals"),
    "acceptance": {
        **{k: v for k, v in _file_defaults("acceptance").items() if k != HEIGHT_LIMIT_KEY},
        HEIGHT_FACTOR_KEY: HEIGHT_FACTOR_DEFAULT,
        DRIVE_LIMIT_KEY: DRIVE_LIMIT_DEFAULT,
    },
    "robustness": ROBUSTNESS_DEFAULTS,
    "stages": _file_defaults("stages"),
    "dynamics": _file_defaults("dynamics"),
    "spacing": SPACING_DEFAULTS,
}

#: the studies a campaign searches with NSGA-II/III: the paper's problem, and the same under the
#: acceptance criteria (``Config.for_study``)
STUDIES = ("paper", "engineering")
#: the multi-spacing study (``study.experiments.spacing``), which a campaign runs beside them when
#: ``[campaign] studies`` lists it
SPACING_STUDY = "spacing"
CAMPAIGN_STUDIES = (*STUDIES, SPACING_STUDY)
#: ``[campaign] studies`` of a file that does not name it (the packaged file names both studies)
DEFAULT_STUDIES = ("paper",)
#: the study's own search algorithms (``study.search.hybrid``) and their variants
ALGORITHMS = ("nsga2", "nsga3")
VARIANTS = ("plain", "reference-point")

#: the algorithm comparison (``study.experiments.compare``): the study's defaults, pymoo's own
#: algorithms, the peers of other libraries (Optuna, jMetalPy), the DE phase alone, the paper's
#: goal attainment, the default at the TPE's budget and the ablation of the default (issue 30)
COMPARE_DEFAULTS = ("default-nsga2", "default-nsga3")
COMPARE_LIBRARY = ("lib-nsga2", "lib-nsga3", "lib-unsga3", "lib-agemoea2", "lib-ctaea", "lib-smsemoa",
                   "lib-moead", "lib-rvea", "lib-spea2")  # fmt: skip
#: peers from other libraries (the ``compare`` extra: optuna, jmetalpy)
COMPARE_PEERS = ("opt-nsga2", "opt-tpe", "jmetal-nsga2")
#: the default method without one of its parts (of default-nsga2); the last three only in the
#: engineering study (the paper study has no later DE phases and no start from the archive)
COMPARE_ABLATIONS = ("abl-no-de", "abl-no-refpoints", "abl-no-compress", "abl-no-everywhere",
                     "abl-no-attainment", "abl-random-start")  # fmt: skip
COMPARE_ENGINEERING_ONLY = ("abl-no-everywhere", "abl-no-attainment", "abl-random-start")
#: the default method at opt-tpe's budget (``[compare.budgets] opt-tpe``)
COMPARE_AT_TPE_BUDGET = "default-nsga2-tpe-budget"
COMPARE_ALGORITHMS = (*COMPARE_DEFAULTS, *COMPARE_LIBRARY, *COMPARE_PEERS, "de-phase", "goal-attainment",
                      COMPARE_AT_TPE_BUDGET, *COMPARE_ABLATIONS)  # fmt: skip
#: keys of a study's own table of the comparison, ``[compare.paper]`` and ``[compare.engineering]``
COMPARE_STUDY_KEYS = ("budget", "de_share", "seeds")

#: the sections a file may have, in the order of a file
SECTIONS = ("mechanism", "goals", "stages", "acceptance", "bounds", "dynamics", "robustness", "spacing",
            "problem", "campaign", "hybrid", "nsga2", "nsga3", "history", "baseline", "compare",
            "sheet")  # fmt: skip


def _model_units(section: str) -> dict[str, str]:
    """The units a reader sees of a model section's keys, from ``MODEL_KEYS``."""
    return {key: SHOWN_UNIT.get(k.unit, k.unit) for key, k in MODEL_KEYS[section][1].items()}


def _model_rules(section: str) -> dict[str, Rule]:
    """The rules of a model section's keys: each the rule of the field it sets
    (``study.model.rules.ruled``), its bounds in the file's units (MODEL_KEYS); a field without a
    rule leaves its key to its section's check."""
    cls, keys = MODEL_KEYS[section]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    out = {}
    for key, k in keys.items():
        rule = fields[k.field].metadata.get("rule")
        if rule is not None:
            to_file = UNITS[k.unit][1]
            out[key] = dataclasses.replace(
                rule, low=None if rule.low is None else to_file(rule.low),
                high=None if rule.high is None else to_file(rule.high))  # fmt: skip
    return out


def _units(section: str) -> dict[str, str]:
    """Every key of ``section`` with the unit a reader sees, in the order of ``KEYS``: a model
    field's key from ``MODEL_KEYS``, the others from their declaration."""
    if section == "bounds":
        return {col: col.rsplit("_", 1)[1] for col in DESIGN_COLUMNS}
    if section == "sheet":
        return {f.name: f.metadata["unit"] for f in dataclasses.fields(SheetSettings)}
    model = _model_units(section) if section in MODEL_KEYS else {}
    return model | {k: key.unit for k, key in DECLARED.get(section, {}).items()}


def _rules(section: str) -> dict[str, Rule]:
    """The keys of ``section`` with a rule of their own: a model field's, or its declaration's."""
    if section == "sheet":
        return {name: f.metadata["rule"] for name, f in declared(SheetSettings).items()}
    model = _model_rules(section) if section in MODEL_KEYS else {}
    return model | {k: key.rule for k, key in DECLARED.get(section, {}).items() if key.rule is not None}


def declaration(section: str, key: str) -> Key:
    """The one declaration of ``[section] key``: its entry of ``MODEL_KEYS`` or ``DECLARED`` (no
    key is in both), or for a ``[sheet]`` key its field on ``SheetSettings`` (KeyError: not a key
    of the section; ``[bounds]`` has none, its keys are the design variables). A model key's
    ``unit`` is its conversion's (``"sign"``, ``"mm pair"``; the reader's is ``KEY_UNITS``) and
    its ``rule`` None (it has the field's, ``RULES``); its ``default`` None (the default model
    object's field, ``MODEL_DEFAULTS``)."""
    if section == "sheet":
        f = {f.name: f for f in dataclasses.fields(SheetSettings)}[key]
        m = f.metadata
        return Key(m["unit"], m["rule"], f.default, m["comment"], m["source"])
    model = MODEL_KEYS[section][1] if section in MODEL_KEYS else {}
    return model[key] if key in model else DECLARED[section][key]


#: every key's unit as the file writes its value ("-": none; docs/configuration.md's tables state
#: the same, a test checks it), by section
KEY_UNITS: dict[str, dict[str, str]] = {section: _units(section) for section in SECTIONS}
#: the keys each section may have, in the order of the sections of a file
KEYS: dict[str, tuple[str, ...]] = {section: tuple(units) for section, units in KEY_UNITS.items()}
#: the bounds of the keys whose rule is their own (no other key in it): the validator checks a
#: file's value against it (``study.inputs.validation``), with the one message ``[section] key =
#: value <reason>``. A key of a model section has the rule of the model field it sets, written
#: once, in ``study.model``; a rule between a model object's fields (the planting unit within
#: l10, a window less than a turn wide) is the object's ``validate``, which its section's check
#: calls; other rules between keys are a section's check.
RULES: dict[str, dict[str, Rule]] = {section: rules for section in SECTIONS if (rules := _rules(section))}


#: keys the shipped data/study.toml does not state as a key, and why: an alternative to a stated
#: key or an optional one (its comments name it), or a list whose default is every choice
NOT_SHIPPED: dict[tuple[str, str], str] = {
    ("mechanism", SPACING_KEY): "instead of forward_speed_m_s (one of the two)",
    ("goals", "min_transmission_deg"): "optional: absent, no constraint g5",
    ("acceptance", HEIGHT_LIMIT_KEY): "instead of height_max_factor (one of the two)",
    **{("bounds", col): "a variable left out keeps the paper's bounds" for col in DESIGN_COLUMNS},
    ("compare", "algorithms"): "absent: every algorithm of COMPARE_ALGORITHMS",
    ("compare", "studies"): "absent: [campaign] studies",
    ("compare", "paper"): "absent: the paper study takes [compare]'s own budget, split and seeds",
}
