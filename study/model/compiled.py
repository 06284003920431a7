"""The closed form, compiled (numba): the one place every kernel solves the loop.

``kernel`` (f and g), ``kernel_spacing`` (the plant spacings) and ``kernel_dynamics`` (the
kinetostatics) all take a design's joints, and their velocities and accelerations, at a crank
angle from :func:`loop_positions` and :func:`loop` (``kinematics.solve`` for one design and one
angle: the dyad closure of the two RR dyads, :func:`dyad` and :func:`dyad_rates`), with the
design's parameters laid out once by :func:`params`; and every bracketed root they locate (a
crossing of the path, a stationary hole width over the depth, an end of the accepted spacings) is
narrowed by the one Illinois step :func:`illinois`. Plain IEEE arithmetic (no fastmath, no fused
multiply-add): the same bits in every kernel that inlines them.

Complex numbers are plane points, as in ``study.model.kinematics``; units mm, rad, s (or m: the
lengths are scaled by ``params``' ``scale``).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

#: the options of every compiled function: cached on disk, numpy's error model
JIT = {"cache": True, "error_model": "numpy"}

#: the length of a design's parameter tuple (``params``) [-]
N_PARAMS = 22


@nb.njit(inline="always", **JIT)
def cross(p, q):
    """z-component of the cross product of two plane vectors given as complex numbers."""
    return p.real * q.imag - p.imag * q.real


@nb.njit(inline="always", **JIT)
def _product_error(a, b, p):
    """The rounding error of the product p = a * b, exactly: a * b = p + e (Dekker's TwoProduct
    with Veltkamp's splitting, plain IEEE operations: no fused multiply-add, the same bits on every
    CPU; |a|, |b| below 1e300)."""
    c = 134217729.0 * a  # 2^27 + 1
    a_hi = c - (c - a)
    a_lo = a - a_hi
    c = 134217729.0 * b
    b_hi = c - (c - b)
    b_lo = b - b_hi
    return ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


@nb.njit(inline="always", **JIT)
def cross_compensated(p, q):
    """``cross`` with both products' rounding errors added back: the residual of two nearly parallel
    vectors, where the plain difference of the rounded products cancels to exactly 0."""
    x = p.real * q.imag
    y = p.imag * q.real
    return (x - y) + (_product_error(p.real, q.imag, x) - _product_error(p.imag, q.real, y))


# ------------------------------------------------------------------------------------------
# One dyad
# ------------------------------------------------------------------------------------------


@nb.njit(inline="always", **JIT)
def dyad(P0, P1, r0, r1, sigma):
    """Joint Q of a dyad (``kinematics._dyad``): |Q - P0| = r0, |Q - P1| = r1, on side sigma of
    P0->P1, continued collinear where the triangle does not exist. -> Q, the margin (h / r0)^2 [-]
    and the distance |P0 P1| [mm]

    Real arithmetic, one square root for the distance and one reciprocal (no hypot, no complex
    division): the loops over the crank samples vectorise. Agrees with the reference to rounding."""
    dx = P1.real - P0.real
    dy = P1.imag - P0.imag
    d2 = dx * dx + dy * dy
    dist = math.sqrt(d2)
    inv = 1.0 / dist
    r0sq = r0 * r0
    a = (r0sq - r1 * r1 + d2) * (0.5 * inv)
    hsq = r0sq - a * a
    sh = sigma * math.sqrt(max(hsq, 0.0))
    ux, uy = dx * inv, dy * inv
    return complex(P0.real + a * ux - sh * uy, P0.imag + a * uy + sh * ux), hsq / r0sq, dist


@nb.njit(inline="always", **JIT)
def dyad_rates(Q, P0, vP0, aP0, P1, vP1, aP1):
    """Angular velocities and accelerations of both links P0-Q and P1-Q of a dyad
    (``kinematics._dyad_rates``): w0, w1 [rad/s], a0, a1 [rad/s^2]."""
    u = 1j * (Q - P0)
    w = -1j * (Q - P1)
    det = cross(u, w)
    if det == 0.0:  # collinear to rounding (a dead point, or the links continued collinear past it):
        det = cross_compensated(u, w)  # the true residual, so that the rates' ratios have their limits
    rhs = vP1 - vP0
    w0 = cross(rhs, w) / det
    w1 = cross(u, rhs) / det
    rhs = aP1 - aP0 + w0 * w0 * (Q - P0) - w1 * w1 * (Q - P1)
    return w0, w1, cross(rhs, w) / det, cross(u, rhs) / det


# ------------------------------------------------------------------------------------------
# The loop at one crank angle
# ------------------------------------------------------------------------------------------


@nb.njit(inline="always", **JIT)
def params(x, n, l10, omega, sE, sH, v, scale):
    """Design n of x laid out for the closed form: a tuple (N_PARAMS,) of B, C (2 each), l3, l6,
    l4, l5, l9, l8, e^{i gamma}, e^{i alpha}, e^{i beta} (2 each), omega, sigma_E, sigma_H, v, l7 /
    l4, l10 / l9. Lengths times ``scale`` (1: mm; 1e-3: m). A tuple, not an array: the compiler
    keeps it in registers (an array might alias the samples' arrays the loops write, and their
    loops would not vectorise). [mm or m, -, rad/s, mm/s]"""
    l1, l2, l3, l4, l5, l6 = x[n, 0] * scale, x[n, 1] * scale, x[n, 2] * scale, x[n, 3] * scale, \
        x[n, 4] * scale, x[n, 5] * scale  # fmt: skip
    l7, l8, l9, L10 = x[n, 6] * scale, x[n, 7] * scale, x[n, 8] * scale, l10 * scale
    th1, th2, al, be, ga = x[n, 9], x[n, 10], x[n, 11], x[n, 12], x[n, 13]
    return (l1 * math.cos(th1), l1 * math.sin(th1), l2 * math.cos(th2), l2 * math.sin(th2),
            l3, l6, l4, l5, l9, l8, math.cos(ga), math.sin(ga), math.cos(al), math.sin(al),
            math.cos(be), math.sin(be), float(omega), float(sE), float(sH), float(v), l7 / l4,
            L10 / l9)  # fmt: skip


@nb.njit(inline="always", **JIT)
def at_speed(prm, v):
    """The parameters ``prm`` at the forward speed v. [mm/s]"""
    return prm[:19] + (float(v),) + prm[20:]


#: the joints at one crank angle (``loop_positions``): complex plane points; BF, DG, GP the
#: vectors of the links from their inner joints; m1, m2 the margins of dyads DEF and GHC (h / r0)^2
#: and dGC the distance |GC|
Positions = namedtuple("Positions", "D BF F E DG G H GP P m1 m2 dGC")

#: the joints, their velocities and accelerations and the links' rates at one crank angle
#: (``loop``): w4, a4 of DEG, w5, a5 of EF, w9, a9 of GHP, w8, a8 of the rocker CH
State = namedtuple(
    "State",
    "D BF F E G H P DG GP vD aD vF aF vE aE vG aG vH aH vP aP w4 a4 w5 a5 w9 a9 w8 a8 m1 m2",
)


@nb.njit(inline="always", **JIT)
def loop_positions(prm, e3):
    """The joints of the design ``prm`` (``params``) at the crank angle e3 = e^{i theta3}
    (``kinematics.solve``): both dyads closed. -> Positions"""
    D = prm[4] * e3
    BF = prm[5] * (e3 * complex(prm[10], prm[11]))
    F = complex(prm[0], prm[1]) + BF
    E, m1, _ = dyad(D, F, prm[6], prm[7], prm[17])  # E from D (l4) and F (l5)
    DG = prm[20] * (complex(prm[12], prm[13]) * (E - D))  # G - D = (l7 / l4) e^{i alpha} (E - D)
    G = D + DG
    H, m2, dGC = dyad(G, complex(prm[2], prm[3]), prm[8], prm[9], prm[18])  # H from G (l9), C (l8)
    GP = prm[21] * (complex(prm[14], prm[15]) * (H - G))  # P - G = (l10 / l9) e^{i beta} (H - G)
    return Positions(D, BF, F, E, DG, G, H, GP, G + GP, m1, m2, dGC)


@nb.njit(inline="always", **JIT)
def loop(prm, e3):
    """The joints with their velocities and accelerations and the links' rates at e3 = e^{i
    theta3}, both cranks at omega (``kinematics.solve``). -> State [mm, mm/s, mm/s^2, rad/s, rad/s^2]"""
    p = loop_positions(prm, e3)
    w = prm[16]
    D, E, F, G, H = p.D, p.E, p.F, p.G, p.H
    vD, aD = 1j * w * D, -w * w * D
    vF, aF = 1j * w * p.BF, -w * w * p.BF
    w4, w5, a4, a5 = dyad_rates(E, D, vD, aD, F, vF, aF)
    vG, aG = vD + 1j * w4 * p.DG, aD + (1j * a4 - w4 * w4) * p.DG
    vE, aE = vD + 1j * w4 * (E - D), aD + (1j * a4 - w4 * w4) * (E - D)
    zero = 0j
    w9, w8, a9, a8 = dyad_rates(H, G, vG, aG, complex(prm[2], prm[3]), zero, zero)
    vH, aH = vG + 1j * w9 * (H - G), aG + (1j * a9 - w9 * w9) * (H - G)
    vP, aP = vG + 1j * w9 * p.GP, aG + (1j * a9 - w9 * w9) * p.GP
    return State(D, p.BF, F, E, G, H, p.P, p.DG, p.GP, vD, aD, vF, aF, vE, aE, vG, aG, vH, aH, vP,
                 aP, w4, a4, w5, a5, w9, a9, w8, a8, p.m1, p.m2)  # fmt: skip


@nb.njit(inline="always", **JIT)
def at_angle(th):
    """e^{i th} as the closed form takes the crank angle. [-]"""
    return complex(math.cos(th), math.sin(th))


# ------------------------------------------------------------------------------------------
# The root finder
# ------------------------------------------------------------------------------------------


@nb.njit(inline="always", **JIT)
def false_position(a, fa, b, fb):
    """The secant's root through (a, fa) and (b, fb) (regula falsi); not finite where fa = fb."""
    return (a * fb - b * fa) / (fb - fa)


