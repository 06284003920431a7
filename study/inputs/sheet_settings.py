"""The ``[sheet]`` settings of the study configuration: the workshop sheet's manufacturing
steps and tolerance Monte Carlo (issue 21; used by ``study.experiments.manufacture`` and
``study.documents.sheet``).

Its defaults and validation live here, beside ``study.inputs.config``, which validates a file's
``[sheet]`` table through :meth:`SheetSettings.from_table`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

from study.errors import InputError
from study.model.units import DESIGN_COLUMNS

#: the lengths' positions in the design vector (the others are angles)
IS_LENGTH = np.array([c.endswith("_mm") for c in DESIGN_COLUMNS])


@dataclass(frozen=True)
class SheetSettings:
    """The ``[sheet]`` section of the study configuration (issue 21).

    Parameters
    ----------
    step_mm : float
        Manufacturing step of the nine lengths l1..l9. [mm] (0.5)
    step_deg : float
        Manufacturing step of the five angles theta1, theta2, alpha, beta, gamma. [deg] (0.5)
    tolerance_samples : int
        Manufactured copies of the tolerance Monte Carlo: the share is resolved to 1 / this. [-]
        (1000: 0.1 %)
    seed : int
        Seed of the copies' errors. [-] (0)
    min_share : float
        Share of copies that must stay accepted. [-] (0.95)
    resolution_mm, resolution_deg : float
        Grid on which each tolerance is located by bisection. [mm], [deg] (0.001)
    max_tolerance_mm, max_tolerance_deg : float
        Largest tolerance searched: a dimension that holds the share at this tolerance is
        reported as ">= cap". [mm], [deg] (5.0)
    """

    step_mm: float = 0.5
    step_deg: float = 0.5
    tolerance_samples: int = 1000
    seed: int = 0
    min_share: float = 0.95
    resolution_mm: float = 0.001
    resolution_deg: float = 0.001
    max_tolerance_mm: float = 5.0
    max_tolerance_deg: float = 5.0

    @classmethod
    def from_config(cls, cfg, **overrides) -> SheetSettings:
        """The settings of ``cfg.settings["sheet"]`` (defaults for missing keys), then the
        non-None ``overrides`` (command-line options, named ``--step-mm`` ... in errors),
        validated: one InputError naming the first bad key and its value."""
        raw = dict(getattr(cfg, "settings", {}).get("sheet", {}) or {}) if cfg is not None else {}
        where = f"configuration {cfg.source}" if getattr(cfg, "source", "") else "configuration"
        return cls.from_table(raw, where, **overrides)

    @classmethod
    def from_table(cls, table: Mapping, where: str = "configuration", **overrides) -> SheetSettings:
        """The settings of a ``[sheet]`` table as read from TOML (``study.inputs.config``'s
        validation calls this), then the non-None ``overrides``; InputError naming ``where``,
        the key and the value."""
        raw = dict(table)
        known = {f.name for f in fields(cls)}
        for key in raw:
            if key not in known:
                raise InputError(f"{where}: unknown key [sheet] {key}; known: {', '.join(sorted(known))}")
        labels = {key: f"{where}: [sheet] {key}" for key in known}
        for key, value in overrides.items():
            if key not in known:
                raise TypeError(f"unknown sheet setting {key!r}")
            if value is not None:
                raw[key] = value
                labels[key] = "--" + key.replace("_", "-")
        values = {f.name: raw.get(f.name, f.default) for f in fields(cls)}
        _validate(values, labels)
        return cls(
            **{k: (int(v) if k in ("tolerance_samples", "seed") else float(v)) for k, v in values.items()}
        )

    @property
    def steps(self) -> np.ndarray:
        """The manufacturing step of each design variable. [mm, deg] (14,)"""
        return np.where(IS_LENGTH, self.step_mm, self.step_deg)

    @property
    def resolutions(self) -> np.ndarray:
        """The tolerance grid of each design variable. [mm, deg] (14,)"""
        return np.where(IS_LENGTH, self.resolution_mm, self.resolution_deg)

    @property
    def caps(self) -> np.ndarray:
        """The largest tolerance searched for each design variable. [mm, deg] (14,)"""
        return np.where(IS_LENGTH, self.max_tolerance_mm, self.max_tolerance_deg)


def _validate(values: Mapping, labels: Mapping) -> None:
    def bad(key: str, why: str) -> InputError:
        return InputError(f"{labels[key]} = {values[key]!r} {why}")

    def number(v) -> bool:
        return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)

    for key in ("step_mm", "step_deg", "resolution_mm", "resolution_deg", "max_tolerance_mm",
                "max_tolerance_deg"):  # fmt: skip
        v = values[key]
        if not (number(v) and math.isfinite(v) and v > 0):
            raise bad(key, "must be a positive finite number")
    for key in ("tolerance_samples", "seed"):
        v = values[key]
        if not (number(v) and math.isfinite(v) and float(v) == int(v)):
            raise bad(key, "must be an integer")
    if values["tolerance_samples"] < 20:
        raise bad("tolerance_samples", "must be at least 20")
    if values["seed"] < 0:
        raise bad("seed", "must be a non-negative integer")
    v = values["min_share"]
    if not (number(v) and 0 < v < 1):
        raise bad("min_share", "must be a share strictly between 0 and 1")
    for unit in ("mm", "deg"):
        if values[f"resolution_{unit}"] >= values[f"max_tolerance_{unit}"]:
            raise bad(f"resolution_{unit}", f"must be smaller than max_tolerance_{unit}")
