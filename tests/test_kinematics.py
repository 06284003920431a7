"""Kinematics: closure equations, link lengths, modes, analytic derivatives (paper section 2)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from study.inputs.designs import bounds_deg
from study.model.kinematics import Mechanism, crank_grid, df_range, solve
from study.model.metrics import evaluate
from study.model.units import to_core

LB, UB = bounds_deg()


@st.composite
def designs(draw):
    """A design within the paper's bounds (core units), any assemblability."""
    u = np.array([draw(st.floats(0.0, 1.0)) for _ in range(14)])
    return to_core(LB + u * (UB - LB))


def assemblable_design(draw_x):
    ev = evaluate(draw_x[None, :], stages=None)
    return bool(ev.assemblable[0])


PROPS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])


@PROPS
@given(designs())
def test_links_keep_their_lengths(x):
    assume(assemblable_design(x))
    k = solve(x, crank_grid(90))
    l1, l2, l3, l4, l5, l6, l7, l8, l9 = x[:9]
    for a, b, length in [
        (k.A, k.B, l1), (k.A, k.C, l2), (k.A, k.D, l3), (k.D, k.E, l4), (k.E, k.F, l5),
        (k.B, k.F, l6), (k.D, k.G, l7), (k.C, k.H, l8), (k.G, k.H, l9), (k.G, k.P, 300.0),
    ]:  # fmt: skip
        np.testing.assert_allclose(np.abs(np.broadcast_to(b - a, k.D.shape)), length, rtol=1e-9)


@PROPS
@given(designs())
def test_loop_closure_equations_hold(x):
    """Equations (8) and (12) of the paper, with the angles the model reports."""
    assume(assemblable_design(x))
    k = solve(x, crank_grid(90))
    l1, l2, l3, l4, l5, l6, l7, l8, l9, th1, th2, alpha, beta, gamma = x
    e = lambda a: np.exp(1j * a)  # noqa: E731
    th3 = k.theta3
    eq8 = l1 * e(th1) - l3 * e(th3) + l4 * e(k.theta4) + l5 * e(k.theta5) + l6 * e(th3 + gamma)
    eq12 = l2 * e(th2) - l3 * e(th3) - l7 * e(k.theta7) + l8 * e(k.theta8) + l9 * e(k.theta9)
    assert np.max(np.abs(eq8)) < 1e-9 * l1
    assert np.max(np.abs(eq12)) < 1e-9 * l7
    # theta7 = theta4 + pi + alpha, theta10 = theta9 + pi + beta
    np.testing.assert_allclose(np.abs(e(k.theta7) - e(k.theta4 + np.pi + alpha)), 0, atol=1e-12)
    np.testing.assert_allclose(np.abs(e(k.theta10) - e(k.theta9 + np.pi + beta)), 0, atol=1e-12)
    # equation (14): X_P + v t = l3 cos th3 + l7 cos th7 + l10 cos th10
    P14 = l3 * e(th3) + l7 * e(k.theta7) + 300.0 * e(k.theta10)
    np.testing.assert_allclose(np.abs(P14 - (k.X_P + 300.0 * k.t + 1j * k.Y_P)), 0, atol=1e-9)


@PROPS
@given(designs())
def test_assembly_mode_sides(x):
    """Default mode: E right of D->F, H left of G->C, at every sample."""
    assume(assemblable_design(x))
    k = solve(x, crank_grid(90))
    cross = lambda p, q: (np.conj(p) * q).imag  # noqa: E731
    assert np.all(cross(k.F - k.D, k.E - k.D) < 0)
    assert np.all(cross(k.C - k.G, k.H - k.G) > 0)
    k2 = solve(x, crank_grid(90), Mechanism(sigma_E=1, sigma_H=-1))
    assert np.all(cross(k2.F - k2.D, k2.E - k2.D) > 0)
    ok = k2.margin_GHC > 0  # GHC may not close in the other mode of DEF
    assert np.all(cross(k2.C - k2.G, k2.H - k2.G)[ok] < 0)


