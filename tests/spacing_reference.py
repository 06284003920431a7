"""An independent model of the spacings a design serves (issue 20), sharing nothing with the
package's path metrics: positions from ``dynamics_reference.joints`` (its own dyad closure),
36,000 crank samples, the lowest point as the lowest sample refined by a parabola, dX/dtheta3
there by a central difference on a fine sub-grid, and the hole width as the largest |distance|
between the path's entry and exit branches over 401 depths of 60..100 mm, each crossing located
by linear interpolation between samples. Lengths [mm], angles [rad].
"""

from __future__ import annotations

import numpy as np
from dynamics_reference import joints

SAMPLES = 36_000


def path(x, th):
    """P relative to the frame [mm] at crank angles th [rad]."""
    return joints(x, th)["P"] * 1e3


def lowest(x):
    """Crank angle [rad] and height [mm] of the lowest point, and dX/dtheta3 there [mm/rad]."""
    th = np.arange(SAMPLES) * (2 * np.pi / SAMPLES)
    P = path(x, th)
    j = int(np.argmin(P.imag))
    h = 2 * np.pi / SAMPLES
    y0, y1, y2 = P.imag[(j - 1) % SAMPLES], P.imag[j], P.imag[(j + 1) % SAMPLES]
    t = th[j] + 0.5 * h * (y0 - y2) / (y0 - 2 * y1 + y2)
    d = 1e-5
    dx = (path(x, np.array([t + d])) - path(x, np.array([t - d])))[0].real / (2 * d)
    return t, float(path(x, np.array([t]))[0].imag), dx


def zero_speed_spacing(x):
    """2 pi dX/dtheta3 at the lowest point [mm] (NaN where not positive)."""
    z = 2 * np.pi * lowest(x)[2]
    return z if z > 0 else np.nan


def hole_width(x, spacing, depths=(60.0, 100.0)):
    """Largest |x_exit - x_entry| on the field path X - s theta / 2 pi over the depths [mm]."""
    th = np.arange(SAMPLES) * (2 * np.pi / SAMPLES)
    P = path(x, th)
    t_lo, y_lo, _ = lowest(x)
    j0 = int(np.argmin(P.imag))
    order = (j0 + np.arange(-SAMPLES // 2, SAMPLES // 2)) % SAMPLES  # one turn centred on the lowest
    T = th[j0] + np.arange(-SAMPLES // 2, SAMPLES // 2) * (2 * np.pi / SAMPLES)
    X = P.real[order] - spacing * T / (2 * np.pi)
    Y = P.imag[order]
    mid = SAMPLES // 2
    widest = 0.0
    for depth in np.linspace(*depths, 401):
        level = y_lo + depth
        right = mid + int(np.argmax(Y[mid:] >= level))  # first sample above, after the lowest
        left = mid - int(np.argmax(Y[mid::-1] >= level))  # and before it
        xr = X[right - 1] + (X[right] - X[right - 1]) * (level - Y[right - 1]) / (Y[right] - Y[right - 1])
        xl = X[left + 1] + (X[left] - X[left + 1]) * (level - Y[left + 1]) / (Y[left] - Y[left + 1])
        widest = max(widest, abs(xr - xl))
    return widest


def accepted_interval(x, spacing0, hole_max=1.5, share=1 / 6, lo=100.0, hi=600.0, tol=0.01):
    """The interval of spacings around spacing0 where the hole width and |vx| at the lowest point
    stay within their limits (the other criteria do not depend on the spacing). [mm]"""
    z = zero_speed_spacing(x)
    a, b = max(lo, z / (1 + share)), min(hi, z / (1 - share))

    def ok(s):
        return a <= s <= b and hole_width(x, s) <= hole_max

    ends = []
    for limit in (a, b):
        inside, step = spacing0, 1.0
        sign = np.sign(limit - spacing0)
        while True:
            s = inside + sign * step
            if sign * (s - limit) >= 0:
                s = limit
            if not ok(s):
                outside = s
                break
            inside = s
            if s == limit:
                outside = None
                break
            step *= 2
        while outside is not None and abs(outside - inside) > tol:
            m = 0.5 * (inside + outside)
            inside, outside = (m, outside) if ok(m) else (inside, m)
        ends.append(inside)
    return tuple(ends)


def on_frame(x, receiving_offset=np.radians(-102.0)):
    """Where the path is on the frame: P at the receiving point c (the lowest point's crank angle
    plus ``receiving_offset``) [mm, mm], theta10 = arg(P - G) there [rad], the lowest point's
    height [mm]."""
    t, y, _ = lowest(x)
    j = joints(x, np.array([t + receiving_offset]))
    P, GP = j["P"][0] * 1e3, (j["P"] - j["G"])[0]
    return np.array([P.real, P.imag, np.angle(GP), y])
