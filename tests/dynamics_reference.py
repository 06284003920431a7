"""An independent reference for the kinetostatics, sharing nothing with ``study.model``.

It does not reuse the package's kinematics, its mass bookkeeping or its group-by-group solution:

- positions: each dyad is closed by the law of cosines (the angle at D between D->F and D->E; at
  G between G->C and G->H), written afresh, then polished by Newton's method on the paper's loop
  closure equations (8) and (12) in the link angles theta4, theta5 and theta8, theta9;
- velocities and accelerations: 8th-order central differences in the crank angle (the link
  angles and the centres of mass, as functions of theta3), times omega and omega^2;
- forces: the full 18 x 18 Newton-Euler system of the six bodies (16 pin-force components and
  the two crank torques) assembled at once at every sample and solved with numpy.linalg.solve.

Conventions as the package states them: the crank torques are applied by the drive, positive
counter-clockwise; a pin force is the force on the body nearer the frame (the frame at A, B, C;
AD at D; DEG at E and G; BF at F; CH at H). SI units: [m], [kg], [N], [N m]. The design comes in
core units (lengths [mm], angles [rad]).
"""

from __future__ import annotations

import numpy as np

PINS = ("A", "B", "C", "D", "E", "F", "G", "H")

# 8th-order central difference stencils (offsets -4..4) of the first and second derivatives.
D1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
D2 = np.array([-1 / 560, 8 / 315, -1 / 5, 8 / 5, -205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560])
OFFSETS = np.arange(-4, 5)


def _e(a):
    return np.cos(a) + 1j * np.sin(a)


def link_angles(x, th3, l10=300.0):
    """theta4, theta5, theta8, theta9 [rad] at crank angles th3 [rad], for one design x (14,).

    The paper's assembly mode: E on the right of D->F, H on the left of G->C.
    """
    l1, l2, l3, l4, l5, l6, l7, l8, l9, th1, th2, alpha, beta, gamma = x
    B = l1 * _e(th1)
    C = l2 * _e(th2)
    D = l3 * _e(th3)
    F = B + l6 * _e(th3 + gamma)
    # law of cosines at D; "right of D->F" is the clockwise side
    dDF = np.abs(F - D)
    phi = np.arccos((l4**2 + dDF**2 - l5**2) / (2 * l4 * dDF))
    E = D + l4 * _e(np.angle(F - D) - phi)
    th4 = np.angle(D - E)
    th5 = np.angle(E - F)
    # Newton on loop (8): l1 e1 + l6 e(th3 + gamma) + l5 e5 + l4 e4 - l3 e3 = 0
    for _ in range(4):
        r = l1 * _e(th1) + l6 * _e(th3 + gamma) + l5 * _e(th5) + l4 * _e(th4) - l3 * _e(th3)
        j4, j5 = 1j * l4 * _e(th4), 1j * l5 * _e(th5)
        det = j4.real * j5.imag - j4.imag * j5.real
        d4 = (r.real * j5.imag - r.imag * j5.real) / det
        d5 = (j4.real * r.imag - j4.imag * r.real) / det
        th4, th5 = th4 - d4, th5 - d5
    G = D + l7 * _e(th4 + np.pi + alpha)
    dGC = np.abs(C - G)
    psi = np.arccos((l9**2 + dGC**2 - l8**2) / (2 * l9 * dGC))
    H = G + l9 * _e(np.angle(C - G) + psi)
    th9 = np.angle(G - H)
    th8 = np.angle(H - C)
    # Newton on loop (12): l2 e2 + l8 e8 + l9 e9 - l3 e3 - l7 e7 = 0
    for _ in range(4):
        r = l2 * _e(th2) + l8 * _e(th8) + l9 * _e(th9) - l3 * _e(th3) - l7 * _e(th4 + np.pi + alpha)
        j8, j9 = 1j * l8 * _e(th8), 1j * l9 * _e(th9)
        det = j8.real * j9.imag - j8.imag * j9.real
        d8 = (r.real * j9.imag - r.imag * j9.real) / det
        d9 = (j8.real * r.imag - j8.imag * r.real) / det
        th8, th9 = th8 - d8, th9 - d9
    return th4, th5, th8, th9


