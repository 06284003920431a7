"""The plant spacings a fixed design serves: compiled (numba), on the kernel's path (issue 20).

A transplanter sets its plant spacing s = 2 pi v / omega by the ratio between its ground wheel
and the planting mechanism: the mechanism and its crank speed stay, the forward speed v follows
the spacing. At a fixed crank speed only two acceptance criteria depend on the spacing: the hole
width (the distance between the path's entry and exit branches, ``kernel._hole_width``) and the
horizontal speed of P at the lowest point, vx = omega dX/dtheta3 - v (X of P relative to the
frame); the swing, the transmission angles, the height and the dynamics do not.

- ``spacing_zero_speed_mm``: the spacing at which vx vanishes, 2 pi dX/dtheta3 at the lowest
  point (closed form; NaN where it is not positive).
- ``spacing_accepted_min_mm``, ``spacing_accepted_max_mm``: the connected interval of spacings
  containing the configured one over which the design stays accepted, within
  ``SPACING_SEARCH_MM``; NaN where it is not accepted at the configured spacing. The vx
  criterion |vx| <= share v holds exactly on [z / (1 + share), z / (1 - share)] (z the zero-speed
  spacing); the hole width is a convex function of the spacing (at each depth the distance
  between the branches is linear in s, and the largest |.| of linear functions is convex), so
  the spacings where it is within its limit form one interval too. Each end is bracketed by
  steps doubling from 1 mm outward and located to ``SPACING_TOL_MM`` (Illinois; the value
  returned is the last accepted spacing found: the design is accepted there).

Units: mm, rad, s as in the core.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from study.model.compiled import JIT as _JIT
from study.model.compiled import at_angle, at_speed, false_position, illinois, loop_positions, params
from study.model.hole import hole_depth_nodes
from study.model.kernel import _TWO_PI, _Y, _cycle_extremes, _hole_width, _state, _x_at
from study.model.kernel import FASTMATH as _FASTMATH
from study.model.kinematics import Mechanism, as_design_array, crank_grid
from study.model.metrics import Acceptance
from study.model.refine import VX_STEP

#: the spacing metrics, in the order of :func:`spacing_metrics`' columns [mm]
SPACING_METRICS = ("spacing_accepted_min_mm", "spacing_accepted_max_mm", "spacing_zero_speed_mm")
#: the spacings searched for a design's accepted interval [mm]: 100..600 (growers plant rapeseed
#: at 200..300 mm, Trans. CSAM 2019)
SPACING_SEARCH_MM = (100.0, 600.0)
#: the tolerance at each end of the accepted interval (issue 20: located to 0.1 mm) [mm]
SPACING_TOL_MM = 0.01
#: the first step outward from the configured spacing when bracketing an end (then doubled) [mm]
SPACING_FIRST_STEP_MM = 1.0


@nb.njit(fastmath=_FASTMATH, **_JIT)
def _hole_excess(prm, Y, j0, y_lo, nodes, omega, s, hole_max):
    """The hole width at spacing s (forward speed s omega / 2 pi) less its limit, <= 0 passes. [mm]"""
    return _hole_width(at_speed(prm, s * omega / _TWO_PI), Y, j0, y_lo, nodes, s) - hole_max


@nb.njit(fastmath=_FASTMATH, **_JIT)
def _end(prm, Y, j0, y_lo, nodes, omega, s0, g0, limit, hole_max, tol, step0):
    """The last spacing from s0 (excess g0 <= 0) towards ``limit`` (either side) with the hole
    width within its limit, ``limit`` if it passes there.

    Bracketed by a first step ``step0``, then steps a tenth past the crossing the secant through
    the last two points predicts (doubled where the excess does not rise); then the crossing
    located by the Illinois variant of regula falsi (the excess is close to linear in s: at each
    depth the distance between the branches is), each estimate followed by a probe ``tol / 2``
    beyond it, until the bracket is at most ``tol`` wide; a bisection step where an estimate
    leaves the bracket. About ten hole widths per design (paper-x: 4 and 5 for its two ends)."""
    sign = 1.0 if limit > s0 else -1.0
    inside, g_in, step = s0, g0, step0
    while True:
        s = inside + sign * step
        if sign * (s - limit) >= 0.0:
            s = limit
        g = _hole_excess(prm, Y, j0, y_lo, nodes, omega, s, hole_max)
        if g > 0.0:
            outside, g_out = s, g
            break
        rise = (g - g_in) / abs(s - inside)  # the excess's slope outward [mm/mm]
        inside, g_in = s, g
        if s == limit:
            return limit
        # the next step: past the secant's crossing (by a tenth), else doubled
        step = max(1.1 * -g / rise, step0) if rise > 0.0 else 2.0 * step
    side = 0
    for _ in range(200):
        if abs(outside - inside) <= tol:
            break
        s = false_position(inside, g_in, outside, g_out)
        if not (math.isfinite(s) and sign * (s - inside) > 0.0 and sign * (outside - s) > 0.0):
            s = 0.5 * (inside + outside)
        g = _hole_excess(prm, Y, j0, y_lo, nodes, omega, s, hole_max)
        inside, g_in, outside, g_out, side = illinois(inside, g_in, outside, g_out, side, s, g, g <= 0.0)
        t = s + side * (sign * 0.5 * tol)  # a probe just beyond: the bracket closes on a linear excess
        if sign * (t - inside) > 0.0 and sign * (outside - t) > 0.0:
            g = _hole_excess(prm, Y, j0, y_lo, nodes, omega, t, hole_max)
            if g <= 0.0:
                inside, g_in = t, g
            else:
                outside, g_out = t, g
    return inside


@nb.njit(parallel=True, fastmath=_FASTMATH, **_JIT)
def _spacings(x, th, l10, omega, sE, sH, s0, share, hole_max, nodes, ok, lo, hi, tol, step0, out):
    """The compiled body of :func:`spacing_metrics`: one parallel loop over the designs.

    Why one function: numba parallelises the loop over designs only within one function; each
    design's steps (its path's heights, its lowest point, vx there, the two ends) are helpers."""
    N, M = x.shape[0], th.shape[0]
    for n in nb.prange(N):
        prm = params(x, n, l10, omega, sE, sH, 0.0, 1.0)  # v = 0: P relative to the frame
        Y = np.empty(M)
        for i in range(M):
            Y[i] = loop_positions(prm, at_angle(th[i])).P.imag
        T = np.empty(2 * M + 2)
        V = np.empty(2 * M + 2)
        y_lo, t_lo, j_lo, _, _, _ = _cycle_extremes(prm, Y, 0.0, _Y, T, V)
        _, vP, _, _, _, _, _, _, _, trusted = _state(prm, t_lo)
        dx = vP.real / omega  # dX/dtheta3 [mm/rad]
        if not trusted:  # next to a dead point: the central difference, as the kernel's vx
            dx = (_x_at(prm, t_lo + VX_STEP) - _x_at(prm, t_lo - VX_STEP)) / (2.0 * VX_STEP)
        z = _TWO_PI * dx
        out[n, 2] = z if z > 0.0 else np.nan
        out[n, 0], out[n, 1] = np.nan, np.nan
        if not (ok[n] and z > 0.0):
            continue
        a = max(lo, z / (1.0 + share))  # where |vx| <= share v (closed form)
        b = min(hi, z / (1.0 - share)) if share < 1.0 else hi
        g0 = _hole_excess(prm, Y, j_lo, y_lo, nodes, omega, s0, hole_max)
        if not (a <= s0 <= b and g0 <= 0.0):
            continue
        out[n, 0] = _end(prm, Y, j_lo, y_lo, nodes, omega, s0, g0, a, hole_max, tol, step0) if a < s0 else s0
        out[n, 1] = _end(prm, Y, j_lo, y_lo, nodes, omega, s0, g0, b, hole_max, tol, step0) if b > s0 else s0


def spacing_metrics(
    x: np.ndarray,
    mechanism: Mechanism,
    acceptance: Acceptance,
    samples: int,
    accepted: np.ndarray | None = None,
) -> np.ndarray:
    """``SPACING_METRICS`` of N designs at the crank speed of ``mechanism``.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs in core units: l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad].
    mechanism : Mechanism
        The operating point (its spacing is the configured one), l10, the assembly modes.
    acceptance : Acceptance
        The hole width limit, its depths and the vx share of the forward speed.
    samples : int
        Crank samples per turn (as the path's evaluation). [-]
    accepted : bool array (N,) or None
        Each design's verdict ``accepted`` at the configured spacing (every criterion; those that
        do not depend on the spacing then hold at every spacing). None: no interval (NaN).

    Returns
    -------
    array (N, 3)
        The accepted interval's ends and the zero-speed spacing. [mm]
    """
    x = np.ascontiguousarray(as_design_array(x))
    th = crank_grid(samples)
    ok = np.zeros(len(x), dtype=bool) if accepted is None else np.asarray(accepted, dtype=bool)
    out = np.empty((len(x), len(SPACING_METRICS)))
    m = mechanism
    _spacings(x, th, float(m.l10), float(m.omega), float(m.sigma_E), float(m.sigma_H),
              float(m.spacing), float(acceptance.vx_max_share), float(acceptance.hole_width_max),
              hole_depth_nodes(acceptance.hole_depths), ok, *SPACING_SEARCH_MM, SPACING_TOL_MM,
              SPACING_FIRST_STEP_MM, out)  # fmt: skip
    return out
