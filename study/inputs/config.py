"""The study configuration: read once, validated once, passed down as one frozen object.

``data/study.toml`` (or any file given with ``--config``) has these sections. A file needs only
what it changes: it is merged, table by table and key by key, over the study.toml installed with
the package (:func:`packaged_defaults`), whose model sections hold the paper's values; an unknown
section or key is refused, so a typo never falls back to a default.

- ``[mechanism]`` the operating point and the assembly mode (paper section 3.1):
  ``forward_speed_m_s`` (0.3), ``crank_speed_r_min`` (60), ``duckbill_length_mm`` (l10, 300),
  ``sigma_E`` (-1: E on the right of D->F), ``sigma_H`` (+1: H on the left of G->C);
- ``[goals]`` the goal functions f1..f5 (section 3.2): ``height_mm`` (300), ``lower_band_mm``
  (200), ``lower_width_mm`` (20), ``upper_band_mm`` (25), ``upper_width_mm`` (200),
  ``theta10_min_deg`` (285), ``theta10_max_deg`` (315), ``bands`` ("continuous", or "sampled":
  the paper's band ends j1, j2, k1, k2 as sample indices), ``min_transmission_deg`` (absent: no g5);
- ``[stages]`` the stage windows of the swing-angle metrics (section 4), as offsets from an anchor:
  ``anchor`` ("lowest": each design's own lowest point a; or a crank angle in degrees, 111 for
  paper-x's fixed windows), ``planting_deg`` ([-12, 6] around the anchor),
  ``receiving_point_deg`` (-102: the best receiving point c), ``receiving_deg`` ([-9, 9] around c);
- ``[acceptance]`` the practical limits a design must pass to be ``accepted`` (issue 11); the
  height limit follows the height goal, ``height_max_factor`` (1.5) x ``[goals] height_mm``, unless
  the file states it in mm, ``height_max_mm`` (the absolute limit wins; a file gives one of the two);
- ``[bounds]`` the search interval of each design variable, ``l1_mm = [150.0, 250.0]`` ...
  ``gamma_deg = [0.0, 360.0]`` ([lower, upper], mm and deg; a variable left out keeps the paper's
  bounds of section 3.4, :func:`study.inputs.designs.bounds_deg`, data/designs.toml lb and ub);
- ``[problem]`` ``samples`` (crank samples per revolution) and ``compress`` (what the algorithms
  see); ``[campaign]``, ``[hybrid]``, ``[nsga2]``, ``[nsga3]``, ``[history]``, ``[baseline]`` the
  search (see ``study.search.hybrid``); ``[robustness]`` the tolerance check of the recommendation;
  ``[compare]`` the algorithm comparison (``study.experiments.compare``).

Defaults are defined once: those of the model sections are the fields of the default model
objects (``Mechanism()``, ``Goals()``, ``Stages()``, ``Acceptance()``), read in the file's units
into :data:`MODEL_DEFAULTS`; [robustness]'s are :data:`ROBUSTNESS_DEFAULTS`. The packaged
study.toml states the same values (a test checks it) and every other key's.

Validation happens here and only here: one :class:`~study.inputs.designs.InputError` naming the file,
the section, the key and the bad value. The model objects (:class:`~study.model.kinematics.Mechanism`,
:class:`~study.model.metrics.Goals`, ...) are built here from the file; no other module keeps a default
the file cannot change. :func:`run_hash` is what makes results comparable: the settings that change
a run's result, the model and search code, the bounds and the design the reference points use;
not the list of seeds or algorithms, so adding a seed runs only the new one.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from study.errors import InputError
from study.inputs.designs import bounds_deg, data_dir, named_design_deg, packaged_data_dir
from study.inputs.sheet_settings import SheetSettings
from study.model.dynamics import MassModel
from study.model.kinematics import Mechanism
from study.model.metrics import BANDS, DEG, Acceptance, Goals, Stages
from study.model.units import DESIGN_COLUMNS, to_core

# ---------------------------------------------------------------- the schema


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
}  # fmt: skip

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
        "link_mass_kg_per_m": ("link_mass_kg_per_m", "-"),
        "planting_unit_mass_kg": ("planting_unit_mass_kg", "-"),
        "planting_unit_offset_mm": ("planting_unit_offset_mm", "mm"),
        "planting_unit_inertia_kg_m2": ("planting_unit_inertia_kg_m2", "-"),
        "gravity_m_s2": ("gravity_m_s2", "-"),
        "soil_force_N": ("soil_force_N", "-"),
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
#: ``[spacing]``: the workshop's adjustments that re-tune a design for other spacings (issue 20)
SPACING_DEFAULTS: dict[str, Any] = {
    "adjustable": ["gamma_deg", "theta1_deg"],
    "gamma_step_deg": 0.0,
    "spacings_mm": [200.0, 250.0, 300.0],
    # where the path stays on the frame at every other setting (issue 27): the receiving point
    # c (P there, frame coordinates), the duckbill's angle there, the lowest point's height
    "receiving_shift_max_mm": 5.0,
    "receiving_turn_max_deg": 3.0,
    "lowest_shift_max_mm": 20.0,
    # which adjustment buys a range of spacings (issue 27 item 2): the candidate adjustments a
    # workshop can build, and the step every interval of spacings is checked at
    "adjustment_sets": [
        ["gamma_deg"],
        ["gamma_deg", "theta1_deg"],
        ["gamma_deg", "theta1_deg", "l1_mm"],
        ["gamma_deg", "l3_mm"],
    ],  # fmt: skip
    "check_step_mm": 10.0,
    # a grower's range of spacings the recommendation must serve (issue 27 item 3) [mm]
    "range_mm": [300.0, 300.0],
}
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

#: the tolerance Monte Carlo of the recommendation (issue 11; ``study.experiments.sensitivity``
#: and ``study.results.decide``): the one place of its defaults, as the file writes them
ROBUSTNESS_DEFAULTS: dict[str, Any] = {
    "length_tolerance_mm": 0.1,
    "angle_tolerance_deg": 0.1,
    "samples": 64,
    "seed": 0,
    "max_designs": 2000,
    "min_share": 0.95,
}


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
#: the code of the multi-spacing study beyond ``RUN_CODE``: a change makes its stored results stale
SPACING_CODE = ("experiments/spacing.py", "experiments/questions.py")

#: the code that defines a run's results: every module of these packages (and these modules of the
#: results package, which build the stored rows); a change to any of them makes old results stale
RUN_CODE = ("model", "search", "results/rows.py", "results/fronts.py")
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
COMPARE_KEYS = (
    "seeds", "budget", "algorithms", "budgets", "every", "goal_attainment_maxiter", "studies", "de_share",
    "paper", "engineering",
)  # fmt: skip
#: keys of a study's own table of the comparison, ``[compare.paper]`` and ``[compare.engineering]``
COMPARE_STUDY_KEYS = ("budget", "de_share", "seeds")

#: the keys each section may have, in the order of the sections of a file
KEYS: dict[str, tuple[str, ...]] = {
    "mechanism": (*MODEL_KEYS["mechanism"][1], SPACING_KEY),
    "goals": (*MODEL_KEYS["goals"][1], *OPTIONAL_KEYS["goals"]),
    "stages": tuple(MODEL_KEYS["stages"][1]),
    "acceptance": (*MODEL_KEYS["acceptance"][1], HEIGHT_FACTOR_KEY, DRIVE_LIMIT_KEY),
    "bounds": DESIGN_COLUMNS,
    "dynamics": tuple(MODEL_KEYS["dynamics"][1]),
    "robustness": tuple(ROBUSTNESS_DEFAULTS),
    "spacing": tuple(SPACING_DEFAULTS),
    "problem": ("samples", "compress"),
    "campaign": ("studies", "algorithms", "seeds", "aspiration", "beyond_paper"),
    "hybrid": ("directions_partitions", "direction_floor", "pop_size", "n_gen", "scales", "everywhere_n_gen",
               "everywhere_partitions", "attainment_n_gen", "attainment_populations", "attainment_scales",
               "start_from_archive"),
    "nsga2": ("variant", "epsilon", "normalization", "pop_size", "n_gen"),
    "nsga3": ("variant", "n_partitions", "mu", "pop_size", "n_gen"),
    "history": ("every", "ideal", "nadir"),
    "baseline": ("weights", "maxiter"),
    "compare": COMPARE_KEYS,
    "sheet": tuple(f.name for f in dataclasses.fields(SheetSettings)),
}  # fmt: skip
#: sections a file may have
SECTIONS = tuple(KEYS)

#: settings that choose which runs to do, not what a run gives: outside the hash
RUN_LIST_KEYS = ("algorithms", "seeds", "studies")


@dataclass(frozen=True)
class Config(Mapping):
    """A validated study configuration.

    The model objects are attributes; the search settings are read as sections,
    ``cfg["hybrid"]["pop_size"]`` (read-only: a copy of the file's tables with defaults filled).

    Attributes
    ----------
    mechanism : Mechanism
        Operating point and assembly mode. [mm, mm/s, rad/s]
    goals : Goals
        Goal values and band definition of f1..f5. [mm, rad]
    samples : int
        Crank samples per revolution. [-]
    compress : tuple of float or None
        c of the c asinh(f / c) the algorithms see. [mm, mm, mm, deg, deg]
    bounds : (tuple of float, tuple of float)
        The search bounds lb, ub of the 14 design variables, ``[bounds]`` over the default ones
        (``bounds_deg``). [mm, deg]
    source : str
        The file it was read from ("" for a configuration built in code).
    """

    settings: Mapping[str, Mapping[str, Any]]
    mechanism: Mechanism
    goals: Goals
    stages: Stages
    acceptance: Acceptance
    mass: MassModel
    samples: int
    compress: tuple[float, ...] | None
    bounds: tuple[tuple[float, ...], tuple[float, ...]]
    source: str = ""
    study: str = "paper"  #: "paper" (the five goals, dead points only) or "engineering" (issue 11)

    @property
    def constrained(self) -> bool:
        """True for the engineering study: the acceptance criteria are constraints of the search."""
        return self.study == "engineering"

    @property
    def campaign_studies(self) -> list[str]:
        """The studies of ``[campaign] studies`` searched with NSGA-II/III (``STUDIES``), in order."""
        return [s for s in self._listed_studies() if s in STUDIES]

    @property
    def runs_spacing_study(self) -> bool:
        """True when ``[campaign] studies`` lists the multi-spacing study (``SPACING_STUDY``)."""
        return SPACING_STUDY in self._listed_studies()

    def _listed_studies(self) -> list[str]:
        return list(self.settings["campaign"].get("studies", DEFAULT_STUDIES))

    def for_study(self, study: str) -> Config:
        """The same configuration for one of the studies ``[campaign] studies``."""
        if study not in STUDIES:
            raise InputError(f"unknown study {study!r}; known: {', '.join(STUDIES)}")
        return dataclasses.replace(self, study=study)

    def __getitem__(self, section: str) -> Mapping[str, Any]:
        return self.settings[section]

    def __iter__(self):
        return iter(self.settings)

    def __len__(self) -> int:
        return len(self.settings)

    def bounds_core(self) -> tuple[np.ndarray, np.ndarray]:
        """The search bounds lb, ub in the core's units, (14,) each. [mm, rad]"""
        return to_core(np.array(self.bounds[0])), to_core(np.array(self.bounds[1]))

    @property
    def model(self) -> dict[str, Any]:
        """The model objects as keyword arguments of ``study.model.metrics.evaluate`` and
        ``study.model.kernel.evaluate_fg``: ``evaluate(x, **cfg.model, samples=cfg.samples)``."""
        return {"mechanism": self.mechanism, "goals": self.goals, "stages": self.stages, "mass": self.mass}

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """The whole configuration, defaults filled, as plain data (recorded in every result)."""
        return copy.deepcopy({k: dict(v) for k, v in self.settings.items()})

    def at_rate(self, rate: float | None) -> Config:
        """This configuration at another planting rate [plants/min]: one plant per crank turn, so
        the crank speed is the rate [r/min]; the plant spacing is kept (the forward speed scales
        with the rate). None: this configuration."""
        if rate is None:
            return self
        m = dict(self.settings["mechanism"])
        m["forward_speed_m_s"] = m["forward_speed_m_s"] * rate / m["crank_speed_r_min"]
        m["crank_speed_r_min"] = rate
        return self.replace(mechanism=m)

    def at_spacing(self, spacing_mm: float | None) -> Config:
        """This configuration at another plant spacing [mm], the planting rate (the crank speed)
        kept: the forward speed follows, v = s n / 60,000 [m/s] (``[spacing] range_mm`` widened to
        hold the spacing). None: this configuration."""
        if spacing_mm is None:
            return self
        m = dict(self.settings["mechanism"])
        m[SPEED_KEY] = speed_of_spacing(spacing_mm, m["crank_speed_r_min"])
        sp = dict(self.settings["spacing"])  # the grower's range widened to hold it, so it validates
        lo, hi = sp["range_mm"]
        sp["range_mm"] = [min(float(lo), float(spacing_mm)), max(float(hi), float(spacing_mm))]
        return self.replace(mechanism=m, spacing=sp)

    def replace(self, **sections: dict) -> Config:
        """A new validated configuration with whole sections replaced."""
        raw = self.as_dict()
        raw.update(copy.deepcopy(sections))
        return build_config(raw, self.source)


def speed_of_spacing(spacing_mm: float, crank_speed_r_min: float) -> float:
    """The forward speed [m/s] of a plant spacing [mm] at a crank speed [r/min] (one plant per
    turn): s n / 60,000, the one conversion (``Config.at_spacing``, a file's ``plant_spacing_mm``)."""
    return float(spacing_mm) * float(crank_speed_r_min) / 60000.0


def normalise_operating_point(mechanism: Mapping) -> dict:
    """A ``[mechanism]`` table with ``plant_spacing_mm`` stated as ``forward_speed_m_s`` (the
    crank speed the table's or the default), so that the hash sees one form; others as given."""
    out = dict(mechanism)
    if SPACING_KEY in out:
        rate = out.get("crank_speed_r_min", MODEL_DEFAULTS["mechanism"]["crank_speed_r_min"])
        out[SPEED_KEY] = speed_of_spacing(out.pop(SPACING_KEY), rate)
    return out


def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"configuration file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise InputError(f"configuration file {str(path)!r} is a folder") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"configuration file {str(path)!r} is not valid TOML: {exc}") from None


def packaged_path() -> Path:
    """The study.toml installed with the package: every key a file may leave out, with its value."""
    return packaged_data_dir() / "study.toml"


@functools.lru_cache(maxsize=1)
def _packaged() -> dict:
    raw = _read_toml(packaged_path())
    validate_config(raw, str(packaged_path()))  # a fault of the package is named as its own
    return raw


def packaged_defaults() -> dict:
    """The tables of the packaged study.toml (:func:`packaged_path`), validated: the default of
    every key of a configuration file. [units in the key names]"""
    return copy.deepcopy(_packaged())


def merge(base: Mapping, over: Mapping) -> dict:
    """``over`` on top of ``base``, table by table and key by key (a table inside a table, as
    ``[compare.engineering]``, too); lists and values are replaced whole."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def load_config(path: str | os.PathLike | None = None) -> Config:
    """Read and validate a study configuration (``study.toml`` in the data folder by default).

    The file needs only what differs from the packaged study.toml (:func:`packaged_defaults`):
    it is merged over it table by table, key by key. The packaged file is the base, not the
    data folder's, so that a file means the same on every machine and from every folder. An
    unknown section or key is refused, so a typo never falls back to a default.
    """
    path = Path(path) if path else data_dir() / "study.toml"
    raw = _read_toml(path)
    _check_names(raw, _where(str(path)))  # before the merge: a typo is the file's own
    base = packaged_defaults()
    if SPACING_KEY in raw.get("mechanism", {}):  # the file states the point by its spacing
        base["mechanism"].pop(SPEED_KEY, None)
    acceptance = raw.get("acceptance", {})
    if HEIGHT_LIMIT_KEY in acceptance and HEIGHT_FACTOR_KEY in acceptance:
        raise InputError(f"{_where(str(path))}: [acceptance] states both {HEIGHT_LIMIT_KEY} ="
                         f" {acceptance[HEIGHT_LIMIT_KEY]!r} and {HEIGHT_FACTOR_KEY} ="
                         f" {acceptance[HEIGHT_FACTOR_KEY]!r}: give one of the two")  # fmt: skip
    if HEIGHT_LIMIT_KEY in acceptance:  # the file states the limit in mm
        base["acceptance"].pop(HEIGHT_FACTOR_KEY, None)
    merged = merge(base, raw)
    mech = raw.get("mechanism", {})
    if (SPACING_KEY in mech or SPEED_KEY in mech) and "range_mm" not in raw.get("spacing", {}):
        s0 = _configured_spacing(merged["mechanism"])  # the range follows the spacing
        if s0 is not None:
            merged["spacing"]["range_mm"] = [s0, s0]
    return build_config(merged, str(path))


def height_limit(acceptance: Mapping, goals: Mapping) -> float:
    """The height limit [mm] of an ``[acceptance]`` table: ``height_max_mm`` when stated, else
    ``height_max_factor`` x ``[goals] height_mm`` (the limit follows the goal)."""
    if HEIGHT_LIMIT_KEY in acceptance:
        return float(acceptance[HEIGHT_LIMIT_KEY])
    return float(acceptance[HEIGHT_FACTOR_KEY]) * float(goals["height_mm"])


def resolved_acceptance(settings: Mapping) -> dict:
    """``[acceptance]`` with the height limit in mm, the one form the model object and the hash
    see (a factor and the limit it gives are the same configuration)."""
    a = {k: v for k, v in settings["acceptance"].items() if k != HEIGHT_FACTOR_KEY}
    return {**a, HEIGHT_LIMIT_KEY: height_limit(settings["acceptance"], settings["goals"])}


def resolved_bounds(table: Mapping) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """lb, ub of a ``[bounds]`` table over the default bounds (``bounds_deg``). [mm, deg]"""
    lb, ub = (list(map(float, b)) for b in bounds_deg())
    for k, col in enumerate(DESIGN_COLUMNS):
        if col in table:
            lb[k], ub[k] = float(table[col][0]), float(table[col][1])
    return tuple(lb), tuple(ub)


def _model_object(section: str, table: Mapping):
    cls, keys = MODEL_KEYS[section]
    keys = {**keys, **{k: v for k, v in OPTIONAL_KEYS.get(section, {}).items() if k in table}}
    return cls(**{field: UNITS[unit][0](table[key]) for key, (field, unit) in keys.items()})


def drive_limit(value: float | str, mechanism: Mechanism, mass: MassModel, samples: int) -> float:
    """The peak drive torque limit of ``[acceptance]``: the number, or for ``"paper-x"`` paper-x's
    own peak |T_AD + T_BF| at this operating point and mass model (``kernel_dynamics``) with the
    tie :data:`DRIVE_TIE` (1 %: the motor that drives paper-x drives a design within its
    rounding; decision "The drive is charged"). [N m]"""
    if value != DRIVE_LIMIT_DEFAULT:
        return float(value)
    from study.model.columns import DRIVE_TORQUE_PEAK
    from study.model.kernel_dynamics import DYNAMICS_METRICS, dynamics_metrics

    x = to_core(named_design_deg("paper-x"))
    peak = dynamics_metrics(x, mechanism, mass, samples)[0, DYNAMICS_METRICS.index(DRIVE_TORQUE_PEAK)]
    if not math.isfinite(peak):
        raise InputError("paper-x cannot be assembled at this configuration: give [acceptance]"
                         f" {DRIVE_LIMIT_KEY} in N m")  # fmt: skip
    return float(peak) * (1.0 + DRIVE_TIE)


def build_config(raw: Mapping, source: str = "") -> Config:
    """Validate a configuration given as tables (as read from TOML) and build its objects.

    A key of a model section or of ``[robustness]`` left out takes :data:`MODEL_DEFAULTS`; the
    search sections must be whole (:func:`load_config` merges a file over the packaged one)."""
    raw = copy.deepcopy(dict(raw))
    validate_config(raw, source)
    if "mechanism" in raw:
        raw["mechanism"] = normalise_operating_point(raw["mechanism"])
    settings = {s: dict(raw.get(s, {})) for s in SECTIONS if s in raw or s in MODEL_DEFAULTS}
    for section, defaults in MODEL_DEFAULTS.items():
        settings[section] = {**defaults, **settings.get(section, {})}
    if HEIGHT_LIMIT_KEY in settings["acceptance"]:  # the limit in mm wins over the factor
        settings["acceptance"].pop(HEIGHT_FACTOR_KEY, None)
    compress = settings["problem"].get("compress")
    mechanism, mass = (
        _model_object("mechanism", settings["mechanism"]),
        _model_object("dynamics", settings["dynamics"]),
    )
    samples = int(settings["problem"]["samples"])
    limit = drive_limit(settings["acceptance"][DRIVE_LIMIT_KEY], mechanism, mass, samples)
    return Config(
        settings=settings,
        mechanism=mechanism,
        goals=_model_object("goals", settings["goals"]),
        stages=_model_object("stages", settings["stages"]),
        acceptance=dataclasses.replace(
            _model_object("acceptance", resolved_acceptance(settings)), drive_torque_peak_max=limit
        ),  # fmt: skip
        mass=mass,
        samples=samples,
        compress=None if compress is None else tuple(float(c) for c in compress),
        bounds=resolved_bounds(settings.get(BOUNDS_SECTION, {})),
        source=source,
    )


# ---------------------------------------------------------------- validation

_MISSING = object()


def is_integer(v: Any) -> bool:
    """An integer of the file (not a bool, which Python counts as one)."""
    return isinstance(v, int) and not isinstance(v, bool)


def is_number(v: Any) -> bool:
    """A finite number of the file (an integer or a float, not a bool)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


SEEDS_RULE = "must be distinct non-negative integers"


def check_seeds(seeds: Any, label: str) -> tuple[int, ...]:
    """The one rule for a list of seeds (``[campaign] seeds``, ``[compare] seeds``, the command
    line's ``--seeds`` and ``--seed``): at least one, each an integer >= 0, none twice. Raise
    InputError ``"{label} {seeds!r} must be distinct non-negative integers"``."""
    if (
        not isinstance(seeds, (list, tuple))
        or not seeds
        or not all(is_integer(s) and s >= 0 for s in seeds)
        or len(set(seeds)) != len(seeds)
    ):
        raise InputError(f"{label} {seeds!r} {SEEDS_RULE}")
    return tuple(seeds)


def _where(source: str) -> str:
    return f"configuration {source}" if source else "configuration"


class _Checks:
    """The checks of one configuration: each refuses a bad value with one message naming the
    file, the section, the key and the value. ``section`` may name a table inside a table
    (``"compare.engineering"``); a key left out takes ``default``, else is missing."""

    def __init__(self, cfg: Mapping, where: str):
        self.cfg, self.where = cfg, where

    def table(self, section: str) -> Mapping:
        t = self.cfg
        for part in section.split("."):
            t = t.get(part, {}) if isinstance(t, Mapping) else {}
        return t

    def fail(self, section: str, key: str, value: Any, why: str) -> InputError:
        return InputError(f"{self.where}: [{section}] {key} = {value!r} {why}")

    def value(self, section: str, key: str, default: Any = _MISSING) -> Any:
        table = self.table(section)
        if key in table:
            return table[key]
        if default is _MISSING:
            default = MODEL_DEFAULTS.get(section, {}).get(key, _MISSING)
        if default is _MISSING:
            raise InputError(f"{self.where}: missing [{section}] {key}")
        return default

    def integer(self, section: str, key: str, least: int, default: Any = _MISSING) -> int:
        v = self.value(section, key, default)
        if not is_integer(v) or v < least:
            raise self.fail(section, key, v, f"must be an integer >= {least}")
        return v

    def number(self, section: str, key: str, why: str = "must be a number", ok=None, default: Any = _MISSING):
        """A finite number, and ``ok(value)`` when given."""
        v = self.value(section, key, default)
        if not is_number(v) or (ok is not None and not ok(v)):
            raise self.fail(section, key, v, why)
        return v

    def positive(self, section: str, key: str, default: Any = _MISSING) -> float:
        """The one "positive finite number" check."""
        v = self.value(section, key, default)
        if not is_number(v) or v <= 0:
            raise self.fail(section, key, v, "must be a positive number")
        return v

    def numbers(self, section: str, key: str, n: int = 5, positive: bool = False) -> np.ndarray:
        v = self.value(section, key)
        if not isinstance(v, list) or len(v) != n or not all(is_number(e) for e in v):
            raise self.fail(section, key, v, f"needs {n} numbers")
        if positive and min(v) <= 0:
            raise self.fail(section, key, v, f"needs {n} positive numbers")
        return np.asarray(v, dtype=float)

    def window(self, section: str, key: str, why: str, turn: float = 360.0, least: float = -math.inf):
        """Two numbers [from, to] with least < from < to <= from + turn."""
        v = self.value(section, key)
        if not (isinstance(v, list) and len(v) == 2 and all(is_number(e) for e in v)
                and least < v[0] < v[1] <= v[0] + turn):  # fmt: skip
            raise self.fail(section, key, v, why)
        return v

    def choice(self, section: str, key: str, options, default: Any = _MISSING, why: str | None = None):
        v = self.value(section, key, default)
        if v not in options:
            raise self.fail(section, key, v, why or f"is unknown; known: {', '.join(map(str, options))}")
        return v

    def flag(self, section: str, key: str, default: Any = _MISSING) -> bool:
        v = self.value(section, key, default)
        if not isinstance(v, bool):
            raise self.fail(section, key, v, "must be true or false")
        return v

    def names(self, section: str, key: str, options, what: str, default: Any = _MISSING) -> list:
        """A list of at least one name (the caller names a name not among ``options``)."""
        v = self.value(section, key, default)
        if not isinstance(v, list) or not v:
            raise self.fail(section, key, v, f"must be a list of {what} out of {', '.join(options)}")
        return v

    def seeds(self, section: str, key: str, default: Any = _MISSING) -> tuple[int, ...]:
        return check_seeds(self.value(section, key, default), f"{self.where}: [{section}] {key} =")


def _check_names(cfg: Mapping, where: str) -> None:
    """Every section and every key known (the tables of a comparison's studies too)."""
    for section, table in cfg.items():
        if section not in SECTIONS:
            raise InputError(f"{where}: unknown section [{section}]; known: {', '.join(SECTIONS)}")
        if not isinstance(table, Mapping):
            raise InputError(f"{where}: [{section}] must be a table")
        tables = [(section, table, KEYS[section])]
        if section == "compare":
            tables += [(f"compare.{s}", table[s], COMPARE_STUDY_KEYS) for s in STUDIES if s in table]
        for name, t, known in tables:
            if not isinstance(t, Mapping):
                raise InputError(f"{where}: [{name}] must be a table")
            for key in t:
                if key not in known:
                    raise InputError(
                        f"{where}: unknown key [{name}] {key}; known: {', '.join(sorted(known))}"
                    )


def validate_config(cfg: Mapping, source: str = "") -> None:
    """Raise InputError naming the first bad setting (file, section, key, value), before any run."""
    where = _where(source)
    _check_names(cfg, where)
    c = _Checks(cfg, where)
    _check_mechanism(c)
    _check_goals(c)
    _check_stages(c)
    _check_acceptance(c)
    _check_dynamics(c)
    _check_spacing(c)
    _check_robustness(c)
    _check_problem(c)
    algorithms = _check_campaign(c)
    _check_search(c, algorithms)
    if "baseline" in cfg:
        c.numbers("baseline", "weights", positive=True)
        c.integer("baseline", "maxiter", 1, default=1)
    if "compare" in cfg:  # the algorithm comparison (study.experiments.compare)
        validate_compare(cfg["compare"], where)
    if "sheet" in cfg:  # the workshop sheet (study.documents.sheet)
        SheetSettings.from_table(cfg["sheet"], where)
    _check_bounds(c)


#: the rule of one ``[bounds]`` key, by the variable's unit
BOUNDS_RULE = {
    "mm": "must be [lower, upper] in mm with 0 < lower < upper (a length)",
    "deg": "must be [lower, upper] in deg with lower < upper <= lower + 360 (an angle, within one turn)",
}


def _check_bounds(c: _Checks) -> None:
    """[bounds]: each given variable two finite numbers [lower, upper], lower < upper, a length's
    lower bound above 0, an angle's interval within one turn; the defaults (designs.toml) too."""
    table = c.table(BOUNDS_SECTION)
    lb, ub = bounds_deg()
    for k, col in enumerate(DESIGN_COLUMNS):
        unit = col.rsplit("_", 1)[1]
        given = col in table
        v = table[col] if given else [float(lb[k]), float(ub[k])]
        ok = isinstance(v, list) and len(v) == 2 and all(is_number(e) for e in v) and v[0] < v[1]
        ok = ok and (v[0] > 0 if unit == "mm" else v[1] <= v[0] + 360.0)
        if not ok and given:
            raise c.fail(BOUNDS_SECTION, col, v, BOUNDS_RULE[unit])
        if not ok:
            raise InputError(f"bounds of designs.toml (lb, ub): {col} = {v!r} {BOUNDS_RULE[unit]}")


def _check_mechanism(c: _Checks) -> None:
    """[mechanism] (paper 3.1; the spacing instead of the speed, issue 20)."""
    table = c.table("mechanism")
    if SPACING_KEY in table and SPEED_KEY in table:
        raise InputError(f"{c.where}: [mechanism] states both {SPEED_KEY} = {table[SPEED_KEY]!r} and"
                         f" {SPACING_KEY} = {table[SPACING_KEY]!r}: give one of the two")  # fmt: skip
    speed = SPACING_KEY if SPACING_KEY in table else SPEED_KEY
    for key in (speed, "crank_speed_r_min", "duckbill_length_mm"):
        c.positive("mechanism", key)
    for key in ("sigma_E", "sigma_H"):
        c.choice("mechanism", key, (-1, 1), why="must be -1 or +1")


def _check_goals(c: _Checks) -> None:
    """[goals] (paper 3.2)."""
    for key in ("height_mm", "lower_band_mm", "upper_band_mm", "upper_width_mm"):
        c.positive("goals", key)
    c.number("goals", "lower_width_mm", "must be a non-negative number", ok=lambda v: v >= 0)
    lo, hi = (c.number("goals", k, "must be a number (deg)") for k in ("theta10_min_deg", "theta10_max_deg"))
    if not lo < hi <= lo + 360.0:
        raise c.fail(
            "goals", "theta10_max_deg", hi, f"must lie above theta10_min_deg = {lo} and within one turn of it"
        )
    height = c.value("goals", "height_mm")
    if c.value("goals", "lower_band_mm") >= height:
        raise c.fail("goals", "lower_band_mm", c.value("goals", "lower_band_mm"),
                     f"must be smaller than height_mm = {height}")  # fmt: skip
    c.choice("goals", "bands", BANDS)
    if "min_transmission_deg" in c.table("goals"):
        v = c.value("goals", "min_transmission_deg")
        if not (is_number(v) and 0 < v < 90):
            raise c.fail("goals", "min_transmission_deg", v, "must lie between 0 and 90 deg")


def _check_stages(c: _Checks) -> None:
    """[stages] (paper 4)."""
    anchor = c.value("stages", "anchor")
    if anchor != "lowest" and not is_number(anchor):
        raise c.fail("stages", "anchor", anchor, 'must be "lowest" or a crank angle in deg')
    for key in ("planting_deg", "receiving_deg"):
        c.window("stages", key, "needs two offsets [from, to] in deg, from < to, within one turn")
    c.number("stages", "receiving_point_deg", "must be a number (deg)")


def _check_acceptance(c: _Checks) -> None:
    """[acceptance] (issue 11: practical limits)."""
    for key in ("swing_abs_max_deg", "swing_range_max_deg", "hole_width_max_mm",
                "vx_max_share_of_forward_speed", "min_transmission_deg"):  # fmt: skip
        c.positive("acceptance", key)
    table = c.table("acceptance")
    if HEIGHT_LIMIT_KEY in table:  # the absolute limit wins
        c.positive("acceptance", HEIGHT_LIMIT_KEY)
    else:
        c.number("acceptance", HEIGHT_FACTOR_KEY, "must be a number >= 1 (the limit x the height goal)",
                 ok=lambda v: v >= 1)  # fmt: skip
    if c.value("acceptance", "min_transmission_deg") >= 90:
        raise c.fail("acceptance", "min_transmission_deg", c.value("acceptance", "min_transmission_deg"),
                     "must lie below 90 deg")  # fmt: skip
    c.window("acceptance", "hole_depths_mm", "needs two depths [from, to] in mm, 0 < from < to",
             turn=math.inf, least=0.0)  # fmt: skip
    limit = c.value("acceptance", DRIVE_LIMIT_KEY)
    if limit != DRIVE_LIMIT_DEFAULT and not (is_number(limit) and limit > 0):
        raise c.fail("acceptance", DRIVE_LIMIT_KEY, limit, 'must be a positive number (N m) or "paper-x"')


def _check_dynamics(c: _Checks) -> None:
    """[dynamics] (issue 19: the mass model, ``study.model.dynamics.MassModel``)."""
    for key in ("link_mass_kg_per_m", "planting_unit_mass_kg"):
        c.positive("dynamics", key)
    c.number("dynamics", "planting_unit_inertia_kg_m2", "must be a number >= 0", ok=lambda v: v >= 0)
    l10 = c.value("mechanism", "duckbill_length_mm")
    c.number("dynamics", "planting_unit_offset_mm", f"must lie within 0..l10 = {l10} mm",
             ok=lambda v: 0 <= v <= l10)  # fmt: skip
    for key in ("gravity_m_s2", "soil_force_N"):
        c.number("dynamics", key, "must be a finite number")
    c.number("dynamics", "soil_depth_mm", "must be a number >= 0", ok=lambda v: v >= 0)


def _check_spacing(c: _Checks) -> None:
    """[spacing] (issue 20): adjustable design variables, the coupling's step, the spacings."""
    names = c.names("spacing", "adjustable", DESIGN_COLUMNS, "design variables")
    if any(n not in DESIGN_COLUMNS for n in names) or len(set(names)) != len(names):
        raise c.fail("spacing", "adjustable", names,
                     f"must be distinct design variables out of {', '.join(DESIGN_COLUMNS)}")  # fmt: skip
    c.number("spacing", "gamma_step_deg", "must be a number >= 0 (0: any angle)", ok=lambda v: 0 <= v < 360)
    v = c.value("spacing", "spacings_mm")
    if (not isinstance(v, list) or not v or not all(is_number(e) and e > 0 for e in v)
            or len(set(v)) != len(v)):  # fmt: skip
        raise c.fail("spacing", "spacings_mm", v, "must be a list of distinct positive numbers (mm)")
    for key in ("receiving_shift_max_mm", "receiving_turn_max_deg", "lowest_shift_max_mm", "check_step_mm"):
        c.positive("spacing", key)
    from study.model.kernel_spacing import SPACING_SEARCH_MM  # the spacings the model judges

    r = c.value("spacing", "range_mm")
    lo, hi = SPACING_SEARCH_MM
    pair = isinstance(r, list) and len(r) == 2 and all(is_number(v) for v in r)
    if not (pair and lo <= r[0] <= r[1] <= hi):
        raise c.fail("spacing", "range_mm", r, f"must be [from, to] with {lo:g} <= from <= to <= {hi:g} (mm)")
    s0 = _configured_spacing(c.table("mechanism"))
    if s0 is not None and not r[0] - 1e-9 <= s0 <= r[1] + 1e-9:
        raise c.fail("spacing", "range_mm", r, f"must hold the configured spacing {s0:g} mm")
    sets = c.value("spacing", "adjustment_sets")

    def one_set(a) -> bool:
        return isinstance(a, list) and bool(a) and len(set(a)) == len(a) and set(a) <= set(DESIGN_COLUMNS)

    if not isinstance(sets, list) or not sets or not all(one_set(a) for a in sets):
        raise c.fail("spacing", "adjustment_sets", sets, "must be a list of lists of distinct design"
                     f" variables out of {', '.join(DESIGN_COLUMNS)}")  # fmt: skip


def _configured_spacing(mechanism: Mapping) -> float | None:
    """The plant spacing [mm] of a ``[mechanism]`` table, or None where it states neither the
    spacing nor the speed, or states them not as positive numbers (its own check says so)."""
    rate = mechanism.get("crank_speed_r_min", MODEL_DEFAULTS["mechanism"]["crank_speed_r_min"])
    v = mechanism.get(SPACING_KEY, mechanism.get(SPEED_KEY, MODEL_DEFAULTS["mechanism"].get(SPEED_KEY)))
    if not (is_number(v) and is_number(rate) and v > 0 and rate > 0):
        return None
    return (
        float(v) if SPACING_KEY in mechanism else float(v) * 60000.0 / float(rate)
    )  # speed_of_spacing inverted


def _check_robustness(c: _Checks) -> None:
    """[robustness] (issue 11: the tolerance Monte Carlo of the recommendation)."""
    for key in ("length_tolerance_mm", "angle_tolerance_deg"):
        c.number("robustness", key, "must be a number >= 0", ok=lambda v: v >= 0)
    for key, least in (("samples", 1), ("seed", 0), ("max_designs", 1)):
        c.integer("robustness", key, least)
    c.number("robustness", "min_share", "must lie in (0, 1]", ok=lambda v: 0 < v <= 1)


def _check_problem(c: _Checks) -> None:
    """[problem]: the crank samples and the compression the algorithms see."""
    c.integer("problem", "samples", 8)
    if c.table("problem").get("compress") is not None:
        c.numbers("problem", "compress", positive=True)


def _check_campaign(c: _Checks) -> list[str]:
    """[campaign]: which runs (algorithms, studies, seeds) and the reference points; returns the
    algorithms."""
    algorithms = c.names("campaign", "algorithms", ALGORITHMS, "algorithms")
    for a in algorithms:
        if a not in ALGORITHMS:
            raise InputError(f"{c.where}: unknown algorithm {a!r}; known: {', '.join(ALGORITHMS)}")
    studies = c.names("campaign", "studies", CAMPAIGN_STUDIES, "studies", default=list(DEFAULT_STUDIES))
    if any(s not in CAMPAIGN_STUDIES for s in studies) or len(set(studies)) < len(studies):
        known = ", ".join(CAMPAIGN_STUDIES)
        raise c.fail("campaign", "studies", studies, f"must be a list of studies out of {known}, each once")
    if not any(s in STUDIES for s in studies):
        raise c.fail("campaign", "studies", studies, f"must name {' or '.join(STUDIES)} too (a campaign"
                     " recommends a design from their global fronts)")  # fmt: skip
    c.seeds("campaign", "seeds")
    for key in ("aspiration", "beyond_paper"):
        if key in c.table("campaign"):
            c.numbers("campaign", key)
    return algorithms


def _check_search(c: _Checks, algorithms: list[str]) -> None:
    """[hybrid], the algorithms' sections and [history]: sizes, scales, reference directions."""
    for section in [*algorithms, "hybrid"]:
        c.integer(section, "pop_size", 1)
        c.integer(section, "n_gen", 0)
    for a in algorithms:
        c.choice(a, "variant", VARIANTS, default="plain")
    if "nsga3" in algorithms:
        _check_nsga3(c, n_points=1 + ("beyond_paper" in c.table("campaign")))
    c.integer("history", "every", 1)
    ideal, nadir = c.numbers("history", "ideal"), c.numbers("history", "nadir")
    if np.any(nadir <= ideal):
        raise c.fail("history", "nadir", c.value("history", "nadir"),
                     f"must lie above ideal = {ideal.tolist()} in every objective")  # fmt: skip
    c.numbers("hybrid", "scales", positive=True)
    for key, least in (("everywhere_n_gen", 0), ("everywhere_partitions", 1), ("attainment_n_gen", 0),
                       ("attainment_populations", 0)):  # fmt: skip
        c.integer("hybrid", key, least, default=least)
    c.flag("hybrid", "start_from_archive", default=False)
    h = c.table("hybrid")
    if h.get("attainment_n_gen", 0) > 0 and h.get("attainment_populations", 0) > 0:
        c.numbers("hybrid", "attainment_scales", positive=True)


def _check_nsga3(c: _Checks, n_points: int) -> None:
    """[nsga3]: its population against its Das-Dennis reference directions (R-NSGA-III: one set
    per reference point, and 5 more)."""
    from pymoo.util.ref_dirs import get_reference_directions

    n_dirs = len(
        get_reference_directions("das-dennis", 5, n_partitions=c.integer("nsga3", "n_partitions", 1))
    )
    pop_size = c.value("nsga3", "pop_size")
    if c.value("nsga3", "variant", "plain") == "reference-point":
        expected = n_points * n_dirs + 5
        if pop_size != expected:
            raise c.fail("nsga3", "pop_size", pop_size, f"but R-NSGA-III with {n_points} reference points x"
                         f" {n_dirs} directions + 5 has {expected}")  # fmt: skip
    elif pop_size < n_dirs:
        raise c.fail("nsga3", "pop_size", pop_size, f"is smaller than its {n_dirs} reference directions")


def validate_compare(c: Mapping, where: str = "configuration") -> None:
    """Raise InputError naming the first bad key of a ``[compare]`` table."""
    _check_names({"compare": c}, where)
    k = _Checks({"compare": c}, where)
    k.seeds("compare", "seeds", default=[1])
    for key in ("budget", "every", "goal_attainment_maxiter"):
        k.integer("compare", key, 1, default=1)
    algorithms = k.names("compare", "algorithms", COMPARE_ALGORITHMS, "algorithms",
                         default=list(COMPARE_ALGORITHMS))  # fmt: skip
    for a in algorithms:
        if a not in COMPARE_ALGORITHMS:
            raise InputError(
                f"{where}: [compare] unknown algorithm {a!r}; known: {', '.join(COMPARE_ALGORITHMS)}"
            )
    budgets = k.value("compare", "budgets", {})
    if not isinstance(budgets, Mapping):
        raise InputError(f"{where}: [compare.budgets] must be a table")
    for a in budgets:
        if a not in COMPARE_ALGORITHMS:
            raise InputError(f"{where}: [compare.budgets] unknown algorithm {a!r}")
        k.integer("compare.budgets", a, 1)
    for table in ["compare"] + [f"compare.{s}" for s in STUDIES if s in c]:
        if table != "compare":
            k.integer(table, "budget", 1, default=1)
            k.seeds(table, "seeds", default=[1])
        k.number(table, "de_share", "must lie between 0 and 1", ok=lambda v: 0 < v < 1, default=0.5)
    studies = k.names("compare", "studies", STUDIES, "studies", default=["paper"])
    if any(s not in STUDIES for s in studies):
        raise k.fail("compare", "studies", studies, f"must be a list out of {', '.join(STUDIES)}")


# ---------------------------------------------------------------- what makes results comparable


def _code_digest(parts: tuple[str, ...] = RUN_CODE) -> str:
    """SHA-256 of the code of ``parts`` (default ``RUN_CODE``): every file's path in the package
    and its bytes."""
    package = Path(__file__).resolve().parents[1]
    files = []
    for part in parts:
        path = package / part
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.relative_to(package).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return digest.hexdigest()


def _digest(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=float).encode()).hexdigest()[:16]


