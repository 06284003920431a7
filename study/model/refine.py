"""The continuous path (issue 9): extremes and crossings of the path located between the crank
samples, which only bracket them.

Every quantity q(theta3) used here is smooth wherever both dyads close, and the closed form gives
it, with its first and second crank derivatives, at any crank angle (``Kinematics.at``). A local
extreme of the samples brackets a stationary point (refined by Newton's method on q' = 0 with the
analytic q''), a sign change of q - level brackets a crossing (refined by Newton's method on
q - level, safeguarded by bisection and inverse quadratic interpolation). Each refinement stays
inside its bracket and is never worse than the samples, so the result is finite for every
design, also where a dyad cannot close. ``study.model.metrics`` builds the path metrics on it.

Pure numpy; units: mm, rad, s.
"""

from __future__ import annotations

import numpy as np

from study.model.kinematics import Kinematics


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


# ---------------------------------------------------------------------------------------------
# The continuous path (issue 9): extremes and crossings located between the samples.
#
# Every quantity q(theta3) used below is smooth wherever both dyads close, and the closed form
# gives it, with its first and second crank derivatives, at any crank angle
# (``Kinematics.at``). The samples only bracket: a local extreme of the samples brackets a
# stationary point (refined by Newton's method on q' = 0 with the analytic q''), a sign change
# of q - level brackets a crossing (refined by Newton's method on q - level, safeguarded by
# bisection). Each refinement stays inside its bracket and is never worse than the samples, so
# the result is finite for every design, also where a dyad cannot close.
# ---------------------------------------------------------------------------------------------

#: Newton iterations at most, and the step [rad] below which a refinement has converged.
NEWTON_ITERATIONS, NEWTON_TOL = 16, 1e-12
#: A crossing of a level is found when the path is this close to it. [mm]
CROSSING_TOL = 1e-10
#: Newton steps are taken only where both dyads' margins (h/l)^2 are at least this: next to a
#: dead point the derivatives are not finite or not accurate, and the bracketing steps decide.
MARGIN_NEWTON = 1e-6
#: Next to a dead point (``MARGIN_NEWTON``) VX_P at the lowest point is the central difference
#: of X_P over +-VX_STEP [rad] of crank: the analytic velocity is not finite or not accurate there.
VX_STEP = 1e-4
#: A Newton step towards a stationary point shorter than this [rad] is the last; the value at
#: its end is the second-order Taylor value, exact to the step cubed (~1e-12 times q'').
TAYLOR_STEP = 1e-4
#: A Newton step towards a crossing shorter than this [rad] is the last, corrected to second
#: order (Chebyshev's method): the crossing is then exact to the step cubed (~1e-15 rad).
CROSSING_STEP = 1e-5


def newton_ok(k: Kinematics) -> np.ndarray:
    """Where the derivatives at these (K, 1) kinematics can be trusted for a Newton step. [-]"""
    return np.minimum(k.margin_DEF[:, 0], k.margin_GHC[:, 0]) >= MARGIN_NEWTON


def q_Y(k: Kinematics, ref: np.ndarray):
    """Y_P and its first two crank derivatives. [mm, mm/rad, mm/rad^2] (K,)"""
    w = k.omega
    return k.Y_P[:, 0], k.VY_P[:, 0] / w, k.aP.imag[:, 0] / (w * w)


def q_X(k: Kinematics, ref: np.ndarray):
    """X_P (continued across revolutions) and its first two crank derivatives. [mm, ...] (K,)"""
    w = k.omega
    return k.X_P[:, 0], k.VX_P[:, 0] / w, k.aP.real[:, 0] / (w * w)


def q_theta10(k: Kinematics, ref: np.ndarray):
    """theta10 on the turn nearest ``ref`` and its first two crank derivatives. [rad, -, 1/rad]"""
    w = k.omega
    raw = k.theta10[:, 0]
    th = raw + 2.0 * np.pi * np.round((ref - raw) / (2.0 * np.pi))
    return th, k.omega9[:, 0] / w, k.alpha9[:, 0] / (w * w)


def q_GC(k: Kinematics, ref: np.ndarray):
    """|GC| and its first two crank derivatives (C is fixed). [mm, mm/rad, mm/rad^2] (K,)"""
    w = k.omega
    d = (k.G - k.C)[:, 0]
    vG, aG = k.vG[:, 0], k.aG[:, 0]
    r = np.abs(d)
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = (d.conjugate() * vG).real / r
        r2 = ((vG * vG.conjugate()).real + (d.conjugate() * aG).real - r1 * r1) / r
    return r, r1 / w, r2 / (w * w)


