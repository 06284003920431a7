"""The explorer's settings and one design: evaluated, typed, exported.

Every number comes from :func:`study.model.metrics.evaluate` and
:func:`study.model.records.records`, the calls ``python -m study evaluate --json`` makes.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.designs import design_names, named_design_deg
from study.model.metrics import Acceptance, Evaluation, Goals, Stages, evaluate
from study.model.records import cycle_columns, records
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.layout import Layout

if TYPE_CHECKING:
    from study.inputs.config import Config

#: The named design the design view starts from (when ``data/designs.toml`` has it).
START_DESIGN = "paper-x"


#: The planting rates the rate control takes, the report's range
#: (``study.documents.sections.kinetostatics.RATES``). [plants/min]
RATE_BOUNDS = (30.0, 120.0)
#: The plant spacings the spacing control takes (issue 20; growers plant rapeseed at 200..300 mm,
#: the accepted interval is searched within ``kernel_spacing.SPACING_SEARCH_MM``). [mm]
SPACING_BOUNDS = (150.0, 400.0)


@functools.lru_cache(maxsize=1)
def packaged_config() -> Config:
    """The packaged study configuration (``study.inputs.config.packaged_path``), read once: what
    settings built without a configuration evaluate with."""
    from study.inputs.config import load_config, packaged_path

    return load_config(packaged_path())


@dataclass(frozen=True)
class ExplorerSettings:
    """What the explorer evaluates with and where it reads results.

    Parameters
    ----------
    cfg : Config or None
        The study configuration (:func:`study.inputs.config.load_config`): the model objects,
        the acceptance limits, the samples per revolution, the operating point and ``[sheet]``;
        None: the packaged one (:func:`packaged_config`).
    data : Path
        Root folder of the study's results (``front/`` or ``pareto/`` inside). [-]
    config : str or None
        The configuration file given, for the page's header. [-]
    """

    cfg: Config | None = None
    data: Path = field(default_factory=lambda: Path("data"))
    config: str | None = None

    @property
    def configuration(self) -> Config:
        """The configuration evaluated with (``cfg``, else the packaged one)."""
        return self.cfg if self.cfg is not None else packaged_config()

    @property
    def model(self) -> dict:
        """The model objects as keyword arguments of :func:`study.model.metrics.evaluate`
        (``Config.model``: mechanism, goals, stages, mass)."""
        return dict(self.configuration.model)

    @property
    def samples(self) -> int:
        """Crank samples per revolution. [-]"""
        return int(self.configuration.samples)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The sliders' and fields' bounds lb, ub, (14,) each: the configuration's search bounds
        (``[bounds]``, the paper's where not given), so that a study searched in a wider box
        shows its designs. [mm, deg]"""
        return self.configuration.bounds_deg()

    @property
    def acceptance(self) -> Acceptance:
        """The acceptance limits the verdicts are taken against (the configuration's). [core units]"""
        return self.configuration.acceptance

    @property
    def goals(self) -> Goals:
        """The goals f1..f5 are measured against. [mm, rad]"""
        return self.model.get("goals", Goals())

    @property
    def stages(self) -> Stages:
        """The stage windows of the swing-angle figures. [rad]"""
        return self.model.get("stages") or Stages()

    @property
    def rate(self) -> float:
        """The planting rate of the configuration: its crank speed, one plant per turn. [plants/min]"""
        return float(self.configuration["mechanism"]["crank_speed_r_min"])

    def at_rate(self, rate: float | None) -> ExplorerSettings:
        """The same settings at another planting rate [plants/min], the plant spacing kept: the
        configuration ``python -m study evaluate --rate RATE`` evaluates with (the command
        line's own, ``Config.at_rate``); None or the configuration's rate: these settings."""
        if rate is None or float(rate) == self.rate:
            return self
        return replace(self, cfg=self.configuration.at_rate(float(rate)))

    @property
    def spacing(self) -> float:
        """The plant spacing of the configuration, the distance travelled per crank turn
        2 pi v / omega (``Mechanism.spacing``). [mm]"""
        return float(self.configuration.mechanism.spacing)

    def at_spacing(self, spacing_mm: float | None) -> ExplorerSettings:
        """The same settings at another plant spacing [mm], the planting rate kept (the forward
        speed follows): the configuration ``python -m study evaluate --spacing S`` evaluates with
        (``Config.at_spacing``); None or the configuration's spacing: these settings."""
        if spacing_mm is None or math.isclose(float(spacing_mm), self.spacing, rel_tol=0.0, abs_tol=1e-9):
            return self
        return replace(self, cfg=self.configuration.at_spacing(float(spacing_mm)))

    def at(self, rate: float | None = None, spacing_mm: float | None = None) -> ExplorerSettings:
        """The settings at a planting rate [plants/min] (the spacing kept), then at a plant spacing
        [mm] (that rate kept): ``evaluate --rate R --spacing S``. None: as configured."""
        return self.at_rate(rate).at_spacing(spacing_mm)


