"""Kinetostatics (issue 19): mechanics checked with mechanics, and an independent reference.

Every check here can fail: the energy balance, the zero net work of the drive over a turn, the
speed-squared scaling, the gravity part against dV/dtheta3, the frame forces against the motion
of the centre of mass (from positions alone, differenced here), the residuals of every body, and
an independent 18 x 18 Newton-Euler reference (``tests/dynamics_reference.py``) that shares
nothing with the package.
"""

import numpy as np
import pytest
from conftest import random_designs
from dynamics_reference import reference
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from study.inputs.designs import bounds_deg
from study.model.dynamics import (
    BODIES,
    MM,
    PINS,
    MassModel,
    bodies,
    cycle_metrics,
    energies,
    evaluate_dynamics,
    kinetostatics,
)
from study.model.kinematics import Mechanism, crank_grid, solve
from study.model.metrics import evaluate, transmission_extremes
from study.model.units import to_core

DEG = np.pi / 180.0
OMEGA = 2.0 * np.pi
# the mass model with gravity off: only the inertia part remains
NO_GRAVITY = MassModel(gravity_m_s2=0.0)


def clear_of_dead_points(x: np.ndarray, min_transmission_deg: float = 10.0) -> np.ndarray:
    """Mask of designs (N, 14) assemblable over the whole turn with both transmission angles
    above ``min_transmission_deg`` (and below 180 deg less it)."""
    ok = np.asarray(evaluate(x, stages=None).assemblable)
    mu = transmission_extremes(solve(x, crank_grid(360)))["mu_min"]
    return ok & (mu > min_transmission_deg * DEG)


def _random_clear(n: int, seed: int = 19) -> np.ndarray:
    x = random_designs(200, seed)
    return x[clear_of_dead_points(x)][:n]


@pytest.fixture(scope="module")
def designs(paper_x):
    """paper-x and two random designs clear of dead points (core units), (3, 14)."""
    return np.vstack([paper_x, _random_clear(2)])


def _d_dtheta(f, th, h=1e-3):
    """4th-order central difference of f(theta3) -> (N, S) in the crank angle. [per rad]"""
    return (-f(th + 2 * h) + 8 * f(th + h) - 8 * f(th - h) + f(th - 2 * h)) / (12 * h)


def _d2_dtheta2(f, th, h=1e-3):
    """4th-order central second difference of f(theta3) in the crank angle. [per rad^2]"""
    return (-f(th + 2 * h) + 16 * f(th + h) - 30 * f(th) + 16 * f(th - h) - f(th - 2 * h)) / (12 * h * h)


def _assert_close(a, b, rel, what=""):
    """max |a - b| <= rel x max |b| per design (row)."""
    a, b = np.broadcast_arrays(np.asarray(a), np.asarray(b))
    err = np.max(np.abs(a - b), axis=-1)
    scale = np.max(np.abs(b), axis=-1)
    assert np.all(err <= rel * scale), f"{what}: relative error {np.max(err / scale):.3g} > {rel}"


# --- the mass model -----------------------------------------------------------------------------


def test_mass_model_defaults():
    m = MassModel()
    assert (m.link_mass_kg_per_m, m.planting_unit_mass_kg, m.planting_unit_offset_mm) == (1.18, 1.5, 250.0)
    assert (m.planting_unit_inertia_kg_m2, m.gravity_m_s2, m.soil_force_N) == (0.01, 9.81, 0.0)
    # 25 x 6 mm steel flat bar at 7,850 kg/m^3
    assert m.link_mass_kg_per_m == pytest.approx(7850 * 25e-3 * 6e-3, rel=0.01)


@pytest.mark.parametrize(
    "bad, name",
    [
        (dict(link_mass_kg_per_m=0.0), "link_mass_kg_per_m"),
        (dict(link_mass_kg_per_m=float("nan")), "link_mass_kg_per_m"),
        (dict(planting_unit_mass_kg=-1.0), "planting_unit_mass_kg"),
        (dict(planting_unit_inertia_kg_m2=-0.1), "planting_unit_inertia_kg_m2"),
        (dict(gravity_m_s2=float("inf")), "gravity_m_s2"),
        (dict(soil_force_N=float("nan")), "soil_force_N"),
        (dict(planting_unit_offset_mm=-1.0), "planting_unit_offset_mm"),
        (dict(planting_unit_offset_mm=301.0), "planting_unit_offset_mm"),
    ],
)
def test_mass_model_rejects_bad_values(paper_x, bad, name):
    with pytest.raises(ValueError, match=name):
        bodies(solve(paper_x, crank_grid(16)), MassModel(**bad))