def joints(x, th3, l10=300.0):
    """Positions of A..H and P [m] at crank angles th3, for one design x (14,)."""
    l1, l2, l3, l4, l5, l6, l7, l8, l9, th1, th2, alpha, beta, gamma = x
    th4, th5, th8, th9 = link_angles(x, th3, l10)
    D = l3 * _e(th3)
    E = D - l4 * _e(th4)
    G = D + l7 * _e(th4 + np.pi + alpha)
    H = G - l9 * _e(th9)
    out = {
        "A": 0 * D, "B": l1 * _e(th1) + 0 * D, "C": l2 * _e(th2) + 0 * D, "D": D, "E": E,
        "F": l1 * _e(th1) + l6 * _e(th3 + gamma), "G": G, "H": H,
        "P": G + l10 * _e(th9 + np.pi + beta), "th": {"DEG": th4, "EF": th5, "CH": th8, "GHP": th9},
    }  # fmt: skip
    return {k: (v * 1e-3 if k != "th" else v) for k, v in out.items()}


def body_layout(x, mass, l10=300.0):
    """For each body: its pins and its mass elements, as functions of the joint positions.

    Returns name -> (pins with the sign of the unknown pin force on this body, list of elements
    (mass [kg], position function of the joints dict, own inertia [kg m^2])).
    """
    rho = mass.link_mass_kg_per_m
    L = dict(zip(("l1", "l2", "l3", "l4", "l5", "l6", "l7", "l8", "l9"), np.asarray(x[:9]) * 1e-3))
    L["l10"] = l10 * 1e-3

    def bar(p, q, length):
        m = rho * length
        return (m, lambda j: 0.5 * (j[p] + j[q]), m * length**2 / 12)

    s = mass.planting_unit_offset_mm / l10
    unit = (
        mass.planting_unit_mass_kg,
        lambda j: j["G"] + s * (j["P"] - j["G"]),
        mass.planting_unit_inertia_kg_m2,
    )
    return {
        "AD": ({"A": -1, "D": +1}, [bar("A", "D", L["l3"])]),
        "BF": ({"B": -1, "F": +1}, [bar("B", "F", L["l6"])]),
        "DEG": ({"D": -1, "E": +1, "G": +1}, [bar("D", "E", L["l4"]), bar("D", "G", L["l7"])]),
        "EF": ({"E": -1, "F": -1}, [bar("E", "F", L["l5"])]),
        "CH": ({"C": -1, "H": +1}, [bar("C", "H", L["l8"])]),
        "GHP": ({"G": -1, "H": -1}, [bar("G", "H", L["l9"]), bar("G", "P", L["l10"]), unit]),
    }


def reference(x, th3, omega, mass, l10=300.0, h=4e-3):
    """Crank torques [N m] and pin forces [N] (complex) of one design at crank angles th3 (S,).

    Returns a dict: "T_AD", "T_BF", and "F_A".."F_H", arrays (S,).
    """
    th3 = np.asarray(th3, dtype=float)
    stencil = th3[None, :] + h * OFFSETS[:, None]  # (9, S)
    j = joints(x, stencil, l10)
    layout = body_layout(x, mass, l10)
    g = -1j * mass.gravity_m_s2
    S = th3.size
    A = np.zeros((S, 18, 18))
    b = np.zeros((S, 18))
    col = {p: 2 * k for k, p in enumerate(PINS)}
    for k, (name, (pins, elements)) in enumerate(layout.items()):
        m_tot = sum(m for m, _, _ in elements)
        c = sum(m * pos(j) for m, pos, _ in elements) / m_tot  # (9, S)
        a_c = omega**2 * np.tensordot(D2, c, axes=1) / h**2
        c0 = c[4]
        inertia = sum(i0 + m * np.abs(pos(j)[4] - c0) ** 2 for m, pos, i0 in elements)
        if name in ("AD", "BF"):
            alpha = np.zeros(S)
        else:
            th = j["th"][name]
            dth = np.angle(np.exp(1j * (th - th[4])))  # unwrapped about the centre sample
            alpha = omega**2 * np.tensordot(D2, dth, axes=1) / h**2
        r0 = 3 * k
        for p, sign in pins.items():
            arm = j[p][4] - c0
            A[:, r0, col[p]] = sign
            A[:, r0 + 1, col[p] + 1] = sign
            # (arm x F) = arm_x F_y - arm_y F_x
            A[:, r0 + 2, col[p]] = -sign * arm.imag
            A[:, r0 + 2, col[p] + 1] = sign * arm.real
        if name == "AD":
            A[:, r0 + 2, 16] = 1.0
        if name == "BF":
            A[:, r0 + 2, 17] = 1.0
        rhs = m_tot * a_c - m_tot * g
        b[:, r0] = rhs.real
        b[:, r0 + 1] = rhs.imag
        b[:, r0 + 2] = inertia * alpha
    u = np.linalg.solve(A, b[..., None])[..., 0]
    out = {"T_AD": u[:, 16], "T_BF": u[:, 17]}
    for p in PINS:
        out[f"F_{p}"] = u[:, col[p]] + 1j * u[:, col[p] + 1]
    return out
