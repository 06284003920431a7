"""Human-facing view of an evaluation: one flat record per design, units in every name.

This is the edge between the core (mm, rad, mm/s) and users (mm, deg, m/s, m/s^2). The CLI,
the Parquet writers and the report all take their columns from :func:`records`; the report's
figures, the explorer's figures and tables take one design's values over the crank cycle from
:func:`cycle_columns`.
"""

from __future__ import annotations

import numpy as np

from study.model.columns import F_COLUMNS, METRIC_COLUMNS
from study.model.hole import HOLE_DEPTHS
from study.model.kernel_spacing import SPACING_METRICS, spacing_metrics
from study.model.kinematics import Mechanism, crank_grid, solve
from study.model.metrics import (
    ACCEPTANCE,
    OBJECTIVES,
    Acceptance,
    Evaluation,
    acceptance_constraints,
    failure,
    swing_angle,
)
from study.model.units import DESIGN_COLUMNS, from_core

#: the objective columns f1..f5 of every stored row (a list, for pandas indexing)
F_COLS = F_COLUMNS

#: accept_* verdict -> the acceptance margins it needs at or below 0
VERDICTS: dict[str, tuple[str, ...]] = {
    "accept_swing": ("a_swing_abs", "a_swing_range"),
    "accept_hole": ("a_hole",),
    "accept_vx": ("a_vx",),
    "accept_transmission": ("a_transmission",),
    "accept_height": ("a_height",),
    "accept_drive": ("a_drive",),
}


def columns(
    ev: Evaluation,
    acceptance: Acceptance | None = Acceptance(),
    mechanism: Mechanism | None = None,
    samples: int | None = None,
) -> dict[str, np.ndarray]:
    """Flat columns (N,) of an evaluation: design, f1..f5, g, metrics, flags. [units in names]

    ``mechanism`` and ``samples``: the evaluation's operating point and crank samples (those of
    ``ev.kinematics`` when None; needed where the evaluation has no kinematics, the kernels').

    Where the evaluation has its dynamics (a mass model), their twenty columns
    (``dynamics.cycle_metrics``: N, N m, W, J). Where it has its stage metrics and ``acceptance``
    is given, also the seven acceptance margins ``a_*`` (``metrics.ACCEPTANCE``, <= 0 passes),
    one verdict per limit (``accept_swing``: both swing limits, ``accept_hole``, ``accept_vx``,
    ``accept_transmission``, ``accept_height``, ``accept_drive``) and ``accepted``: all of them and
    assemblable; and the plant spacings the design serves at its crank speed
    (``kernel_spacing.SPACING_METRICS``: the accepted interval around the configured spacing, the
    zero-speed spacing) [mm].
    """
    out: dict[str, np.ndarray] = {}
    x_deg = from_core(ev.x)
    for k, name in enumerate(DESIGN_COLUMNS):
        out[name] = x_deg[:, k]
    for k, name in enumerate(OBJECTIVES):
        out[name] = ev.f[:, k]
    for k in range(ev.g.shape[1]):
        out[f"g{k + 1}"] = ev.g[:, k]
    for key, (name, factor) in METRIC_COLUMNS.items():
        if key in ev.metrics:
            out[name] = ev.metrics[key] * factor
    out["theta10_range_deg"] = out["theta10_max_deg"] - out["theta10_min_deg"]
    out["assemblable"] = ev.assemblable
    for name, values in (ev.dynamics or {}).items():
        out[name] = np.asarray(values, dtype=float)
    if acceptance is not None and "hole_width_max" in ev.metrics:
        if ev.kinematics is None and (mechanism is None or samples is None):
            raise ValueError("the kernels' evaluation has no kinematics: give its mechanism and samples")
        mechanism = ev.kinematics.mechanism if mechanism is None else mechanism
        samples = ev.kinematics.theta3.shape[-1] if samples is None else samples
        a = acceptance_constraints(ev.metrics, acceptance, mechanism.v, ev.dynamics)
        for k, name in enumerate(ACCEPTANCE):
            out[name] = a[:, k]
        for verdict, names in VERDICTS.items():
            out[verdict] = np.all([out[n] <= 0 for n in names], axis=0)
        out["accepted"] = np.all([out[v] for v in VERDICTS], axis=0) & ev.assemblable
        S = spacing_metrics(ev.x, mechanism, acceptance, samples, out["accepted"])
        for j, name in enumerate(SPACING_METRICS):
            out[name] = S[:, j]
    return out


