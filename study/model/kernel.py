"""Fast evaluation of f1..f5 and g1..g4 (g5): a compiled (numba) twin of the reference path.

The readable reference is ``study.model.metrics.evaluate``; this module computes the same objectives
and constraints with the continuous definition of the path metrics (``Goals.bands =
"continuous"``; the paper's sampled definition lives in the reference only): the same assembly
mode, the same brackets on the samples, the same Newton and Illinois refinements on the closed
form between them, the same wrap-around and theta10 unwrapping. It is tested against the
reference to 1e-9 relative (``tests/test_kernel.py``). It computes the rest of the stage metrics
only on request (``evaluate_fg(..., rows_out=...)``: the stored rows, ``study.results.rows``,
tested against the reference in ``tests/test_rows.py``) and shares the crank's cos/sin over all
designs. Designs run in parallel over the machine's cores (numba ``prange``); the compiled code is
cached on disk, so only the first call on a machine pays for compilation.

Units as in the core: mm, rad, s; f4 and f5 in degrees.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from study.model.columns import DRIVE_LOADS
from study.model.compiled import JIT as _JIT
from study.model.compiled import (
    at_angle,
    false_position,
    illinois,
    loop,
    loop_positions,
    params,
    same_sign,
)
from study.model.dynamics import MassModel
from study.model.hole import HOLE_DEPTH_TOL, HOLE_DEPTHS, hole_depth_nodes
from study.model.kernel_dynamics import DYNAMICS_METRICS, dynamics_metrics
from study.model.kinematics import Mechanism, as_design_array, crank_grid, plant_spacing
from study.model.metrics import (
    Acceptance,
    Goals,
    Stages,
    acceptance_margins,
    acute_transmission,
    check_bands,
    drive_margin,
)
from study.model.refine import (
    CROSSING_STEP,
    CROSSING_TOL,
    MARGIN_NEWTON,
    NEWTON_ITERATIONS,
    NEWTON_TOL,
    TAYLOR_STEP,
    VX_STEP,
)

_TWO_PI = 2.0 * math.pi
_acute = nb.njit(inline="always", **_JIT)(acute_transmission)
_margins = nb.njit(**_JIT)(acceptance_margins)

#: the floating-point flags of every compiled function: none (strict IEEE arithmetic). numba applies
#: fastmath flags per compiled context: a helper inlined into one caller and loaded from the cache
#: into another rounded differently (LLVM contracts a*b+c into an FMA where the context allows it,
#: only on CPUs that have one), so the same seeds gave other archives with the compile history and
#: NUMBA_CPU_NAME (docs/decisions.md, "Reproducibility"). Without flags every operation rounds as
#: written, in every context and for every CPU numba generates code for; tests check every
#: dispatcher of the package
FASTMATH = False

# quantities of the crank angle refined between samples (``metrics._q_*``)
_Y, _X, _TH10, _GC = 0, 1, 2, 3


# Cephes atan: rational approximation on |t| <= 0.66 (relative error ~1e-16), see below.
_P = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
      -1.228866684490136173410e2, -6.485021904942025371773e1)  # fmt: skip
_Q = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
      4.853903996359136964868e2, 1.945506571482613964425e2)  # fmt: skip
_MOREBITS = 6.123233995736765886130e-17


@nb.njit(inline="always", **_JIT)
def _atan2(y, x):
    """atan2 without a libm call, branch-light so that loops over it vectorise.

    The octant reduction keeps t = min/max of |x|, |y| in [0, 1]; t > 0.66 is mapped to
    (t - 1) / (t + 1) about pi/4 (Cephes ``atan``). Agrees with math.atan2 to a few ulp.
    """
    ax = abs(x)
    ay = abs(y)
    big = max(ax, ay)
    t = min(ax, ay) / big if big > 0.0 else 0.0
    mid = t > 0.66
    u = (t - 1.0) / (t + 1.0) if mid else t
    z = u * u
    p = (((_P[0] * z + _P[1]) * z + _P[2]) * z + _P[3]) * z + _P[4]
    q = ((((z + _Q[0]) * z + _Q[1]) * z + _Q[2]) * z + _Q[3]) * z + _Q[4]
    r = u + u * (z * p / q)
    r = r + (0.25 * math.pi + 0.5 * _MOREBITS) if mid else r
    r = 0.5 * math.pi - r if ay > ax else r
    r = math.pi - r if x < 0.0 else r
    return -r if y < 0.0 else r


@nb.njit(inline="always", **_JIT)
def _parabolic(ym, y0, yp, sign):
    curv = ym - 2.0 * y0 + yp
    if sign * curv > 0:
        vertex = y0 - (yp - ym) ** 2 / (8.0 * curv)
        if math.isfinite(vertex):
            return min(y0, vertex) if sign > 0 else max(y0, vertex)
    return y0


# ------------------------------------------------------------------------------------------
# The closed form at one crank angle (``kinematics.solve`` for one design and one angle)
# ------------------------------------------------------------------------------------------


@nb.njit(**_JIT)
def _state(prm, th):
    """Positions, velocities and accelerations of G and P and the duckbill's rates at crank
    angle th (``compiled.loop``), and whether a Newton step may trust them (both dyads' margins
    at least ``MARGIN_NEWTON``). ``prm``: the design's parameters (``compiled.params``)."""
    s = loop(prm, at_angle(th))
    return s.P, s.vP, s.aP, s.G, s.vG, s.aG, s.GP, s.w9, s.a9, min(s.m1, s.m2) >= MARGIN_NEWTON


