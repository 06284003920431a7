"""Loading the study configuration: TOML reading, the merge over the packaged study.toml, the
operating point and height limit normalised, and the frozen :class:`Config` built from the
validated tables (:func:`load_config`, :func:`build_config`).

The keys, units and defaults are :mod:`study.inputs.schema`'s; every check is
:mod:`study.inputs.validation`'s (:func:`~study.inputs.validation.validate_config` runs before
anything is built).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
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
from study.inputs.schema import (
    BOUNDS_SECTION,
    DEFAULT_STUDIES,
    DRIVE_LIMIT_DEFAULT,
    DRIVE_LIMIT_KEY,
    DRIVE_TIE,
    HEIGHT_FACTOR_KEY,
    HEIGHT_LIMIT_KEY,
    MODEL_DEFAULTS,
    MODEL_KEYS,
    OPTIONAL_KEYS,
    SECTIONS,
    SPACING_KEY,
    SPACING_STUDY,
    SPEED_KEY,
    STUDIES,
    UNITS,
)
from study.inputs.validation import _check_names, _configured_spacing, _where, validate_config
from study.model.dynamics import MassModel
from study.model.kinematics import Mechanism
from study.model.metrics import Acceptance, Goals, Stages
from study.model.units import DESIGN_COLUMNS, to_core

__all__ = [
    "Config",
    "speed_of_spacing",
    "normalise_operating_point",
    "packaged_path",
    "packaged_defaults",
    "merge",
    "load_config",
    "height_limit",
    "resolved_acceptance",
    "resolved_bounds",
    "drive_limit",
    "build_config",
]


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

    def bounds_deg(self) -> tuple[np.ndarray, np.ndarray]:
        """The search bounds lb, ub, (14,) each. [mm, deg]"""
        return np.array(self.bounds[0], dtype=float), np.array(self.bounds[1], dtype=float)

    def bounds_core(self) -> tuple[np.ndarray, np.ndarray]:
        """The search bounds lb, ub in the core's units, (14,) each. [mm, rad]"""
        return tuple(to_core(b) for b in self.bounds_deg())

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
    return cls(**{k.field: UNITS[k.unit][0](table[key]) for key, k in keys.items()})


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