def records(
    ev: Evaluation,
    acceptance: Acceptance | None = Acceptance(),
    mechanism: Mechanism | None = None,
    samples: int | None = None,
) -> list[dict]:
    """One JSON-ready dict per design, with the keys the CLI promises; the verdicts against
    ``acceptance`` (the configuration's, at the command line). ``mechanism``, ``samples``: as
    :func:`columns` (an evaluation by the kernels has no kinematics: the failing dyad is then read
    off the designs' kinematics solved anew)."""
    cols = columns(ev, acceptance, mechanism, samples)
    kin = ev.kinematics
    if kin is None:
        if mechanism is None or samples is None:
            raise ValueError("the kernels' evaluation has no kinematics: give its mechanism and samples")
        kin = solve(ev.x, crank_grid(samples), mechanism)
    fails = failure(kin, ev.g)
    out = []
    for n in range(ev.f.shape[0]):
        rec = {
            "design": {name: float(cols[name][n]) for name in DESIGN_COLUMNS},
            "assemblable": bool(cols["assemblable"][n]),
            "failure": fails[n],
        }
        for name, values in cols.items():
            if name in DESIGN_COLUMNS or name == "assemblable":
                continue
            if values.dtype == bool:
                rec[name] = bool(values[n])
                continue
            if name in OBJECTIVES or (name.startswith("g") and name[1:].isdigit()):
                continue
            rec[name] = float(values[n])
        rec["f"] = [float(v) for v in ev.f[n]]
        rec["g"] = [float(v) for v in ev.g[n]]
        if "min_transmission_DEF_deg" in cols:
            rec["min_transmission_angle_deg"] = [
                float(cols["min_transmission_DEF_deg"][n]),
                float(cols["min_transmission_GHC_deg"][n]),
            ]
        out.append(rec)
    return out


def stage_windows_deg(metrics: dict, n: int = 0) -> dict[str, tuple[float, float]]:
    """The crank windows of design ``n``'s planting and receiving stages, as the metrics located
    them (``planting_lo`` .. ``receiving_hi``), each start in [0, 360) and its end after it (a
    window may run past 360). [deg]"""
    out = {}
    for name in ("planting", "receiving"):
        lo, hi = float(np.degrees(metrics[f"{name}_lo"][n])), float(np.degrees(metrics[f"{name}_hi"][n]))
        out[name] = (lo % 360.0, lo % 360.0 + (hi - lo))
    return out


def cycle_columns(ev: Evaluation, n: int = 0) -> dict[str, np.ndarray]:
    """Design ``n``'s values over the crank cycle, one array (M,) per column, in human units: the
    one cycle table (the report's and the explorer's figures and tables take theirs from it).

    ``crank_deg`` (theta3), ``X_P_mm``, ``Y_P_mm`` (P on the absolute path), ``theta10_deg`` (in
    [0, 360)), ``psi_deg`` (the swing angle theta10 - theta10(c); where the evaluation has its stage
    metrics), ``vx_m_s``, ``vy_m_s``, ``ax_m_s2``, ``ay_m_s2`` (P on the absolute path).
    [deg, mm, m/s, m/s^2]
    """
    k = ev.kinematics
    if k is None:
        raise ValueError("an evaluation by the kernels has no cycle: evaluate with metrics.evaluate")
    out = {
        "crank_deg": np.degrees(k.theta3[n]),
        "X_P_mm": k.X_P[n],
        "Y_P_mm": k.Y_P[n],
        "theta10_deg": np.degrees(k.theta10[n]) % 360.0,
    }
    if "theta3_c" in ev.metrics:
        out["psi_deg"] = np.degrees(swing_angle(k, theta3_c=ev.metrics["theta3_c"])[n])
    out.update(
        {
            "vx_m_s": k.VX_P[n] * 1e-3,
            "vy_m_s": k.VY_P[n] * 1e-3,
            "ax_m_s2": k.aP.real[n] * 1e-3,
            "ay_m_s2": k.aP.imag[n] * 1e-3,
        }
    )
    return out


def depths_label(depths: tuple[float, float] = HOLE_DEPTHS) -> str:
    """Planting depths as the documents and the explorer write them: ``"60..100 mm"``. [mm]"""
    return f"{depths[0]:g}..{depths[1]:g} mm"
