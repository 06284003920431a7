"""Trajectory metrics, the five goal functions and the dead-point constraints (paper 3.2, 3.3).

Pure numpy: no I/O, no pandas, no plotting. Units inside: mm, rad, s; the goal functions f4, f5
are in degrees, as the problem states them (f1..f3 in mm).

Every function here reads a :class:`~study.kinematics.Kinematics` sampled uniformly over one
revolution starting at theta3 = 0 (``kinematics.crank_grid``), so sample i sits at crank angle
2 pi i / M and the sample after M - 1 is sample 0 of the next revolution. All windows are taken
on that circle: a band around the lowest point may straddle theta3 = 0, and the absolute path is
then continued across the revolution (X_P of the previous revolution is shifted by the plant
spacing), never cut.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import Kinematics, Mechanism, as_design_array, crank_grid, df_range, solve

DEG = np.pi / 180.0

#: Names of the goal functions and constraints, in order.
OBJECTIVES = ("f1", "f2", "f3", "f4", "f5")
CONSTRAINTS = ("g1", "g2", "g3", "g4")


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
    """

    height: float = 300.0
    lower_band: float = 200.0
    lower_width: float = 20.0
    upper_band: float = 25.0
    upper_width: float = 200.0
    theta10_max: float = 315.0 * DEG
    theta10_min: float = 285.0 * DEG
    min_transmission: float | None = None

    @property
    def constraint_names(self) -> tuple[str, ...]:
        """Names of the constraint columns produced with these goals."""
        return CONSTRAINTS + (("g5",) if self.min_transmission is not None else ())


@dataclass(frozen=True)
class Stages:
    """Crank-angle windows of the planting cycle (paper section 4).

    Parameters
    ----------
    planting : (float, float)
        Crank window of the planting stage. [rad] (paper: 99..117 deg)
    receiving : (float, float)
        Crank window of the receiving stage. [rad] (paper: 0..18 deg)
    receiving_point : float
        Crank angle of the best receiving point c, where the swing angle is 0 by definition.
        [rad] (paper: 9 deg)
    """

    planting: tuple[float, float] = (99.0 * DEG, 117.0 * DEG)
    receiving: tuple[float, float] = (0.0, 18.0 * DEG)
    receiving_point: float = 9.0 * DEG


