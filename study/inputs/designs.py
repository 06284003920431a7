"""Named designs, bounds and the paper's reported values, read from ``data/``.

Lengths in mm and angles in degrees, as in the files; ``study.model.units`` converts for the core.
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path

import numpy as np

from study.errors import InputError
from study.model.kinematics import DESIGN_VARIABLES, N_VARIABLES
from study.model.units import DESIGN_COLUMNS

#: the input file that marks a folder as the study's input data
MARKER = "designs.toml"


def data_dir() -> Path:
    """The folder of input data (designs.toml, paper_reported.toml, study.toml). [-]

    Looked up in this order:

    1. ``$STUDY_DATA``, when set (it must be a folder holding ``designs.toml``);
    2. ``data/`` in the current working directory, when it holds ``designs.toml`` (a checkout
       of the repository, or an engineer's own copy of the inputs);
    3. the copy installed with the package (``study.data``; in a source checkout without an
       installation, the repository's ``data/`` beside the package).

    Returns
    -------
    Path
        The folder. Raises InputError when ``$STUDY_DATA`` names a folder without the inputs.
    """
    env = os.environ.get("STUDY_DATA")
    if env:
        folder = Path(env)
        if not (folder / MARKER).is_file():
            raise InputError(f"STUDY_DATA={env!r} is not a folder holding {MARKER}")
        return folder
    here = Path.cwd() / "data"
    if (here / MARKER).is_file():
        return here
    return packaged_data_dir()


def packaged_data_dir() -> Path:
    """The input data installed with the package (``study.data``), else ``data/`` beside the
    package in a source checkout. [-]"""
    from importlib.util import find_spec

    try:
        spec = find_spec("study.data")
    except ImportError:
        spec = None
    for location in (spec.submodule_search_locations or []) if spec else []:
        if (Path(location) / MARKER).is_file():
            return Path(location)
    return Path(__file__).resolve().parents[2] / "data"


def _entry_to_deg(name: str, entry: dict) -> np.ndarray:
    values = []
    for var in DESIGN_VARIABLES:
        if f"{var}_mm" in entry:
            values.append(float(entry[f"{var}_mm"]))
        elif f"{var}_deg" in entry:
            values.append(float(entry[f"{var}_deg"]))
        elif f"{var}_rad" in entry:
            values.append(math.degrees(float(entry[f"{var}_rad"])))
        else:
            raise InputError(f"design {name!r} in designs.toml has no value for {var}")
    return np.array(values)


@lru_cache(maxsize=1)
def _designs() -> dict[str, dict]:
    with open(data_dir() / "designs.toml", "rb") as fh:
        return tomllib.load(fh)


def design_names() -> list[str]:
    """Names of the designs in ``data/designs.toml`` (bounds excluded)."""
    return [k for k in _designs() if k not in ("lb", "ub")]


def named_design_deg(name: str) -> np.ndarray:
    """A named design, (14,) with angles in degrees. [mm, deg]"""
    table = _designs()
    if name not in table or name in ("lb", "ub"):
        raise InputError(f"unknown design {name!r}; known: {', '.join(design_names())}")
    return _entry_to_deg(name, table[name])


def design_source(name: str) -> str:
    """Where the named design comes from in the paper."""
    return str(_designs()[name].get("source", ""))


def bounds_deg() -> tuple[np.ndarray, np.ndarray]:
    """The paper's bounds lb, ub (section 3.4), (14,) each, angles in degrees. [mm, deg]"""
    t = _designs()
    return _entry_to_deg("lb", t["lb"]), _entry_to_deg("ub", t["ub"])


def pressed_bounds(x_deg: np.ndarray, lb: np.ndarray, ub: np.ndarray, share: float) -> list[str]:
    """Names of the bounds a design presses against: ``l4_mm<=`` (its upper bound), ``>=`` its
    lower, within ``share`` of the range. [-]"""
    span = ub - lb
    out = []
    for j, name in enumerate(DESIGN_COLUMNS):
        if x_deg[j] - lb[j] <= share * span[j]:
            out.append(f"{name}>=")
        if ub[j] - x_deg[j] <= share * span[j]:
            out.append(f"{name}<=")
    return out


def design_deg_from_row(row: Mapping, where: str = "row") -> np.ndarray:
    """The design of one result row (a pandas Series or any mapping with the columns
    l1_mm .. gamma_deg), (14,) with angles in degrees. [mm, deg]

    Raises InputError naming ``where`` and the missing columns.
    """
    missing = [c for c in DESIGN_COLUMNS if c not in row]
    if missing:
        raise InputError(f"{where} lacks design columns {', '.join(missing)}")
    return np.array([float(row[c]) for c in DESIGN_COLUMNS])


def parse_design_deg(text: str) -> np.ndarray:
    """Parse "l1,...,l9,theta1,theta2,alpha,beta,gamma" (angles in degrees) into (14,).

    Raises InputError naming the bad value: wrong count, not a number, NaN or infinity, or a
    non-positive length.
    """
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != N_VARIABLES:
        raise InputError(
            f"--x {text!r}: expected {N_VARIABLES} comma-separated values "
            f"({','.join(DESIGN_COLUMNS)}), got {len(parts)}"
        )
    values = []
    for col, p in zip(DESIGN_COLUMNS, parts):
        try:
            v = float(p)
        except ValueError:
            raise InputError(f"--x: {col} = {p!r} is not a number") from None
        if not math.isfinite(v):
            raise InputError(f"--x: {col} = {p!r} is not finite")
        if col.endswith("_mm") and v <= 0:
            raise InputError(f"--x: {col} = {p} must be a positive length")
        values.append(v)
    return np.array(values)


def parse_row_spec(spec: str, option: str = "--row") -> tuple[str, int]:
    """``FILE.parquet:INDEX`` -> (FILE, INDEX): the one reading of a row of a result file that
    the command line and the workshop sheet take. [-]

    Raises InputError naming ``option`` when there is no file or the index is not a whole number.
    """
    path, _, index = spec.rpartition(":")
    if not path or not index.isdigit():
        raise InputError(f"{option} {spec!r}: expected FILE.parquet:INDEX")
    return path, int(index)


@lru_cache(maxsize=1)
def paper_reported() -> dict:
    """Every figure the paper reports about its design (``data/paper_reported.toml``)."""
    with open(data_dir() / "paper_reported.toml", "rb") as fh:
        return tomllib.load(fh)