def _newton_stationary(kin, rows, th, lo, hi, quantity, ref, sign):
    """Stationary points q'(theta) = 0 by Newton's method, kept inside [lo, hi].

    ``sign`` +1 looks for minima (q'' > 0), -1 for maxima. An iteration that would leave the
    bracket, meet the wrong curvature or a non-finite value, or start next to a dead point
    (``MARGIN_NEWTON``), stops at the last angle evaluated. A step shorter than
    ``TAYLOR_STEP`` is the last: q there is q - q'^2 / (2 q'') (exact to the step cubed).
    Returns the angles [rad] and q there. (K,) each
    """
    th = np.array(th, dtype=np.float64)
    val = np.full(rows.size, np.nan)
    active = np.arange(rows.size)
    for _ in range(NEWTON_ITERATIONS):
        if active.size == 0:
            break
        k = kin.at(rows[active], th[active])
        q, q1, q2 = quantity(k, ref[active])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = q1 / q2
        new = th[active] - step
        ok = np.isfinite(new) & (sign[active] * q2 > 0) & (new >= lo[active]) & (new <= hi[active])
        ok &= newton_ok(k)
        small = ok & (np.abs(step) <= TAYLOR_STEP)
        val[active] = np.where(ok, q - 0.5 * q1 * step, q)
        th[active] = np.where(ok, new, th[active])
        active = active[ok & ~small]
    if active.size:
        val[active] = quantity(kin.at(rows[active], th[active]), ref[active])[0]
    return th, val


def _iqi(t0, t1, t2, f0, f1, f2):
    """Inverse quadratic interpolation: the root of the parabola t(f) through three points."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return (
            t0 * f1 * f2 / ((f0 - f1) * (f0 - f2))
            + t1 * f0 * f2 / ((f1 - f0) * (f1 - f2))
            + t2 * f0 * f1 / ((f2 - f0) * (f2 - f1))
        )


def _newton_crossing(kin, rows, a, b, fa, fb, level, t2=None, f2=None):
    """Crossings Y_P(theta) = level in [a, b], where Y_P - level changes sign (fa, fb: its
    values at a and b), and X_P there.

    Newton's method, and where a Newton step would leave the bracket or start next to a dead
    point (``MARGIN_NEWTON``) an Illinois step of false position; the bracket shrinks every
    iteration. Stops when |Y_P - level| <= ``CROSSING_TOL``, the bracket is narrower than
    ``NEWTON_TOL``, or a Newton step is shorter than ``TAYLOR_STEP`` (then X_P at its end is
    the second-order Taylor value, exact to the step cubed). The first guess is the inverse
    quadratic interpolation through (a, fa), (b, fb) and a third sample (t2, f2), else false
    position. -> angles [rad], X_P [mm] (K,)"""
    a, b, fa, fb = (np.array(v, dtype=np.float64) for v in (a, b, fa, fb))
    with np.errstate(divide="ignore", invalid="ignore"):
        th = (a * fb - b * fa) / (fb - fa)
    if t2 is not None:
        q = _iqi(a, b, t2, fa, fb, f2)
        th = np.where(np.isfinite(q) & (q > np.minimum(a, b)) & (q < np.maximum(a, b)), q, th)
    th = np.where(np.isfinite(th), th, 0.5 * (a + b))
    xval = np.full(rows.size, np.nan)
    side = np.zeros(rows.size)
    active = np.arange(rows.size)
    for _ in range(4 * NEWTON_ITERATIONS):
        if active.size == 0:
            break
        k = kin.at(rows[active], th[active])
        q, q1, q2 = q_Y(k, level[active])
        x, x1, x2 = q_X(k, level[active])
        f = q - level[active]
        t, A, B, FA, FB, sd = th[active], a[active], b[active], fa[active], fb[active], side[active]
        left = np.sign(f) == np.sign(FA)
        FB = np.where(left & (sd == 1), 0.5 * FB, FB)  # Illinois: the end kept twice is halved
        FA = np.where(~left & (sd == -1), 0.5 * FA, FA)
        A, FA = np.where(left, t, A), np.where(left, f, FA)
        B, FB = np.where(left, B, t), np.where(left, FB, f)
        sd = np.where(left, 1.0, -1.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - f / q1
            falsi = (A * FB - B * FA) / (FB - FA)
        lo, hi = np.minimum(A, B), np.maximum(A, B)
        use = np.isfinite(newton) & (newton > lo) & (newton < hi) & newton_ok(k)
        new = np.where(use, newton, falsi)
        new = np.where(np.isfinite(new) & (new >= lo) & (new <= hi), new, 0.5 * (lo + hi))
        exact = (np.abs(f) <= CROSSING_TOL) | (hi - lo <= NEWTON_TOL)
        with np.errstate(divide="ignore", invalid="ignore"):
            dt = (newton - t) * (1.0 + 0.5 * (q2 / q1) * (newton - t))  # Chebyshev
        taylor = ~exact & use & (np.abs(newton - t) <= CROSSING_STEP) & np.isfinite(dt)
        new = np.where(taylor, t + dt, new)
        th[active] = np.where(exact, t, new)
        xval[active] = np.where(exact, x, np.where(taylor, x + dt * (x1 + 0.5 * dt * x2), np.nan))
        a[active], b[active], fa[active], fb[active], side[active] = A, B, FA, FB, sd
        active = active[~(exact | taylor)]
    if active.size:
        xval[active] = q_X(kin.at(rows[active], th[active]), None)[0]
    return th, xval


def _vertex(t0, t1, t2, v0, v1, v2):
    """Abscissa of the parabola's vertex through three points; t1 where it is not defined."""
    with np.errstate(divide="ignore", invalid="ignore"):
        num = (t1 - t0) ** 2 * (v1 - v2) - (t1 - t2) ** 2 * (v1 - v0)
        den = (t1 - t0) * (v1 - v2) - (t1 - t2) * (v1 - v0)
        t = t1 - 0.5 * num / den
    return np.where(np.isfinite(t) & (t >= t0) & (t <= t2), t, t1)


