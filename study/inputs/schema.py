"""The schema of the study configuration: the sections a file may have, the keys of each, their
units and defaults (``data/study.toml`` states every default; :mod:`study.inputs.loading` reads a
file, :mod:`study.inputs.validation` checks it against this).

The model sections (``[mechanism]``, ``[goals]``, ``[stages]``, ``[acceptance]``, ``[dynamics]``)
set the fields of the model objects: :data:`MODEL_KEYS` maps each file key to its field and unit,
and their defaults are the default model objects' fields read in the file's units
(:data:`MODEL_DEFAULTS`), so that the paper's values are defined once, in ``study.model``. Every
other key is one :class:`Key` of :data:`DECLARED` (unit, rule, default), the ``[sheet]`` keys
one field each of ``SheetSettings``; :data:`KEYS`, :data:`KEY_UNITS` and :data:`RULES` are read
off these declarations.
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

#: the model sections: file key -> (field of the model object it sets, unit of the file's value)
MODEL_KEYS: dict[str, tuple[type, dict[str, tuple[str, str]]]] = {
    "mechanism": (Mechanism, {
        "forward_speed_m_s": ("v", "m/s"), "crank_speed_r_min": ("omega", "r/min"),
        "duckbill_length_mm": ("l10", "mm"), "sigma_E": ("sigma_E", "sign"), "sigma_H": ("sigma_H", "sign"),
    }),
    "goals": (Goals, {
        "height_mm": ("height", "mm"), "lower_band_mm": ("lower_band", "mm"),
        "lower_width_mm": ("lower_width", "mm"), "upper_band_mm": ("upper_band", "mm"),
        "upper_width_mm": ("upper_width", "mm"), "theta10_min_deg": ("theta10_min", "deg"),
        "theta10_max_deg": ("theta10_max", "deg"), "bands": ("bands", "name"),
    }),
    "acceptance": (Acceptance, {
        "swing_abs_max_deg": ("swing_abs_max", "deg"), "swing_range_max_deg": ("swing_range_max", "deg"),
        "hole_width_max_mm": ("hole_width_max", "mm"), "hole_depths_mm": ("hole_depths", "mm pair"),
        "vx_max_share_of_forward_speed": ("vx_max_share", "-"),
        "min_transmission_deg": ("min_transmission", "deg"), "height_max_mm": ("height_max", "mm"),
    }),
    "stages": (Stages, {
        "anchor": ("anchor", "anchor"), "planting_deg": ("planting", "deg pair"),
        "receiving_point_deg": ("receiving_point", "deg"), "receiving_deg": ("receiving", "deg pair"),
    }),
    "dynamics": (MassModel, {
        "link_mass_kg_per_m": ("link_mass_kg_per_m", "kg/m"),
        "planting_unit_mass_kg": ("planting_unit_mass_kg", "kg"),
        "planting_unit_offset_mm": ("planting_unit_offset_mm", "mm"),
        "planting_unit_inertia_kg_m2": ("planting_unit_inertia_kg_m2", "kg m^2"),
        "gravity_m_s2": ("gravity_m_s2", "m/s^2"),
        "soil_force_N": ("soil_force_N", "N"),
        "soil_depth_mm": ("soil_depth_mm", "mm"),
    }),
}  # fmt: skip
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
#: keys of the model sections a file may leave out without a default (absent: not used)
OPTIONAL_KEYS = {"goals": {"min_transmission_deg": ("min_transmission", "deg")}}
#: the height limit of ``[acceptance]``: a factor of the height goal (``[goals] height_mm``), so
#: that it follows the goal, or stated in mm; the absolute limit wins where a table has both (a
#: file may state only one of the two). 1.5 x 300 mm = 450 mm, ``Acceptance().height_max`` [-]
HEIGHT_LIMIT_KEY, HEIGHT_FACTOR_KEY, HEIGHT_FACTOR_DEFAULT = "height_max_mm", "height_max_factor", 1.5
#: ``[bounds]``: a design variable's search interval [lower, upper] in the file's units (mm, deg),
#: keyed by its column (``l1_mm`` .. ``gamma_deg``); a variable left out keeps the default bounds,
#: :func:`study.inputs.designs.bounds_deg` (the paper's, section 3.4)
BOUNDS_SECTION = "bounds"


@dataclass(frozen=True)
class Key:
    """A key that sets no model field, declared once: the unit a file writes its value in ("-":
    none; the reader sees it in ``KEY_UNITS`` and docs/configuration.md's tables), its own
    :class:`Rule` (None: free, or its section's check in ``study.inputs.validation`` says what it
    may be, as for a rule between keys), and its default where the code holds one (None:
    ``data/study.toml`` states it). ``KEYS``, ``KEY_UNITS``, ``RULES`` and the defaults below
    are read off these declarations."""

    unit: str = "-"
    rule: Rule | None = None
    default: Any = None


def _integer(least: int) -> Rule:
    return Rule(kind="integer", low=least)


#: the objectives' units, of a key with one value per objective f1..f5
PER_OBJECTIVE = "mm, mm, mm, deg, deg"
_FRACTION = Rule(low=0, high=1, high_open=True, reason="must lie in [0, 1)")

#: every key that sets no field of a model object, by section: the model sections' further keys
#: (an alternative to a field's key, an optional one, a limit resolved when the configuration is
#: built) and the keys of the other sections, the sheet's aside (declared on ``SheetSettings``'
#: fields). A new key of these sections is one entry here.
DECLARED: dict[str, dict[str, Key]] = {
    "mechanism": {SPACING_KEY: Key("mm", POSITIVE)},
    "goals": {k: Key(SHOWN_UNIT.get(u, u)) for k, (_, u) in OPTIONAL_KEYS["goals"].items()},
    "acceptance": {
        HEIGHT_FACTOR_KEY: Key("-", Rule(low=1, reason="must be a number >= 1 (the limit x the height goal)"),
                               HEIGHT_FACTOR_DEFAULT),
        DRIVE_LIMIT_KEY: Key("N m", default=DRIVE_LIMIT_DEFAULT),
    },
    # the tolerance Monte Carlo of the recommendation (issue 11; ``study.experiments.sensitivity``
    # and ``study.results.decide``)
    "robustness": {
        "length_tolerance_mm": Key("mm", NON_NEGATIVE, 0.1),
        "angle_tolerance_deg": Key("deg", NON_NEGATIVE, 0.1),
        "samples": Key("-", _integer(1), 64),
        "seed": Key("-", _integer(0), 0),
        "max_designs": Key("-", _integer(1), 2000),
        "min_share": Key("-", Rule(low=0, high=1, low_open=True, reason="must lie in (0, 1]"), 0.95),
    },
    # the workshop's adjustments that re-tune a design for other spacings (issue 20)
    "spacing": {
        "adjustable": Key(default=["gamma_deg", "theta1_deg"]),
        "gamma_step_deg": Key("deg", Rule(low=0, high=360, high_open=True,
                                          reason="must be a number >= 0 (0: any angle)"), 0.0),
        "spacings_mm": Key("mm", default=[200.0, 250.0, 300.0]),
        # where the path stays on the frame at every other setting (issue 27): the receiving
        # point c (P there, frame coordinates), the duckbill's angle there, the lowest point's
        # height
        "receiving_shift_max_mm": Key("mm", POSITIVE, 5.0),
        "receiving_turn_max_deg": Key("deg", POSITIVE, 3.0),
        "lowest_shift_max_mm": Key("mm", POSITIVE, 20.0),
        # which adjustment buys a range of spacings (issue 27 item 2): the candidate adjustments
        # a workshop can build, and the step every interval of spacings is checked at
        "adjustment_sets": Key(default=[
            ["gamma_deg"],
            ["gamma_deg", "theta1_deg"],
            ["gamma_deg", "theta1_deg", "l1_mm"],
            ["gamma_deg", "l3_mm"],
        ]),
        "check_step_mm": Key("mm", POSITIVE, 10.0),
        # a grower's range of spacings the recommendation must serve (issue 27 item 3)
        "range_mm": Key("mm", default=[300.0, 300.0]),
    },
    "problem": {"samples": Key("-", _integer(8)), "compress": Key(PER_OBJECTIVE)},
    "campaign": {"studies": Key(), "algorithms": Key(), "seeds": Key(), "aspiration": Key(PER_OBJECTIVE),
                 "beyond_paper": Key(PER_OBJECTIVE)},
    "hybrid": {
        "directions_partitions": Key("-", _integer(1)), "direction_floor": Key("-", _FRACTION),
        "pop_size": Key("-", _integer(1)), "n_gen": Key("-", _integer(0)), "scales": Key(PER_OBJECTIVE),
        "everywhere_n_gen": Key("-", _integer(0)), "everywhere_partitions": Key("-", _integer(1)),
        "attainment_n_gen": Key("-", _integer(0)), "attainment_populations": Key("-", _integer(0)),
        "attainment_scales": Key(PER_OBJECTIVE), "start_from_archive": Key(),
    },
    "nsga2": {"variant": Key(), "epsilon": Key("mm or deg", POSITIVE), "normalization": Key(),
              "pop_size": Key("-", _integer(1)), "n_gen": Key("-", _integer(0))},
    "nsga3": {"variant": Key(), "n_partitions": Key("-", _integer(1)), "mu": Key("-", POSITIVE),
              "pop_size": Key("-", _integer(1)), "n_gen": Key("-", _integer(0))},
    "history": {"every": Key("-", _integer(1)), "ideal": Key(PER_OBJECTIVE), "nadir": Key(PER_OBJECTIVE)},
    "baseline": {"weights": Key(), "maxiter": Key("-", _integer(1))},
    # the algorithm comparison; ``paper`` and ``engineering`` are a study's own table
    # (``COMPARE_STUDY_KEYS``)
    "compare": {
        "seeds": Key(), "budget": Key("-", _integer(1)), "algorithms": Key(), "budgets": Key(),
        "every": Key("-", _integer(1)), "goal_attainment_maxiter": Key("-", _integer(1)), "studies": Key(),
        "de_share": Key("-", Rule(low=0, high=1, low_open=True, high_open=True,
                                  reason="must lie between 0 and 1")),
        "paper": Key(), "engineering": Key(),
    },
}  # fmt: skip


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
    return {key: UNITS[unit][1](getattr(default, field)) for key, (field, unit) in keys.items()}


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
    return {key: SHOWN_UNIT.get(unit, unit) for key, (_, unit) in MODEL_KEYS[section][1].items()}


def _model_rules(section: str) -> dict[str, Rule]:
    """The rules of a model section's keys: each the rule of the field it sets
    (``study.model.rules.ruled``), its bounds in the file's units (MODEL_KEYS); a field without a
    rule leaves its key to its section's check."""
    cls, keys = MODEL_KEYS[section]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    out = {}
    for key, (name, unit) in keys.items():
        rule = fields[name].metadata.get("rule")
        if rule is not None:
            to_file = UNITS[unit][1]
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