@PROPS
@given(designs(), st.floats(0.0, 2 * np.pi))
def test_analytic_velocity_and_acceleration_match_finite_differences(x, th):
    """Central differences in time, Richardson-extrapolated: positions against the analytic
    velocity, the analytic velocity against the analytic acceleration."""
    assume(assemblable_design(x))
    m = Mechanism()
    k0 = solve(x, np.array([th]), m)
    # near a dead point the derivatives blow up and differences say nothing: stay clear of it
    assume(min(k0.margin_DEF.min(), k0.margin_GHC.min()) > 1e-3)

    def central(h):
        k = solve(x, np.array([th - h, th + h]), m)
        dt = 2 * h / m.omega
        X = k.X_P + 1j * k.Y_P
        return (X[0, 1] - X[0, 0]) / dt, (k.vP[0, 1] - k.vP[0, 0]) / dt

    (v1, a1), (v2, a2) = central(1e-4), central(5e-5)
    v_fd, a_fd = (4 * v2 - v1) / 3, (4 * a2 - a1) / 3
    v = k0.VX_P[0, 0] + 1j * k0.VY_P[0, 0]
    a = k0.aP[0, 0]
    assert abs(v - v_fd) <= 1e-6 * max(abs(k0.vP[0, 0]), 1.0)
    assert abs(a - a_fd) <= 1e-5 * max(abs(a), 100.0)


def test_paper_x_velocity_at_lowest_point_by_finite_difference(paper_x):
    """A fixed case of the same check at the paper's lowest point (crank 111 deg)."""
    m = Mechanism()
    th = np.radians(111.0)
    h = 1e-6
    k = solve(paper_x, np.array([th - h, th, th + h]), m)
    vy_fd = (k.Y_P[0, 2] - k.Y_P[0, 0]) / (2 * h / m.omega)
    assert k.VY_P[0, 1] == pytest.approx(vy_fd, rel=1e-6)


def test_only_default_mode_reproduces_paper(paper_x):
    """Of the four assembly modes only (sigma_E, sigma_H) = (-1, +1) gives the paper's path:
    height about 300 mm (section 4), lowest point at 111 deg, highest at 267 deg."""
    found = []
    for sE in (-1, 1):
        for sH in (-1, 1):
            ev = evaluate(paper_x, Mechanism(sigma_E=sE, sigma_H=sH), stages=None)
            m = ev.metrics
            ok = (
                abs(m["H"][0] - 300.0) < 1.0
                and round(np.degrees(m["theta3_lowest"][0])) == 111
                and round(np.degrees(m["theta3_highest"][0])) == 267
            )
            if ok:
                found.append((sE, sH))
    assert found == [(-1, 1)]


@settings(max_examples=40, deadline=None)
@given(designs())
def test_df_range_bounds_sampled_distance(x):
    """The exact |DF| range over the continuous cycle contains every sampled |DF|."""
    k = solve(x, crank_grid(720))
    lo, hi = df_range(x)
    d = np.abs(k.D - k.F)
    assert d.min() >= lo[0] - 1e-9 and d.max() <= hi[0] + 1e-9
    assert d.min() == pytest.approx(lo[0], abs=1e-3 * hi[0])
    assert d.max() == pytest.approx(hi[0], abs=1e-3 * hi[0])


def test_non_assemblable_design_stays_finite():
    """x0 of the paper cannot close dyad GHC near crank 340 deg: positions stay finite."""
    from study.inputs.designs import named_design_deg

    x0 = to_core(named_design_deg("x0"))
    k = solve(x0, crank_grid(360))
    assert np.all(np.isfinite(k.P))
    assert not np.all(k.assembled)
    assert np.all(k.margin_DEF > 0)  # dyad DEF is fine; GHC fails


def test_mechanism_validation():
    with pytest.raises(ValueError, match="sigma_E"):
        Mechanism(sigma_E=0).validate()
    with pytest.raises(ValueError, match="l10"):
        Mechanism(l10=-1.0).validate()
    with pytest.raises(ValueError, match="shape"):
        solve(np.zeros((2, 13)), crank_grid(10))