def test_body_masses_and_inertias(paper_x):
    """Six bodies; total mass rho (l3 + .. + l10) + the planting unit; the bars' inertias."""
    x = paper_x[0]
    body = bodies(solve(paper_x, crank_grid(16)))
    assert tuple(body) == BODIES
    total = sum(float(np.mean(b.mass)) for b in body.values())
    assert total == pytest.approx(1.18 * (x[2:9].sum() + 300.0) * MM + 1.5, rel=1e-12)
    # crank AD: m l3^2 / 12 about its middle
    m3 = 1.18 * x[2] * MM
    np.testing.assert_allclose(body["AD"].inertia, m3 * (x[2] * MM) ** 2 / 12, rtol=1e-12)
    np.testing.assert_allclose(body["AD"].c, solve(paper_x, crank_grid(16)).D * MM / 2, rtol=1e-12)


# --- mechanics checked with mechanics ------------------------------------------------------------


def _power_balance_error(x, mass=MassModel(), samples=72, omega=OMEGA):
    """max |T omega + soil power - d(kinetic + potential)/dt| / max |d(K + V)/dt| per design."""
    mech = Mechanism(omega=omega)
    th = crank_grid(samples)
    kin = solve(x, th, mech)
    loads = kinetostatics(kin, mass).at_speed()
    energy = lambda t: sum(energies(solve(x, t, mech), mass))  # noqa: E731
    dE_dt = _d_dtheta(energy, th) * omega
    lift = np.where(
        kin.P.imag < kin.P.imag.min(axis=1, keepdims=True) + mass.soil_depth_mm, mass.soil_force_N, 0
    )
    soil_power = lift * kin.vP.imag * MM  # [N] x [m/s]
    err = np.max(np.abs(loads.drive_torque * omega + soil_power - dE_dt), axis=1)
    return err / np.max(np.abs(dE_dt), axis=1)


def test_drive_power_equals_rate_of_energy(designs):
    """T omega = d(kinetic + potential)/dt at every sample, no soil force."""
    assert np.all(_power_balance_error(designs) < 1e-7)


def test_energy_balance_with_a_soil_force(designs):
    """With a soil force on P: T omega + F_soil . v_P = d(K + V)/dt; the soil part is not zero."""
    mass = MassModel(soil_force_N=80.0)
    assert np.all(_power_balance_error(designs, mass) < 1e-7)
    ks = kinetostatics(solve(designs, crank_grid(72)), mass)
    assert np.max(np.abs(ks.soil.drive_torque)) > 0.1
    assert np.all(kinetostatics(solve(designs, crank_grid(72))).soil.drive_torque == 0)


def test_drive_torque_does_no_net_work_per_turn(designs):
    """The integral of T dtheta3 over a turn vanishes, for each part and for the total."""
    ks = kinetostatics(solve(designs, crank_grid(360)))
    for part in (ks.gravity, ks.inertia, ks.at_speed()):
        T = part.drive_torque
        work = np.mean(T, axis=1) * 2 * np.pi  # periodic trapezoid rule, spectrally accurate
        assert np.all(np.abs(work) < 1e-9 * np.max(np.abs(T), axis=1))
    # ... while each crank alone does work (the coupling carries it across)
    assert np.all(np.abs(np.mean(ks.at_speed().T_AD, axis=1)) > 1e-3)


def test_without_gravity_everything_scales_with_speed_squared(designs):
    th = crank_grid(90)
    w1, w2 = OMEGA, 3.0 * np.pi  # 60 and 90 plants per minute
    L1 = kinetostatics(solve(designs, th, Mechanism(omega=w1)), NO_GRAVITY).at_speed()
    L2 = kinetostatics(solve(designs, th, Mechanism(omega=w2)), NO_GRAVITY).at_speed()
    for name in ("T_AD", "T_BF") + tuple(f"F_{p}" for p in PINS):
        _assert_close(getattr(L2, name), (w2 / w1) ** 2 * getattr(L1, name), 1e-12, name)


