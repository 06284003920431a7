"""The hole width: the largest distance between the path's entry and exit branches over the
planting depths (paper section 4), located by a depth grid and refined (Illinois steps).

``hole_width_max`` is the acceptance metric (over a depth range, refined), ``hole_width_at_depth``
the width at one depth on the samples (the paper's way, for the reproduction).

Pure numpy; units: mm, rad, s.
"""

from __future__ import annotations

import numpy as np

from study.model.kinematics import Kinematics
from study.model.refine import NEWTON_ITERATIONS, absolute_x, band_window, run_slots

#: depth step [mm] of the grid that brackets the hole width's stationary points before refinement
HOLE_DEPTH_STEP = 2.5
#: the stationary depth is refined to this bracket width [mm]
HOLE_DEPTH_TOL = 1e-9
#: planting depths over which the hole width is taken (paper section 4): the one place of the
#: 60..100 mm (``Acceptance.hole_depths`` and ``[acceptance] hole_depths_mm`` default to it) [mm]
HOLE_DEPTHS = (60.0, 100.0)


def _branches(kin: Kinematics, rows: np.ndarray, j0: np.ndarray, level: np.ndarray):
    """Entry and exit crossings of ``level`` by the path around the lowest sample j0, for the
    designs ``rows``: the horizontal distance w = X_exit - X_entry [mm] and dw/d(level) [-].
    Where the path stays below the level the whole revolution, w is one plant spacing (the
    limit as the level reaches the highest point) and dw/d(level) is 0. (K,) each"""
    T, _, _, first, last, everywhere, _ = run_slots(kin, j0, level, True, rows)
    w = np.full(rows.size, kin.spacing)
    dw = np.zeros(rows.size)
    n = np.flatnonzero(~everywhere)
    if n.size:
        ins = kin.at(rows[n], T[n, first[n] - 1])
        out = kin.at(rows[n], T[n, last[n] + 1])
        w[n] = out.X_P[:, 0] - ins.X_P[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = out.VX_P[:, 0] / out.VY_P[:, 0] - ins.VX_P[:, 0] / ins.VY_P[:, 0]
        dw[n] = np.where(np.isfinite(slope), slope, 0.0)
    return w, dw


def hole_depth_nodes(depths: tuple[float, float]) -> np.ndarray:
    """Depths [mm] at which the hole width is first found: ``depths`` every HOLE_DEPTH_STEP."""
    d0, d1 = (float(v) for v in depths)
    return np.linspace(d0, d1, max(2, int(np.ceil((d1 - d0) / HOLE_DEPTH_STEP)) + 1))


def _illinois_depth(kin, rows, j0, y_lo, a, b, fa, fb):
    """Depths in [a, b] where dw/dh = 0 (it changes sign: fa, fb), by the Illinois method.
    Stops when the bracket is narrower than ``HOLE_DEPTH_TOL``. Returns the final bracket's two
    ends [mm] (K,) each: where w itself jumps (the band around the lowest point merges with
    another dip) the sign change is a jump, and w is taken on both sides of it."""
    a, b, fa, fb = (np.array(v, dtype=np.float64) for v in (a, b, fa, fb))
    side = np.zeros(rows.size)
    active = np.arange(rows.size)
    for _ in range(4 * NEWTON_ITERATIONS):
        if active.size == 0:
            break
        A, B, FA, FB, sd = a[active], b[active], fa[active], fb[active], side[active]
        with np.errstate(divide="ignore", invalid="ignore"):
            h = (A * FB - B * FA) / (FB - FA)
        h = np.where(np.isfinite(h) & (h >= A) & (h <= B), h, 0.5 * (A + B))
        _, f = _branches(kin, rows[active], j0[active], y_lo[active] + h)
        left = np.sign(f) == np.sign(FA)
        FB = np.where(left & (sd == 1), 0.5 * FB, FB)
        FA = np.where(~left & (sd == -1), 0.5 * FA, FA)
        A, FA = np.where(left, h, A), np.where(left, f, FA)
        B, FB = np.where(left, B, h), np.where(left, FB, f)
        a[active], b[active], fa[active], fb[active], side[active] = A, B, FA, FB, np.where(left, 1.0, -1.0)
        active = active[(B - A > HOLE_DEPTH_TOL) & (f != 0)]
    return a, b


def hole_width_max(
    kin: Kinematics, j_lo: np.ndarray, y_lo: np.ndarray, depths: tuple[float, float] = HOLE_DEPTHS
) -> tuple[np.ndarray, np.ndarray]:
    """Largest horizontal distance between the entry and exit branches of the absolute path
    over planting depths ``depths`` above the lowest point (paper section 4), on the
    continuous path.

    The distance w(h) between the branches at depth h is found at depths every
    ``HOLE_DEPTH_STEP`` mm (each crossing refined on the closed form); where dw/dh changes
    sign between two of them the stationary depth is refined (Illinois method on dw/dh, the
    branches' slopes VX/VY). The largest |w| over those and the interval's ends is returned.

    Parameters
    ----------
    j_lo : int array (N,)
        Sample index next to the lowest point. [-]
    y_lo : array (N,)
        Height of the lowest point. [mm]
    depths : (float, float)
        Planting depths, lowest first. [mm]

    Returns
    -------
    width, depth : arrays (N,)
        The largest |w| [mm] and the depth where it occurs [mm].
    """
    d0, d1 = (float(v) for v in depths)
    nodes = hole_depth_nodes((d0, d1))
    N = y_lo.size
    rows = np.arange(N)
    W = np.empty((N, nodes.size))
    dW = np.empty((N, nodes.size))
    for i, d in enumerate(nodes):
        W[:, i], dW[:, i] = _branches(kin, rows, j_lo, y_lo + d)
    best = np.abs(W).argmax(axis=1)
    width, depth = np.abs(W[rows, best]), nodes[best]
    n, i = np.nonzero(dW[:, :-1] * dW[:, 1:] < 0)
    if n.size:
        ends = _illinois_depth(kin, n, j_lo[n], y_lo[n], nodes[i], nodes[i + 1], dW[n, i], dW[n, i + 1])
        for hs in ends:
            w, _ = _branches(kin, n, j_lo[n], y_lo[n] + hs)
            # a design may have several stationary depths: keep the largest
            for k in np.flatnonzero(np.abs(w) > width[n]):
                if abs(w[k]) > width[n[k]]:
                    width[n[k]], depth[n[k]] = abs(w[k]), hs[k]
    return width, depth


def hole_width_at_depth(kin: Kinematics, depth: float) -> np.ndarray:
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