@nb.njit(**_JIT)
def _closes(prm, th):
    """Whether both dyads close strictly at crank angle th (``Kinematics.assembled``). [-]"""
    s = loop_positions(prm, at_angle(th))
    return s.m1 > 0.0 and s.m2 > 0.0


@nb.njit(**_JIT)
def _q(prm, th, kind, ref):
    """A crank function, its first two crank derivatives at th (``metrics._q_*``) and whether
    they can be trusted for a Newton step (``metrics.newton_ok``)."""
    P, vP, aP, G, vG, aG, GP, w9, a9, ok = _state(prm, th)
    w, v = prm[16], prm[19]
    if kind == _Y:
        return P.imag, vP.imag / w, aP.imag / (w * w), ok
    if kind == _X:
        return P.real - v * (th / w), (vP.real - v) / w, aP.real / (w * w), ok
    if kind == _TH10:
        raw = math.atan2(GP.imag, GP.real)
        return raw + _TWO_PI * np.rint((ref - raw) / _TWO_PI), w9 / w, a9 / (w * w), ok
    d = G - complex(prm[2], prm[3])
    r = abs(d)
    r1 = (d.real * vG.real + d.imag * vG.imag) / r
    r2 = (vG.real * vG.real + vG.imag * vG.imag + d.real * aG.real + d.imag * aG.imag - r1 * r1) / r
    return r, r1 / w, r2 / (w * w), ok


@nb.njit(**_JIT)
def _x_at(prm, th):
    return _q(prm, th, _X, 0.0)[0]


@nb.njit(**_JIT)
def _vertex(t0, t1, t2, v0, v1, v2):
    num = (t1 - t0) ** 2 * (v1 - v2) - (t1 - t2) ** 2 * (v1 - v0)
    den = (t1 - t0) * (v1 - v2) - (t1 - t2) * (v1 - v0)
    t = t1 - 0.5 * num / den
    if math.isfinite(t) and t >= t0 and t <= t2:
        return t
    return t1


@nb.njit(**_JIT)
def _stationary(prm, t0, t1, t2, v0, v1, v2, kind, sign):
    """Newton on q' = 0 inside [t0, t2] from the parabola's vertex (``metrics._newton_stationary``).
    -> angle [rad], q there"""
    th = _vertex(t0, t1, t2, v0, v1, v2)
    for _ in range(NEWTON_ITERATIONS):
        q, q1, q2, ok = _q(prm, th, kind, v1)
        step = q1 / q2
        new = th - step
        if not (ok and math.isfinite(new) and sign * q2 > 0 and new >= t0 and new <= t2):
            return th, q
        if abs(step) <= TAYLOR_STEP:
            return new, q - 0.5 * q1 * step
        th = new
    return th, _q(prm, th, kind, v1)[0]


@nb.njit(**_JIT)
def _crossing(prm, a, b, fa, fb, level, t2, f2):
    """Crossing Y_P = level in [a, b] and X_P there (``metrics._newton_crossing``). [rad, mm]"""
    th = false_position(a, fa, b, fb)
    q = (
        a * fb * f2 / ((fa - fb) * (fa - f2))
        + b * fa * f2 / ((fb - fa) * (fb - f2))
        + t2 * fa * fb / ((f2 - fa) * (f2 - fb))
    )
    if math.isfinite(q) and q > min(a, b) and q < max(a, b):
        th = q
    if not math.isfinite(th):
        th = 0.5 * (a + b)
    side = 0
    for _ in range(4 * NEWTON_ITERATIONS):
        P, vP, aP, _, _, _, _, _, _, ok = _state(prm, th)
        w, v = prm[16], prm[19]
        f, q1, q2 = P.imag - level, vP.imag / w, aP.imag / (w * w)
        x, x1, x2 = P.real - v * (th / w), (vP.real - v) / w, aP.real / (w * w)
        a, fa, b, fb, side = illinois(a, fa, b, fb, side, th, f, same_sign(f, fa))
        newton = th - f / q1
        falsi = false_position(a, fa, b, fb)
        lo, hi = min(a, b), max(a, b)
        use = ok and math.isfinite(newton) and newton > lo and newton < hi
        new = newton if use else falsi
        if not (math.isfinite(new) and new >= lo and new <= hi):
            new = 0.5 * (lo + hi)
        if abs(f) <= CROSSING_TOL or hi - lo <= NEWTON_TOL:
            return th, x
        dt = (newton - th) * (1.0 + 0.5 * (q2 / q1) * (newton - th))  # Chebyshev
        if use and abs(newton - th) <= CROSSING_STEP and math.isfinite(dt):
            return th + dt, x + dt * (x1 + 0.5 * dt * x2)
        th = new
    return th, _x_at(prm, th)


