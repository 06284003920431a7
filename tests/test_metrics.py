"""Trajectory metrics, goal functions and constraints (paper sections 3.2, 3.3, 4)."""

import numpy as np
import pytest
from conftest import random_designs

from study.kinematics import solve
from study.metrics import DEG, Goals, constraints, evaluate, hole_width, path_metrics

# Reported by the paper for its optimiser's vector X (section 4).
PAPER_HEIGHT_MM = 300.0  # "轨迹高度为 300 mm", rounded to the mm
PAPER_D1_MM = 12.8  # width below 200 mm
PAPER_D2_MM = 217.0  # width of the top 25 mm, rounded to the mm
PAPER_LOWEST_DEG, PAPER_HIGHEST_DEG = 111, 267


def test_paper_x_reference_values(paper_x):
    """paper-x reproduces the paper's height, d1, d2 and crank angles within its rounding."""
    ev = evaluate(paper_x)
    m = ev.metrics
    assert m["H"][0] == pytest.approx(PAPER_HEIGHT_MM, abs=0.5)
    assert m["d1"][0] == pytest.approx(PAPER_D1_MM, abs=0.1)
    assert m["d2"][0] == pytest.approx(PAPER_D2_MM, abs=0.5)
    assert np.degrees(m["theta3_lowest"][0]) == pytest.approx(PAPER_LOWEST_DEG)
    assert np.degrees(m["theta3_highest"][0]) == pytest.approx(PAPER_HIGHEST_DEG)
    # Issue 4 reading of the goals for paper-x: f1 about +0.4 mm, f5 about +15 deg.
    assert ev.F[0, 0] == pytest.approx(0.4, abs=0.05)
    assert ev.F[0, 4] == pytest.approx(15.3, abs=0.1)
    assert ev.assemblable[0]


def test_rounding_moves_d1_by_about_2mm(paper, paper_x):
    """Issue 6: rounding X to the published design moves d1 by about 2 mm (about 15 %)."""
    d1 = evaluate(np.vstack([paper, paper_x]), stages=None).metrics["d1"]
    assert d1[0] - d1[1] == pytest.approx(2.0, abs=0.1)


def test_swing_angle_at_highest_point(paper_x):
    """Section 4: swing angle 27.7 deg at the highest point b (model within 0.2 deg)."""
    m = evaluate(paper_x).metrics
    assert np.degrees(m["psi_highest"][0]) == pytest.approx(27.7, abs=0.2)


def test_objectives_follow_their_definitions(paper_x):
    ev = evaluate(paper_x)
    m, f = ev.metrics, ev.F[0]
    assert f[0] == pytest.approx(300.0 - m["H"][0])
    assert f[1] == pytest.approx(m["d1"][0] - 20.0)
    assert f[2] == pytest.approx(200.0 - m["d2"][0])
    assert f[3] == pytest.approx(np.degrees(m["theta10_max"][0]) - 315.0)
    assert f[4] == pytest.approx(285.0 - np.degrees(m["theta10_min"][0]))


def _brute_force_band_width(x, lowest: bool, band: float, samples: int = 360) -> float:
    """Independent reference: sample three revolutions in one piece of time, take the extreme
    in the middle one and walk outward while the path stays inside the band."""
    th = np.arange(-samples, 2 * samples) * (2 * np.pi / samples)
    k = solve(x, th)
    Y, X = k.Y_P[0], k.X_P[0]
    mid = slice(samples, 2 * samples)
    i = samples + (np.argmin(Y[mid]) if lowest else np.argmax(Y[mid]))
    level = Y[i] + band if lowest else Y[i] - band
    inside = (Y <= level) if lowest else (Y >= level)
    a = b = i
    while a - 1 >= 0 and inside[a - 1] and b - a < samples - 1:
        a -= 1
    while b + 1 < 3 * samples and inside[b + 1] and b - a < samples - 1:
        b += 1
    return float(np.ptp(X[a : b + 1]))


def _wrap_cases():
    x = random_designs(4000, seed=11)
    ev = evaluate(x, stages=None)
    lo = np.degrees(ev.metrics["theta3_lowest"])
    hi = np.degrees(ev.metrics["theta3_highest"])
    near0 = lambda a: (a < 15) | (a > 345)  # noqa: E731
    ok = ev.assemblable & (ev.metrics["H"] > 210)
    return x[ok & near0(lo)][:6], x[ok & near0(hi)][:6], x[ok][:6]