@nb.njit(inline="always", **JIT)
def illinois(a, fa, b, fb, side, t, ft, at_a):
    """One step of the Illinois variant of regula falsi: the estimate t (value ft) replaces the
    bracket's end a if ``at_a`` (ft on a's side of the root), else b; an end kept twice running has
    its value halved (so that the next estimate moves past the root). ``side``: which end the last
    step replaced (1: a, -1: b, 0: none yet). -> a, fa, b, fb, side"""
    if at_a:
        if side == 1:
            fb = 0.5 * fb
        return t, ft, b, fb, 1
    if side == -1:
        fa = 0.5 * fa
    return a, fa, t, ft, -1


@nb.njit(inline="always", **JIT)
def same_sign(f, g):
    """Whether f and g have the same sign (numpy.sign's: 0 its own). [-]"""
    return np.sign(f) == np.sign(g)


@nb.njit(**JIT)
def _scaled(F, c, inverse):
    out = np.empty_like(F)
    for i in range(F.shape[0]):
        for j in range(F.shape[1]):
            out[i, j] = c[j] * (math.sinh(F[i, j] / c[j]) if inverse else math.asinh(F[i, j] / c[j]))
    return out


def compressed(F: np.ndarray, c: np.ndarray, inverse: bool = False) -> np.ndarray:
    """c asinh(F / c) per column (``inverse``: c sinh(F / c)), F (..., M), c (M,), by the C
    library's asinh and sinh, compiled.

    Why not numpy's ``np.arcsinh``: numpy picks its transcendental loops by the CPU it runs on
    (AVX-512 machines get SIMD approximations, others another loop), and on this study's AVX-512
    machine its arcsinh differs from the other loop in the last bit for 8 % of the arguments, so
    what the algorithms saw depended on the CPU (docs/decisions.md, "Reproducibility"). The C
    library's functions differ far less: glibc picks FMA builds of the log and exp behind them,
    whose last bit differs from the plain build's for 0.005 % (asinh) and 0.07 % (sinh) of the
    arguments. ``c`` is one value per column, or one for all. -> the same shape as F"""
    F = np.asarray(F, dtype=float)
    if F.ndim == 0:
        raise ValueError("compressed: F needs at least one axis (its columns)")
    c = np.ascontiguousarray(np.broadcast_to(np.asarray(c, dtype=float), F.shape[-1:]))
    flat = np.ascontiguousarray(F.reshape(-1, F.shape[-1]))
    return _scaled(flat, c, inverse).reshape(F.shape)