@nb.njit(**_JIT)
def _slot_extremes(prm, T, V, s0, s1, kind, ends):
    """Smallest and largest value over the slots s0..s1 (``metrics._extremes``): interior local
    extremes refined; the end slots count if ``ends``. -> vmin, tmin, smin, vmax, tmax, smax"""
    vmin, tmin, vmax, tmax = math.inf, 0.0, -math.inf, 0.0
    smin, smax = s0, s0
    best_min, best_max = math.inf, -math.inf
    p0, p1 = (s0, s1) if ends else (s0 + 1, s1 - 1)
    for s in range(p0, p1 + 1):
        best_min = min(best_min, V[s])
        best_max = max(best_max, V[s])
    for s in range(p0, p1 + 1):
        val, t = V[s], T[s]
        if s > s0 and s < s1:
            vl, vc, vr = V[s - 1], V[s], V[s + 1]
            reach = abs(vl - vc) + abs(vr - vc)
            if not (vc == vl and vc == vr):
                if vc <= vl and vc <= vr and vc - best_min <= reach:
                    th, q = _stationary(prm, T[s - 1], T[s], T[s + 1], vl, vc, vr, kind, 1.0)
                    if math.isfinite(q) and q < vc:
                        val, t = q, th
                elif vc >= vl and vc >= vr and best_max - vc <= reach:
                    th, q = _stationary(prm, T[s - 1], T[s], T[s + 1], vl, vc, vr, kind, -1.0)
                    if math.isfinite(q) and q > vc:
                        val, t = q, th
        if val < vmin:
            vmin, tmin, smin = val, t, s
        if val > vmax:
            vmax, tmax, smax = val, t, s
    return vmin, tmin, smin, vmax, tmax, smax


@nb.njit(**_JIT)
def _cycle_extremes(prm, values, wind, kind, T, V):
    """Continuous extremes over one revolution (``metrics.cycle_extremes``); T, V: work arrays
    of M + 2 slots. -> vmin, tmin, jmin, vmax, tmax, jmax"""
    M = values.shape[0]
    h = _TWO_PI / M
    for s in range(M + 2):
        T[s] = (s - 1) * h
    for j in range(M):
        V[j + 1] = values[j]
    V[0] = values[M - 1] - _TWO_PI * wind
    V[M + 1] = values[0] + _TWO_PI * wind
    vmin, tmin, smin, vmax, tmax, smax = _slot_extremes(prm, T, V, 0, M + 1, kind, False)
    return vmin, tmin % _TWO_PI, (smin - 1) % M, vmax, tmax % _TWO_PI, (smax - 1) % M


@nb.njit(**_JIT)
def _run(Y, j0, level, below):
    """Offsets of the nearest samples outside the band on each side of j0 (``band_window``);
    (-1, -1) if every sample is inside."""
    M = Y.shape[0]
    n_left = -1
    for k in range(1, M):
        y = Y[(j0 - k) % M]
        if (y > level) if below else (y < level):
            n_left = k - 1
            break
    if n_left < 0:
        return -1, -1
    n_right = 0
    for k in range(1, M):
        y = Y[(j0 + k) % M]
        if (y > level) if below else (y < level):
            n_right = k - 1
            break
    return n_left, n_right


@nb.njit(**_JIT)
def _edges(prm, Y, j0, level, below, n_left, n_right):
    """Crank angles [rad] and X_P [mm] of the band's two crossings of ``level`` around j0."""
    M = Y.shape[0]
    h = _TWO_PI / M
    jo, ji = j0 - n_left - 1, j0 - n_left
    t_in, x_in = _crossing(
        prm, jo * h, ji * h, Y[jo % M] - level, Y[ji % M] - level, level,
        2.0 * (ji * h) - jo * h, Y[(2 * ji - jo) % M] - level,
    )  # fmt: skip
    jo, ji = j0 + n_right + 1, j0 + n_right
    t_out, x_out = _crossing(
        prm, jo * h, ji * h, Y[jo % M] - level, Y[ji % M] - level, level,
        2.0 * (ji * h) - jo * h, Y[(2 * ji - jo) % M] - level,
    )  # fmt: skip
    return t_in, x_in, t_out, x_out


@nb.njit(**_JIT)
def _window_slots(M, lo, hi):
    """The first sample strictly inside the crank window [lo, hi] and how many there are (the
    slots of ``metrics._window_slots``). [-]"""
    h = _TWO_PI / M
    jf = int(math.floor(lo / h)) + 1
    jl = int(math.ceil(hi / h)) - 1
    return jf, max(jl - jf + 1, 0)