@pytest.mark.parametrize("which", ["lowest_near_0", "highest_near_0", "ordinary"])
def test_band_widths_match_brute_force_across_the_wrap(which):
    """d1 and d2 when the lowest or highest point sits near crank angle 0 (issue: mind the
    wrap-around): the cycle metric equals a brute-force walk over continuous time."""
    cases = dict(zip(["lowest_near_0", "highest_near_0", "ordinary"], _wrap_cases()))[which]
    assert len(cases) >= 3
    m = evaluate(cases, stages=None).metrics
    for n, x in enumerate(cases):
        assert m["d1"][n] == pytest.approx(_brute_force_band_width(x, True, 200.0), abs=1e-9)
        assert m["d2"][n] == pytest.approx(_brute_force_band_width(x, False, 25.0), abs=1e-9)


def test_theta10_straddling_360_is_continuous():
    """Designs whose theta10 crosses 0/360 deg get one continuous range, not a 360 deg jump."""
    x = random_designs(4000, seed=5)
    ev = evaluate(x, stages=None)
    lo, hi = np.degrees(ev.metrics["theta10_min"]), np.degrees(ev.metrics["theta10_max"])
    straddle = ev.assemblable & (lo < 360) & (hi > 360)
    assert straddle.sum() > 10
    raw = np.degrees(ev.kinematics.theta10[straddle]) % 360
    assert np.all(np.ptp(raw, axis=1) > 300)  # the raw angle jumps across the cut ...
    assert np.all(hi[straddle] - lo[straddle] < 180)  # ... the metric does not


def test_constraints_graded_for_unassemblable_designs():
    """g is finite and continuous (no constant penalty) even where a dyad cannot close."""
    x = random_designs(3000, seed=3)
    ev = evaluate(x, stages=None)
    assert np.all(np.isfinite(ev.G)) and np.all(np.isfinite(ev.F))
    bad = ~ev.assemblable
    assert bad.sum() > 100
    worst = ev.G[bad].max(axis=1)
    assert np.all(worst >= 0)
    assert np.unique(np.round(worst, 12)).size > 0.9 * bad.sum()  # graded, not one value


def test_constraint_continuity_along_a_segment(paper_x):
    """Along a straight line from paper-x towards a non-assemblable design, max(g) changes
    by small steps: a continuous margin."""
    from study.designs import named_design_deg, to_core

    x0 = to_core(named_design_deg("x0"))
    s = np.linspace(0, 1, 401)[:, None]
    xs = (1 - s) * paper_x + s * x0
    g = constraints(xs, solve(xs, np.arange(360) * np.pi / 180)).max(axis=1)
    assert g[0] < 0 < g[-1]
    assert np.max(np.abs(np.diff(g))) < 0.02


def test_dyad_one_exact_between_samples():
    """A design whose |DF| leaves the feasible range only between samples is caught by g1/g2
    (exact range), while the samples alone would miss it."""
    from study.kinematics import df_range

    x = random_designs(20000, seed=8)
    lo, hi = df_range(x)
    k = solve(x, np.arange(24) * (2 * np.pi / 24))
    df_s = np.abs(k.D - k.F).max(axis=1)
    l45 = x[:, 3] + x[:, 4]
    missed = (df_s < l45) & (hi > l45)
    assert missed.any()
    g = constraints(x[missed], solve(x[missed], k.theta3[0]))
    assert np.all(g[:, 1] > 0)


def test_hole_width_small_for_paper_x(paper_x):
    """Section 4: the entry and exit paths nearly coincide at depths 60..100 mm."""
    k = solve(paper_x, np.arange(36000) * (2 * np.pi / 36000))
    w = [hole_width(k, h)[0] for h in (60, 70, 80, 90, 100)]
    assert all(0 <= v < 1.5 for v in w)


def test_transmission_angle_constraint_optional(paper_x):
    ev = evaluate(paper_x, goals=Goals(min_transmission=40 * DEG))
    assert ev.G.shape == (1, 5)
    assert ev.G[0, 4] > 0  # dyad DEF reaches 30 deg < 40 deg
    assert evaluate(paper_x).G.shape == (1, 4)


def test_resolution_is_a_parameter(paper_x):
    m90 = path_metrics(solve(paper_x, np.arange(90) * (2 * np.pi / 90)))
    m3600 = evaluate(paper_x, samples=3600, stages=None).metrics
    assert m90["H"][0] == pytest.approx(m3600["H"][0], abs=2.0)
    assert m3600["d1"][0] == pytest.approx(12.8, abs=0.2)