def load_settings(config: str | None = None, data: str | Path = "data") -> ExplorerSettings:
    """The explorer's settings from the study configuration (:func:`study.inputs.config.load_config`:
    ``config``, or study.toml in the data folder); it validates the file and names a bad value."""
    from study.inputs.config import load_config

    return ExplorerSettings(cfg=load_config(config), data=Path(data), config=config)


def evaluate_design(x_deg: np.ndarray, settings: ExplorerSettings) -> tuple[Evaluation, dict]:
    """Evaluate one design (angles in degrees): the evaluation and its record, the numbers that
    ``python -m study evaluate --json`` prints for it with the same configuration (and
    ``--rate``, ``--spacing``: :meth:`ExplorerSettings.at`). [mm, deg, m/s, N, N m]"""
    ev = evaluate(to_core(np.asarray(x_deg, dtype=float)), **settings.model, samples=settings.samples)
    return ev, records(ev, settings.acceptance)[0]


def drive_curves(x_deg: np.ndarray, settings: ExplorerSettings) -> pd.DataFrame:
    """The drive torque T_AD + T_BF and the shaking force of one design over the crank cycle at
    the settings' rate: the report's computation (``study.documents.sections.kinetostatics.curves``).

    Columns ``rate_per_min``, ``crank_deg``, ``drive_torque_N_m``, ``shaking_x_N``,
    ``shaking_y_N`` (nan where the design cannot be assembled). [plants/min, deg, N m, N]
    """
    from study.documents.sections.kinetostatics import curves

    x = np.asarray(x_deg, dtype=float)
    return curves(x, settings.configuration, rates=(settings.rate,), samples=settings.samples)


def sheet_zip(x_deg: np.ndarray, label: str, settings: ExplorerSettings) -> bytes:
    """The workshop sheet of the design shown, as a zip (``study.documents.sheet.sheet_archive``)
    with the settings' configuration (its rate, its spacing and ``[sheet]``). Raises InputError for a design
    that cannot be assembled. [bytes]"""
    from study.documents.sheet import Source, sheet_archive
    from study.inputs.sheet_settings import SheetSettings

    cfg = settings.configuration
    x = np.asarray(x_deg, dtype=float)
    lines = [
        ("from", "the design explorer"), ("design", label),
        ("planting rate", f"{settings.rate:g} plants/min"), ("plant spacing", f"{settings.spacing:g} mm"),
        ("configuration", settings.config or cfg.source or "packaged"), ("--x", x_option(x)),
    ]  # fmt: skip
    source = Source(label, lines)
    return sheet_archive(x, source, cfg, SheetSettings.from_config(cfg))


def parse_value(column: str, text, lb: float, ub: float, unit: str | None = None) -> float:
    """One typed value: a finite number within ``lb..ub`` (a design value: the study's bounds,
    ``ExplorerSettings.bounds``).

    ``unit`` names the bounds' unit in the message; None: mm or deg from the column's suffix.
    Raises InputError naming the field and the bad value. [mm or deg, or ``unit``]
    """
    unit = unit or ("mm" if column.endswith("_mm") else "deg")
    if text is None or str(text).strip() == "":
        raise InputError(f"{column}: enter a number ({lb:g}..{ub:g} {unit})")
    try:
        v = float(str(text).strip())
    except ValueError:
        raise InputError(f"{column} = {str(text)!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{column} = {text!r} is not finite")
    if not lb <= v <= ub:
        where = "the study's bounds" if column in DESIGN_COLUMNS else "the range"
        raise InputError(f"{column} = {v:g} is outside {where} {lb:g}..{ub:g} {unit}")
    return v


def parse_rate(text) -> float:
    """The typed planting rate: a number within :data:`RATE_BOUNDS`; InputError naming the bad
    value. [plants/min]"""
    return parse_value("planting rate", text, *RATE_BOUNDS, unit="plants/min")


def parse_spacing(text) -> float:
    """The typed plant spacing: a number within :data:`SPACING_BOUNDS`; InputError naming the
    bad value. [mm]"""
    return parse_value("plant spacing", text, *SPACING_BOUNDS, unit="mm")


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
    accelerations on the absolute path (the cycle table ``records.cycle_columns``, without the
    swing angle). [deg, mm, m/s, m/s^2]"""
    cols = cycle_columns(ev, n)
    cols.pop("psi_deg", None)
    return pd.DataFrame(cols)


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