def band_window(extreme: np.ndarray, inside: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The contiguous run of ``inside`` samples around each design's extreme sample.

    The run is bounded by the nearest outside sample on each side, taken on the circle, so it
    may straddle theta3 = 0 and be up to M - 1 samples long; if every sample is inside, the run
    is one whole revolution centred on the extreme.

    Parameters
    ----------
    extreme : int array (N,)
        Sample index of the lowest (or highest) point. [-]
    inside : bool array (N, M)
        Samples within the band. [-]

    Returns
    -------
    idx : int array (N, 2M - 1)
        Unwrapped sample indices extreme - (M - 1) .. extreme + (M - 1) (take ``idx % M`` to read
        a cycle array; ``idx // M`` counts revolutions from the sampled one). [-]
    window : bool array (N, 2M - 1)
        True on the contiguous run j1..j2 (or k1..k2) that contains the extreme. [-]
    """
    N, M = inside.shape
    k = np.arange(-(M - 1), M)
    idx = extreme[:, None] + k[None, :]
    m = np.take_along_axis(inside, idx % M, axis=1)
    out_left = ~m[:, : M - 1][:, ::-1]  # offsets -1, -2, ..., -(M - 1)
    out_right = ~m[:, M:]  # offsets +1, ..., M - 1
    everywhere = ~out_right.any(axis=1)
    n_left = np.where(everywhere, M // 2, out_left.argmax(axis=1))
    n_right = np.where(everywhere, M - 1 - M // 2, out_right.argmax(axis=1))
    window = (k >= -n_left[:, None]) & (k <= n_right[:, None])
    return idx, window


def absolute_x(kin: Kinematics, idx: np.ndarray) -> np.ndarray:
    """X_P at unwrapped sample indices, continued across revolutions (one plant spacing each). [mm]"""
    M = kin.P.shape[1]
    return np.take_along_axis(kin.X_P, idx % M, axis=1) - kin.spacing * (idx // M)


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


def crank_window(theta3: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """Samples whose crank angle lies in [lo, hi], taken on the circle (lo > hi wraps). [-]"""
    lo, hi = window
    span = (hi - lo) % (2.0 * np.pi)
    return ((theta3 - lo) % (2.0 * np.pi)) <= span + 1e-12


def periodic_interp(values: np.ndarray, angle: float) -> np.ndarray:
    """Linear interpolation of (N, M) cycle samples at one crank angle. [unit of values]"""
    M = values.shape[1]
    pos = (angle % (2.0 * np.pi)) / (2.0 * np.pi) * M
    i = int(np.floor(pos)) % M
    frac = pos - np.floor(pos)
    return (1.0 - frac) * values[:, i] + frac * values[:, (i + 1) % M]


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
    min(mu, pi - mu) over both dyads' transmission angles.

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
        g.append((goals.min_transmission - min_transmission(kin)) / (np.pi / 2.0))
    return np.stack(g, axis=1)


def min_transmission(kin: Kinematics) -> np.ndarray:
    """Smallest of min(mu, pi - mu) over the cycle and both dyads. [rad] (N,)"""
    per_dyad = [np.minimum(mu, np.pi - mu).min(axis=1) for mu in transmission(kin)]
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
    (sample index of a and b) [-], ``theta3_lowest``, ``theta3_highest`` [rad].
    """
    Y = kin.Y_P
    i_lo = Y.argmin(axis=1)
    i_hi = Y.argmax(axis=1)
    y_lo = Y.min(axis=1)
    y_hi = Y.max(axis=1)
    th10 = theta10_unwrapped(kin, 0.5 * (goals.theta10_min + goals.theta10_max))
    rows = np.arange(Y.shape[0])
    w1_lo, w1_hi = band_limits(kin, i_lo, Y <= (y_lo + goals.lower_band)[:, None])
    w2_lo, w2_hi = band_limits(kin, i_hi, Y >= (y_hi - goals.upper_band)[:, None])
    return {
        "H": y_hi - y_lo,
        "d1": w1_hi - w1_lo,
        "d2": w2_hi - w2_lo,
        "W1_x": np.stack([w1_lo, w1_hi], axis=1),
        "W2_x": np.stack([w2_lo, w2_hi], axis=1),
        "theta10_min": th10.min(axis=1),
        "theta10_max": th10.max(axis=1),
        "i_lowest": i_lo,
        "i_highest": i_hi,
        "theta3_lowest": kin.theta3[rows, i_lo],
        "theta3_highest": kin.theta3[rows, i_hi],
    }


def hole_width(kin: Kinematics, depth: float) -> np.ndarray:
    """Horizontal distance between the entry and exit crossings of the line ``depth`` above
    the lowest point (the hole the duckbill opens at that planting depth).

    The crossings are interpolated linearly between the samples on either side; resolve finer
    with more samples. NaN where the line does not cross the path on both sides.

    Parameters
    ----------
    depth : float
        Height of the line above the lowest point. [mm]

    Returns
    -------
    array (N,)
        [mm]
    """
    Y = kin.Y_P
    M = Y.shape[1]
    i_lo = Y.argmin(axis=1)
    level = Y.min(axis=1) + depth
    idx, window = band_window(i_lo, Y <= level[:, None])
    X = absolute_x(kin, idx)
    Yw = np.take_along_axis(Y, idx % M, axis=1)
    L = window.shape[1]
    first = window.argmax(axis=1)
    last = L - 1 - window[:, ::-1].argmax(axis=1)
    rows = np.arange(Y.shape[0])
    closed = (last - first) < M - 1  # a whole revolution inside: no crossing
    f0, l0 = np.maximum(first - 1, 0), np.minimum(last + 1, L - 1)

    def cross(i_out, i_in):
        y0, y1 = Yw[rows, i_out], Yw[rows, i_in]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (level - y0) / (y1 - y0)
        return X[rows, i_out] + u * (X[rows, i_in] - X[rows, i_out])

    width = np.abs(cross(l0, last) - cross(f0, first))
    return np.where(closed, width, np.nan)


def swing_angle(kin: Kinematics, stages: Stages = Stages()) -> np.ndarray:
    """The duckbill's swing angle psi = theta10 - theta10(c) over the cycle, c the best receiving
    point (``stages.receiving_point``), theta10 continued along the cycle. [rad] (N, M)"""
    th10 = np.unwrap(kin.theta10, axis=1)
    return th10 - periodic_interp(th10, stages.receiving_point)[:, None]


def stage_metrics(
    kin: Kinematics, path: dict[str, np.ndarray], stages: Stages = Stages()
) -> dict[str, np.ndarray]:
    """Swing angle, stage ranges and the state of P at the lowest point (paper section 4).

    The swing angle of the duckbill is psi = theta10 - theta10(c): its turn away from the
    attitude it has at the best receiving point c. With it the paper's statements of section 4
    can be compared: psi(c) = 0 by definition, and the paper reports psi = 0 at the lowest point
    a, 27.7 deg at the highest point b, -2.3..2.3 deg while planting and -2.4..2.2 deg while
    receiving.

    Returns a dict of (N,) arrays [rad, mm/s, mm/s^2]: ``psi_lowest``, ``psi_highest``,
    ``psi_planting_min``/``max``, ``psi_receiving_min``/``max``, ``VX_lowest``, ``VY_lowest``,
    ``AX_lowest``, ``AY_lowest``, ``mu_DEF_min``/``max``, ``mu_GHC_min``/``max``,
    ``mu_min`` (min(mu, pi - mu) over both dyads).
    """
    psi = swing_angle(kin, stages)
    rows = np.arange(psi.shape[0])
    i_lo, i_hi = path["i_lowest"], path["i_highest"]
    out = {"psi_lowest": psi[rows, i_lo], "psi_highest": psi[rows, i_hi]}
    for name, window in (("planting", stages.planting), ("receiving", stages.receiving)):
        inside = crank_window(kin.theta3, window)
        out[f"psi_{name}_min"] = np.where(inside, psi, np.inf).min(axis=1)
        out[f"psi_{name}_max"] = np.where(inside, psi, -np.inf).max(axis=1)
    out["VX_lowest"] = kin.VX_P[rows, i_lo]
    out["VY_lowest"] = kin.VY_P[rows, i_lo]
    out["AX_lowest"] = kin.aP.real[rows, i_lo]
    out["AY_lowest"] = kin.aP.imag[rows, i_lo]
    mu1, mu2 = transmission(kin)
    out["mu_DEF_min"], out["mu_DEF_max"] = mu1.min(axis=1), mu1.max(axis=1)
    out["mu_GHC_min"], out["mu_GHC_max"] = mu2.min(axis=1), mu2.max(axis=1)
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


@dataclass(frozen=True)
class Evaluation:
    """Objectives, constraints and metrics of N designs (arrays (N,) unless noted)."""

    x: np.ndarray  #: the designs, (N, 14) [mm, rad]
    F: np.ndarray  #: goal functions f1..f5, (N, 5) [mm, mm, mm, deg, deg]
    G: np.ndarray  #: constraints, (N, 4 or 5), <= 0 feasible [-]
    metrics: dict[str, np.ndarray]  #: path and stage metrics [mm, rad, mm/s, mm/s^2]
    kinematics: Kinematics

    @property
    def assemblable(self) -> np.ndarray:
        """True where both dyads close strictly over the whole cycle (g1..g4 < 0). [-]"""
        return np.all(self.G[:, :4] < 0, axis=1)


def evaluate(
    x: np.ndarray,
    mechanism: Mechanism = Mechanism(),
    goals: Goals = Goals(),
    samples: int = 360,
    stages: Stages | None = Stages(),
) -> Evaluation:
    """Evaluate N designs: kinematics over one revolution, metrics, f1..f5 and g.

    This is the readable reference path; ``study.kernel`` computes F and G faster and is tested
    against it.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    samples : int
        Crank samples over one revolution (paper: 360, one per degree). [-]
    stages : Stages or None
        Stage windows for the swing-angle metrics; None skips those metrics.
    """
    x = as_design_array(x)
    kin = solve(x, crank_grid(samples), mechanism)
    m = path_metrics(kin, goals)
    if stages is not None:
        m.update(stage_metrics(kin, m, stages))
    return Evaluation(x=x, F=objectives(m, goals), G=constraints(x, kin, goals), metrics=m, kinematics=kin)
