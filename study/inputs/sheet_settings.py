"""The ``[sheet]`` settings of the study configuration: the workshop sheet's manufacturing
steps and tolerance Monte Carlo (issue 21; used by ``study.experiments.manufacture`` and
``study.documents.sheet``).

Each key is declared once, on its field (:func:`study.inputs.keys.key`: default, unit, comment,
bounds); the file's ``[sheet]`` table (``study.inputs.validation`` checks it through
:meth:`SheetSettings.from_table`) and the ``sheet`` command's options are checked against it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from study.errors import InputError
from study.inputs.keys import key, settings_from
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

    # fmt: off
    step_mm: float = key(0.5, "mm", "manufacturing step of the lengths l1..l9",
                         "practice (the paper prints its design to 0.5 mm)", low=0, low_open=True)
    step_deg: float = key(0.5, "deg", "manufacturing step of the angles theta1, theta2, alpha, beta, gamma",
                          "practice", low=0, low_open=True)
    tolerance_samples: int = key(1000, "-", "manufactured copies of the tolerance Monte Carlo: the share "
                                 "resolved to 1 / this (0.1 %)", "-", kind="integer", low=20)
    seed: int = key(0, "-", "seed of the copies' errors", "-", kind="integer", low=0)
    min_share: float = key(0.95, "-", "each tolerance keeps at least this share of the copies accepted",
                           "practice", low=0, high=1, low_open=True, high_open=True)
    resolution_mm: float = key(0.001, "mm", "the grid on which a length's tolerance is located by bisection",
                               "-", low=0, low_open=True)
    resolution_deg: float = key(0.001, "deg", "the same for an angle's", "-", low=0, low_open=True)
    max_tolerance_mm: float = key(5.0, "mm", 'the largest length tolerance searched: beyond it "or more"',
                                  "-", low=0, low_open=True)
    max_tolerance_deg: float = key(5.0, "deg", "the largest angle tolerance searched", "-", low=0,
                                   low_open=True)
    # fmt: on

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
        """The settings of a ``[sheet]`` table as read from TOML (``study.inputs.validation``
        calls this), then the non-None ``overrides``; InputError naming ``where``, the key and
        the value (each key's declaration, :func:`study.inputs.keys.settings_from`)."""
        return settings_from(cls, "sheet", table, where, **overrides)

    @staticmethod
    def check_together(values: Mapping, labels: Mapping) -> None:
        """Each tolerance's grid finer than its largest tolerance."""
        for unit in ("mm", "deg"):
            res = f"resolution_{unit}"
            if values[res] >= values[f"max_tolerance_{unit}"]:
                raise InputError(f"{labels[res]} = {values[res]!r} must be smaller than max_tolerance_{unit}")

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