def model_identity(cfg: Config) -> dict:
    """What defines the problem and its evaluation: model sections (the height limit in mm, so a
    factor and the limit it gives hash alike), the bounds (``[bounds]`` over the default
    ones, as lists like before), the reference design
    (paper-x, whose objectives the reference points and dominance use), and the code."""
    lb, ub = cfg.bounds  # [bounds] over the default bounds
    model = {k: cfg.settings[k] for k in ("mechanism", "goals", "stages", "dynamics", "problem")
             if k in cfg.settings}  # fmt: skip
    model["acceptance"] = resolved_acceptance(cfg.settings)  # the height limit in mm
    return {
        "model": model,
        "lb": list(lb),
        "ub": list(ub),
        "paper_x": named_design_deg("paper-x").tolist(),
        "objects": [repr(cfg.mechanism), repr(cfg.goals), cfg.samples, cfg.compress],
        "code": _code_digest(),
    }


def run_hash(cfg: Config, algorithm: str) -> str:
    """Hash of what changes one run's result: the model identity, the search settings that run
    uses (campaign reference points, hybrid phase, its algorithm's section, history), not the
    list of seeds or algorithms."""
    campaign = {k: v for k, v in cfg.settings["campaign"].items() if k not in RUN_LIST_KEYS}
    return _digest(
        {
            **model_identity(cfg),
            "study": cfg.study,
            "campaign": campaign,
            "hybrid": cfg.settings["hybrid"],
            "algorithm": algorithm,
            "algorithm_settings": cfg.settings[algorithm],
            "history": cfg.settings["history"],
        }
    )