def _extremes(kin, T, V, valid, quantity, pick=None, rows=None):
    """Smallest and largest value of a crank function over the continuous interval spanned by
    the valid slots of T (crank angles, increasing, contiguous) with values V.

    Every interior slot that is a local extreme of its neighbours brackets a stationary point,
    which is refined unless it cannot reach the extreme of the slots: a smooth function gains
    at most an eighth of its second difference between samples, so a local extreme further than
    the sum of its differences to its neighbours from the extreme slot is skipped. The extreme
    is taken over the refined values and every slot (the end slots hold the interval's ends),
    or the slots ``pick`` only. ``rows``: the designs of the arrays' rows (default all).
    Returns ``(vmin, tmin, smin), (vmax, tmax, smax)``: values, crank angles [rad] and the slot
    of each. (N,) each
    """
    N, S = V.shape
    pick = valid if pick is None else pick
    inner = valid[:, :-2] & valid[:, 1:-1] & valid[:, 2:]
    Vl, Vc, Vr = V[:, :-2], V[:, 1:-1], V[:, 2:]
    flat = (Vc == Vl) & (Vc == Vr)
    reach = np.abs(Vl - Vc) + np.abs(Vr - Vc)
    best_min = np.where(pick, V, np.inf).min(axis=1)[:, None]
    best_max = np.where(pick, V, -np.inf).max(axis=1)[:, None]
    is_min = inner & (Vc <= Vl) & (Vc <= Vr) & ~flat & (Vc - best_min <= reach)
    is_max = inner & (Vc >= Vl) & (Vc >= Vr) & ~flat & (best_max - Vc <= reach)
    R, RT = V.copy(), T.copy()
    for cand, sign in ((is_min, 1.0), (is_max, -1.0)):
        n, s = np.nonzero(cand)
        if n.size == 0:
            continue
        t0, t1, t2 = T[n, s], T[n, s + 1], T[n, s + 2]
        start = _vertex(t0, t1, t2, V[n, s], V[n, s + 1], V[n, s + 2])
        design = n if rows is None else rows[n]
        th, q = _newton_stationary(kin, design, start, t0, t2, quantity, V[n, s + 1], np.full(n.size, sign))
        better = np.isfinite(q) & (sign * q < sign * V[n, s + 1])
        R[n[better], s[better] + 1] = q[better]
        RT[n[better], s[better] + 1] = th[better]
    rows = np.arange(N)
    smin = np.where(pick, R, np.inf).argmin(axis=1)
    smax = np.where(pick, R, -np.inf).argmax(axis=1)
    return (R[rows, smin], RT[rows, smin], smin), (R[rows, smax], RT[rows, smax], smax)


