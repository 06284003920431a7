"""The explorer's settings and one design: evaluated, typed, exported.

Every number comes from :func:`study.model.metrics.evaluate` and
:func:`study.model.records.records`, the calls ``python -m study evaluate --json`` makes.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.designs import design_names, named_design_deg
from study.model.metrics import Evaluation, Goals, Stages, evaluate
from study.model.records import records
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.layout import Layout

#: The named design the design view starts from (when ``data/designs.toml`` has it).
START_DESIGN = "paper-x"


@dataclass(frozen=True)
class ExplorerSettings:
    """What the explorer evaluates with and where it reads results.

    Parameters
    ----------
    model : dict
        The model objects of the configuration as keyword arguments of
        :func:`study.model.metrics.evaluate` (``Config.model``: mechanism, goals and, where the
        configuration has them, stages); empty for the paper's defaults.
    samples : int
        Crank samples per revolution. [-]
    data : Path
        Root folder of the study's results (``front/`` or ``pareto/`` inside). [-]
    config : str or None
        The configuration file given, for the page's header. [-]
    """

    model: dict = field(default_factory=dict)
    samples: int = 360
    data: Path = field(default_factory=lambda: Path("data"))
    config: str | None = None

    @property
    def goals(self) -> Goals:
        """The goals f1..f5 are measured against. [mm, rad]"""
        return self.model.get("goals", Goals())

    @property
    def stages(self) -> Stages:
        """The stage windows of the swing-angle figures. [rad]"""
        return self.model.get("stages") or Stages()


def load_settings(config: str | None = None, data: str | Path = "data") -> ExplorerSettings:
    """The explorer's settings from the study configuration (:func:`study.inputs.config.load_config`:
    ``config``, or study.toml in the data folder); it validates the file and names a bad value."""
    from study.inputs.config import load_config

    cfg = load_config(config)
    return ExplorerSettings(model=dict(cfg.model), samples=int(cfg.samples), data=Path(data), config=config)


def evaluate_design(x_deg: np.ndarray, settings: ExplorerSettings) -> tuple[Evaluation, dict]:
    """Evaluate one design (angles in degrees): the evaluation and its record, the numbers that
    ``python -m study evaluate --json`` prints for it with the same configuration. [mm, deg, m/s]"""
    ev = evaluate(to_core(np.asarray(x_deg, dtype=float)), **settings.model, samples=settings.samples)
    return ev, records(ev)[0]


def parse_value(column: str, text, lb: float, ub: float) -> float:
    """One typed design value: a finite number within the paper's bounds ``lb..ub``.

    Raises InputError naming the field and the bad value. [mm or deg]
    """
    unit = "mm" if column.endswith("_mm") else "deg"
    if text is None or str(text).strip() == "":
        raise InputError(f"{column}: enter a number ({lb:g}..{ub:g} {unit})")
    try:
        v = float(str(text).strip())
    except ValueError:
        raise InputError(f"{column} = {str(text)!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{column} = {text!r} is not finite")
    if not lb <= v <= ub:
        raise InputError(f"{column} = {v:g} is outside the paper's bounds {lb:g}..{ub:g} {unit}")
    return v


def failure_text(record: dict) -> str | None:
    """The dead-point message of an unassemblable design, in words; None if it assembles."""
    f = record.get("failure")
    if f is None:
        return None
    links = {"DEF": "DE = l4 and EF = l5", "GHC": "GH = l9 and CH = l8"}[f["dyad"]]
    if f.get("crank_deg") is None:
        where = "reaches a dead point between two crank samples"
    else:
        where = (
            f"cannot close from crank angle θ3 = {f['crank_deg']:.0f}° on"
            f" ({100 * f['share_of_cycle']:.0f}% of the cycle)"
        )
    return (
        f"This design cannot be assembled: the triangle {f['dyad']} (links {links}) {where}."
        " The curves show the links continued collinear at the dead point."
    )


def x_option(x_deg: np.ndarray) -> str:
    """The design as the command line's ``--x`` value (l1..l9 [mm], angles [deg])."""
    return ",".join(f"{float(v):.10g}" for v in x_deg)


def toml_entry(name: str, x_deg: np.ndarray, source: str = "saved from the design explorer") -> str:
    """The design as an entry of ``data/designs.toml``. [mm, deg]"""
    key = name if name.replace("-", "").replace("_", "").isalnum() else json.dumps(name)
    lines = [f"[{key}]", f"source = {json.dumps(source)}"]
    lines += [f"{col} = {float(v):.10g}" for col, v in zip(DESIGN_COLUMNS, x_deg)]
    return "\n".join(lines) + "\n"


def path_table(ev: Evaluation, n: int = 0) -> pd.DataFrame:
    """The path of P over one revolution: crank angle, absolute X, Y, theta10, velocities and
    accelerations on the absolute path. [deg, mm, m/s, m/s^2]"""
    k = ev.kinematics
    return pd.DataFrame(
        {
            "crank_deg": np.degrees(k.theta3[n]),
            "X_P_mm": k.X_P[n],
            "Y_P_mm": k.Y_P[n],
            "theta10_deg": np.degrees(k.theta10[n]) % 360.0,
            "vx_m_s": k.VX_P[n] * 1e-3,
            "vy_m_s": k.VY_P[n] * 1e-3,
            "ax_m_s2": k.aP.real[n] * 1e-3,
            "ay_m_s2": k.aP.imag[n] * 1e-3,
        }
    )


def starting_designs(root: Path) -> dict[str, np.ndarray]:
    """The named designs of ``data/designs.toml`` and, when results exist, the recommended one.
    [mm, deg]"""
    out = {name: named_design_deg(name) for name in design_names()}
    rec = Layout(root).recommended
    if rec.is_file():
        try:
            df = pd.read_parquet(rec)
            out["recommended"] = df[list(DESIGN_COLUMNS)].to_numpy(dtype=float)[0]
        except Exception:
            pass  # an unreadable file is reported by the report and pareto commands
    return out


def start_name(starts: dict[str, np.ndarray]) -> str:
    """The design the page opens with: :data:`START_DESIGN`, else the first named one."""
    return START_DESIGN if START_DESIGN in starts else next(iter(starts))
