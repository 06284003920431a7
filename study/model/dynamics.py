"""Kinetostatics of the double five-bar planting mechanism: crank torques, pin forces, shaking.

Pure numpy: no I/O, no pandas, no plotting. The kinematics come in in the core's units (mm, rad,
s); everything this module returns is SI: forces [N], torques and moments [N m], power [W],
energy [J], positions [m], velocities [m/s], accelerations [m/s^2]. The one conversion is ``MM``.

The paper gives no masses; the mass model (``MassModel``) is an assumption, each default with its
reason. Six moving bodies, every link a uniform slender bar between its joint centres (mass =
linear density x length, centre of mass at its middle, moment of inertia m L^2 / 12 about it):

    ======  =========================================  ======================================
    body    bars                                       turns with
    ======  =========================================  ======================================
    AD      crank AD (l3)                              theta3, at omega
    BF      crank BF (l6)                              theta6 = theta3 + gamma, at omega
    DEG     DE (l4) and DG (l7), rigid at alpha        theta4 (theta7 = theta4 + pi + alpha)
    EF      EF (l5)                                    theta5
    CH      rocker CH (l8)                             theta8
    GHP     GH (l9), GP (l10) rigid at beta, and the   theta9 (theta10 = theta9 + pi + beta)
            planting unit (a lumped mass on GP)
    ======  =========================================  ======================================

Pins: A, B, C (frame - AD, BF, CH), D (AD - DEG), E (DEG - EF), F (EF - BF), G (DEG - GHP),
H (GHP - CH): 8 pins, 16 force components, and the two crank torques T_AD, T_BF: 18 unknowns
for the 18 Newton-Euler equations of the six bodies.

Conventions
-----------
- A crank torque is the torque the drive applies to that crank, positive counter-clockwise. Both
  cranks turn counter-clockwise at the same constant speed omega, coupled 1:1 by an ideal drive
  (no mass, no loss) that acts on each crank as a pure couple and reacts on the frame: the drive
  supplies T_AD + T_BF (``Loads.drive_torque``); the torque that crosses the coupling is T_BF.
  A chain's pull on the bearings is not modelled.
- A pin force is the force on the body nearer the frame, as a complex number F_x + i F_y [N]:
  at A, B, C the frame itself (the bearing load the mechanism puts on the frame); at D on crank
  AD, at F on crank BF, at H on rocker CH. E and G join two bodies equally far from the frame;
  there the force is the one on DEG, the body that comes first in the kinematic order (E and G are
  both found from DEG's side: the kinematics builds DEG before GHP, and the forces at E, G are
  solved onto DEG).
- y is up: gravity acts along -y of the machine frame.

Method (forces the way the kinematics go, one Assur group at a time, the driving joints last)
----------------------------------------------------------------------------------------------
The closed-form positions, velocities and accelerations of ``study.model.kinematics.solve`` give
each body's centre-of-mass acceleration a_c and angular acceleration alpha (nothing is
differenced). Each body carries the d'Alembert load -m a_c at its centre and the couple -I alpha,
and its weight m g. Then, at every crank angle:

1. dyad GHC (bodies GHP, CH): the moment of each body about the inner pin H and the force balance
   of the pair give the pin forces at G and C (a 2x2 system whose determinant is the cross
   product (G - H) x (C - H): it vanishes only at a dead point); H follows from CH's balance;
2. dyad DEF (bodies DEG, EF), with the force at G now known: the same about E gives D and F; E
   follows from EF's balance;
3. the two cranks: the moment about A (B) gives T_AD (T_BF), the force balance the pin A (B).

The equations are linear in the loads, so the same solution is taken for each part of the load
separately (``Kinetostatics``): the gravity part, the soil part (both independent of the speed)
and the inertia part. At constant crank speed the positions depend on the crank angle only, the
velocities scale with omega and the accelerations with omega^2, so the inertia part at another
crank speed is the inertia part times (omega' / omega)^2 (``Kinetostatics.at_speed``): any
planting rate follows without solving again.

At a dead point (a dyad's links collinear) the pin forces grow without bound. Where a dyad
cannot be assembled (``Kinematics.assembled`` False: the kinematics continues it with collinear
links) the torques and pin forces are nan, and so is every metric of that design. Not modelled:
friction in the pins, a chain's pull on the bearings, elastic links, the drive's own inertia.

Checks (``tests/test_dynamics.py``)
-----------------------------------
The mechanism has one degree of freedom and the drive is its only source of work (no soil force),
so (T_AD + T_BF) omega = d(kinetic + potential)/dt at every crank angle, and the drive does no net
work over a turn. Quasi-statically (the gravity part alone) this reads T_g dtheta3 = dV: the
gravity part of the drive torque is +dV/dtheta3, with the sign of the conventions above (the
drive's torque on the cranks, counter-clockwise positive, the cranks turning counter-clockwise).
The frame pins less the weight carry -sum m a = -M a_cm. An independent reference
(``tests/dynamics_reference.py``: positions closed afresh, differenced numerically, the 18 x 18
system solved at once) agrees on every torque and pin force.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from study.model.columns import DRIVE_TORQUE_PEAK, PIN_FORCE_PEAK, SHAKING_FORCE_PEAK
from study.model.kinematics import Kinematics, Mechanism, _dyad_rates, crank_grid, solve
from study.model.rules import FINITE, NON_NEGATIVE, POSITIVE, check_fields, ruled

#: The one length conversion of this module: mm (the kinematics) -> m (the dynamics).
MM = 1e-3

#: The moving bodies, nearest the frame first.
BODIES: tuple[str, ...] = ("AD", "BF", "DEG", "EF", "CH", "GHP")
#: The pins, frame pins first.
PINS: tuple[str, ...] = ("A", "B", "C", "D", "E", "F", "G", "H")


@dataclass(frozen=True)
class MassModel:
    """Masses and loads of the mechanism (an assumption: the paper gives no masses).

    Parameters
    ----------
    link_mass_kg_per_m : float
        Linear density of every link, a uniform slender bar between its joint centres. [kg/m]
        Default 1.18: a 25 x 6 mm steel flat bar (7,850 kg/m^3 x 150 mm^2), a common section for
        the links of a light planting mechanism of this size.
    planting_unit_mass_kg : float
        Mass of the planting unit (the duckbill and its opening parts), lumped on GP. [kg]
        Default 1.5: a sheet-steel duckbill of about 300 mm with its opening cam and spring.
    planting_unit_offset_mm : float
        Distance of the planting unit's centre of mass from G along GP, towards P, 0..l10. [mm]
        Default 250: the duckbill's bulk sits near its tip P (l10 = 300 mm).
    planting_unit_inertia_kg_m2 : float
        Moment of inertia of the planting unit about its own centre of mass, >= 0. [kg m^2]
        Default 0.01: about that of a 1.5 kg body some 0.28 m long (m L^2 / 12).
    gravity_m_s2 : float
        Gravitational acceleration, along -y of the machine frame (y up: the lowest point of
        the path is where the duckbill plants). [m/s^2] Default 9.81; 0 switches gravity off.
    soil_force_N : float
        Vertical reaction of the soil on P (positive: up, against the duckbill's push) while P is
        below the soil surface. [N] Default 0: no soil force (the energy balance of the tests holds
        exactly only then).
    soil_depth_mm : float
        Where the soil surface is: this far above the lowest sampled point of P over the cycle,
        per design (the duckbill then plants this deep). [mm] Default 80, the middle of the
        planting depths of the hole width (60..100 mm). Used only with a soil force.
    """

    link_mass_kg_per_m: float = ruled(1.18, POSITIVE)
    planting_unit_mass_kg: float = ruled(1.5, POSITIVE)
    planting_unit_offset_mm: float = ruled(250.0, FINITE)
    planting_unit_inertia_kg_m2: float = ruled(0.01, NON_NEGATIVE)
    gravity_m_s2: float = ruled(9.81, FINITE)
    soil_force_N: float = ruled(0.0, FINITE)
    soil_depth_mm: float = ruled(80.0, NON_NEGATIVE)

    def validate(self, l10: float | None = None) -> None:
        """Raise ``ValueError`` naming the first bad parameter.

        Parameters
        ----------
        l10 : float or None
            Length of GP [mm]; when given, the planting unit's offset must lie within 0..l10.
        """
        check_fields(self)
        off = self.planting_unit_offset_mm
        if off < 0 or (l10 is not None and off > l10):
            raise ValueError(f"planting_unit_offset_mm must lie within 0..l10 = {l10}, got {off!r}")


@dataclass(frozen=True)
class Body:
    """Mass properties and motion of one moving body over the crank samples.

    Arrays broadcast to (N, S): N designs, S crank samples. Complex arrays are plane vectors
    x + i y in the machine frame (origin A).
    """

    name: str  #: one of ``BODIES``
    mass: np.ndarray  #: [kg] (N, 1)
    inertia: np.ndarray  #: about the centre of mass [kg m^2] (N, S), the same at every sample
    c: np.ndarray  #: centre of mass [m]
    v: np.ndarray  #: velocity of the centre of mass [m/s]
    a: np.ndarray  #: acceleration of the centre of mass [m/s^2]
    omega: np.ndarray  #: angular velocity, counter-clockwise [rad/s]
    alpha: np.ndarray  #: angular acceleration [rad/s^2]


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """z-component of p x q, plane vectors as complex numbers."""
    return (p.conjugate() * q).imag


def _rigid(name, parts, origin, v_origin, a_origin, omega, alpha) -> Body:
    """A rigid body from point masses and bars given relative to a point of it.

    ``parts``: (mass [kg], position relative to ``origin`` [m] (complex), own inertia about its
    centre [kg m^2]). The body turns at ``omega``, ``alpha`` about ``origin``, which moves with
    ``v_origin``, ``a_origin``.
    """
    mass = sum(m for m, _, _ in parts)
    rc = sum(m * r for m, r, _ in parts) / mass
    inertia = sum(i0 + m * np.abs(r - rc) ** 2 for m, r, i0 in parts)
    return Body(
        name=name, mass=mass, inertia=inertia, c=origin + rc, v=v_origin + 1j * omega * rc,
        a=a_origin + (1j * alpha - omega * omega) * rc, omega=omega, alpha=alpha,
    )  # fmt: skip


def bodies(kin: Kinematics, mass: MassModel = MassModel()) -> dict[str, Body]:
    """Mass properties, centres of mass and their motion for the six moving bodies.

    From the closed-form kinematics (positions, velocities, accelerations), nothing differenced.

    Parameters
    ----------
    kin : Kinematics
        From ``kinematics.solve`` (with its designs and mechanism). [mm, rad, s]
    mass : MassModel
        The mass model.

    Returns
    -------
    dict
        ``BODIES`` name -> ``Body`` (SI units: kg, kg m^2, m, m/s, m/s^2, rad/s, rad/s^2).
    """
    if kin.x is None or kin.mechanism is None:
        raise ValueError("these kinematics carry no design: solve them with kinematics.solve")
    l10 = kin.mechanism.l10
    mass.validate(l10)
    rho = mass.link_mass_kg_per_m
    w = kin.omega
    A = kin.A * MM
    B, C, D, E, F, G, H, P = (z * MM for z in (kin.B, kin.C, kin.D, kin.E, kin.F, kin.G, kin.H, kin.P))
    zero = np.zeros(D.shape)  # real: a zero angular velocity; zero + 0j: a zero vector

    l3, l4, l5, l6, l7, l8, l9 = (kin.x[:, k : k + 1] * MM for k in range(2, 9))

    def bar(p, q, length):
        """A uniform slender bar of ``length`` [m] from p to q, relative to p: (mass, centre, own
        inertia); the mass and inertia from the design's link length, (N, 1)."""
        m = rho * length
        return m, 0.5 * (q - p), m * length * length / 12.0

    # The link angular velocities and accelerations, from the kinematics' own dyad rates
    # (the differentiated loop equations; no differencing).
    vD, aD = 1j * w * kin.D, -w * w * kin.D
    vF, aF = 1j * w * (kin.F - kin.B), -w * w * (kin.F - kin.B)
    w4, w5, a4, a5 = _dyad_rates(kin.E, kin.D, vD, aD, kin.F, vF, aF)
    w9, w8, a9, a8 = _dyad_rates(kin.H, kin.G, kin.vG, kin.aG, kin.C, 0 * kin.G, 0 * kin.G)
    vD, aD, vF, aF, vG, aG = (z * MM for z in (vD, aD, vF, aF, kin.vG, kin.aG))

    wc = np.full(D.shape, w)
    unit = (
        mass.planting_unit_mass_kg,
        (P - G) * (mass.planting_unit_offset_mm / l10),
        mass.planting_unit_inertia_kg_m2,
    )
    return {
        "AD": _rigid("AD", [bar(A, D, l3)], A + zero, 0j * zero, 0j * zero, wc, zero),
        "BF": _rigid("BF", [bar(B, F, l6)], B + zero, 0j * zero, 0j * zero, wc, zero),
        "DEG": _rigid("DEG", [bar(D, E, l4), bar(D, G, l7)], D, vD, aD, w4, a4),
        "EF": _rigid("EF", [bar(F, E, l5)], F, vF, aF, w5, a5),
        "CH": _rigid("CH", [bar(C, H, l8)], C + zero, 0j * zero, 0j * zero, w8, a8),
        "GHP": _rigid("GHP", [bar(G, H, l9), bar(G, P, l10 * MM), unit], G, vG, aG, w9, a9),
    }


@dataclass(frozen=True)
class Loads:
    """Crank torques and pin forces over the crank samples, (N, S) each.

    Torques [N m], positive counter-clockwise, applied by the drive to the crank. Pin forces
    complex F_x + i F_y [N], the force on the body nearer the frame (the frame at A, B, C; AD at
    D; DEG at E and G; BF at F; CH at H).
    """

    T_AD: np.ndarray  #: torque of the drive on crank AD [N m]
    T_BF: np.ndarray  #: torque of the drive on crank BF [N m]
    F_A: np.ndarray  #: on the frame from AD [N]
    F_B: np.ndarray  #: on the frame from BF [N]
    F_C: np.ndarray  #: on the frame from CH [N]
    F_D: np.ndarray  #: on AD from DEG [N]
    F_E: np.ndarray  #: on DEG from EF [N]
    F_F: np.ndarray  #: on BF from EF [N]
    F_G: np.ndarray  #: on DEG from GHP [N]
    F_H: np.ndarray  #: on CH from GHP [N]

    @property
    def drive_torque(self) -> np.ndarray:
        """The torque the drive supplies, T_AD + T_BF. [N m]"""
        return self.T_AD + self.T_BF

    def pin(self, name: str) -> np.ndarray:
        """The force at pin ``name`` (one of ``PINS``). [N] complex"""
        if name not in PINS:
            raise ValueError(f"unknown pin {name!r}; pins: {', '.join(PINS)}")
        return getattr(self, f"F_{name}")

    def where(self, valid: np.ndarray) -> Loads:
        """The same loads, nan wherever ``valid`` (broadcast to (N, S)) is False."""
        return Loads(**{f.name: np.where(valid, getattr(self, f.name), np.nan) for f in fields(self)})

    def combine(self, other: Loads, factor: float = 1.0) -> Loads:
        """self + factor x other, field by field (the parts are linear in their loads)."""
        return Loads(
            **{f.name: getattr(self, f.name) + factor * getattr(other, f.name) for f in fields(self)}
        )


def _dyad_forces(J, P0, P1, mom0, mom1, S):
    """Forces at the outer pins of a dyad (body 0: P0-J, body 1: J-P1, inner pin J).

    ``mom0``, ``mom1``: moments about J of every load on each body except the outer pin forces;
    ``S`` = minus the sum of those loads' forces. Solves (P0 - J) x f0 = -mom0,
    (P1 - J) x f1 = -mom1, f0 + f1 = S for the force f0 on body 0 at P0 and f1 on body 1 at P1.
    [m, N, N m] -> [N]
    """
    u, w = P0 - J, P1 - J
    a1 = -mom0
    a2 = _cross(w, S) + mom1
    with np.errstate(divide="ignore", invalid="ignore"):
        det = _cross(u, w)
        fx = (a1 * w.real - u.real * a2) / det
        fy = (w.imag * a1 - u.imag * a2) / det
    f0 = fx + 1j * fy
    return f0, S - f0


def _solve_groups(body: dict[str, Body], joints: dict[str, np.ndarray], load) -> Loads:
    """Pin forces and crank torques for one set of body loads, group by group.

    ``load[name]`` = (f, m): the resultant load force on the body at its centre of mass [N]
    (complex) and the couple [N m]. ``joints``: positions of A..H [m].
    """
    A, B, C, D, E, F, G, H = (joints[p] for p in PINS)

    def moment(name, about):
        f, m = load[name]
        return _cross(body[name].c - about, f) + m

    # 1. dyad GHC: body GHP (outer pin G), body CH (outer pin C), inner pin H.
    f_ghp, f_ch = load["GHP"][0], load["CH"][0]
    g, c = _dyad_forces(H, G, C, moment("GHP", H), moment("CH", H), -(f_ghp + f_ch))
    F_G = -g  # on DEG from GHP
    F_C = -c  # on the frame from CH
    F_H = -c - f_ch  # on CH from GHP

    # 2. dyad DEF: body DEG (outer pin D, with F_G known at G), body EF (outer pin F), inner pin E.
    f_deg, f_ef = load["DEG"][0], load["EF"][0]
    mom_deg = moment("DEG", E) + _cross(G - E, F_G)
    d, f = _dyad_forces(E, D, F, mom_deg, moment("EF", E), -(f_deg + f_ef + F_G))
    F_D = -d  # on AD from DEG
    F_F = -f  # on BF from EF
    F_E = f + f_ef  # on DEG from EF

    # 3. the cranks, driven by pure couples.
    T_AD = -(_cross(D - A, F_D) + moment("AD", A))
    F_A = F_D + load["AD"][0]
    T_BF = -(_cross(F - B, F_F) + moment("BF", B))
    F_B = F_F + load["BF"][0]
    return Loads(T_AD=T_AD, T_BF=T_BF, F_A=F_A, F_B=F_B, F_C=F_C, F_D=F_D, F_E=F_E, F_F=F_F, F_G=F_G, F_H=F_H)


@dataclass(frozen=True)
class Kinetostatics:
    """The crank torques and pin forces of N designs over S crank samples, in three parts.

    Each part is a ``Loads`` of (N, S) arrays [N m, N]. The gravity and soil parts do not depend
    on the crank speed; the inertia part was solved at ``omega`` and scales with its square.
    """

    gravity: Loads  #: from the weights of the moving bodies alone [N m, N]
    soil: Loads  #: from the soil force on P alone (zero without it) [N m, N]
    inertia: Loads  #: from the d'Alembert loads -m a, -I alpha at ``omega`` [N m, N]
    omega: float  #: crank speed of the inertia part [rad/s]
    weight: np.ndarray  #: total weight of the moving bodies, complex (N, 1) [N]
    weight_moment: np.ndarray  #: moment of the weights about A, (N, S) [N m]
    B: np.ndarray  #: frame pin B [m] (N, 1)
    C: np.ndarray  #: frame pin C [m] (N, 1)

    def at_speed(self, omega: float | None = None) -> Loads:
        """Torques and pin forces at crank speed ``omega`` (default: the solved one).

        gravity + soil + (omega / self.omega)^2 x inertia; valid because both cranks turn at a
        constant speed (positions depend on the crank angle only).

        Parameters
        ----------
        omega : float or None
            Crank speed, > 0. [rad/s] (the planting rate in plants per minute is 60 omega / 2 pi)

        Returns
        -------
        Loads
            [N m, N]
        """
        omega = self.omega if omega is None else float(omega)
        if not np.isfinite(omega) or omega <= 0:
            raise ValueError(f"omega must be a positive finite number, got {omega!r}")
        return self.gravity.combine(self.soil).combine(self.inertia, (omega / self.omega) ** 2)

    def shaking_force(self, loads: Loads | None = None) -> np.ndarray:
        """Force the mechanism puts on the frame beyond its weight, F_A + F_B + F_C - weight.

        With no soil force this is -sum m a over the centres of mass. [N] complex (N, S)
        """
        loads = self.at_speed() if loads is None else loads
        return loads.F_A + loads.F_B + loads.F_C - self.weight

    def shaking_moment(self, loads: Loads | None = None) -> np.ndarray:
        """Moment about A the mechanism puts on the frame beyond that of its weight.

        B x F_B + C x F_C - T_AD - T_BF (the drive's reaction couple) - the weights' moment; with
        no soil force it equals -sum (I alpha + r x m a). [N m] (N, S)
        """
        loads = self.at_speed() if loads is None else loads
        return _cross(self.B, loads.F_B) + _cross(self.C, loads.F_C) - loads.drive_torque - self.weight_moment


def _soil_lift(kin: Kinematics, mass: MassModel) -> np.ndarray:
    """Soil force on P along +y: ``soil_force_N`` where P is below the surface, else 0. [N] (N, S)"""
    y = kin.P.imag
    surface = np.min(y, axis=-1, keepdims=True) + mass.soil_depth_mm
    return np.where(y < surface, mass.soil_force_N, 0.0)


def kinetostatics(kin: Kinematics, mass: MassModel = MassModel()) -> Kinetostatics:
    """Crank torques and pin forces of N designs at every crank sample, in three parts; nan at
    the samples where the mechanism cannot be assembled.

    Parameters
    ----------
    kin : Kinematics
        From ``kinematics.solve``, (N, S) samples at any crank angles; the inertia part is solved
        at its crank speed ``kin.omega``. [mm, rad, s]
    mass : MassModel
        The mass model (validated here).

    Returns
    -------
    Kinetostatics
        Gravity, soil and inertia parts [N m, N]; ``at_speed(omega)`` combines them.
    """
    return _kinetostatics(kin, mass, bodies(kin, mass))


def _kinetostatics(kin: Kinematics, mass: MassModel, body: dict[str, Body]) -> Kinetostatics:
    """``kinetostatics`` with the bodies already computed."""
    shape = kin.D.shape
    joints = {p: np.broadcast_to(getattr(kin, p) * MM, shape) for p in PINS}
    g = mass.gravity_m_s2
    zero = np.zeros(shape)

    gravity = {n: (-1j * g * b.mass + zero, zero) for n, b in body.items()}
    inertia = {n: (-b.mass * b.a + zero, -b.inertia * b.alpha + zero) for n, b in body.items()}
    lift = 1j * _soil_lift(kin, mass)
    ghp = body["GHP"]
    soil = {n: (zero + 0j, zero) for n in body}
    soil["GHP"] = (lift, _cross(kin.P * MM - ghp.c, lift))

    weight = sum(-1j * g * b.mass for b in body.values())
    weight_moment = sum(_cross(b.c, -1j * g * b.mass) for b in body.values())
    assembled = kin.assembled
    parts = (_solve_groups(body, joints, part).where(assembled) for part in (gravity, soil, inertia))
    gravity, soil, inertia = parts
    return Kinetostatics(
        gravity=gravity, soil=soil, inertia=inertia,
        omega=float(kin.omega), weight=weight, weight_moment=weight_moment + zero,
        B=kin.B * MM, C=kin.C * MM,
    )  # fmt: skip


def energies(kin: Kinematics, mass: MassModel = MassModel()) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential (gravity) energy of the moving bodies at every sample.

    Kinetic: sum (m |v_c|^2 + I omega^2) / 2; potential: sum m g y_c (zero at y = 0, the height
    of A). [J] (N, S) each, at the kinematics' crank speed (the kinetic energy scales with its
    square).
    """
    return _energies(bodies(kin, mass), mass.gravity_m_s2)


def _energies(body: dict[str, Body], g: float) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy of the bodies [J]; ``g`` [m/s^2]."""
    kinetic = sum(0.5 * (b.mass * np.abs(b.v) ** 2 + b.inertia * b.omega**2) for b in body.values())
    potential = sum(b.mass * g * b.c.imag for b in body.values())
    return kinetic, potential