def config_hash(cfg: Config) -> str:
    """Hash of the whole study: every run's hash and the baseline's settings (derived products)."""
    return _digest(
        {
            "runs": {a: run_hash(cfg, a) for a in sorted(cfg["campaign"]["algorithms"])},
            "seeds": sorted(cfg["campaign"]["seeds"]),
            "baseline": cfg.settings.get("baseline"),
        }
    )


def spacing_study_hash(cfg: Config, settings: Mapping) -> str:
    """Hash of what changes the multi-spacing study: the model identity, its own code
    (``SPACING_CODE``), ``[spacing]``, the DE phase's directions and scales (the keys of
    ``[hybrid]`` it uses) and its own budgets ``settings``."""
    used = ("directions_partitions", "direction_floor", "scales")
    hybrid = {k: cfg.settings["hybrid"].get(k) for k in used}
    return _digest({**model_identity(cfg), "spacing_code": _code_digest(SPACING_CODE), "hybrid": hybrid,
                    "spacing": cfg.settings.get("spacing"), "settings": dict(settings)})  # fmt: skip


def baseline_hash(cfg: Config) -> str:
    """Hash of what changes the goal-attainment baseline: the model identity and its settings."""
    return _digest({**model_identity(cfg), "baseline": cfg.settings.get("baseline")})