def test_another_speed_without_solving_again(designs):
    """at_speed(omega') of the parts solved at omega = the loads solved at omega' (gravity on)."""
    th = crank_grid(90)
    w2 = 4.0 * np.pi
    direct = kinetostatics(solve(designs, th, Mechanism(omega=w2))).at_speed()
    scaled = kinetostatics(solve(designs, th)).at_speed(w2)
    for name in ("T_AD", "T_BF") + tuple(f"F_{p}" for p in PINS):
        _assert_close(getattr(scaled, name), getattr(direct, name), 1e-12, name)
    m_direct = evaluate_dynamics(designs, Mechanism(omega=w2), samples=90)
    m_scaled = cycle_metrics(solve(designs, th), omega=w2)
    for key, value in m_direct.items():
        np.testing.assert_allclose(m_scaled[key], value, rtol=1e-12, err_msg=key)


def test_gravity_part_is_dV_dtheta3(designs):
    """Quasi-statically the drive's work raises the potential energy: T_g dtheta3 = dV, so the
    gravity part of T_AD + T_BF (torques applied by the drive, counter-clockwise positive, the
    cranks turning counter-clockwise) is +dV/dtheta3."""
    th = crank_grid(72)
    ks = kinetostatics(solve(designs, th))
    dV = _d_dtheta(lambda t: energies(solve(designs, t))[1], th)
    _assert_close(ks.gravity.drive_torque, dV, 1e-8, "gravity part")
    assert np.all(np.max(np.abs(dV), axis=1) > 0.5)  # not trivially zero [N m]


def _centre_of_mass(x, th, mass=MassModel(), l10=300.0):
    """Centre of mass of the moving links, from the joint positions alone. [m], total [kg]"""
    k = solve(x, th)
    rho = mass.link_mass_kg_per_m
    bars = [(k.A, k.D), (k.B, k.F), (k.D, k.E), (k.D, k.G), (k.E, k.F), (k.C, k.H), (k.G, k.H), (k.G, k.P)]
    m = [rho * np.abs(q - p) * MM for p, q in bars]
    r = [0.5 * (p + q) * MM for p, q in bars]
    m.append(mass.planting_unit_mass_kg + 0 * m[0])
    r.append((k.G + mass.planting_unit_offset_mm / l10 * (k.P - k.G)) * MM)
    total = sum(m)
    return sum(mi * ri for mi, ri in zip(m, r)) / total, total


def test_frame_forces_less_weight_are_minus_sum_m_a(designs):
    """F_A + F_B + F_C - weight = -sum m a = -M a_cm, a_cm differenced from positions."""
    th = crank_grid(72)
    ks = kinetostatics(solve(designs, th))
    _, total = _centre_of_mass(designs, th)
    a_cm = _d2_dtheta2(lambda t: _centre_of_mass(designs, t)[0], th) * OMEGA**2
    _assert_close(ks.shaking_force(), -total * a_cm, 1e-6, "shaking force")
    np.testing.assert_allclose(ks.weight, -1j * 9.81 * total[:, :1], rtol=1e-12)


def test_shaking_moment_is_minus_rate_of_angular_momentum(designs):
    """Moment on the frame about A beyond the weights' = -sum (I alpha + r x m a)."""
    kin = solve(designs, crank_grid(72))
    ks = kinetostatics(kin)
    expected = -sum(
        b.inertia * b.alpha + (b.c.conjugate() * (b.mass * b.a)).imag for b in bodies(kin).values()
    )
    _assert_close(ks.shaking_moment(), expected, 1e-10, "shaking moment")


# the pins of each body, with the sign of the stored pin force on it (a pin force is the force on
# the body nearer the frame: the frame at A, B, C; AD at D; DEG at E and G; BF at F; CH at H)
ON_BODY = {
    "AD": {"A": -1, "D": +1},
    "BF": {"B": -1, "F": +1},
    "DEG": {"D": -1, "E": +1, "G": +1},
    "EF": {"E": -1, "F": -1},
    "CH": {"C": -1, "H": +1},
    "GHP": {"G": -1, "H": -1},
}


