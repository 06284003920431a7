"""The closed form at one crank angle, compiled (numba): one dyad's joint and its links' rates,
shared by the two kernels (``kernel``: f and g; ``kernel_dynamics``: the kinetostatics).

Complex numbers are plane points, as in ``study.model.kinematics``; units mm, rad, s.
"""

from __future__ import annotations

import math

import numba as nb

#: the options of every compiled function: cached on disk, numpy's error model
JIT = {"cache": True, "error_model": "numpy"}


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


@nb.njit(inline="always", **JIT)
def cdyad(P0, P1, r0, r1, sigma):
    """Joint Q of a dyad (``kinematics._dyad``): |Q - P0| = r0, |Q - P1| = r1, on side sigma of
    P0->P1, continued collinear where the triangle does not exist; and the margin (h / r0)^2."""
    d = P1 - P0
    dist = abs(d)
    a = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist)
    margin = (r0 * r0 - a * a) / (r0 * r0)
    h = r0 * math.sqrt(max(margin, 0.0))
    return P0 + (a + 1j * sigma * h) * (d / dist), margin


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
