"""The design vector at the human-facing edge: its column names and the one conversion between
degrees (people) and radians (the core).

The human-facing design vector is (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [deg]); the core
takes radians. ``to_core`` and ``from_core`` are the only two places that convert.
"""

from __future__ import annotations

import numpy as np

from study.model.kinematics import ANGLE_INDEX, DESIGN_VARIABLES

#: Column names of the design at every human-facing edge (CLI, Parquet, tables).
DESIGN_COLUMNS: tuple[str, ...] = tuple(
    f"{name}_mm" if k < 9 else f"{name}_deg" for k, name in enumerate(DESIGN_VARIABLES)
)


def to_core(x_deg: np.ndarray) -> np.ndarray:
    """Design(s) with angles in degrees -> the core's units (angles in radians)."""
    x = np.array(x_deg, dtype=np.float64)
    x[..., ANGLE_INDEX] = np.radians(x[..., ANGLE_INDEX])
    return x


def from_core(x: np.ndarray) -> np.ndarray:
    """Design(s) in the core's units -> angles in degrees."""
    out = np.array(x, dtype=np.float64)
    out[..., ANGLE_INDEX] = np.degrees(out[..., ANGLE_INDEX])
    return out