# ---------------------------------------------------------------------------------------------
# A power every machine computes alike: what the search's operators draw with
# ---------------------------------------------------------------------------------------------

#: ln 2 in two parts (fdlibm's): k LN2_HI is exact for |k| < 2**11 [-]
LN2_HI = 6.93147180369123816490e-01
LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
#: Taylor coefficients of exp on |r| <= ln 2 / 2, highest first (1 / 13! .. 1 / 0!): the first
#: term left out, r**14 / 14!, is below 4e-18 [-]
_EXP_TAYLOR = tuple(1.0 / math.factorial(n) for n in range(13, -1, -1))
#: 1 / (2 n + 1) of 2 atanh(s) = log((1 + s) / (1 - s)), highest first (n = 12 .. 0): with
#: |s| <= 0.1716 the first term left out is below 1e-19 of s [-]
_ATANH_SERIES = tuple(1.0 / (2 * n + 1) for n in range(12, -1, -1))


@nb.njit(inline="always", **JIT)
def _strict_log(a):
    """ln a for a finite a > 0, from +, -, *, / and the exact frexp alone. [-]"""
    m, k = math.frexp(a)  # a = m 2**k, 0.5 <= m < 1
    if m < 0.7071067811865476:
        m, k = 2.0 * m, k - 1
    f = m - 1.0  # exact (Sterbenz)
    s = f / (2.0 + f)
    z = s * s
    acc = 0.0
    for c in _ATANH_SERIES:
        acc = acc * z + c
    return k * LN2_HI + (k * LN2_LO + 2.0 * s * acc)


