"""Fast kinetostatics: the compiled (numba) twin of the reference ``study.model.dynamics``.

For N designs at the operating point it computes, over one crank turn, the two crank torques, the
eight pin forces, the shaking force and moment, the drive power and the kinetic energy, and
returns their peaks (``DYNAMICS_METRICS``). The equations are the reference's: every moving
link a uniform slender bar between its joint centres, DE+DG and GH+GP (with the planting unit)
rigid bodies, the soil's vertical reaction on P below the surface, both cranks at the same
constant speed; Newton-Euler solved one Assur group at a
time (dyad GHC, dyad DEF, the two cranks), each group a 2x2 system for the pin force at its
outer joint of the first link (moments about the inner joint), the rest from force balances.

Units: the kinematics in mm, rad, s as in the core; the dynamics in SI inside each sample
(positions converted to m), results in N, N m, W, J.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from study.model.columns import DYNAMICS_COLUMNS
from study.model.compiled import JIT as _JIT
from study.model.compiled import cross as _cross
from study.model.compiled import loop, loop_positions, params
from study.model.dynamics import MassModel
from study.model.kinematics import Mechanism, as_design_array, crank_grid

#: the kernel's dynamics metrics, in the order of its output columns (``dynamics.cycle_metrics``'s
#: keys, units in the names)
DYNAMICS_METRICS = DYNAMICS_COLUMNS  # study.model.columns, the one table of columns
_K = len(DYNAMICS_METRICS)
_MM = 1e-3  # m per mm


@nb.njit(inline="always", **_JIT)
def _solve2(u, w, a, b):
    """The plane vector X with u x X = a and w x X = b (Cramer's rule)."""
    det = _cross(u, w)
    return complex((a * w.real - b * u.real) / det, (a * w.imag - b * u.imag) / det)


@nb.njit(inline="always", **_JIT)
def _bar(m, r0, r1, a0, a1, I_alpha, g, Q):
    """A uniform bar of mass m from r0 to r1 (accelerations a0, a1; I alpha about its centre):
    its d'Alembert load (m (g - a_c)) and that load's moment about Q, minus I alpha; SI."""
    c = 0.5 * (r0 + r1)
    load = m * (complex(0.0, -g) - 0.5 * (a0 + a1))
    return load, _cross(c - Q, load) - I_alpha


@nb.njit(inline="always", **_JIT)
def _sq(z):
    """|z|^2 of a plane vector given as a complex number."""
    return z.real * z.real + z.imag * z.imag


@nb.njit(parallel=True, **_JIT)
def _dynamics(x, c3, s3, l10, omega, sE, sH, mass, out):
    """The compiled body of :func:`dynamics_metrics`: one parallel loop over the designs, writing
    each design's peaks into ``out``.

    Why one function: numba parallelises the loop over designs (``prange``) only within one
    function, and the per-sample Newton-Euler solution (two dyads, two cranks) feeds the running
    peaks of that design without storing the cycle; its steps are the closed form
    (``compiled.loop``, in m) and the helpers above (``_bar``, ``_solve2``)."""
    rho, m_unit, offset, I_unit, g = mass[0], mass[1], mass[2] * _MM, mass[3], mass[4]
    soil, depth = mass[5], mass[6] * _MM
    N, M = x.shape[0], c3.shape[0]
    w = omega
    for n in nb.prange(N):
        l3, l4, l5, l6 = x[n, 2] * _MM, x[n, 3] * _MM, x[n, 4] * _MM, x[n, 5] * _MM
        l7, l8, l9 = x[n, 6] * _MM, x[n, 7] * _MM, x[n, 8] * _MM
        L10 = l10 * _MM
        m3, m6, m4, m5, m7, m8, m9, m10 = rho * l3, rho * l6, rho * l4, rho * l5, rho * l7, \
            rho * l8, rho * l9, rho * L10  # fmt: skip
        prm = params(x, n, l10, omega, sE, sH, 0.0, _MM)  # in m
        B, C = complex(prm[0], prm[1]), complex(prm[2], prm[3])
        s = offset / L10
        m_all = m3 + m6 + m4 + m5 + m7 + m8 + m9 + m10 + m_unit
        # moments of inertia about the centres [kg m^2]: the cranks, DEG, EF, GHP, CH
        I3, I6, I5, I8 = m3 * l3 * l3 / 12.0, m6 * l6 * l6 / 12.0, m5 * l5 * l5 / 12.0, m8 * l8 * l8 / 12.0
        I4, I7, I9, I10 = (
            m4 * l4 * l4 / 12.0,
            m7 * l7 * l7 / 12.0,
            m9 * l9 * l9 / 12.0,
            m10 * L10 * L10 / 12.0,
        )
        T = np.empty(M)
        peaks = np.zeros(_K)
        surface = -np.inf  # the soil surface, above the lowest sampled point of P [m]
        if soil != 0.0:
            y_low = np.inf
            for i in range(M):
                y_low = min(y_low, loop_positions(prm, complex(c3[i], s3[i])).P.imag)
            surface = y_low + depth
        t_min, t_max, t_sq, p_max = np.inf, -np.inf, 0.0, 0.0
        e_min, e_max = np.inf, -np.inf
        ok = True
        for i in range(M):
            q = loop(prm, complex(c3[i], s3[i]))  # the closed form at the sample, in m
            if not (q.m1 > 0.0 and q.m2 > 0.0):
                ok = False
                break
            D, E, F, G, H, P, BF, GP = q.D, q.E, q.F, q.G, q.H, q.P, q.BF, q.GP
            vD, aD, vE, aE, vF, aF, vG, aG = q.vD, q.aD, q.vE, q.aE, q.vF, q.aF, q.vG, q.aG
            vH, aH, vP, aP = q.vH, q.aH, q.vP, q.aP
            w4, a4, w5, a5, w9, a9, w8, a8 = q.w4, q.a4, q.w5, q.a5, q.w9, q.a9, q.w8, q.a8
            zero = 0j
            U = G + s * GP  # the planting unit's centre
            vU, aU = vG + s * (vP - vG), aG + s * (aP - aG)

            # dyad GHC: bodies GHP (bars GH, GP and the unit) and the rocker CH; moments about H
            L5a, M5a = _bar(m9, G, H, aG, aH, I9 * a9, g, H)
            L5b, M5b = _bar(m10, G, P, aG, aP, I10 * a9, g, H)
            L5u = m_unit * (complex(0.0, -g) - aU)
            lift = complex(0.0, soil) if P.imag < surface else 0j
            L5 = L5a + L5b + L5u + lift
            M5 = M5a + M5b + _cross(U - H, L5u) - I_unit * a9 + _cross(P - H, lift)
            L6, M6 = _bar(m8, C, H, zero, aH, I8 * a8, g, H)
            XG = _solve2(G - H, C - H, -M5, M6 - _cross(C - H, L5 + L6))  # on GHP at G, from DEG
            XH = -XG - L5  # on GHP at H, from the rocker
            XC = -XG - L5 - L6  # on the rocker at C, from the frame

            # dyad DEF: body DEG (bars DE, DG; carries -XG at G) and the link EF; moments about E
            L3a, M3a = _bar(m4, D, E, aD, aE, I4 * a4, g, E)
            L3b, M3b = _bar(m7, D, G, aD, aG, I7 * a4, g, E)
            L3 = L3a + L3b - XG
            M3 = M3a + M3b + _cross(G - E, -XG)
            L4, M4 = _bar(m5, E, F, aE, aF, I5 * a5, g, E)
            YD = _solve2(D - E, F - E, -M3, M4 - _cross(F - E, L3 + L4))  # on DEG at D, from AD
            YE = -YD - L3  # on DEG at E, from EF
            YF = -YD - L3 - L4  # on EF at F, from the crank BF

            # the cranks, each with -Y at its outer joint and the drive's couple
            L1, M1 = _bar(m3, 0j, D, zero, aD, 0.0, g, 0j)
            L2, M2 = _bar(m6, B, F, zero, aF, 0.0, g, B)
            T_AD = _cross(D, YD) - M1
            T_BF = _cross(F - B, YF) - M2
            ZA = YD - L1  # on AD at A, from the frame
            ZB = YF - L2  # on BF at B, from the frame

            t = T_AD + T_BF
            T[i] = t
            t_min, t_max, t_sq = min(t_min, t), max(t_max, t), t_sq + t * t
            p_max = max(p_max, t * w)
            peaks[5] = max(peaks[5], abs(T_AD))
            peaks[6] = max(peaks[6], abs(T_BF))
            # squared magnitudes here, their roots once per design
            peaks[8] = max(peaks[8], _sq(ZA))
            peaks[9] = max(peaks[9], _sq(ZB))
            peaks[10] = max(peaks[10], _sq(XC))
            peaks[11] = max(peaks[11], _sq(YD))
            peaks[12] = max(peaks[12], _sq(YE))
            peaks[13] = max(peaks[13], _sq(YF))
            peaks[14] = max(peaks[14], _sq(XG))
            peaks[15] = max(peaks[15], _sq(XH))
            # on the frame: -Z_A, -Z_B, -X_C and the drive's reaction couple -T, less the weights
            peaks[16] = max(peaks[16], _sq(-(ZA + ZB + XC) + complex(0.0, g * m_all)))
            x_weights = (m3 * 0.5 * D.real + m6 * (B.real + 0.5 * BF.real) + m4 * 0.5 * (D.real + E.real)
                         + m7 * 0.5 * (D.real + G.real) + m5 * 0.5 * (E.real + F.real)
                         + m9 * 0.5 * (G.real + H.real) + m10 * 0.5 * (G.real + P.real) + m_unit * U.real
                         + m8 * 0.5 * (C.real + H.real))  # fmt: skip
            Ms = _cross(B, -ZB) + _cross(C, -XC) - t + g * x_weights
            peaks[17] = max(peaks[17], abs(Ms))
            ke = 0.5 * (
                0.25 * (m3 * _sq(vD) + m6 * _sq(vF) + m4 * _sq(vD + vE) + m7 * _sq(vD + vG)
                        + m5 * _sq(vE + vF) + m9 * _sq(vG + vH) + m10 * _sq(vG + vP) + m8 * _sq(vH))
                + m_unit * _sq(vU) + (I3 + I6) * w * w + (I4 + I7) * w4 * w4 + I5 * w5 * w5
                + (I9 + I10 + I_unit) * w9 * w9 + I8 * w8 * w8
            )  # fmt: skip
            e_min, e_max = min(e_min, ke), max(e_max, ke)
        if not ok:
            out[n, :] = np.nan
            continue
        reversals = 0
        for i in range(M):
            if (T[i] > 0.0) != (T[i - 1] > 0.0):
                reversals += 1
        out[n, 0] = max(abs(t_min), abs(t_max))
        out[n, 1], out[n, 2], out[n, 3] = t_min, t_max, math.sqrt(t_sq / M)
        out[n, 4] = reversals
        out[n, 5], out[n, 6] = peaks[5], peaks[6]
        for k in range(8, 17):
            peaks[k] = math.sqrt(peaks[k])
        out[n, 7] = peaks[8:16].max()
        out[n, 8:16] = peaks[8:16]
        out[n, 16], out[n, 17] = peaks[16], peaks[17]
        out[n, 18], out[n, 19] = p_max, e_max - e_min


def dynamics_metrics(
    x: np.ndarray, mechanism: Mechanism, mass: MassModel = MassModel(), samples: int = 360
) -> np.ndarray:
    """The peaks of ``DYNAMICS_METRICS`` of N designs over one turn at the operating point.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    mechanism : Mechanism
        l10 [mm], the crank speed omega [rad/s] and the assembly modes (the forward speed does
        not enter the dynamics).
    mass : MassModel
        The mass model (``study.model.dynamics``).
    samples : int
        Crank samples per turn; peaks are taken over the samples. [-]

    Returns
    -------
    array (N, 20)
        Columns ``DYNAMICS_METRICS``: torques [N m], forces [N], power [W], energy [J], reversals
        [-]; NaN for a design that cannot be assembled over the whole turn.
    """
    x = as_design_array(x)
    th = crank_grid(samples)
    out = np.empty((x.shape[0], _K))
    m = mechanism
    _dynamics(x, np.cos(th), np.sin(th), float(m.l10), float(m.omega), float(m.sigma_E),
              float(m.sigma_H), _mass_vector(mass), out)  # fmt: skip
    return out


def _mass_vector(mass: MassModel) -> np.ndarray:
    """The mass model as the kernel takes it. [kg/m, kg, mm, kg m^2, m/s^2, N, mm]"""
    return np.array([
        mass.link_mass_kg_per_m, mass.planting_unit_mass_kg, mass.planting_unit_offset_mm,
        mass.planting_unit_inertia_kg_m2, mass.gravity_m_s2, mass.soil_force_N, mass.soil_depth_mm,
    ], dtype=np.float64)  # fmt: skip
