"""Fast evaluation of f1..f5 and g1..g4 (g5): a compiled (numba) twin of the reference path.

The readable reference is ``study.metrics.evaluate``; this module computes the same objectives
and constraints, with the same assembly mode, band widths, wrap-around and theta10 unwrapping,
and is tested against it to 1e-9 relative (``tests/test_kernel.py``). It skips what the optimiser
does not need (velocities, accelerations, the stage metrics) and shares the crank's cos/sin
over all designs. Designs run in parallel over the machine's cores (numba ``prange``); the
compiled code is cached on disk, so only the first call on a machine pays for compilation.

Units as in the core: mm, rad, s; f4 and f5 in degrees.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .kinematics import Mechanism, as_design_array
from .metrics import Goals

_TWO_PI = 2.0 * math.pi


@nb.njit(cache=True, inline="always")
def _band_width(Y, X, i0, level, below, spacing):
    """Width of X over the contiguous run around sample i0 with Y <= level (below) or
    Y >= level (not below), on the circle; X continued by -spacing per revolution."""
    M = Y.shape[0]
    # nearest outside sample to the left and to the right (offsets), on the circle
    n_left = -1
    for k in range(1, M):
        y = Y[(i0 - k) % M]
        if (y > level) if below else (y < level):
            n_left = k - 1
            break
    if n_left < 0:  # every sample inside: one revolution centred on the extreme
        n_left = M // 2
        n_right = M - 1 - M // 2
    else:
        n_right = 0
        for k in range(1, M):
            y = Y[(i0 + k) % M]
            if (y > level) if below else (y < level):
                n_right = k - 1
                break
    lo = math.inf
    hi = -math.inf
    for k in range(-n_left, n_right + 1):
        j = i0 + k
        x = X[j % M] - spacing * math.floor(j / M)
        lo = min(lo, x)
        hi = max(hi, x)
    return hi - lo


# Cephes atan: rational approximation on |t| <= 0.66 (relative error ~1e-16), see below.
_P = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
      -1.228866684490136173410e2, -6.485021904942025371773e1)  # fmt: skip
_Q = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
      4.853903996359136964868e2, 1.945506571482613964425e2)  # fmt: skip
_MOREBITS = 6.123233995736765886130e-17


@nb.njit(cache=True, inline="always")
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


@nb.njit(cache=True, inline="always")
def _dyad(x0, y0, x1, y1, r0sq, r1sq, sigma):
    """Joint of a dyad (as ``kinematics._dyad``): |Q - P0| = r0, |Q - P1| = r1, on side sigma
    of the line P0->P1, continued collinear where the triangle does not exist. -> Qx, Qy, |P0P1|"""
    dx, dy = x1 - x0, y1 - y0
    d2 = dx * dx + dy * dy
    dist = math.sqrt(d2)
    inv = 1.0 / dist
    a = (r0sq - r1sq + d2) * (0.5 * inv)
    h = math.sqrt(max(r0sq - a * a, 0.0))
    ux, uy = dx * inv, dy * inv
    return x0 + a * ux - sigma * h * uy, y0 + a * uy + sigma * h * ux, dist


@nb.njit(cache=True, inline="always")
def _parabolic(ym, y0, yp, sign):
    curv = ym - 2.0 * y0 + yp
    if sign * curv > 0:
        vertex = y0 - (yp - ym) ** 2 / (8.0 * curv)
        if math.isfinite(vertex):
            return min(y0, vertex) if sign > 0 else max(y0, vertex)
    return y0


@nb.njit(cache=True, parallel=True, fastmath={"arcp", "contract"})
def _evaluate(x, c3, s3, l10, v, omega, sE, sH, goals, with_mu, F, G):
    N = x.shape[0]
    M = c3.shape[0]
    dt = _TWO_PI / omega / M
    spacing = v * _TWO_PI / omega
    (height, lower_band, lower_width, upper_band, upper_width, th_max, th_min, mu_req) = goals
    centre = 0.5 * (th_min + th_max)
    for n in nb.prange(N):
        l1, l2, l3, l4, l5, l6, l7, l8, l9 = x[n, 0], x[n, 1], x[n, 2], x[n, 3], x[n, 4], \
            x[n, 5], x[n, 6], x[n, 7], x[n, 8]  # fmt: skip
        th1, th2, al, be, ga = x[n, 9], x[n, 10], x[n, 11], x[n, 12], x[n, 13]
        Bx, By = l1 * math.cos(th1), l1 * math.sin(th1)
        Cx, Cy = l2 * math.cos(th2), l2 * math.sin(th2)
        cg, sg = math.cos(ga), math.sin(ga)
        ca, sa = math.cos(al), math.sin(al)
        cb, sb = math.cos(be), math.sin(be)
        k7 = l7 / l4
        l44, l55, l88, l99 = l4 * l4, l5 * l5, l8 * l8, l9 * l9
        k10 = l10 / l9
        X = np.empty(M)
        Y = np.empty(M)
        TH = np.empty(M)
        PX = np.empty(M)
        GC = np.empty(M)
        mu_min = math.inf
        for i in range(M):
            Dx, Dy = l3 * c3[i], l3 * s3[i]
            Fx = Bx + l6 * (c3[i] * cg - s3[i] * sg)
            Fy = By + l6 * (s3[i] * cg + c3[i] * sg)
            Ex, Ey, _ = _dyad(Dx, Dy, Fx, Fy, l44, l55, sE)  # E from D (l4) and F (l5)
            # G = D + (l7/l4) e^{i alpha} (E - D)
            ex, ey = Ex - Dx, Ey - Dy
            Gx = Dx + k7 * (ca * ex - sa * ey)
            Gy = Dy + k7 * (sa * ex + ca * ey)
            Hx, Hy, dist2 = _dyad(Gx, Gy, Cx, Cy, l99, l88, sH)  # H from G (l9) and C (l8)
            # P = G + (l10/l9) e^{i beta} (H - G)
            hx, hy = Hx - Gx, Hy - Gy
            px = k10 * (cb * hx - sb * hy)
            py = k10 * (sb * hx + cb * hy)
            X[i] = Gx + px - v * (i * dt)
            Y[i] = Gy + py
            PX[i] = px
            TH[i] = py
            GC[i] = dist2
            if with_mu:
                # min(mu, pi - mu) = atan2(|cross|, |dot|) for both dyads
                m1 = math.atan2(abs((Dx - Ex) * (Fy - Ey) - (Dy - Ey) * (Fx - Ex)),
                                abs((Dx - Ex) * (Fx - Ex) + (Dy - Ey) * (Fy - Ey)))  # fmt: skip
                m2 = math.atan2(abs((Gx - Hx) * (Cy - Hy) - (Gy - Hy) * (Cx - Hx)),
                                abs((Gx - Hx) * (Cx - Hx) + (Gy - Hy) * (Cy - Hy)))  # fmt: skip
                mu_min = min(mu_min, m1, m2)
        for i in range(M):  # a separate, branch-light loop: it vectorises
            TH[i] = _atan2(TH[i], PX[i])
        # extremes (first occurrence, as numpy's argmin/argmax)
        i_lo = 0
        i_hi = 0
        i_gmin = 0
        i_gmax = 0
        for i in range(1, M):
            if Y[i] < Y[i_lo]:
                i_lo = i
            if Y[i] > Y[i_hi]:
                i_hi = i
            if GC[i] < GC[i_gmin]:
                i_gmin = i
            if GC[i] > GC[i_gmax]:
                i_gmax = i
        y_lo, y_hi = Y[i_lo], Y[i_hi]
        d1 = _band_width(Y, X, i_lo, y_lo + lower_band, True, spacing)
        d2 = _band_width(Y, X, i_hi, y_hi - upper_band, False, spacing)
        # theta10 unwrapped along the cycle (as numpy.unwrap), turn nearest the window centre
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
        t_lo = math.inf
        t_hi = -math.inf
        for i in range(M):
            t_lo = min(t_lo, TH[i])
            t_hi = max(t_hi, TH[i])
        t_lo += _TWO_PI * turns
        t_hi += _TWO_PI * turns
        F[n, 0] = height - (y_hi - y_lo)
        F[n, 1] = d1 - lower_width
        F[n, 2] = upper_width - d2
        F[n, 3] = (t_hi - th_max) * (180.0 / math.pi)
        F[n, 4] = (th_min - t_lo) * (180.0 / math.pi)
        # constraints: dyad 1 exact over the continuous cycle, dyad 2 refined samples
        R = math.sqrt((l3 - l6 * cg) ** 2 + (l6 * sg) ** 2)
        df_min, df_max = abs(l1 - R), l1 + R
        gmin = _parabolic(GC[(i_gmin - 1) % M], GC[i_gmin], GC[(i_gmin + 1) % M], 1.0)
        gmax = _parabolic(GC[(i_gmax - 1) % M], GC[i_gmax], GC[(i_gmax + 1) % M], -1.0)
        G[n, 0] = (abs(l4 - l5) - df_min) / (l4 + l5)
        G[n, 1] = (df_max - (l4 + l5)) / (l4 + l5)
        G[n, 2] = (abs(l8 - l9) - gmin) / (l8 + l9)
        G[n, 3] = (gmax - (l8 + l9)) / (l8 + l9)
        if with_mu:
            G[n, 4] = (mu_req - mu_min) / (math.pi / 2.0)


def evaluate_fg(
    x: np.ndarray, mechanism: Mechanism = Mechanism(), goals: Goals = Goals(), samples: int = 360
) -> tuple[np.ndarray, np.ndarray]:
    """f1..f5 and g of N designs, as ``study.metrics.evaluate`` computes them, fast.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    samples : int
        Crank samples per revolution. [-]

    Returns
    -------
    F : array (N, 5)
        [mm, mm, mm, deg, deg]
    G : array (N, 4), or (N, 5) with ``goals.min_transmission``
        [-]
    """
    x = np.ascontiguousarray(as_design_array(x))
    th3 = np.arange(int(samples)) * (_TWO_PI / int(samples))
    with_mu = goals.min_transmission is not None
    g = (
        goals.height, goals.lower_band, goals.lower_width, goals.upper_band, goals.upper_width,
        goals.theta10_max, goals.theta10_min,
        goals.min_transmission if with_mu else 0.0,
    )  # fmt: skip
    F = np.empty((x.shape[0], 5))
    G = np.empty((x.shape[0], 5 if with_mu else 4))
    m = mechanism
    _evaluate(
        x, np.cos(th3), np.sin(th3), float(m.l10), float(m.v), float(m.omega),
        float(m.sigma_E), float(m.sigma_H), g, with_mu, F, G,
    )  # fmt: skip
    return F, G