@nb.njit(inline="always", **JIT)
def _strict_exp(y):
    """e**y, from +, -, *, / and the exact ldexp alone (0 below -745.13, inf above 709.78). [-]"""
    if y > 709.782712893384:
        return math.inf
    if y < -745.1332191019412:
        return 0.0
    k = math.floor(y * _INV_LN2 + 0.5)
    r = (y - k * LN2_HI) - k * LN2_LO
    acc = 0.0
    for c in _EXP_TAYLOR:
        acc = acc * r + c
    return math.ldexp(acc, int(k))


@nb.vectorize(["float64(float64, float64)"], cache=True)
def power(a, b):
    """a**b for a >= 0 (NaN for a < 0), the same bits on every machine: exp(b ln a) from IEEE
    754's +, -, *, / alone, which are correctly rounded everywhere, compiled without fastmath so
    that nothing is fused; a numpy ufunc (it broadcasts).

    Why not numpy's ``np.power`` or ``**``: numpy picks its power loop by the CPU (AVX-512
    machines get a SIMD approximation), and the C library's ``pow`` differs between its FMA and
    plain builds and between systems; pymoo's SBX and polynomial mutation and the study's DE
    mutation draw their offspring with it, and the search grid, which hides last bits in what the
    algorithms see, does not reach the designs they make (docs/decisions.md, "Reproducibility").
    Accuracy, for normal results: relative error below 1e-15 (1 + |b ln a|), within an ulp at the
    operators' roots x**(1 / (eta + 1)) (``tests/test_operators.py``); not correctly rounded
    (x**1 is x for 91 % of x), and subnormal results are coarser (relative 3e-10). An operator's
    random draw needs no more. [-]"""
    if b == 0.0 or a == 1.0:
        return 1.0
    if a != a or b != b or a < 0.0:
        return math.nan
    if a == 0.0:
        return 0.0 if b > 0.0 else math.inf
    if a == math.inf:
        return math.inf if b > 0.0 else 0.0
    return _strict_exp(b * _strict_log(a))