def _cycle_slots(kin: Kinematics, values: np.ndarray, winding: np.ndarray | None = None):
    """Slots of one whole periodic revolution: samples -1..M (unwrapped), so that every sample
    0..M-1 has both neighbours. ``winding``: turns [-] a non-periodic angle adds per
    revolution. -> T [rad], V, valid, pick (the samples 0..M-1 only), idx (unwrapped sample
    index). (N, M + 2) each"""
    N, M = values.shape
    idx = np.broadcast_to(np.arange(-1, M + 1), (N, M + 2))
    V = values[:, idx[0] % M] + (0.0 if winding is None else 2.0 * np.pi * winding[:, None] * (idx // M))
    pick = np.ones((N, M + 2), dtype=bool)
    pick[:, [0, -1]] = False
    return idx * (2.0 * np.pi / M), V, np.ones((N, M + 2), dtype=bool), pick, idx


def cycle_extremes(kin: Kinematics, values: np.ndarray, quantity, winding: np.ndarray | None = None):
    """Continuous smallest and largest value over one revolution of a periodic crank function
    sampled on ``crank_grid`` as ``values`` (N, M).

    Returns ``(vmin, theta_min, j_min), (vmax, theta_max, j_max)``: values, crank angles in
    [0, 2 pi) [rad] and the sample index next to each [-]. (N,) each
    """
    M = values.shape[1]
    T, V, valid, pick, idx = _cycle_slots(kin, values, winding)
    out = []
    rows = np.arange(values.shape[0])
    for v, t, s in _extremes(kin, T, V, valid, quantity, pick):
        out.append((v, t % (2.0 * np.pi), idx[rows, s] % M))
    return tuple(out)


def run_slots(kin: Kinematics, j0: np.ndarray, level: np.ndarray, below: bool, rows=None):
    """The contiguous run of samples around j0 on the side ``below`` (or above) ``level``,
    its ends located on the continuous path.

    Returns T [rad] (unwrapped crank angles: the two end slots hold the crossings), valid (the
    run and its two ends), idx (unwrapped sample indices), first, last (slots of the run's
    first and last sample) and ``everywhere`` (no crossing: the run is one revolution, its
    end slots are samples). (N, 2M - 1) arrays and (N,) ones. ``rows``: only these designs
    (then j0 and level are theirs and the arrays have one row per entry of ``rows``).
    """
    rows = np.arange(kin.P.shape[0]) if rows is None else rows
    Y = kin.Y_P[rows]
    N, M = Y.shape
    inside = Y <= level[:, None] if below else Y >= level[:, None]
    idx, window = band_window(j0, inside)
    L = window.shape[1]
    first = window.argmax(axis=1)
    last = L - 1 - window[:, ::-1].argmax(axis=1)
    everywhere = (last - first) >= M - 1
    h = 2.0 * np.pi / M
    T = idx * h
    ends_x = np.full((N, 2), np.nan)
    n = np.flatnonzero(~everywhere)
    if n.size:
        Yw = np.take_along_axis(Y, idx % M, axis=1)
        for e, (s_out, s_in) in enumerate(((first[n] - 1, first[n]), (last[n] + 1, last[n]))):
            lv = level[n]
            j3 = (idx[n, s_in] + (s_in - s_out)) % M  # the next sample inwards, for the first guess
            T[n, s_out], ends_x[n, e] = _newton_crossing(
                kin, rows[n], T[n, s_out], T[n, s_in], Yw[n, s_out] - lv, Yw[n, s_in] - lv, lv,
                2.0 * T[n, s_in] - T[n, s_out], Y[n, j3] - lv,
            )  # fmt: skip
    slot = np.arange(L)[None, :]
    lo = np.where(everywhere, first, first - 1)
    valid = (slot >= lo[:, None]) & (slot <= (last + 1)[:, None])
    return T, valid, idx, first, last, everywhere, ends_x


def band_continuous(kin: Kinematics, j0: np.ndarray, theta0: np.ndarray, level: np.ndarray, below: bool):
    """Horizontal sides of the rectangle W1 (``below``) or W2 on the continuous path.

    The band is the contiguous stretch of the path around the extreme near sample j0 on the
    inner side of ``level``; its ends are the crossings of ``level``, and its horizontal
    extremes are taken at the ends or where VX_P = 0 between them. Where the whole path lies
    inside the band (no crossing) the band is the revolution centred on the extreme at crank
    angle ``theta0``.

    Returns
    -------
    lo, hi : arrays (N,)
        Smallest and largest X_P over the band. [mm]
    ends : array (N, 2)
        Crank angles of the band's ends (unwrapped: the left end may be negative). [rad]
    """
    N, M = kin.Y_P.shape
    T, valid, idx, first, last, everywhere, ends_x = run_slots(kin, j0, level, below)
    V = absolute_x(kin, idx)
    rows = np.arange(N)
    n = np.flatnonzero(~everywhere)
    for e, s in enumerate((first[n] - 1, last[n] + 1)):
        V[n, s] = ends_x[n, e]
    (lo, _, _), (hi, _, _) = _extremes(kin, T, V, valid, q_X)
    ends = np.stack([T[rows, first - 1], T[rows, last + 1]], axis=1)
    e = np.flatnonzero(everywhere)
    if e.size:
        ends[e, 0], ends[e, 1] = theta0[e] - np.pi, theta0[e] + np.pi
        lo[e], hi[e] = window_x(kin, e, ends[e, 0], ends[e, 1])
    return lo, hi, ends


def theta10_winding(kin: Kinematics, th: np.ndarray) -> np.ndarray:
    """Whole turns the unwrapped theta10 ``th`` (N, M) gains over one revolution. [-] (N,)"""
    raw = kin.theta10
    last_step = (raw[:, 0] - raw[:, -1] + np.pi) % (2.0 * np.pi) - np.pi
    return np.round((th[:, -1] + last_step - th[:, 0]) / (2.0 * np.pi))


def _theta10_samples(th: np.ndarray, winding: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Unwrapped theta10 at unwrapped sample indices (continued by ``winding`` turns). [rad]"""
    M = th.shape[1]
    return np.take_along_axis(th, idx % M, axis=1) + 2.0 * np.pi * winding[:, None] * (idx // M)


def theta10_at(kin: Kinematics, th: np.ndarray, winding: np.ndarray, theta3: np.ndarray) -> np.ndarray:
    """theta10 at one crank angle per design (any turn), on the unwrapped branch of ``th``. [rad]"""
    M = th.shape[1]
    j = np.floor(theta3 / (2.0 * np.pi / M)).astype(np.int64)
    ref = _theta10_samples(th, winding, j[:, None])[:, 0]
    return q_theta10(kin.at(np.arange(th.shape[0]), theta3), ref)[0]


def _window_slots(M: int, lo: np.ndarray, hi: np.ndarray):
    """Slots of the crank window [lo, hi] (per design, any turn, lo <= hi < lo + 2 pi): slot 0
    holds lo, slots 1..cnt the samples strictly inside, slot cnt + 1 holds hi.
    -> T [rad], idx (unwrapped sample index of each slot), valid, cnt. (N, S) and (N,)"""
    h = 2.0 * np.pi / M
    jf = np.floor(lo / h).astype(np.int64) + 1
    jl = np.ceil(hi / h).astype(np.int64) - 1
    cnt = np.maximum(jl - jf + 1, 0)
    slot = np.arange(int(cnt.max()) + 2)[None, :]
    idx = jf[:, None] - 1 + slot
    T = idx * h
    rows = np.arange(lo.size)
    T[:, 0] = lo
    T[rows, cnt + 1] = hi
    return T, idx, slot <= (cnt + 1)[:, None], cnt


def window_theta10(kin, th, winding, lo, hi):
    """Continuous extremes of theta10 over the crank window [lo, hi] (per design, any turn,
    lo <= hi < lo + 2 pi): the window's ends evaluated on the closed form, stationary points
    between samples refined. [rad] -> (min, max), (N,) each"""
    N, M = th.shape
    T, idx, valid, cnt = _window_slots(M, lo, hi)
    V = _theta10_samples(th, winding, idx)
    rows = np.arange(N)
    for s in (np.zeros(N, dtype=np.int64), cnt + 1):
        ref = V[rows, np.maximum(s - 1, 0)]
        V[rows, s] = q_theta10(kin.at(rows, T[rows, s]), ref)[0]
    (vmin, _, _), (vmax, _, _) = _extremes(kin, T, V, valid, q_theta10)
    return vmin, vmax


def window_x(kin: Kinematics, rows: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Continuous extremes of the absolute X_P over the crank window [lo, hi] of the designs
    ``rows`` (any turn). [mm] -> (min, max), (K,) each"""
    M = kin.P.shape[1]
    T, idx, valid, cnt = _window_slots(M, lo, hi)
    Xs = kin.X_P[rows]
    V = np.take_along_axis(Xs, idx % M, axis=1) - kin.spacing * (idx // M)
    k = np.arange(rows.size)
    for s in (np.zeros(rows.size, dtype=np.int64), cnt + 1):
        V[k, s] = kin.at(rows, T[k, s]).X_P[:, 0]
    (vmin, _, _), (vmax, _, _) = _extremes(kin, T, V, valid, q_X, rows=rows)
    return vmin, vmax
