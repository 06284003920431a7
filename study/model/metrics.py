"""Trajectory metrics, the five goal functions and the dead-point constraints (paper 3.2, 3.3).

Pure numpy: no I/O, no pandas, no plotting. Units inside: mm, rad, s; the goal functions f4, f5
are in degrees, as the problem states them (f1..f3 in mm).

Every function here reads a :class:`~study.model.kinematics.Kinematics` sampled uniformly over one
revolution starting at theta3 = 0 (``kinematics.crank_grid``), so sample i sits at crank angle
2 pi i / M and the sample after M - 1 is sample 0 of the next revolution. All windows are taken
on that circle: a band around the lowest point may straddle theta3 = 0, and the absolute path is
then continued across the revolution (X_P of the previous revolution is shifted by the plant
spacing), never cut.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from study.model.columns import DRIVE_TORQUE_PEAK
from study.model.dynamics import MassModel, cycle_metrics
from study.model.hole import HOLE_DEPTHS, hole_width_max
from study.model.kinematics import Kinematics, Mechanism, as_design_array, crank_grid, df_range, solve
from study.model.refine import (
    VX_STEP,
    absolute_x,
    band_continuous,
    band_window,
    cycle_extremes,
    newton_ok,
    q_GC,
    q_theta10,
    q_Y,
    theta10_at,
    theta10_winding,
    window_theta10,
)
from study.model.rules import FINITE, POSITIVE, Rule, check_fields, ruled

DEG = np.pi / 180.0

#: Names of the goal functions and constraints, in order.
OBJECTIVES = ("f1", "f2", "f3", "f4", "f5")
CONSTRAINTS = ("g1", "g2", "g3", "g4")
#: The two definitions of the path metrics (``Goals.bands``).
BANDS = ("continuous", "sampled")


def check_bands(bands: str) -> str:
    """Return ``bands`` if it names a definition of the path metrics, else raise ValueError."""
    if bands not in BANDS:
        raise ValueError(f"bands must be 'continuous' or 'sampled', got {bands!r}")
    return bands


@dataclass(frozen=True)
class Goals:
    """Goal values of paper section 3.2 and the bands that define d1 and d2.

    Parameters
    ----------
    height : float
        Required path height H. [mm] (f1 = height - H)
    lower_band : float
        Band above the lowest point over which d1 is measured (rectangle W1). [mm]
    lower_width : float
        Largest acceptable d1. [mm] (f2 = d1 - lower_width)
    upper_band : float
        Band below the highest point over which d2 is measured (rectangle W2). [mm]
    upper_width : float
        Smallest acceptable d2. [mm] (f3 = upper_width - d2)
    theta10_max, theta10_min : float
        Window of the duckbill angle theta10. [rad] (f4 = max theta10 - theta10_max,
        f5 = theta10_min - min theta10, both reported in degrees)
    min_transmission : float or None
        Optional extra constraint g5: smallest acceptable transmission angle of both dyads,
        min(mu, pi - mu) over the cycle. [rad] None (the paper's set-up) leaves it out.
    bands : str
        How the path metrics are located. "continuous" (default): the extreme points, band
        edges, horizontal extremes, theta10 and transmission extremes and stage windows on the
        continuous path, between the crank samples, so that they converge as the sampling is
        refined and change continuously with the design. "sampled": the paper's definition,
        over whole crank samples (j1, j2, k1, k2 are sample indices; section 3.2).
    """

    height: float = ruled(300.0, POSITIVE)
    lower_band: float = ruled(200.0, POSITIVE)
    lower_width: float = ruled(20.0, Rule(low=0, reason="must be a non-negative number"))
    upper_band: float = ruled(25.0, POSITIVE)
    upper_width: float = ruled(200.0, POSITIVE)
    theta10_max: float = 315.0 * DEG
    theta10_min: float = 285.0 * DEG
    min_transmission: float | None = None
    bands: str = "continuous"

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field (each field's rule)."""
        check_fields(self)

    @property
    def constraint_names(self) -> tuple[str, ...]:
        """Names of the constraint columns produced with these goals."""
        return CONSTRAINTS + (("g5",) if self.min_transmission is not None else ())


@dataclass(frozen=True)
class Stages:
    """Crank-angle windows of the planting cycle (paper section 4), as offsets from an anchor.

    The paper states its windows for its own design: planting at crank 99..117 deg around the
    lowest point a (111 deg), the best receiving point c at 9 deg, receiving at 0..18 deg. As
    offsets from a: planting a - 12 .. a + 6 deg, c = a - 102 deg, receiving c - 9 .. c + 9 deg.
    Anchored to each design's own lowest point (``anchor=None``, the default) the stages follow
    the design's timing; ``Stages.paper_fixed()`` (anchor 111 deg) gives the paper's fixed windows
    for every design.

    Parameters
    ----------
    anchor : float or None
        None: each design's own lowest point a (its continuous crank angle, or the sample's with
        ``bands="sampled"``); a crank angle: the same fixed windows for every design. [rad]
    planting : (float, float)
        Planting stage, offsets from the anchor. [rad] (paper: -12, +6 deg)
    receiving_point : float
        Offset of c, the best receiving point, from the anchor; the swing angle is 0 at c by
        definition. [rad] (paper: -102 deg)
    receiving : (float, float)
        Receiving stage, offsets from c. [rad] (paper: -9, +9 deg)
    """

    anchor: float | None = None
    planting: tuple[float, float] = (-12 * DEG, 6 * DEG)
    receiving_point: float = ruled(-102 * DEG, FINITE)
    receiving: tuple[float, float] = (-9 * DEG, 9 * DEG)

    @classmethod
    def paper_fixed(cls) -> Stages:
        """The paper's fixed windows for every design: planting 99..117, c = 9, receiving 0..18 deg."""
        return cls(anchor=111 * DEG)

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        if self.anchor is not None and not np.isfinite(self.anchor):
            raise ValueError(f"Stages.anchor must be None or a finite crank angle, got {self.anchor!r}")
        check_fields(self)
        for name in ("planting", "receiving"):
            lo, hi = getattr(self, name)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi < lo + 2.0 * np.pi):
                raise ValueError(
                    f"Stages.{name} must be offsets lo < hi spanning less than a turn, got {(lo, hi)!r}"
                )

    def windows(self, theta3_lowest: np.ndarray) -> dict[str, np.ndarray]:
        """The crank windows each design uses, from its lowest point's crank angle.

        Returns ``planting_lo``, ``planting_hi``, ``receiving_lo``, ``receiving_hi`` (each window's
        lower end in [0, 2 pi), its upper end the lower plus its width, so it may pass 2 pi) and
        ``theta3_c`` (in [0, 2 pi)). [rad] (N,) each
        """
        self.validate()
        a = np.asarray(theta3_lowest, dtype=np.float64)
        a = a if self.anchor is None else np.full(a.shape, float(self.anchor))
        c = a + self.receiving_point
        out = {"theta3_c": c % (2.0 * np.pi)}
        for name, base in (("planting", a), ("receiving", c)):
            lo, hi = base + getattr(self, name)[0], base + getattr(self, name)[1]
            turns = np.floor(lo / (2.0 * np.pi)) * (2.0 * np.pi)
            out[f"{name}_lo"], out[f"{name}_hi"] = lo - turns, hi - turns
        return out