@pytest.mark.parametrize("mass", [MassModel(), MassModel(soil_force_N=80.0)], ids=["default", "soil"])
def test_every_body_is_in_equilibrium(designs, mass):
    """Each body's force and moment residuals (Newton-Euler) vanish, and the pin forces are
    action = reaction by construction of the signs above."""
    kin = solve(designs, crank_grid(72))
    ks = kinetostatics(kin, mass)
    loads = ks.at_speed()
    body = bodies(kin, mass)
    lift = 1j * np.where(kin.P.imag < kin.P.imag.min(axis=1, keepdims=True) + 80.0, mass.soil_force_N, 0)
    for name, pins in ON_BODY.items():
        b = body[name]
        force = sum(s * loads.pin(p) for p, s in pins.items()) - 1j * 9.81 * b.mass
        moment = sum(
            s * ((getattr(kin, p) * MM - b.c).conjugate() * loads.pin(p)).imag for p, s in pins.items()
        )
        moment = moment + {"AD": loads.T_AD, "BF": loads.T_BF}.get(name, 0.0)
        if name == "GHP":
            force = force + lift
            moment = moment + ((kin.P * MM - b.c).conjugate() * lift).imag
        scale = np.max(np.abs(loads.F_A)) + np.max(np.abs(loads.T_AD))
        assert np.max(np.abs(force - b.mass * b.a)) < 1e-10 * scale, name
        assert np.max(np.abs(moment - b.inertia * b.alpha)) < 1e-10 * scale, name


def test_agrees_with_independent_reference(designs):
    """paper-x and two random designs clear of dead points: an 18 x 18 Newton-Euler system, with
    positions closed afresh and differenced numerically, gives both crank torques and every pin
    force to 1e-4 relative (of each quantity's largest magnitude over the turn)."""
    th = crank_grid(72)
    mass = MassModel()
    loads = kinetostatics(solve(designs, th), mass).at_speed()
    for i, x in enumerate(designs):
        ref = reference(x, th, OMEGA, mass)
        for name in ("T_AD", "T_BF") + tuple(f"F_{p}" for p in PINS):
            _assert_close(getattr(loads, name)[i], ref[name], 1e-4, f"design {i} {name}")


def test_agrees_with_independent_reference_near_the_limit():
    """The random design (of the same draw) with the smallest transmission angle above 10 deg."""
    x = random_designs(200, 19)
    clear = np.flatnonzero(clear_of_dead_points(x))
    mu = transmission_extremes(solve(x[clear], crank_grid(360)))["mu_min"]
    x = x[clear[np.argmin(mu)]]
    assert np.degrees(mu.min()) < 12.0
    th = crank_grid(72)
    loads = kinetostatics(solve(x, th)).at_speed()
    ref = reference(x, th, OMEGA, MassModel())
    for name in ("T_AD", "T_BF") + tuple(f"F_{p}" for p in PINS):
        _assert_close(getattr(loads, name)[0], ref[name], 1e-4, name)


def test_independent_reference_sees_the_difference():
    """The reference is not blind: another mass model changes its answer beyond the tolerance."""
    x = _random_clear(1)[0]
    th = crank_grid(24)
    a = reference(x, th, OMEGA, MassModel())
    b = reference(x, th, OMEGA, MassModel(planting_unit_offset_mm=200.0))
    assert np.max(np.abs(a["T_BF"] - b["T_BF"])) > 1e-2 * np.max(np.abs(a["T_BF"]))


LB, UB = bounds_deg()


@st.composite
def design(draw):
    u = np.array([draw(st.floats(0.0, 1.0)) for _ in range(14)])
    return to_core(LB + u * (UB - LB))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(design(), st.floats(0.5, 3.0))
def test_energy_balance_for_random_designs(x, rate_factor):
    """Property: for assemblable designs clear of dead points, at any speed, T omega = d(K + V)/dt."""
    assume(bool(clear_of_dead_points(x[None, :])[0]))
    assert _power_balance_error(x[None, :], samples=36, omega=OMEGA * rate_factor)[0] < 1e-6


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(design())
def test_independent_reference_for_random_designs(x):
    """Property: the 18 x 18 reference agrees on the torques and pin forces to 1e-4 relative."""
    assume(bool(clear_of_dead_points(x[None, :])[0]))
    th = crank_grid(24)
    loads = kinetostatics(solve(x, th)).at_speed()
    ref = reference(x, th, OMEGA, MassModel())
    for name in ("T_AD", "T_BF") + tuple(f"F_{p}" for p in PINS):
        _assert_close(getattr(loads, name)[0], ref[name], 1e-4, name)