def _peak(z: np.ndarray) -> np.ndarray:
    """Largest magnitude over the samples (last axis). (N,)"""
    return np.max(np.abs(z), axis=-1)


def cycle_metrics(
    kin: Kinematics, mass: MassModel = MassModel(), omega: float | None = None
) -> dict[str, np.ndarray]:
    """Per-design dynamics metrics over one revolution.

    Peaks, extremes and the rms are taken over the samples (not refined between them). A design
    that cannot be assembled at every sample (``Kinematics.assembled``) gets nan in every metric.

    Parameters
    ----------
    kin : Kinematics
        Sampled uniformly over one revolution (``kinematics.crank_grid``). [mm, rad, s]
    mass : MassModel
        The mass model.
    omega : float or None
        Crank speed of the operating point [rad/s]; default the kinematics' own. Another speed
        scales the inertia part (``Kinetostatics.at_speed``) and the kinetic energy.

    Returns
    -------
    dict of (N,) arrays
        - ``drive_torque_peak_N_m``: largest |T_AD + T_BF| [N m]
        - ``drive_torque_min_N_m``, ``drive_torque_max_N_m``: extremes of T_AD + T_BF [N m]
        - ``drive_torque_rms_N_m``: root mean square of T_AD + T_BF over the turn [N m]
        - ``drive_torque_reversals``: sign changes of T_AD + T_BF per turn (backlash in the
          coupling; a sample of exactly zero counts as negative; a float, for the nan of the
          designs that cannot be assembled) [-]
        - ``crank_torque_peak_AD_N_m``, ``crank_torque_peak_BF_N_m``: largest |T_AD|, |T_BF| [N m]
        - ``pin_force_peak_N``: largest pin force over all pins [N]
        - ``pin_force_peak_<pin>_N`` for each pin A..H: largest |F_pin| [N]
        - ``shaking_force_peak_N``: largest |F_A + F_B + F_C - weight| [N]
        - ``shaking_moment_peak_N_m``: largest |shaking moment about A| [N m]
        - ``drive_power_peak_W``: largest power the drive delivers, max(0, max (T_AD + T_BF) omega)
          [W]
        - ``kinetic_energy_fluctuation_J``: max - min of the kinetic energy over the turn (what a
          flywheel would have to absorb) [J]
    """
    th = np.broadcast_to(kin.theta3, kin.D.shape)
    step = 2.0 * np.pi / th.shape[-1]
    if not np.allclose(np.diff(th, axis=-1), step, rtol=0.0, atol=1e-9):
        raise ValueError(
            f"cycle_metrics needs {th.shape[-1]} crank samples evenly spread over one revolution "
            "(kinematics.crank_grid)"
        )
    body = bodies(kin, mass)
    ks = _kinetostatics(kin, mass, body)
    omega = ks.omega if omega is None else float(omega)
    loads = ks.at_speed(omega)
    T = loads.drive_torque
    positive = T > 0
    out = {
        DRIVE_TORQUE_PEAK: _peak(T),
        "drive_torque_min_N_m": np.min(T, axis=-1),
        "drive_torque_max_N_m": np.max(T, axis=-1),
        "drive_torque_rms_N_m": np.sqrt(np.mean(T * T, axis=-1)),
        "drive_torque_reversals": np.sum(positive != np.roll(positive, 1, axis=-1), axis=-1),
        "crank_torque_peak_AD_N_m": _peak(loads.T_AD),
        "crank_torque_peak_BF_N_m": _peak(loads.T_BF),
    }
    pins = {p: _peak(loads.pin(p)) for p in PINS}
    out[PIN_FORCE_PEAK] = np.max(np.stack(list(pins.values())), axis=0)
    out.update({f"pin_force_peak_{p}_N": v for p, v in pins.items()})
    out[SHAKING_FORCE_PEAK] = _peak(ks.shaking_force(loads))
    out["shaking_moment_peak_N_m"] = _peak(ks.shaking_moment(loads))
    out["drive_power_peak_W"] = np.maximum(np.max(T, axis=-1) * omega, 0.0)
    kinetic, _ = _energies(body, mass.gravity_m_s2)
    kinetic = kinetic * (omega / ks.omega) ** 2
    out["kinetic_energy_fluctuation_J"] = np.max(kinetic, axis=-1) - np.min(kinetic, axis=-1)
    defined = np.all(kin.assembled, axis=-1)
    return {key: np.where(defined, value, np.nan) for key, value in out.items()}


def evaluate_dynamics(
    x: np.ndarray, mechanism: Mechanism = Mechanism(), mass: MassModel = MassModel(), samples: int = 360
) -> dict[str, np.ndarray]:
    """The dynamics metrics of N designs at the mechanism's operating point.

    Parameters
    ----------
    x : array (N, 14) or (14,)
        Designs (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad]).
    mechanism : Mechanism
        Fixed parameters; its ``omega`` is the operating crank speed. [mm, mm/s, rad/s]
    mass : MassModel
        The mass model.
    samples : int
        Crank samples over one revolution. [-]

    Returns
    -------
    dict of (N,) arrays
        As ``cycle_metrics`` [N, N m, W, J].
    """
    return cycle_metrics(solve(x, crank_grid(samples), mechanism), mass)