def band_limits(kin: Kinematics, extreme: np.ndarray, inside: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest X_P over the run of ``inside`` around ``extreme``: the horizontal
    sides of the rectangle W1 (or W2). [mm] (N,) each"""
    idx, window = band_window(extreme, inside)
    X = absolute_x(kin, idx)
    return np.where(window, X, np.inf).min(axis=1), np.where(window, X, -np.inf).max(axis=1)


def theta10_unwrapped(kin: Kinematics, centre: float = 300.0 * DEG) -> np.ndarray:
    """theta10 continued along the cycle, on the turn whose cycle mean is nearest ``centre``.

    theta10 of the paper's design runs about 270..308 deg, across no branch cut, but random
    designs may straddle 0/360 deg. Unwrapping along the cycle and then choosing the turn
    nearest the goal window's centre keeps f4 and f5 continuous in the design. [rad]
    """
    th = np.unwrap(kin.theta10, axis=1)
    turns = np.round((centre - th.mean(axis=1)) / (2.0 * np.pi))
    return th + 2.0 * np.pi * turns[:, None]


def crank_window(theta3: np.ndarray, window) -> np.ndarray:
    """Samples whose crank angle lies in [lo, hi], taken on the circle (lo > hi wraps); lo and
    hi may be (N, 1) arrays, one window per design. Ends are matched to 1e-12 rad. [-]"""
    lo, hi = window
    span = (hi - lo) % (2.0 * np.pi)
    return ((theta3 - lo + 1e-12) % (2.0 * np.pi)) <= span + 2e-12


def periodic_interp(values: np.ndarray, angle) -> np.ndarray:
    """Linear interpolation of (N, M) cycle samples at one crank angle, or one per design (N,).
    [unit of values]"""
    M = values.shape[1]
    angle = np.broadcast_to(np.asarray(angle, dtype=np.float64), values.shape[:1])
    pos = (angle % (2.0 * np.pi)) / (2.0 * np.pi) * M
    i = np.floor(pos).astype(np.int64) % M
    frac = pos - np.floor(pos)
    rows = np.arange(values.shape[0])
    return (1.0 - frac) * values[rows, i] + frac * values[rows, (i + 1) % M]


def _parabolic_extreme(y: np.ndarray, i: np.ndarray, sign: float) -> np.ndarray:
    """Extreme of a sampled periodic curve refined by a parabola through 3 samples.

    ``sign`` = +1 refines a minimum, -1 a maximum. Never worse than the sample itself.
    """
    M = y.shape[1]
    rows = np.arange(y.shape[0])
    y0 = y[rows, i]
    ym = y[rows, (i - 1) % M]
    yp = y[rows, (i + 1) % M]
    curv = ym - 2.0 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = y0 - (yp - ym) ** 2 / (8.0 * curv)
    ok = np.isfinite(vertex) & (sign * curv > 0)
    vertex = np.where(ok, vertex, y0)
    return np.minimum(y0, vertex) if sign > 0 else np.maximum(y0, vertex)


def _path_metrics_continuous(kin: Kinematics, goals: Goals) -> dict[str, np.ndarray]:
    (y_lo, t_lo, j_lo), (y_hi, t_hi, j_hi) = cycle_extremes(kin, kin.Y_P, q_Y)
    th10 = theta10_unwrapped(kin, 0.5 * (goals.theta10_min + goals.theta10_max))
    (th_lo, _, _), (th_hi, _, _) = cycle_extremes(kin, th10, q_theta10, theta10_winding(kin, th10))
    w1_lo, w1_hi, ends1 = band_continuous(kin, j_lo, t_lo, y_lo + goals.lower_band, True)
    w2_lo, w2_hi, ends2 = band_continuous(kin, j_hi, t_hi, y_hi - goals.upper_band, False)
    out = _path_result((y_lo, t_lo, j_lo), (y_hi, t_hi, j_hi), (w1_lo, w1_hi), (w2_lo, w2_hi), th_lo, th_hi)
    return {**out, "W1_ends": ends1, "W2_ends": ends2}


def _path_result(lowest, highest, w1, w2, th_lo, th_hi) -> dict[str, np.ndarray]:
    """The path metrics both band definitions return, from the lowest and highest points
    (Y, crank angle, sample index), the bands' horizontal sides and theta10's extremes."""
    (y_lo, t_lo, j_lo), (y_hi, t_hi, j_hi) = lowest, highest
    return {
        "H": y_hi - y_lo,
        "d1": w1[1] - w1[0],
        "d2": w2[1] - w2[0],
        "W1_x": np.stack(w1, axis=1),
        "W2_x": np.stack(w2, axis=1),
        "theta10_min": th_lo,
        "theta10_max": th_hi,
        "i_lowest": j_lo,
        "i_highest": j_hi,
        "theta3_lowest": t_lo,
        "theta3_highest": t_hi,
        "Y_lowest": y_lo,
        "Y_highest": y_hi,
    }


def transmission_angle(d: np.ndarray, r0: np.ndarray, r1: np.ndarray) -> np.ndarray:
    """Transmission angle of a dyad with links r0, r1 whose free ends are d apart: the angle
    opposite d, arccos((r0^2 + r1^2 - d^2) / (2 r0 r1)). Past a dead point (the cosine outside
    [-1, 1]) it is continued linearly below 0 and above pi, so margins stay graded. [rad]"""
    c = (r0 * r0 + r1 * r1 - d * d) / (2.0 * r0 * r1)
    return np.arccos(np.clip(c, -1.0, 1.0)) - np.maximum(c - 1.0, 0.0) + np.maximum(-1.0 - c, 0.0)


def acute_transmission(mu_min, mu_max):
    """The smallest of min(mu, pi - mu) over a cycle, from the cycle's extremes of mu.

    The one definition of the transmission-angle margin (metrics, summary and kernel use it;
    min_j min(mu_j, pi - mu_j) = min(min mu, pi - max mu) exactly). [rad]
    """
    return np.minimum(mu_min, np.pi - mu_max)


def transmission_extremes(kin: Kinematics) -> dict[str, np.ndarray]:
    """Continuous extremes of both transmission angles over the revolution. [rad] (N,) each

    The angle at E is monotone in |DF| and the angle at H in |GC| (law of cosines), so their
    extremes are those of the distances: exact for |DF| (``df_range``), refined between samples
    for |GC|.
    """
    x = kin.x
    l4, l5, l8, l9 = x[:, 3], x[:, 4], x[:, 7], x[:, 8]
    df_min, df_max = df_range(x)
    (gc_min, _, _), (gc_max, _, _) = cycle_extremes(kin, np.abs(kin.G - kin.C), q_GC)
    out = {
        "mu_DEF_min": transmission_angle(df_min, l4, l5),
        "mu_DEF_max": transmission_angle(df_max, l4, l5),
        "mu_GHC_min": transmission_angle(gc_min, l9, l8),
        "mu_GHC_max": transmission_angle(gc_max, l9, l8),
    }
    for dyad in ("DEF", "GHC"):
        out[f"min_transmission_{dyad}"] = acute_transmission(out[f"mu_{dyad}_min"], out[f"mu_{dyad}_max"])
    out["mu_min"] = np.minimum(out["min_transmission_DEF"], out["min_transmission_GHC"])
    return out


def constraints(x: np.ndarray, kin: Kinematics, goals: Goals = Goals()) -> np.ndarray:
    """Dead-point constraints g1..g4 (paper 3.3), normalised margins, g <= 0 feasible.

    The paper asks that the triangles DEF and GHC exist at every crank position:

        g1 = (|l4 - l5| - |DF|) / (l4 + l5)     g2 = (|DF| - (l4 + l5)) / (l4 + l5)
        g3 = (|l8 - l9| - |GC|) / (l8 + l9)     g4 = (|GC| - (l8 + l9)) / (l8 + l9)

    each taken at its worst over the revolution. The paper's printed g(1), g(2) are these
    inequalities squared (|DF| = |l4 e(theta4) + l5 e(theta5)|); its g(3), g(4) are garbled in the
    OCR and are derived here the same way for dyad 2, whose links are GH = l9 and CH = l8, so the
    triangle is G H C with |GC| = |l8 e(theta8) + l9 e(theta9)|.

    For dyad 1 the extremes of |DF| over the continuous revolution are exact (``df_range``); for
    dyad 2 the extremes of |GC| are the sampled ones refined by a parabola through the three
    samples around each. Where dyad 1 fails, G is continued with DEF collinear, so g3, g4 stay
    graded. The optional g5 = (mu_min_required - mu_min) / (pi / 2), mu_min the smaller of
    min(mu, pi - mu) over both dyads' transmission angles (continuous extremes, or over the
    samples with ``goals.bands == "sampled"``).

    Returns
    -------
    array (N, 4) or (N, 5)
        [-] (dimensionless)
    """
    x = as_design_array(x)
    l4, l5, l8, l9 = x[:, 3], x[:, 4], x[:, 7], x[:, 8]
    df_min, df_max = df_range(x)
    gc = np.abs(kin.G - kin.C)
    gc_min = _parabolic_extreme(gc, gc.argmin(axis=1), +1.0)
    gc_max = _parabolic_extreme(gc, gc.argmax(axis=1), -1.0)
    g = [
        (np.abs(l4 - l5) - df_min) / (l4 + l5),
        (df_max - (l4 + l5)) / (l4 + l5),
        (np.abs(l8 - l9) - gc_min) / (l8 + l9),
        (gc_max - (l8 + l9)) / (l8 + l9),
    ]
    if goals.min_transmission is not None:
        if check_bands(goals.bands) == "sampled":
            mu = min_transmission(kin)
        else:
            mu = transmission_extremes(kin)["mu_min"]
        g.append((goals.min_transmission - mu) / (np.pi / 2.0))
    return np.stack(g, axis=1)


def min_transmission(kin: Kinematics) -> np.ndarray:
    """Smallest of min(mu, pi - mu) over the samples and both dyads. [rad] (N,)"""
    per_dyad = [acute_transmission(mu.min(axis=1), mu.max(axis=1)) for mu in transmission(kin)]
    return np.minimum(*per_dyad)


def transmission(kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """Transmission angles of dyad DEF (at E) and dyad GHC (at H). [rad] (N, M) each"""
    return kin.transmission_DEF, kin.transmission_GHC


def objectives(m: dict[str, np.ndarray], goals: Goals = Goals()) -> np.ndarray:
    """The five goal functions f1..f5 (paper 3.2), all to be minimised.

    f1 = height - H, f2 = d1 - lower_width, f3 = upper_width - d2 [mm];
    f4 = max theta10 - theta10_max, f5 = theta10_min - min theta10 [deg].

    Parameters
    ----------
    m : dict
        Metrics from :func:`path_metrics` (``H``, ``d1``, ``d2``, ``theta10_min``,
        ``theta10_max``). [mm], [rad]

    Returns
    -------
    array (N, 5)
        [mm, mm, mm, deg, deg]
    """
    return np.stack(
        [
            goals.height - m["H"],
            m["d1"] - goals.lower_width,
            goals.upper_width - m["d2"],
            (m["theta10_max"] - goals.theta10_max) / DEG,
            (goals.theta10_min - m["theta10_min"]) / DEG,
        ],
        axis=1,
    )


def path_metrics(kin: Kinematics, goals: Goals = Goals()) -> dict[str, np.ndarray]:
    """The metrics the goal functions need: H, d1, d2, theta10 range, extreme points.

    Returns a dict of (N,) arrays: ``H`` [mm], ``d1`` [mm] (width over j1..j2), ``d2`` [mm]
    (width over k1..k2), ``W1_x``, ``W2_x`` (N, 2) the horizontal sides of the rectangles W1 and
    W2 on the absolute path [mm], ``theta10_min``, ``theta10_max`` [rad], ``i_lowest``, ``i_highest``
    (sample index of a and b, or the sample next to them) [-], ``theta3_lowest``,
    ``theta3_highest`` [rad], ``Y_lowest``, ``Y_highest`` [mm]. With the continuous definition
    (``goals.bands``, the default) also ``W1_ends``, ``W2_ends`` (N, 2): the crank angles where
    the bands' edges cross the path (the first may be negative: the previous revolution) [rad].
    """
    if check_bands(goals.bands) == "continuous":
        return _path_metrics_continuous(kin, goals)
    Y = kin.Y_P
    i_lo = Y.argmin(axis=1)
    i_hi = Y.argmax(axis=1)
    y_lo = Y.min(axis=1)
    y_hi = Y.max(axis=1)
    th10 = theta10_unwrapped(kin, 0.5 * (goals.theta10_min + goals.theta10_max))
    rows = np.arange(Y.shape[0])
    w1 = band_limits(kin, i_lo, Y <= (y_lo + goals.lower_band)[:, None])
    w2 = band_limits(kin, i_hi, Y >= (y_hi - goals.upper_band)[:, None])
    lowest, highest = (y_lo, kin.theta3[rows, i_lo], i_lo), (y_hi, kin.theta3[rows, i_hi], i_hi)
    return _path_result(lowest, highest, w1, w2, th10.min(axis=1), th10.max(axis=1))


def swing_angle(kin: Kinematics, stages: Stages = Stages(), theta3_c: np.ndarray | None = None) -> np.ndarray:
    """The duckbill's swing angle psi = theta10 - theta10(c) over the cycle samples, c the best
    receiving point, theta10 continued along the cycle. [rad] (N, M)

    ``theta3_c``: the crank angle of c per design (the metrics' ``theta3_c``) [rad]; None takes
    it from ``stages``, anchored to the continuous lowest point where ``stages.anchor`` is None.
    theta10(c) is then the closed form's value at c.
    """
    th10 = np.unwrap(kin.theta10, axis=1)
    if theta3_c is None and stages.anchor is not None:
        return th10 - periodic_interp(th10, stages.windows(np.zeros(1))["theta3_c"][0])[:, None]
    if theta3_c is None:
        (_, t_lo, _), _ = cycle_extremes(kin, kin.Y_P, q_Y)
        theta3_c = stages.windows(t_lo)["theta3_c"]
    return th10 - theta10_at(kin, th10, theta10_winding(kin, th10), np.asarray(theta3_c))[:, None]


def stage_metrics(
    kin: Kinematics,
    path: dict[str, np.ndarray],
    stages: Stages = Stages(),
    bands: str = "continuous",
    depths: tuple[float, float] = HOLE_DEPTHS,
    known_hole_width_max: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Swing angle, stage ranges and the state of P at the lowest point (paper section 4).

    The swing angle of the duckbill is psi = theta10 - theta10(c): its turn away from the
    attitude it has at the best receiving point c. With it the paper's statements of section 4
    can be compared: psi(c) = 0 by definition, and the paper reports psi = 0 at the lowest point
    a, 27.7 deg at the highest point b, -2.3..2.3 deg while planting and -2.4..2.2 deg while
    receiving.

    The windows follow ``stages``: anchored to each design's lowest point (the default) or fixed.

    Returns a dict of (N,) arrays [rad, mm/s, mm/s^2]: ``planting_lo``, ``planting_hi``,
    ``receiving_lo``, ``receiving_hi``, ``theta3_c`` (the crank windows used, see
    ``Stages.windows``), ``psi_lowest``, ``psi_highest``,
    ``psi_planting_min``/``max``, ``psi_receiving_min``/``max``, ``VX_lowest``, ``VY_lowest``,
    ``AX_lowest``, ``AY_lowest``, ``mu_DEF_min``/``max``, ``mu_GHC_min``/``max``,
    ``min_transmission_DEF``/``GHC`` (min(mu, pi - mu) of each dyad), ``mu_min`` (of both),
    ``hole_width_max`` [mm] and ``hole_depth_at_max`` [mm] (``hole_width_max``, over ``depths``).
    ``VY_lowest``, ``AX_lowest`` and ``AY_lowest`` are NaN where the loop does not close at the
    lowest point (``Kinematics.assembled``: the dyads are continued collinear there, and their
    rates are rounding noise); ``VX_lowest`` is then the central difference (``vx_at``).

    With ``bands="continuous"`` (the default) the windows' ends, the lowest point and the
    transmission extremes lie on the continuous path (``window_theta10``,
    ``transmission_extremes``); with ``"sampled"`` they are read off the samples (the paper's
    way; then the window holds the samples inside it). The hole width is always the continuous
    one, taken from the lowest point the definition gives. Given ``known_hole_width_max`` (N,) [mm], the
    same designs' hole width computed elsewhere (the kernel's, which is tested against
    ``hole_width_max``), it is taken as it is and ``hole_depth_at_max`` is NaN: the hole width
    is most of this function's cost.
    """
    if check_bands(bands) == "continuous":
        out = _stage_metrics_continuous(kin, path, stages)
    else:
        out = _stage_metrics_sampled(kin, path, stages)
    if known_hole_width_max is None:
        out["hole_width_max"], out["hole_depth_at_max"] = hole_width_max(
            kin, path["i_lowest"], path["Y_lowest"], depths
        )
    else:
        out["hole_width_max"] = np.asarray(known_hole_width_max, dtype=float).reshape(kin.P.shape[0])
        out["hole_depth_at_max"] = np.full(kin.P.shape[0], np.nan)
    return out


def _stage_metrics_continuous(kin: Kinematics, path: dict[str, np.ndarray], stages: Stages):
    N = kin.P.shape[0]
    rows = np.arange(N)
    out = stages.windows(path["theta3_lowest"])
    th = np.unwrap(kin.theta10, axis=1)
    wind = theta10_winding(kin, th)
    th_c = theta10_at(kin, th, wind, out["theta3_c"])
    out["psi_lowest"] = theta10_at(kin, th, wind, path["theta3_lowest"]) - th_c
    out["psi_highest"] = theta10_at(kin, th, wind, path["theta3_highest"]) - th_c
    for name in ("planting", "receiving"):
        vmin, vmax = window_theta10(kin, th, wind, out[f"{name}_lo"], out[f"{name}_hi"])
        out[f"psi_{name}_min"], out[f"psi_{name}_max"] = vmin - th_c, vmax - th_c
    k = kin.at(rows, path["theta3_lowest"])
    out["VX_lowest"] = vx_at(kin, path["theta3_lowest"], k)
    # P's rates where the loop does not close (the dyads continued collinear) are rounding
    # noise (the links' rates divide by a vanishing cross product): NaN, there is no motion
    closes = k.assembled[:, 0]
    out["VY_lowest"] = np.where(closes, k.VY_P[:, 0], np.nan)
    out["AX_lowest"] = np.where(closes, k.aP.real[:, 0], np.nan)
    out["AY_lowest"] = np.where(closes, k.aP.imag[:, 0], np.nan)
    out.update(transmission_extremes(kin))
    return out


def vx_at(kin: Kinematics, theta3: np.ndarray, k: Kinematics | None = None) -> np.ndarray:
    """Absolute horizontal velocity of P at one crank angle per design: the analytic VX_P, or
    next to a dead point the central difference of X_P over +-VX_STEP. [mm/s] (N,)"""
    rows = np.arange(theta3.size)
    k = kin.at(rows, theta3) if k is None else k
    vx = k.VX_P[:, 0].copy()
    bad = np.flatnonzero(~newton_ok(k))
    if bad.size:
        xp = kin.at(bad, theta3[bad] + VX_STEP).X_P[:, 0]
        xm = kin.at(bad, theta3[bad] - VX_STEP).X_P[:, 0]
        vx[bad] = (xp - xm) / (2.0 * VX_STEP) * kin.omega
    return vx


def _stage_metrics_sampled(kin: Kinematics, path: dict[str, np.ndarray], stages: Stages):
    win = stages.windows(path["theta3_lowest"])
    th10 = np.unwrap(kin.theta10, axis=1)
    psi = th10 - periodic_interp(th10, win["theta3_c"])[:, None]
    rows = np.arange(psi.shape[0])
    i_lo, i_hi = path["i_lowest"], path["i_highest"]
    out = dict(win)
    out.update({"psi_lowest": psi[rows, i_lo], "psi_highest": psi[rows, i_hi]})
    for name in ("planting", "receiving"):
        inside = crank_window(kin.theta3, (win[f"{name}_lo"][:, None], win[f"{name}_hi"][:, None]))
        out[f"psi_{name}_min"] = np.where(inside, psi, np.inf).min(axis=1)
        out[f"psi_{name}_max"] = np.where(inside, psi, -np.inf).max(axis=1)
    out["VX_lowest"] = kin.VX_P[rows, i_lo]
    closes = kin.assembled[rows, i_lo]  # no rates where the loop does not close (as continuous)
    out["VY_lowest"] = np.where(closes, kin.VY_P[rows, i_lo], np.nan)
    out["AX_lowest"] = np.where(closes, kin.aP.real[rows, i_lo], np.nan)
    out["AY_lowest"] = np.where(closes, kin.aP.imag[rows, i_lo], np.nan)
    mu1, mu2 = transmission(kin)
    out["mu_DEF_min"], out["mu_DEF_max"] = mu1.min(axis=1), mu1.max(axis=1)
    out["mu_GHC_min"], out["mu_GHC_max"] = mu2.min(axis=1), mu2.max(axis=1)
    for dyad in ("DEF", "GHC"):
        out[f"min_transmission_{dyad}"] = acute_transmission(out[f"mu_{dyad}_min"], out[f"mu_{dyad}_max"])
    out["mu_min"] = min_transmission(kin)
    return out


def failure(kin: Kinematics, g: np.ndarray) -> list[dict | None]:
    """Which dyad cannot be assembled, and over which crank angles, per design.

    Dyad 1 is checked on the exact continuous |DF| range (g1, g2) and dyad 2 on the refined
    |GC| extremes (g3, g4). Where a dyad fails, the crank angles of its first failing sample and
    the share of failing samples are given. [deg] None for an assemblable design.
    """
    out: list[dict | None] = []
    samples = {"DEF": kin.margin_DEF <= 0, "GHC": kin.margin_GHC <= 0}
    for n in range(g.shape[0]):
        result = None
        for dyad, cols in (("DEF", (0, 1)), ("GHC", (2, 3))):
            if np.any(g[n, list(cols)] >= 0):
                bad = samples[dyad][n]
                first = float(np.degrees(kin.theta3[n, bad.argmax()])) if bad.any() else None
                result = {
                    "dyad": dyad,
                    "crank_deg": first,
                    "share_of_cycle": float(bad.mean()),
                    "reason": "dead point between samples" if first is None else "cannot close",
                }
                break
        out.append(result)
    return out


#: Names of the acceptance constraints on the path (issue 11), in order; then the drive's (issue 19).
PATH_ACCEPTANCE = ("a_swing_abs", "a_swing_range", "a_hole", "a_vx", "a_transmission", "a_height")
ACCEPTANCE = (*PATH_ACCEPTANCE, "a_drive")


#: a transmission angle's limit: min(mu, pi - mu) is at most 90 deg, so a limit of 90 or more
#: refuses every design
_BELOW_RIGHT_ANGLE = Rule(low=0, high=math.pi / 2, low_open=True, high_open=True,
                          reason="must be a positive number below 90 deg")  # fmt: skip


@dataclass(frozen=True)
class Acceptance:
    """Practical limits a design must meet to be built (issue 11; core units).

    Parameters
    ----------
    swing_abs_max : float
        Largest |psi| over the planting stage: the seedling must stay upright. [rad] (3 deg;
        paper-x -2.3..2.4 deg)
    swing_range_max : float
        Largest max - min of psi over the planting stage. [rad] (6 deg; paper-x 4.7 deg)
    hole_width_max : float
        Largest distance between the entry and exit branches over ``hole_depths``. [mm] (1.5 mm;
        paper-x 1.12 mm in this model, the paper reports 0.15..0.91 mm)
    hole_depths : (float, float)
        Planting depths above the lowest point over which the hole width is taken. [mm] (60, 100)
    vx_max_share : float
        Largest |VX_P| at the lowest point as a share of the forward speed v. [-] (1/6: 0.05 m/s
        at 0.3 m/s, zero-speed planting; the paper quotes 0.04 m/s)
    min_transmission : float
        Smallest acceptable min(mu, pi - mu) of each dyad over the cycle. [rad] (30 deg)
    height_max : float
        Largest path height H. [mm] (450 mm: 1.5 times the goal)
    drive_torque_peak_max : float
        Largest peak drive torque |T_AD + T_BF| over a turn (``study.model.dynamics``). [N m]
        (default infinity: no limit; the configuration's default is paper-x's own peak at the
        operating point, issue 19)
    """

    swing_abs_max: float = ruled(3 * DEG, POSITIVE)
    swing_range_max: float = ruled(6 * DEG, POSITIVE)
    hole_width_max: float = ruled(1.5, POSITIVE)
    hole_depths: tuple[float, float] = HOLE_DEPTHS
    vx_max_share: float = ruled(1 / 6, POSITIVE)
    min_transmission: float = ruled(30 * DEG, _BELOW_RIGHT_ANGLE)
    height_max: float = ruled(450.0, POSITIVE)
    drive_torque_peak_max: float = math.inf

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field (each field's rule, then the drive's
        limit, which may be infinite, and the hole's depths)."""
        check_fields(self)
        if not (self.drive_torque_peak_max > 0):  # infinity: no limit
            raise ValueError(
                "Acceptance.drive_torque_peak_max must be a positive number,"
                f" got {self.drive_torque_peak_max!r}"
            )
        d0, d1 = self.hole_depths
        if not (np.isfinite(d0) and np.isfinite(d1) and 0 < d0 < d1):
            raise ValueError(f"Acceptance.hole_depths must be 0 < lo < hi [mm], got {self.hole_depths!r}")

    def limits(self, v: float) -> tuple[float, ...]:
        """The six limits of the path in the order of ``PATH_ACCEPTANCE``, the vx limit share * |v|
        [mm/s] (the drive's limit is ``drive_torque_peak_max``)."""
        self.validate()
        return (self.swing_abs_max, self.swing_range_max, self.hole_width_max,
                self.vx_max_share * abs(v), self.min_transmission, self.height_max)  # fmt: skip


def acceptance_margins(swing_abs, swing_range, hole, vx, mu_min, height, limits):
    """The six graded acceptance margins, <= 0 passes: (value - limit) / scale, the scale of
    each criterion its limit (the vx one at least 1 mm/s), the transmission margin reversed
    (limit - value) / limit. Works on arrays and (compiled, in the kernel) on scalars. [-]"""
    lim_abs, lim_range, lim_hole, lim_vx, lim_mu, lim_h = limits
    return (
        (swing_abs - lim_abs) / lim_abs,
        (swing_range - lim_range) / lim_range,
        (hole - lim_hole) / lim_hole,
        (np.abs(vx) - lim_vx) / np.maximum(lim_vx, 1.0),
        (lim_mu - mu_min) / lim_mu,
        (height - lim_h) / lim_h,
    )


def drive_margin(torque_peak: np.ndarray, limit: float) -> np.ndarray:
    """The graded drive-torque margin, <= 0 passes: (peak - limit) / limit; -1 without a limit
    (infinity); 0 where the peak is nan (a design that cannot be assembled at every sample, whose
    dead-point constraints fail already: the drive adds nothing to its violation). [-]

    Parameters
    ----------
    torque_peak : array (N,)
        Peak drive torque |T_AD + T_BF| over a turn. [N m]
    limit : float
        ``Acceptance.drive_torque_peak_max``. [N m]
    """
    torque_peak = np.asarray(torque_peak, dtype=float)
    if not math.isfinite(limit):
        return np.full(torque_peak.shape, -1.0)
    return np.where(np.isnan(torque_peak), 0.0, (torque_peak - limit) / limit)


def acceptance_metrics(m: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The planting-stage swing range and largest |psi| from the stage metrics. [rad] (N,)"""
    lo, hi = m["psi_planting_min"], m["psi_planting_max"]
    return {"swing_planting_range": hi - lo, "swing_planting_abs_max": np.maximum(np.abs(lo), np.abs(hi))}


def acceptance_constraints(
    metrics: dict[str, np.ndarray], acceptance: Acceptance, v: float, dynamics: dict | None = None
) -> np.ndarray:
    """The acceptance criteria as graded constraints, in the order of ``ACCEPTANCE``.

    Parameters
    ----------
    metrics : dict
        Path and stage metrics (``evaluate(...).metrics``, stages included). [mm, rad, mm/s]
    acceptance : Acceptance
        The limits.
    v : float
        Forward speed. [mm/s]
    dynamics : dict or None
        The designs' dynamics metrics (``study.model.dynamics.cycle_metrics``); needed only with a
        finite ``drive_torque_peak_max``.

    Returns
    -------
    array (N, 7)
        [-], <= 0 passes; finite for every design, unassemblable ones included.
    """
    m = dict(metrics)
    if "swing_planting_range" not in m:
        m.update(acceptance_metrics(m))
    mu = np.minimum(m["min_transmission_DEF"], m["min_transmission_GHC"])
    cols = acceptance_margins(
        m["swing_planting_abs_max"], m["swing_planting_range"], m["hole_width_max"], m["VX_lowest"], mu,
        m["H"], acceptance.limits(v),
    )  # fmt: skip
    limit = acceptance.drive_torque_peak_max
    if math.isfinite(limit) and dynamics is None:
        raise ValueError("a drive torque limit needs the designs' dynamics (evaluate with a mass model)")
    peak = dynamics[DRIVE_TORQUE_PEAK] if dynamics is not None else np.zeros(len(cols[0]))
    return np.stack([*cols, drive_margin(peak, limit)], axis=1)


def constraint_names(goals: Goals = Goals(), acceptance: Acceptance | None = None) -> tuple[str, ...]:
    """Names of the columns of G for these goals and (optional) acceptance limits."""
    return goals.constraint_names + (ACCEPTANCE if acceptance is not None else ())


@dataclass(frozen=True)
class Evaluation:
    """Objectives, constraints and metrics of N designs (arrays (N,) unless noted)."""

    x: np.ndarray  #: the designs, (N, 14) [mm, rad]
    f: np.ndarray  #: goal functions f1..f5, (N, 5) [mm, mm, mm, deg, deg]
    g: np.ndarray  #: constraints g1..g4 (g5) (a_* with acceptance), <= 0 feasible [-]
    metrics: dict[str, np.ndarray]  #: path and stage metrics [mm, rad, mm/s, mm/s^2]
    #: the kinematics over the cycle; None for an evaluation by the kernels (``results.rows``)
    kinematics: Kinematics | None
    #: the dynamics metrics at the operating point (``dynamics.cycle_metrics``), with a mass model
    dynamics: dict[str, np.ndarray] | None = None

    @property
    def assemblable(self) -> np.ndarray:
        """True where both dyads close strictly over the whole cycle (g1..g4 < 0). [-]"""
        return np.all(self.g[:, :4] < 0, axis=1)


def evaluate(
    x: np.ndarray,
    mechanism: Mechanism = Mechanism(),
    goals: Goals = Goals(),
    samples: int = 360,
    stages: Stages | None = Stages(),
    acceptance: Acceptance | None = None,
    hole_depths: tuple[float, float] | None = None,
    hole_width_max: np.ndarray | None = None,
    mass: MassModel | None = None,
    dynamics: dict[str, np.ndarray] | None = None,
) -> Evaluation:
    """Evaluate N designs: kinematics over one revolution, metrics, f1..f5 and g.

    This is the readable reference path; ``study.model.kernel`` computes F and G faster and is tested
    against it.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    samples : int
        Crank samples over one revolution (paper: 360, one per degree). [-]
    stages : Stages or None
        Stage windows for the swing-angle and acceptance metrics; None skips those metrics
        (unless ``acceptance`` is given: then the default ``Stages()``).
    acceptance : Acceptance or None
        With limits, G gets the seven acceptance constraints (``ACCEPTANCE``, the drive's last)
        after g1..g4 (g5);
        the hole width is taken over its ``hole_depths``.
    hole_depths : (float, float) or None
        Planting depths of the hole width [mm]; None: those of ``acceptance`` (or the paper's,
        60..100 mm, without it).
    hole_width_max : array (N,) or None
        The designs' largest hole width [mm] over those depths computed elsewhere (the kernel);
        None computes it here (``stage_metrics``).
    mass : MassModel or None
        With a mass model, the dynamics metrics at the operating point
        (``study.model.dynamics.cycle_metrics``) in ``Evaluation.dynamics``, and the drive's
        acceptance constraint.
    dynamics : dict or None
        Those dynamics metrics computed elsewhere (the compiled ``kernel_dynamics``), instead.

    Returns
    -------
    Evaluation
        With stages the metrics also hold the acceptance metrics ``swing_planting_range``,
        ``swing_planting_abs_max`` [rad], ``hole_width_max`` [mm].
    """
    x = as_design_array(x)
    check_bands(goals.bands)
    goals.validate()
    if acceptance is not None:
        acceptance.validate()
        stages = Stages() if stages is None else stages
    kin = solve(x, crank_grid(samples), mechanism)
    m = path_metrics(kin, goals)
    if stages is not None:
        depths = (acceptance or Acceptance()).hole_depths if hole_depths is None else hole_depths
        m.update(stage_metrics(kin, m, stages, goals.bands, depths, hole_width_max))
        m.update(acceptance_metrics(m))
    if dynamics is None and mass is not None:
        dynamics = cycle_metrics(kin, mass)
    G = constraints(x, kin, goals)
    if acceptance is not None:
        G = np.hstack([G, acceptance_constraints(m, acceptance, mechanism.v, dynamics)])
    return Evaluation(x=x, f=objectives(m, goals), g=G, metrics=m, kinematics=kin, dynamics=dynamics)
