"""Closed-form kinematics of the double five-bar planting mechanism (paper section 2).

Pure numpy: no I/O, no pandas, no plotting. Units inside this module: mm, rad, s.

Geometry (paper Fig. 2, table 1). The frame is A (origin), B = l1 e(theta1), C = l2 e(theta2),
where e(phi) = (cos phi, sin phi) and angles are measured from +x, counter-clockwise positive.
The two cranks turn at the same speed omega:

    D = l3 e(theta3),            theta3 = omega t            (crank AD)
    F = B + l6 e(theta6),        theta6 = theta3 + gamma     (crank BF)

Dyad 1 (links DE = l4, EF = l5) closes loop (8): E is an intersection of the circles (D, l4) and
(F, l5). The rigid link DEG carries G = D + l7 e(theta7), theta7 = theta4 + pi + alpha, where theta4
is the angle of the vector E->D (equation 7). Dyad 2 (links GH = l9, rocker CH = l8) closes loop
(12): H is an intersection of the circles (G, l9) and (C, l8). The duckbill GP is rigid with GH:
P = G + l10 e(theta10), theta10 = theta9 + pi + beta, theta9 the angle of the vector H->G
(equation 13). The absolute (ground) path is X_P = x_P - v t, Y_P = y_P (equation 14).

Points are complex numbers z = x + i y throughout, so a rotation by phi is a product with
exp(i phi).

Assembly modes. Each dyad closes in two ways. ``sigma_E = -1`` puts E on the right of the directed
line D->F, ``sigma_H = +1`` puts H on the left of the directed line G->C. That combination (the
default) is the only one of the four that reproduces the paper's path (height 299.6 mm, lowest
point at crank 111 deg, highest at 267 deg for the paper's vector X; the other three give heights
of 294, 143 and 129 mm and extreme points at other crank angles, see
``tests/test_kinematics.py::test_only_default_mode_reproduces_paper``).

Velocities and accelerations are analytic: each dyad's link angular velocities solve the
differentiated loop equation, a 2x2 linear system (Cramer's rule), and likewise for the angular
accelerations. Nothing is differenced.

When a triangle DEF or GHC cannot be formed (|DF| or |GC| outside the range the two links can
span) the dyad is continued with the links collinear (the nearest configuration), so positions
stay finite and the constraint margins stay graded; such samples are flagged in
``Kinematics.assembled``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from study.model.rules import POSITIVE, Rule, check_fields, ruled

#: Names of the 14 design variables, in the paper's order X = x(1)..x(14) (section 3.1).
DESIGN_VARIABLES: tuple[str, ...] = (
    "l1", "l2", "l3", "l4", "l5", "l6", "l7", "l8", "l9",
    "theta1", "theta2", "alpha", "beta", "gamma",
)  # fmt: skip
#: Indices of the five angular variables in the design vector.
ANGLE_INDEX = slice(9, 14)
N_VARIABLES = len(DESIGN_VARIABLES)


def plant_spacing(v: float, omega: float) -> float:
    """Plant spacing, the distance the machine travels in one crank revolution, 2 pi v / omega.

    The one definition used by the mechanism, the kinematics and the compiled kernel.

    Parameters
    ----------
    v : float
        Forward speed. [mm/s]
    omega : float
        Crank speed. [rad/s]

    Returns
    -------
    float
        [mm]
    """
    return v * 2.0 * np.pi / omega


#: an assembly mode: which of a dyad's two closures
_SIGN = Rule(kind="choice", choices=(-1, 1), reason="must be -1 or +1")


@dataclass(frozen=True)
class Mechanism:
    """Fixed parameters of the mechanism and the assembly mode (paper section 3.1).

    Parameters
    ----------
    l10 : float
        Length GP of the duckbill, from G to its tip P. [mm] (paper: 300 mm)
    v : float
        Forward speed of the machine, along -x. [mm/s] (paper: 0.3 m/s = 300 mm/s)
    omega : float
        Angular speed of both cranks, counter-clockwise. [rad/s] (paper: 2 pi rad/s, 60 r/min)
    sigma_E : int
        Assembly mode of dyad DEF: -1 puts E on the right of the directed line D->F, +1 on its
        left. [-] (default -1, the paper's mode)
    sigma_H : int
        Assembly mode of dyad GHC: +1 puts H on the left of the directed line G->C, -1 on its
        right. [-] (default +1, the paper's mode)
    """

    l10: float = ruled(300.0, POSITIVE)
    v: float = ruled(300.0, POSITIVE)
    omega: float = ruled(2.0 * np.pi, POSITIVE)
    sigma_E: int = ruled(-1, _SIGN)
    sigma_H: int = ruled(1, _SIGN)

    @property
    def period(self) -> float:
        """Duration of one crank revolution, 2 pi / omega. [s]"""
        return 2.0 * np.pi / self.omega

    @property
    def spacing(self) -> float:
        """Plant spacing, the distance travelled in one revolution (``plant_spacing``). [mm]"""
        return plant_spacing(self.v, self.omega)

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad parameter (each field's rule)."""
        check_fields(self)


@dataclass(frozen=True)
class Kinematics:
    """Positions, velocities and accelerations of every joint over a set of crank angles.

    Every array has shape (N, M): N designs, M crank samples. Points are complex, x + i y,
    in the frame of the machine (origin A). [mm], velocities [mm/s], accelerations [mm/s^2].
    Angles are [rad], link angular velocities [rad/s].
    """

    theta3: np.ndarray  #: crank angle of AD [rad], shape (N, M) or broadcastable
    t: np.ndarray  #: time, theta3 / omega [s]
    B: np.ndarray  #: frame point B [mm] (N, 1)
    C: np.ndarray  #: frame point C [mm] (N, 1)
    D: np.ndarray
    E: np.ndarray
    F: np.ndarray
    G: np.ndarray
    H: np.ndarray
    P: np.ndarray
    vP: np.ndarray  #: velocity of P relative to the machine [mm/s]
    aP: np.ndarray  #: acceleration of P [mm/s^2] (the same on the ground)
    omega9: np.ndarray  #: angular velocity of GH and of the duckbill GP [rad/s]
    margin_DEF: np.ndarray  #: (h/l4)^2 of dyad 1; < 0 where DEF cannot be formed [-]
    margin_GHC: np.ndarray  #: (h/l9)^2 of dyad 2; < 0 where GHC cannot be formed [-]
    v: float  #: forward speed [mm/s]
    omega: float  #: crank speed [rad/s]
    vG: np.ndarray | None = None  #: velocity of G [mm/s]
    aG: np.ndarray | None = None  #: acceleration of G [mm/s^2]
    alpha9: np.ndarray | None = None  #: angular acceleration of GH and the duckbill [rad/s^2]
    x: np.ndarray | None = None  #: the designs solved, (N, 14) [mm, rad]
    mechanism: Mechanism | None = None  #: the fixed parameters they were solved with

    def at(self, rows: np.ndarray, theta3: np.ndarray) -> Kinematics:
        """The same designs' kinematics at other crank angles, one angle per row.

        Parameters
        ----------
        rows : int array (K,)
            Design indices (rows of ``x``), repeats allowed. [-]
        theta3 : array (K,)
            One crank angle per row, any turn (X_P continues across revolutions). [rad]

        Returns
        -------
        Kinematics
            Arrays of shape (K, 1).
        """
        if self.x is None or self.mechanism is None:
            raise ValueError("these kinematics carry no design: solve them with kinematics.solve")
        return solve(self.x[rows], np.asarray(theta3, dtype=np.float64)[:, None], self.mechanism)

    @property
    def A(self) -> np.ndarray:
        """Frame point A, the origin. [mm]"""
        return np.zeros_like(self.B)

    @property
    def spacing(self) -> float:
        """Plant spacing, the distance the machine travels in one crank revolution. [mm]"""
        return plant_spacing(self.v, self.omega)

    @property
    def assembled(self) -> np.ndarray:
        """True where both triangles exist strictly (no dead point) at that sample. [-]"""
        return (self.margin_DEF > 0) & (self.margin_GHC > 0)

    @property
    def X_P(self) -> np.ndarray:
        """Absolute horizontal position of P, x_P - v t (equation 14). [mm]"""
        return self.P.real - self.v * self.t

    @property
    def Y_P(self) -> np.ndarray:
        """Absolute vertical position of P (equation 14). [mm]"""
        return self.P.imag

    @property
    def VX_P(self) -> np.ndarray:
        """Absolute horizontal velocity of P. [mm/s]"""
        return self.vP.real - self.v

    @property
    def VY_P(self) -> np.ndarray:
        """Absolute vertical velocity of P. [mm/s]"""
        return self.vP.imag

    @property
    def theta4(self) -> np.ndarray:
        """Angle of DE, the vector E->D (equation 7). [rad] in (-pi, pi]"""
        return np.angle(self.D - self.E)

    @property
    def theta5(self) -> np.ndarray:
        """Angle of EF, the vector F->E (equation 6). [rad] in (-pi, pi]"""
        return np.angle(self.E - self.F)

    @property
    def theta7(self) -> np.ndarray:
        """Angle of DG, the vector D->G; theta4 + pi + alpha. [rad] in (-pi, pi]"""
        return np.angle(self.G - self.D)

    @property
    def theta8(self) -> np.ndarray:
        """Angle of the rocker CH, the vector C->H (equation 10). [rad] in (-pi, pi]"""
        return np.angle(self.H - self.C)

    @property
    def theta9(self) -> np.ndarray:
        """Angle of GH, the vector H->G (equation 11). [rad] in (-pi, pi]"""
        return np.angle(self.G - self.H)

    @property
    def theta10(self) -> np.ndarray:
        """Angle of the duckbill GP, the vector G->P; theta9 + pi + beta. [rad] in (-pi, pi]"""
        return np.angle(self.P - self.G)

    @property
    def transmission_DEF(self) -> np.ndarray:
        """Transmission angle of dyad 1, the angle DEF at E between ED and EF. [rad] in [0, pi]"""
        return np.abs(np.angle((self.D - self.E) / (self.F - self.E)))

    @property
    def transmission_GHC(self) -> np.ndarray:
        """Transmission angle of dyad 2, the angle GHC at H between HG and HC. [rad] in [0, pi]"""
        return np.abs(np.angle((self.G - self.H) / (self.C - self.H)))


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """z-component of the cross product of two plane vectors given as complex numbers."""
    return (p.conjugate() * q).imag


def _dyad(P0, P1, r0, r1, sigma):
    """Joint Q with |Q - P0| = r0 and |Q - P1| = r1, on side ``sigma`` of the line P0->P1.

    Returns Q [mm] and the normalised margin (h / r0)^2, where h is the distance of Q from the
    line P0 P1: positive where the triangle exists, negative where it does not (then Q is
    continued at h = 0, the links collinear).
    """
    d = P1 - P0
    dist = np.abs(d)
    # a: distance from P0 to the foot of Q on the line P0->P1.
    a = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist)
    margin = (r0 * r0 - a * a) / (r0 * r0)
    h = r0 * np.sqrt(np.clip(margin, 0.0, None))
    Q = P0 + (a + 1j * sigma * h) * (d / dist)
    return Q, margin


def _dyad_rates(Q, P0, vP0, aP0, P1, vP1, aP1):
    """Angular velocities and accelerations of the links P0-Q and P1-Q of a dyad.

    Q moves with both links: vQ = vP0 + i w0 (Q - P0) = vP1 + i w1 (Q - P1), and
    aQ = aP0 + (i a0 - w0^2)(Q - P0) = aP1 + (i a1 - w1^2)(Q - P1).
    Each is a real 2x2 system in (w0, w1) and (a0, a1), solved by Cramer's rule.
    [rad/s], [rad/s^2]; infinite at a dead point (collinear links).
    """
    u = 1j * (Q - P0)
    w = -1j * (Q - P1)
    det = _cross(u, w)
    with np.errstate(divide="ignore", invalid="ignore"):
        rhs = vP1 - vP0
        w0 = _cross(rhs, w) / det
        w1 = _cross(u, rhs) / det
        rhs = aP1 - aP0 + w0 * w0 * (Q - P0) - w1 * w1 * (Q - P1)
        a0 = _cross(rhs, w) / det
        a1 = _cross(u, rhs) / det
    return w0, w1, a0, a1


def as_design_array(x: np.ndarray) -> np.ndarray:
    """Return x as a float64 array of shape (N, 14), accepting a single design of shape (14,)."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2 or x.shape[1] != N_VARIABLES:
        raise ValueError(f"design array must have shape (N, {N_VARIABLES}), got {x.shape}")
    return x


def crank_grid(samples: int) -> np.ndarray:
    """``samples`` crank angles evenly spread over one revolution, starting at 0. [rad]"""
    if int(samples) != samples or samples < 8:
        raise ValueError(f"samples must be an integer >= 8, got {samples!r}")
    return np.arange(int(samples)) * (2.0 * np.pi / int(samples))


def solve(x: np.ndarray, theta3: np.ndarray, mechanism: Mechanism = Mechanism()) -> Kinematics:
    """Solve both loop closures (equations 8 and 12) for N designs at M crank angles.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    theta3 : array (M,) or (N, M)
        Crank angles of AD, theta3 = omega t. [rad]
    mechanism : Mechanism
        Fixed parameters (l10 [mm], v [mm/s], omega [rad/s]) and assembly modes.

    Returns
    -------
    Kinematics
        Every joint's position, P's velocity and acceleration, margins; arrays (N, M).
    """
    x = as_design_array(x)
    l1, l2, l3, l4, l5, l6, l7, l8, l9, th1, th2, alpha, beta, gamma = (
        x[:, k : k + 1] for k in range(N_VARIABLES)
    )
    m = mechanism
    th3 = np.broadcast_to(np.asarray(theta3, dtype=np.float64), (x.shape[0], np.shape(theta3)[-1]))
    w = m.omega

    B = l1 * np.exp(1j * th1)
    C = l2 * np.exp(1j * th2)
    D = l3 * np.exp(1j * th3)
    vD = 1j * w * D
    aD = -w * w * D
    BF = l6 * np.exp(1j * (th3 + gamma))
    F = B + BF
    vF = 1j * w * BF
    aF = -w * w * BF

    # Dyad 1: E from D (link l4) and F (link l5).
    E, margin_DEF = _dyad(D, F, l4, l5, m.sigma_E)
    w4, _, a4, _ = _dyad_rates(E, D, vD, aD, F, vF, aF)
    # Rigid link DEG: G - D = (l7 / l4) exp(i alpha) (E - D), turning with DE at w4.
    DG = (l7 / l4) * np.exp(1j * alpha) * (E - D)
    G = D + DG
    vG = vD + 1j * w4 * DG
    aG = aD + (1j * a4 - w4 * w4) * DG

    # Dyad 2: H from G (link l9) and C (rocker l8, C fixed).
    H, margin_GHC = _dyad(G, C, l9, l8, m.sigma_H)
    zero = np.zeros_like(G)
    w9, _, a9, _ = _dyad_rates(H, G, vG, aG, C, zero, zero)
    # Duckbill rigid with GH: P - G = (l10 / l9) exp(i beta) (H - G), turning at w9.
    GP = (m.l10 / l9) * np.exp(1j * beta) * (H - G)
    P = G + GP
    vP = vG + 1j * w9 * GP
    aP = aG + (1j * a9 - w9 * w9) * GP

    return Kinematics(
        theta3=th3, t=th3 / w, B=B, C=C, D=D, E=E, F=F, G=G, H=H, P=P, vP=vP, aP=aP,
        omega9=w9, margin_DEF=margin_DEF, margin_GHC=margin_GHC, v=m.v, omega=m.omega,
        vG=vG, aG=aG, alpha9=a9, x=x, mechanism=m,
    )  # fmt: skip


def df_range(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact range of the distance |DF| over a whole continuous crank revolution.

    D - F = -B + (l3 - l6 exp(i gamma)) exp(i theta3): a circle of radius
    R = |l3 - l6 exp(i gamma)| about -B, so |DF| runs from |l1 - R| to l1 + R. Dyad 1 can be
    assembled over the whole continuous cycle iff |l4 - l5| < |l1 - R| and l1 + R < l4 + l5.

    Returns
    -------
    (min, max) : arrays (N,)
        [mm]
    """
    x = as_design_array(x)
    R = np.abs(x[:, 2] - x[:, 5] * np.exp(1j * x[:, 13]))
    return np.abs(x[:, 0] - R), x[:, 0] + R