# --- the metrics ---------------------------------------------------------------------------------

KEYS = (
    ["drive_torque_peak_N_m", "drive_torque_min_N_m", "drive_torque_max_N_m", "drive_torque_rms_N_m"]
    + ["drive_torque_reversals", "crank_torque_peak_AD_N_m", "crank_torque_peak_BF_N_m", "pin_force_peak_N"]
    + [f"pin_force_peak_{p}_N" for p in PINS]
    + [
        "shaking_force_peak_N",
        "shaking_moment_peak_N_m",
        "drive_power_peak_W",
        "kinetic_energy_fluctuation_J",
    ]
)


def test_metrics_keys_shapes_and_consistency(designs):
    m = evaluate_dynamics(designs)
    assert list(m) == KEYS
    for key, value in m.items():
        assert value.shape == (len(designs),), key
        assert np.all(np.isfinite(value)), key
        assert np.isrealobj(value), key
    assert np.allclose(
        m["drive_torque_peak_N_m"], np.maximum(-m["drive_torque_min_N_m"], m["drive_torque_max_N_m"])
    )
    assert np.all(m["drive_torque_rms_N_m"] <= m["drive_torque_peak_N_m"])
    assert np.all(m["drive_torque_reversals"] % 2 == 0) and np.all(m["drive_torque_reversals"] >= 2)
    pins = np.stack([m[f"pin_force_peak_{p}_N"] for p in PINS])
    np.testing.assert_array_equal(m["pin_force_peak_N"], pins.max(axis=0))
    np.testing.assert_allclose(m["drive_power_peak_W"], m["drive_torque_max_N_m"] * OMEGA)
    # vectorised over designs: each row as if alone
    alone = evaluate_dynamics(designs[1:2])
    for key in KEYS:
        np.testing.assert_allclose(m[key][1], alone[key][0], rtol=1e-12, err_msg=key)


def test_designs_that_cannot_be_assembled_get_nan(designs):
    """No number for a mechanism that cannot be built; the other rows of the batch unchanged."""
    x = random_designs(60, 3)
    bad = x[~np.asarray(evaluate(x, stages=None).assemblable)][:3]
    kin = solve(np.vstack([designs, bad]), crank_grid(90))
    assert not np.any(np.all(kin.assembled[len(designs) :], axis=1))
    m = evaluate_dynamics(np.vstack([designs, bad]), samples=90)
    alone = evaluate_dynamics(designs, samples=90)
    for key in KEYS:
        assert np.all(np.isnan(m[key][len(designs) :])), key
        np.testing.assert_array_equal(m[key][: len(designs)], alone[key], err_msg=key)
    loads = kinetostatics(kin).at_speed()
    np.testing.assert_array_equal(np.isnan(loads.drive_torque), ~kin.assembled)


def test_metrics_need_one_whole_turn(paper_x):
    with pytest.raises(ValueError, match="evenly spread over one revolution"):
        cycle_metrics(solve(paper_x, crank_grid(90)[:45]))
    with pytest.raises(ValueError, match="omega"):
        cycle_metrics(solve(paper_x, crank_grid(90)), omega=-1.0)


def test_kinetic_energy_fluctuation_matches_the_energy_curve(designs):
    kinetic, _ = energies(solve(designs, crank_grid(360)))
    m = evaluate_dynamics(designs)
    np.testing.assert_allclose(m["kinetic_energy_fluctuation_J"], np.ptp(kinetic, axis=1), rtol=1e-12)


def test_paper_x_against_the_issue(paper_x):
    """Issue 19 quotes, for paper-x with this mass model, a peak drive torque of 13.3 N m and a
    peak shaking force of 42.5 N, computed there from the energy balance."""
    m = evaluate_dynamics(paper_x)
    assert m["drive_torque_peak_N_m"][0] == pytest.approx(13.3, abs=0.05)
    assert m["shaking_force_peak_N"][0] == pytest.approx(42.5, abs=0.05)