@nb.njit(**_JIT)
def _window_x(prm, X, spacing, lo, hi, T, V):
    """Extremes of the absolute X_P over the crank window [lo, hi] (``metrics.window_x``)."""
    jf, cnt = _window_slots(X.shape[0], lo, hi)
    T[0], V[0] = lo, _x_at(prm, lo)
    _fill_x(X, spacing, jf, cnt, T, V)
    T[cnt + 1], V[cnt + 1] = hi, _x_at(prm, hi)
    vmin, _, _, vmax, _, _ = _slot_extremes(prm, T, V, 0, cnt + 1, _X, True)
    return vmin, vmax


@nb.njit(**_JIT)
def _fill_x(X, spacing, j_first, count, T, V):
    """Slots 1..count: the samples j_first.. (unwrapped) of the absolute X_P, continued by one
    plant spacing per revolution (``metrics.absolute_x``)."""
    M = X.shape[0]
    h = _TWO_PI / M
    jm = j_first % M
    shift = spacing * (j_first // M)
    for s in range(1, count + 1):
        T[s] = (j_first + s - 1) * h
        V[s] = X[jm] - shift
        jm += 1
        if jm == M:
            jm = 0
            shift += spacing
    return


@nb.njit(**_JIT)
def _band(prm, Y, X, spacing, j0, t0, level, below, T, V):
    """Horizontal sides of W1 or W2 on the continuous path (``metrics.band_continuous``)."""
    n_left, n_right = _run(Y, j0, level, below)
    if n_left < 0:
        return _window_x(prm, X, spacing, t0 - math.pi, t0 + math.pi, T, V)
    t_in, x_in, t_out, x_out = _edges(prm, Y, j0, level, below, n_left, n_right)
    S = n_left + n_right + 3
    T[0], V[0] = t_in, x_in
    _fill_x(X, spacing, j0 - n_left, S - 2, T, V)
    T[S - 1], V[S - 1] = t_out, x_out
    vmin, _, _, vmax, _, _ = _slot_extremes(prm, T, V, 0, S - 1, _X, True)
    return vmin, vmax


@nb.njit(**_JIT)
def _mu(d, r0, r1):
    """``metrics.transmission_angle``: the angle opposite d, continued past the dead points."""
    c = (r0 * r0 + r1 * r1 - d * d) / (2.0 * r0 * r1)
    return math.acos(min(max(c, -1.0), 1.0)) - max(c - 1.0, 0.0) + max(-1.0 - c, 0.0)


@nb.njit(**_JIT)
def _theta10_sample(TH, wind, j):
    """Unwrapped theta10 at the unwrapped sample index j (``metrics._theta10_samples``). [rad]"""
    M = TH.shape[0]
    return TH[j % M] + _TWO_PI * wind * (j // M)


@nb.njit(**_JIT)
def _theta10_at(prm, TH, wind, th):
    """theta10 at crank angle th on the samples' branch (``metrics.theta10_at``). [rad]"""
    j = int(math.floor(th / (_TWO_PI / TH.shape[0])))
    return _q(prm, th, _TH10, _theta10_sample(TH, wind, j))[0]


@nb.njit(**_JIT)
def _window_theta10(prm, TH, wind, lo, hi, T, V):
    """Extremes of theta10 over the crank window [lo, hi] (``metrics.window_theta10``). [rad]"""
    h = _TWO_PI / TH.shape[0]
    jf, cnt = _window_slots(TH.shape[0], lo, hi)
    T[0], V[0] = lo, _q(prm, lo, _TH10, _theta10_sample(TH, wind, jf - 1))[0]
    for s in range(1, cnt + 1):
        j = jf + s - 1
        T[s] = j * h
        V[s] = _theta10_sample(TH, wind, j)
    T[cnt + 1], V[cnt + 1] = hi, _q(prm, hi, _TH10, V[cnt])[0]
    vmin, _, _, vmax, _, _ = _slot_extremes(prm, T, V, 0, cnt + 1, _TH10, True)
    return vmin, vmax


@nb.njit(**_JIT)
def _branches(prm, Y, j0, level, spacing):
    """Distance between the entry and exit branches at ``level`` and its derivative in the
    level (``metrics._branches``). [mm], [-]"""
    n_left, n_right = _run(Y, j0, level, True)
    if n_left < 0:
        return spacing, 0.0
    t_in, _, t_out, _ = _edges(prm, Y, j0, level, True, n_left, n_right)
    w, v = prm[16], prm[19]
    P1, vP1, _, _, _, _, _, _, _, _ = _state(prm, t_in)
    P2, vP2, _, _, _, _, _, _, _, _ = _state(prm, t_out)
    width = (P2.real - v * (t_out / w)) - (P1.real - v * (t_in / w))
    slope = (vP2.real - v) / vP2.imag - (vP1.real - v) / vP1.imag
    return width, slope if math.isfinite(slope) else 0.0


@nb.njit(**_JIT)
def _hole_width(prm, Y, j0, y_lo, nodes, spacing):
    """Largest |distance| between the branches over the depths ``nodes`` (``metrics.hole_width_max``). [mm]"""
    K = nodes.shape[0]
    W = np.empty(K)
    dW = np.empty(K)
    width = -1.0
    for i in range(K):
        W[i], dW[i] = _branches(prm, Y, j0, y_lo + nodes[i], spacing)
        if abs(W[i]) > width:
            width = abs(W[i])
    for i in range(K - 1):
        if not dW[i] * dW[i + 1] < 0:
            continue
        a, b, fa, fb = nodes[i], nodes[i + 1], dW[i], dW[i + 1]
        side = 0
        for _ in range(4 * NEWTON_ITERATIONS):
            hd = false_position(a, fa, b, fb)
            if not (math.isfinite(hd) and hd >= a and hd <= b):
                hd = 0.5 * (a + b)
            _, f = _branches(prm, Y, j0, y_lo + hd, spacing)
            a, fa, b, fb, side = illinois(a, fa, b, fb, side, hd, f, same_sign(f, fa))
            if not (b - a > HOLE_DEPTH_TOL and f != 0):
                break
        for he in (a, b):  # both ends: w may jump inside the bracket (metrics._illinois_depth)
            wv, _ = _branches(prm, Y, j0, y_lo + he, spacing)
            if abs(wv) > width:
                width = abs(wv)
    return width


@nb.njit(parallel=True, fastmath=FASTMATH, **_JIT)
def _evaluate(
    x,
    c3,
    s3,
    l10,
    v,
    omega,
    spacing,
    sE,
    sH,
    goals,
    with_mu,
    with_acc,
    with_rows,
    stage,
    limits,
    nodes,
    F,
    G,
    A,
):
    """The compiled body of :func:`evaluate_fg`: one parallel loop over the designs, writing F, G
    and A in place.

    Why one function: numba parallelises the loop over designs (``prange``) only within one
    function, and each design's scratch arrays (the cycle's samples) are allocated once per
    design inside it; the steps it runs in order (joint positions over the cycle, the path's
    extremes and bands, theta10, the transmission angles, the stage and acceptance metrics) are
    each a helper of this module, so what remains here is their sequence.
    """
    N = x.shape[0]
    M = c3.shape[0]
    dt = _TWO_PI / omega / M
    (height, lower_band, lower_width, upper_band, upper_width, th_max, th_min, mu_req) = goals
    centre = 0.5 * (th_min + th_max)
    for n in nb.prange(N):
        l1, l3, l4, l5, l6, l8, l9 = x[n, 0], x[n, 2], x[n, 3], x[n, 4], x[n, 5], x[n, 7], x[n, 8]
        ga = x[n, 13]
        prm = params(x, n, l10, omega, sE, sH, v, 1.0)
        cg, sg = math.cos(ga), math.sin(ga)
        X = np.empty(M)
        Y = np.empty(M)
        TH = np.empty(M)
        PX = np.empty(M)
        GC = np.empty(M)
        T = np.empty(2 * M + 2)
        V = np.empty(2 * M + 2)
        for i in range(M):  # the joints over the cycle (the closed form's positions)
            p = loop_positions(prm, complex(c3[i], s3[i]))
            X[i] = p.P.real - v * (i * dt)
            Y[i] = p.P.imag
            PX[i] = p.GP.real
            TH[i] = p.GP.imag
            GC[i] = p.dGC
        for i in range(M):  # a separate, branch-light loop: it vectorises
            TH[i] = _atan2(TH[i], PX[i])
        # lowest and highest points on the continuous path
        y_lo, t_lo, j_lo, y_hi, t_hi, j_hi = _cycle_extremes(prm, Y, 0.0, _Y, T, V)
        d1_lo, d1_hi = _band(prm, Y, X, spacing, j_lo, t_lo, y_lo + lower_band, True, T, V)
        d2_lo, d2_hi = _band(prm, Y, X, spacing, j_hi, t_hi, y_hi - upper_band, False, T, V)
        # theta10 unwrapped along the cycle (as numpy.unwrap), turn nearest the window centre
        raw0, raw_last = TH[0], TH[M - 1]
        corr = 0.0
        total = TH[0]
        prev = TH[0]
        for i in range(1, M):
            dd = TH[i] - prev
            prev = TH[i]
            ddmod = (dd + math.pi) % _TWO_PI - math.pi
            if ddmod == -math.pi and dd > 0:
                ddmod = math.pi
            if abs(dd) >= math.pi:
                corr += ddmod - dd
            TH[i] += corr
            total += TH[i]
        turns = np.rint((centre - total / M) / _TWO_PI)
        for i in range(M):
            TH[i] += _TWO_PI * turns
        last_step = (raw0 - raw_last + math.pi) % _TWO_PI - math.pi
        wind = np.rint((TH[M - 1] + last_step - TH[0]) / _TWO_PI)
        t_lo10, _, _, t_hi10, _, _ = _cycle_extremes(prm, TH, wind, _TH10, T, V)
        F[n, 0] = height - (y_hi - y_lo)
        F[n, 1] = (d1_hi - d1_lo) - lower_width
        F[n, 2] = upper_width - (d2_hi - d2_lo)
        F[n, 3] = (t_hi10 - th_max) * (180.0 / math.pi)
        F[n, 4] = (th_min - t_lo10) * (180.0 / math.pi)
        # constraints: dyad 1 exact over the continuous cycle, dyad 2 refined samples
        R = math.sqrt((l3 - l6 * cg) ** 2 + (l6 * sg) ** 2)
        df_min, df_max = abs(l1 - R), l1 + R
        i_gmin = 0
        i_gmax = 0
        for i in range(1, M):
            if GC[i] < GC[i_gmin]:
                i_gmin = i
            if GC[i] > GC[i_gmax]:
                i_gmax = i
        gmin = _parabolic(GC[(i_gmin - 1) % M], GC[i_gmin], GC[(i_gmin + 1) % M], 1.0)
        gmax = _parabolic(GC[(i_gmax - 1) % M], GC[i_gmax], GC[(i_gmax + 1) % M], -1.0)
        G[n, 0] = (abs(l4 - l5) - df_min) / (l4 + l5)
        G[n, 1] = (df_max - (l4 + l5)) / (l4 + l5)
        G[n, 2] = (abs(l8 - l9) - gmin) / (l8 + l9)
        G[n, 3] = (gmax - (l8 + l9)) / (l8 + l9)
        if not (with_mu or with_acc):
            continue
        # transmission angles: dyad 1 exact (|DF| range), dyad 2 from the refined |GC| extremes
        gc_lo, _, _, gc_hi, _, _ = _cycle_extremes(prm, GC, 0.0, _GC, T, V)
        m1 = _acute(_mu(df_min, l4, l5), _mu(df_max, l4, l5))
        m2 = _acute(_mu(gc_lo, l9, l8), _mu(gc_hi, l9, l8))
        k = 4
        if with_mu:
            G[n, 4] = (mu_req - min(m1, m2)) / (math.pi / 2.0)
            k = 5
        if with_acc:
            # stages anchored to the lowest point (or fixed), as Stages.windows
            anchor_none, anchor, p_lo, p_hi, rp, r_lo, r_hi = stage
            a = t_lo if anchor_none else anchor
            c = (a + rp) % _TWO_PI
            lo = a + p_lo
            turns = math.floor(lo / _TWO_PI) * _TWO_PI
            lo, hi = lo - turns, a + p_hi - turns
            th_c = _theta10_at(prm, TH, wind, c)
            s_lo, s_hi = _window_theta10(prm, TH, wind, lo, hi, T, V)
            s_lo, s_hi = s_lo - th_c, s_hi - th_c
            hole = _hole_width(prm, Y, j_lo, y_lo, nodes, spacing)
            _, vP, aP, _, _, _, _, _, _, ok = _state(prm, t_lo)
            vx = vP.real - v
            if not ok:  # next to a dead point: the central difference (metrics.vx_at)
                vx = (_x_at(prm, t_lo + VX_STEP) - _x_at(prm, t_lo - VX_STEP)) / (2.0 * VX_STEP) * omega
            acc = _margins(max(abs(s_lo), abs(s_hi)), s_hi - s_lo, hole, vx, min(m1, m2), y_hi - y_lo, limits)
            for i in range(6):
                G[n, k + i] = acc[i]
            A[n, 0], A[n, 1], A[n, 2] = max(abs(s_lo), abs(s_hi)), s_hi - s_lo, hole
            A[n, 3], A[n, 4], A[n, 5] = vx, m1, m2
            # where the path is on the frame: P and theta10 at c, the lowest point's height
            Pc = _state(prm, c)[0]
            A[n, 9], A[n, 10], A[n, 11], A[n, 12] = Pc.real, Pc.imag, th_c, y_lo
            if not with_rows:
                continue
            # the rest of a stored row (ROW_METRICS): the path, its extremes' crank angles, psi at
            # them and over the receiving stage (around c, as Stages.windows), P's state at the
            # lowest point, the transmission angles' extremes
            K = _ROW0
            A[n, K], A[n, K + 1], A[n, K + 2] = y_hi - y_lo, d1_hi - d1_lo, d2_hi - d2_lo
            A[n, K + 3], A[n, K + 4], A[n, K + 5], A[n, K + 6] = t_lo10, t_hi10, t_lo, t_hi
            A[n, K + 7] = _theta10_at(prm, TH, wind, t_lo) - th_c
            A[n, K + 8] = _theta10_at(prm, TH, wind, t_hi) - th_c
            A[n, K + 9], A[n, K + 10] = s_lo, s_hi
            lo = a + rp + r_lo
            turns = math.floor(lo / _TWO_PI) * _TWO_PI
            r_min, r_max = _window_theta10(prm, TH, wind, lo - turns, a + rp + r_hi - turns, T, V)
            A[n, K + 11], A[n, K + 12] = r_min - th_c, r_max - th_c
            if _closes(prm, t_lo):
                A[n, K + 13], A[n, K + 14], A[n, K + 15] = vP.imag, aP.real, aP.imag
            else:  # the loop does not close there: no rates (metrics._stage_metrics_continuous)
                A[n, K + 13], A[n, K + 14], A[n, K + 15] = math.nan, math.nan, math.nan
            A[n, K + 16], A[n, K + 17] = _mu(df_min, l4, l5), _mu(df_max, l4, l5)
            A[n, K + 18], A[n, K + 19] = _mu(gc_lo, l9, l8), _mu(gc_hi, l9, l8)
            A[n, K + 20] = y_hi


#: the metrics ``evaluate_fg(..., metrics_out=...)`` fills, in order: the path's six acceptance
#: metrics [rad, rad, mm, mm/s, rad, rad], three of the dynamics (``kernel_dynamics``) [N m, N, N],
#: then where the path is on the frame (issue 27): P at the best receiving point c in frame
#: coordinates [mm, mm], theta10 there [rad] (unwrapped near the duckbill window's centre) and the
#: lowest point's height Y_lowest [mm]
PATH_METRICS = ("swing_planting_abs_max", "swing_planting_range", "hole_width_max", "VX_lowest",
                "min_transmission_DEF", "min_transmission_GHC")  # fmt: skip
DRIVE_METRICS = DRIVE_LOADS  # study.model.columns, the one table of columns
POSITION_METRICS = ("X_receiving", "Y_receiving", "theta10_receiving", "Y_lowest")
KERNEL_METRICS = (*PATH_METRICS, *DRIVE_METRICS, *POSITION_METRICS)
#: the metrics ``evaluate_fg(..., rows_out=...)`` fills besides ``KERNEL_METRICS``, the rest of a
#: stored row (``study.results.rows``; keys of ``metrics.evaluate(...).metrics``): H, d1, d2 [mm],
#: theta10's extremes, the crank angles of the lowest and highest points, psi there, psi's
#: extremes over the planting and the receiving stage [rad], P's VY [mm/s], AX, AY [mm/s^2] at the
#: lowest point (nan where the loop does not close there, as the reference), the extremes of both
#: transmission angles [rad], the highest point's height [mm]
ROW_METRICS = ("H", "d1", "d2", "theta10_min", "theta10_max", "theta3_lowest", "theta3_highest",
               "psi_lowest", "psi_highest", "psi_planting_min", "psi_planting_max", "psi_receiving_min",
               "psi_receiving_max", "VY_lowest", "AX_lowest", "AY_lowest", "mu_DEF_min", "mu_DEF_max",
               "mu_GHC_min", "mu_GHC_max", "Y_highest")  # fmt: skip
_ROW0 = len(KERNEL_METRICS)  # the first of ROW_METRICS in the kernel's metrics array


def evaluate_fg(
    x: np.ndarray,
    mechanism: Mechanism = Mechanism(),
    goals: Goals = Goals(),
    samples: int = 360,
    stages: Stages = Stages(),
    acceptance: Acceptance | None = None,
    metrics_out: np.ndarray | None = None,
    mass: MassModel = MassModel(),
    dynamics_rows: np.ndarray | None = None,
    rows_out: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """f1..f5 and g of N designs, as ``study.model.metrics.evaluate`` computes them, fast.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    mechanism : Mechanism
        Fixed parameters and assembly modes.
    goals : Goals
        Goal values; ``goals.bands`` must be "continuous" (the sampled definition is the
        reference's only).
    samples : int
        Crank samples per revolution. [-]
    stages : Stages
        The planting stage and the swing reference c (used with ``acceptance`` only).
    acceptance : Acceptance or None
        With limits, G gets the seven acceptance constraints (``metrics.ACCEPTANCE``) after
        g1..g4 (g5), as ``metrics.evaluate(..., acceptance=..., mass=...)``; the horizontal
        velocity is evaluated at the lowest point's crank angle only.
    metrics_out : array (N, 13) or None
        With ``acceptance``, filled with the acceptance metrics themselves (``KERNEL_METRICS``):
        largest |psi| and range of psi over the planting stage [rad], the hole width [mm], VX_P at
        the lowest point [mm/s], min(mu, pi - mu) of dyad DEF and of dyad GHC [rad], the peak
        drive torque [N m], shaking force [N] and pin force [N]; then P at the receiving point c
        in frame coordinates [mm, mm], theta10 there [rad] and the lowest point's height [mm].
    mass : MassModel
        The mass model of the dynamics (used with ``acceptance`` only).
    dynamics_rows : bool array (N,) or None
        With ``acceptance``, the designs whose dynamics are computed (``kernel_dynamics``; default
        all): the others get nan in the drive's constraint and metrics (not computed). A search
        that needs them only where a design could beat paper-x asks for those.
    rows_out : array (N, 21) or None
        With ``acceptance``, filled with ``ROW_METRICS`` (core units): with ``metrics_out`` every
        metric of a stored row (``study.results.rows.kernel_evaluation``).

    Returns
    -------
    F : array (N, 5)
        [mm, mm, mm, deg, deg]
    G : array (N, 4), (N, 5) with ``goals.min_transmission``, plus 7 with ``acceptance``
        [-] (``metrics.constraint_names(goals, acceptance)``)
    """
    x = np.ascontiguousarray(as_design_array(x))
    if check_bands(goals.bands) != "continuous":
        raise ValueError(f"the kernel computes bands='continuous' only, got bands={goals.bands!r}")
    goals.validate()
    th3 = crank_grid(samples)
    with_mu = goals.min_transmission is not None
    g = tuple(float(v) for v in (
        goals.height, goals.lower_band, goals.lower_width, goals.upper_band, goals.upper_width,
        goals.theta10_max, goals.theta10_min,
        goals.min_transmission if with_mu else 0.0,
    ))  # fmt: skip
    with_acc = acceptance is not None
    if with_acc:
        stages.validate()
    anchor = stages.anchor
    stage = (anchor is None, 0.0 if anchor is None else float(anchor), float(stages.planting[0]),
             float(stages.planting[1]), float(stages.receiving_point), float(stages.receiving[0]),
             float(stages.receiving[1]))  # fmt: skip
    limits = acceptance.limits(mechanism.v) if with_acc else (1.0,) * 6
    nodes = hole_depth_nodes(acceptance.hole_depths if with_acc else HOLE_DEPTHS)
    N, n_path = x.shape[0], len(PATH_METRICS)
    F = np.empty((N, 5))
    G = np.empty((N, 4 + with_mu + (n_path + 1) * with_acc))
    if metrics_out is not None and (not with_acc or metrics_out.shape != (N, len(KERNEL_METRICS))):
        raise ValueError(f"metrics_out needs acceptance limits and shape (N, {len(KERNEL_METRICS)})")
    if rows_out is not None and (not with_acc or rows_out.shape != (N, len(ROW_METRICS))):
        raise ValueError(f"rows_out needs acceptance limits and shape (N, {len(ROW_METRICS)})")
    # whole C-contiguous arrays of its own, so that numba compiles the kernel for one signature
    # (a view such as G[:, :-1], or a caller's strided metrics_out, is typed "A" and costs a
    # second compilation of about 15 s); the kernel writes the path's columns only, the drive's
    # are filled below
    A = np.empty((N if with_acc else 1, len(KERNEL_METRICS) + len(ROW_METRICS)))
    m = mechanism
    _evaluate(
        x, np.cos(th3), np.sin(th3), float(m.l10), float(m.v), float(m.omega),
        float(plant_spacing(m.v, m.omega)), float(m.sigma_E), float(m.sigma_H), g, with_mu, with_acc,
        rows_out is not None, stage, tuple(float(v) for v in limits), nodes, F, G, A,
    )  # fmt: skip
    if with_acc:
        A[:, n_path : n_path + len(DRIVE_METRICS)], G[:, -1] = np.nan, np.nan
        rows = np.ones(N, dtype=bool) if dynamics_rows is None else np.asarray(dynamics_rows, dtype=bool)
        fill_drive(x, rows, mechanism, mass, samples, acceptance, G, A)
        if metrics_out is not None:
            metrics_out[...] = A[:, : len(KERNEL_METRICS)]
        if rows_out is not None:
            rows_out[...] = A[:, len(KERNEL_METRICS) :]
    return F, G


def fill_drive(
    x: np.ndarray,
    rows: np.ndarray,
    mechanism: Mechanism,
    mass: MassModel,
    samples: int,
    acceptance: Acceptance,
    G: np.ndarray,
    A: np.ndarray,
) -> None:
    """The drive's part of ``evaluate_fg``'s output for the designs ``rows`` (bool (N,)): their
    dynamics (``kernel_dynamics``), written in place into the last column of G (the drive's
    acceptance margin) and the ``DRIVE_METRICS`` columns of A. [-, N m, N, N]"""
    if not rows.any():
        return
    full = dynamics_metrics(x[rows], mechanism, mass, samples)
    D = full[:, [DYNAMICS_METRICS.index(k) for k in DRIVE_METRICS]]
    A[rows, len(PATH_METRICS) : len(PATH_METRICS) + len(DRIVE_METRICS)] = D
    G[rows, -1] = drive_margin(D[:, 0], acceptance.drive_torque_peak_max)
