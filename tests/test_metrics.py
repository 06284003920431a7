"""Trajectory metrics, goal functions and constraints (paper sections 3.2, 3.3, 4)."""

import numpy as np
import pytest
from conftest import random_designs

from study.model.dynamics import MassModel
from study.model.hole import hole_width_at_depth, hole_width_max
from study.model.kinematics import Kinematics, solve
from study.model.metrics import (
    ACCEPTANCE,
    DEG,
    Acceptance,
    Goals,
    Stages,
    constraint_names,
    constraints,
    evaluate,
    path_metrics,
    swing_angle,
)

# Reported by the paper for its optimiser's vector X (section 4).
PAPER_HEIGHT_MM = 300.0  # "轨迹高度为 300 mm", rounded to the mm
PAPER_D1_MM = 12.8  # width below 200 mm
PAPER_D2_MM = 217.0  # width of the top 25 mm, rounded to the mm
PAPER_LOWEST_DEG, PAPER_HIGHEST_DEG = 111, 267


SAMPLED = Goals(bands="sampled")
PAPER_STAGES = Stages.paper_fixed()


def test_paper_x_reference_values(paper_x):
    """paper-x reproduces the paper's height, d1, d2 and crank angles within its rounding, with
    the paper's own (sampled, one per degree) definition of the band ends."""
    ev = evaluate(paper_x, goals=SAMPLED)
    m = ev.metrics
    assert m["H"][0] == pytest.approx(PAPER_HEIGHT_MM, abs=0.5)
    assert m["d1"][0] == pytest.approx(PAPER_D1_MM, abs=0.1)
    assert m["d2"][0] == pytest.approx(PAPER_D2_MM, abs=0.5)
    assert np.degrees(m["theta3_lowest"][0]) == pytest.approx(PAPER_LOWEST_DEG)
    assert np.degrees(m["theta3_highest"][0]) == pytest.approx(PAPER_HIGHEST_DEG)
    # Issue 4 reading of the goals for paper-x: f1 about +0.4 mm, f5 about +15 deg.
    assert ev.f[0, 0] == pytest.approx(0.4, abs=0.05)
    assert ev.f[0, 4] == pytest.approx(15.3, abs=0.1)
    assert ev.assemblable[0]


def test_paper_x_continuous_values(paper_x):
    """The continuous definition of paper-x: the same figures where the one-degree sampling does
    not matter (H, d1 within 0.05 mm), d2 = 218.0 mm (the sampled 216.5 mm moves to 217.75 at 3,600
    and 217.98 at 36,000 samples: it converges to the continuous value), and the lowest point
    at crank 110.7 deg, where the vertical velocity vanishes."""
    ev = evaluate(paper_x)
    m = ev.metrics
    fine = evaluate(paper_x, goals=SAMPLED, samples=36000, stages=None).metrics
    assert m["H"][0] == pytest.approx(PAPER_HEIGHT_MM, abs=0.5)
    assert m["d1"][0] == pytest.approx(PAPER_D1_MM, abs=0.1)
    for key in ("H", "d1", "d2"):
        assert m[key][0] == pytest.approx(fine[key][0], abs=0.02)
    assert m["d2"][0] == pytest.approx(217.99, abs=0.01)
    assert np.degrees(m["theta3_lowest"][0]) == pytest.approx(110.69, abs=0.01)
    assert abs(m["VY_lowest"][0]) < 1e-4  # [mm/s]: a stationary point of Y_P
    assert ev.assemblable[0]


def test_rounding_moves_d1_by_about_2mm(paper, paper_x):
    """Issue 6: rounding X to the published design moves d1 by about 2 mm (about 15 %)."""
    d1 = evaluate(np.vstack([paper, paper_x]), stages=None).metrics["d1"]
    assert d1[0] - d1[1] == pytest.approx(2.0, abs=0.1)


def test_swing_angle_at_highest_point(paper_x):
    """Section 4: swing angle 27.7 deg at the highest point b (model within 0.2 deg), with the
    paper's reference c at crank 9 deg."""
    m = evaluate(paper_x, stages=PAPER_STAGES).metrics
    assert np.degrees(m["psi_highest"][0]) == pytest.approx(27.7, abs=0.2)


def test_objectives_follow_their_definitions(paper_x):
    ev = evaluate(paper_x)
    m, f = ev.metrics, ev.f[0]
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
    m = evaluate(cases, goals=SAMPLED, stages=None).metrics
    for n, x in enumerate(cases):
        assert m["d1"][n] == pytest.approx(_brute_force_band_width(x, True, 200.0), abs=1e-9)
        assert m["d2"][n] == pytest.approx(_brute_force_band_width(x, False, 25.0), abs=1e-9)
    # The continuous definition against the brute-force walk over 36,000 samples: the samples
    # inside the band are a subset of the continuous band, so the walk's width is never larger,
    # and it misses at most one sample's travel at each end (|X_P'| h, h = 0.01 deg: < 0.1 mm).
    m = evaluate(cases, stages=None).metrics
    for n, x in enumerate(cases):
        for key, lowest, band in (("d1", True, 200.0), ("d2", False, 25.0)):
            gap = m[key][n] - _brute_force_band_width(x, lowest, band, 36000)
            assert -1e-6 <= gap < 0.1, (key, n, gap)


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
    """g is finite and continuous (no constant penalty) even where a dyad cannot close, and its
    verdict agrees with an independent check: the triangles' margins on a fine crank grid."""
    x = random_designs(1500, seed=3)
    ev = evaluate(x, stages=None)
    assert np.all(np.isfinite(ev.g)) and np.all(np.isfinite(ev.f))
    fine = solve(x, np.arange(2000) * (2 * np.pi / 2000))
    margin = np.minimum(fine.margin_DEF, fine.margin_GHC).min(axis=1)
    bad = margin <= 0  # a dead point on the fine grid: the design cannot be assembled
    assert bad.sum() > 100
    worst = ev.g[bad].max(axis=1)
    assert np.all(worst >= 0)
    clear = margin > 1e-3  # well clear of a dead point everywhere on the fine grid
    assert np.all(ev.g[clear].max(axis=1) < 0)
    assert np.unique(np.round(worst, 12)).size > 0.9 * bad.sum()  # graded, not one value


def test_constraint_continuity_along_a_segment(paper_x):
    """Along a straight line from paper-x towards a non-assemblable design, max(g) changes
    by small steps: a continuous margin."""
    from study.inputs.designs import named_design_deg
    from study.model.units import to_core

    x0 = to_core(named_design_deg("x0"))
    s = np.linspace(0, 1, 401)[:, None]
    xs = (1 - s) * paper_x + s * x0
    g = constraints(xs, solve(xs, np.arange(360) * np.pi / 180)).max(axis=1)
    assert g[0] < 0 < g[-1]
    assert np.max(np.abs(np.diff(g))) < 0.02


def test_dyad_one_exact_between_samples():
    """A design whose |DF| leaves the feasible range only between samples is caught by g1/g2
    (exact range), while the samples alone would miss it."""
    from study.model.kinematics import df_range

    x = random_designs(20000, seed=8)
    k = solve(x, np.arange(24) * (2 * np.pi / 24))
    df_s = np.abs(k.D - k.F).max(axis=1)
    l45 = x[:, 3] + x[:, 4]
    near = np.flatnonzero((df_s < l45) & (df_s > 0.9 * l45))
    # |DF| over the continuous cycle, found independently of df_range: D and F on a fine grid
    th = np.arange(20000) * (2 * np.pi / 20000)
    l1, l3, l6, th1, gamma = (x[near, k][:, None] for k in (0, 2, 5, 9, 13))
    D = l3 * np.exp(1j * th)
    F = l1 * np.exp(1j * th1) + l6 * np.exp(1j * (th + gamma))
    dense = np.abs(D - F).max(axis=1)
    missed = np.zeros(len(x), dtype=bool)
    missed[near[dense > l45[near] + 1e-6]] = True
    assert missed.any()
    assert np.all(df_range(x[missed])[1] > l45[missed])
    g = constraints(x[missed], solve(x[missed], k.theta3[0]))
    assert np.all(g[:, 1] > 0)


def test_hole_width_small_for_paper_x(paper_x):
    """Section 4: the entry and exit paths nearly coincide at depths 60..100 mm."""
    k = solve(paper_x, np.arange(36000) * (2 * np.pi / 36000))
    w = [hole_width_at_depth(k, h)[0] for h in (60, 70, 80, 90, 100)]
    assert all(0 <= v < 1.5 for v in w)


def test_transmission_angle_constraint_optional(paper_x):
    ev = evaluate(paper_x, goals=Goals(min_transmission=40 * DEG))
    assert ev.g.shape == (1, 5)
    assert ev.g[0, 4] > 0  # dyad DEF reaches 30 deg < 40 deg
    assert evaluate(paper_x).g.shape == (1, 4)


def test_resolution_is_a_parameter(paper_x):
    m90 = path_metrics(solve(paper_x, np.arange(90) * (2 * np.pi / 90)))
    m3600 = evaluate(paper_x, samples=3600, stages=None).metrics
    assert m90["H"][0] == pytest.approx(m3600["H"][0], abs=2.0)
    assert m3600["d1"][0] == pytest.approx(12.8, abs=0.2)


# ---------------------------------------------------------------------------------------------
# Issue 9: metrics that do not depend on the crank sampling
# ---------------------------------------------------------------------------------------------

#: metric -> tolerance of the issue: 0.05 mm for lengths, 0.01 deg for angles [core units]
CONVERGENCE_KEYS = {
    "H": 0.05, "d1": 0.05, "d2": 0.05, "hole_width_max": 0.05,
    "theta10_min": 0.01 * DEG, "theta10_max": 0.01 * DEG,
    "psi_lowest": 0.01 * DEG, "psi_highest": 0.01 * DEG,
    "psi_planting_min": 0.01 * DEG, "psi_planting_max": 0.01 * DEG,
    "psi_receiving_min": 0.01 * DEG, "psi_receiving_max": 0.01 * DEG,
    "mu_DEF_min": 0.01 * DEG, "mu_DEF_max": 0.01 * DEG, "mu_GHC_min": 0.01 * DEG, "mu_GHC_max": 0.01 * DEG,
    "theta3_lowest": 0.01 * DEG, "theta3_highest": 0.01 * DEG,
}  # fmt: skip


def changes_for_real(ev, near: float = 1.0, goals: Goals = Goals()) -> np.ndarray:
    """Designs whose path metrics may jump under a small change of the design or the sampling,
    read off a fine sampling: two dips (or two peaks) of the path within ``near`` mm of each
    other (the lowest or highest point may switch between them), or a local extreme of Y_P
    within ``near`` mm of a band's level (the band may leave and re-enter). [-] (N,)"""
    Y = ev.kinematics.Y_P
    lmin = (Y <= np.roll(Y, 1, axis=1)) & (Y <= np.roll(Y, -1, axis=1))
    lmax = (Y >= np.roll(Y, 1, axis=1)) & (Y >= np.roll(Y, -1, axis=1))
    lo, hi = Y.min(axis=1)[:, None], Y.max(axis=1)[:, None]
    two_dips = (lmin & (Y - lo < near)).sum(axis=1) > 1
    two_peaks = (lmax & (hi - Y < near)).sum(axis=1) > 1
    levels = (lo + goals.lower_band, hi - goals.upper_band)
    at_level = ((lmin | lmax) & ((np.abs(Y - levels[0]) < near) | (np.abs(Y - levels[1]) < near))).any(axis=1)
    return two_dips | two_peaks | at_level


def _assemblable_designs(n: int, seed: int) -> np.ndarray:
    from study.search.problem import random_designs as draw

    x = draw(40 * n, np.random.default_rng(seed))
    return x[evaluate(x, stages=None).assemblable][:n]


def test_metrics_converge_with_the_sampling():
    """For random assemblable designs every metric at 360 samples agrees with its value at
    36,000 within 0.05 mm (0.01 deg), and the difference to 36,000 does not grow as the sampling
    is refined (90 -> 360 -> 3,600; to within a 1e-6 round-off floor). Designs that change for
    real are recognised and listed, not hidden in the tolerance."""
    x = _assemblable_designs(24, seed=90)
    ev = {s: evaluate(x, samples=s) for s in (90, 360, 3600, 36000)}
    real = changes_for_real(ev[36000])
    print("designs that change for real (two dips or peaks within 1 mm, an extreme at a band level):",
          np.flatnonzero(real).tolist())  # fmt: skip
    assert real.mean() < 0.2
    for key, tol in CONVERGENCE_KEYS.items():
        ref = ev[36000].metrics[key]
        err = {s: np.abs(ev[s].metrics[key] - ref) for s in (90, 360, 3600)}
        if key.startswith("theta3"):  # crank angles: on the circle
            err = {s: np.abs((e + np.pi) % (2 * np.pi) - np.pi) for s, e in err.items()}
        off = err[360] > tol
        assert not np.any(off & ~real), (key, np.flatnonzero(off & ~real), err[360][off & ~real])
        ok = ~real
        assert np.all(err[3600][ok] <= err[360][ok] + 1e-6), key
        assert np.all(err[360][ok] <= err[90][ok] + 1e-6), key


def test_sampled_definition_does_not_converge_like_that(paper_x):
    """The check above can fail: the paper's sampled d2 of paper-x moves by more than 1 mm
    between 360 and 36,000 samples (issue 9)."""
    d2 = [evaluate(paper_x, goals=SAMPLED, samples=s, stages=None).metrics["d2"][0] for s in (360, 36000)]
    assert abs(d2[1] - d2[0]) > 1.0


def _segment(x0: np.ndarray, direction: np.ndarray, half: float, n: int):
    s = np.linspace(-half, half, n)
    return s, x0 + s[:, None] * direction[None, :]


#: the largest change of f1..f5 between neighbouring points along a segment, as a multiple of
#: the step: |df| <= L |ds|. Along l1, s in mm: L = 100 [mm/mm, deg/mm] (paper-x: at most 11);
#: along a random direction, s in units of each variable's span ub - lb: L = 2000 [mm, deg per
#: span] (paper-x: at most 490). The sampled definition jumps by ~1 mm per 0.5 um of l1: 2000 mm/mm.
LIPSCHITZ = {"l1": 100.0, "random": 2000.0}


def test_objectives_continuous_along_a_segment(paper_x):
    """Along short straight segments through paper-x (l1 alone: +-50 um, the issue's case; and
    a random direction in all 14 variables, +-1e-4 of each bound's span; 201 points) f1..f5
    change between neighbouring points by no more than L times the step (LIPSCHITZ); the
    sampled definition does not (its staircase)."""
    from study.inputs.designs import bounds_deg
    from study.model.units import to_core

    lb, ub = (to_core(b) for b in bounds_deg())
    rng = np.random.default_rng(14)
    e_l1 = np.zeros(14)
    e_l1[0] = 1.0  # [mm] per unit of s
    for name, direction, half in (("l1", e_l1, 0.05), ("random", rng.uniform(-1, 1, 14) * (ub - lb), 1e-4)):
        s, xs = _segment(paper_x[0], direction, half, 201)
        ev = evaluate(xs, stages=None)
        assert not changes_for_real(evaluate(xs[::50], samples=3600, stages=None)).any()
        step = s[1] - s[0]
        jumps = np.abs(np.diff(ev.f, axis=0)).max(axis=0)
        assert np.all(jumps <= LIPSCHITZ[name] * step), (name, jumps / step)
    F = evaluate(_segment(paper_x[0], e_l1, 0.05, 201)[1], goals=SAMPLED, stages=None).f
    assert np.abs(np.diff(F, axis=0)).max() > LIPSCHITZ["l1"] * (0.1 / 200)


# f1..f5, psi planting min/max, psi receiving min/max [rad], VX at the lowest point [mm/s],
# mu_DEF_min, mu_GHC_max [rad] of paper-x and six random assemblable designs
# (study.inputs.designs.random_designs(400, np.random.default_rng(2026)), rows 0, 3, 8, 9, 12, 14),
# computed by the code at commit 6f266fa (before the continuous definition) with
# evaluate(x, samples=360) and 90, default Goals and Stages (crank 99..117, 0..18, c = 9 deg).
PINNED_SAMPLED = {
    90: [
        (
            0.48292910418030033,
            -7.28643440727825,
            -12.057000578891632,
            -7.174775043135891,
            15.314566443693742,
            -0.035167410309012936,
            0.03728149441507833,
            -0.028850353466969292,
            0.03951912884004072,
            22.826420465461297,
            0.5250040813512719,
            2.088311633605746,
        ),
        (
            -89.46729567159036,
            11.298532410054008,
            98.20124046566659,
            -23.463249780354396,
            25.15964327382174,
            0.308688679468087,
            0.32602466837711463,
            -0.032260085974936015,
            0.029325388431608035,
            60.04070661624314,
            0.47622091913184217,
            2.6846802090842785,
        ),
        (
            74.87847341833117,
            56.77788781480797,
            -18.448819255605088,
            -27.90092563945501,
            38.76115427169007,
            0.5161588010868925,
            0.5323377076113402,
            -0.06246014706646852,
            0.052859594648385855,
            207.58078571833357,
            0.6418388381046198,
            2.206293267710045,
        ),
        (
            122.7351927936536,
            391.5954016093894,
            76.41367663176402,
            -5.967962024010051,
            3.611434660899111,
            -0.038757546079572824,
            0.042067429447591564,
            -0.018866653917329224,
            0.015755070250717207,
            -598.0050213995397,
            1.4357569441905955,
            2.2867450030036127,
        ),
        (
            14.312743228629529,
            200.27858014154344,
            3.0752842461571674,
            -15.945160310887589,
            49.89088718444222,
            0.727656259125212,
            0.7479440324489839,
            -0.12481224059107632,
            0.10019647400466769,
            621.4893458369027,
            0.6697452506539397,
            2.9759125631797536,
        ),
        (
            92.14269562971583,
            681.2780192782354,
            60.55425991854989,
            -32.87439809754616,
            71.86842640292963,
            0.9234115400454117,
            1.0162059496730784,
            -0.051435799956764505,
            0.0575490531477616,
            1915.2697837347023,
            0.41748433544206903,
            1.8431822139774128,
        ),
        (
            -104.3789583578315,
            126.47889087150753,
            154.05639068851696,
            47.13950576091139,
            -30.104496390886126,
            0.4155732891470163,
            0.5084649285342924,
            -0.014420751183347513,
            0.016454082728672326,
            -293.70282020482364,
            1.1290053983993518,
            1.4527209904934288,
        ),
    ],
    360: [
        (
            0.39634654027861416,
            -7.268035898345488,
            -16.50203079662191,
            -7.163975102167233,
            15.314566443693742,
            -0.03947251669265195,
            0.04195596145996139,
            -0.0366994620970007,
            0.03957265555466849,
            15.911088730880351,
            0.5241170472715311,
            2.088702755887219,
        ),
        (
            -89.50724436484501,
            11.357730959276296,
            97.16373454637673,
            -23.458708511787478,
            25.166685843658573,
            0.3075211577526149,
            0.3271143957218716,
            -0.0321478121357901,
            0.03835086498057039,
            41.8002719406843,
            0.47562737924991166,
            2.6847826203879266,
        ),
        (
            74.87233407923884,
            58.2937486666973,
            -25.372443182577513,
            -27.898877967059413,
            38.764304594832176,
            0.5146341302780051,
            0.5329076974119369,
            -0.06235079629004625,
            0.06854990745070166,
            207.58078571833357,
            0.6417901825080948,
            2.206293267710045,
        ),
        (
            122.69683538738337,
            392.2112240194729,
            70.98922861622762,
            -5.967962024010051,
            3.625012029190622,
            -0.04349824901674637,
            0.047283442743681015,
            -0.025451861468212877,
            0.015564003235416513,
            -602.9112076448866,
            1.4356135413033955,
            2.2869225909868316,
        ),
        (
            14.289604912183847,
            200.4158630066363,
            -7.461500507466695,
            -15.941229900092114,
            49.934016262622876,
            0.7259503418192421,
            0.7485648641770748,
            -0.12473873765426613,
            0.1290710471358152,
            621.4893458369027,
            0.6696965539406838,
            2.9759125631797536,
        ),
        (
            92.08689711295472,
            681.4893709487828,
            60.142913993584926,
            -32.87385302310608,
            71.86842640292963,
            0.9170793701601141,
            1.0215088419841059,
            -0.05097069292402079,
            0.0768673646373852,
            1914.7228918264618,
            0.41706992614443955,
            1.8431822139774128,
        ),
        (
            -104.38335568165076,
            127.49182483931872,
            150.48508243596376,
            47.155174407346735,
            -30.101133950544273,
            0.4099093100628577,
            0.5143609861140175,
            -0.014277539515231474,
            0.022121003072687162,
            -302.4287293532024,
            1.1287857061830329,
            1.452771864645002,
        ),
    ],
}


@pytest.mark.parametrize("samples", [90, 360])
def test_sampled_definition_reproduces_the_previous_values_exactly(samples):
    """bands="sampled" with the paper's fixed windows gives what the code gave before the
    continuous definition (pinned above, with their source), to the last few bits: numpy's
    trigonometric functions take a SIMD path chosen for the CPU, and on another machine the same
    code gave f5 of one design 1.4e-14 relative apart (2026-12-17); a changed definition moves
    them by far more."""
    from study.inputs.designs import named_design_deg
    from study.model.units import to_core
    from study.search.problem import random_designs

    x = random_designs(400, np.random.default_rng(2026))[[0, 3, 8, 9, 12, 14]]
    x = np.vstack([to_core(named_design_deg("paper-x")), x])
    ev = evaluate(x, goals=SAMPLED, samples=samples, stages=PAPER_STAGES)
    m = ev.metrics
    got = np.column_stack(
        [ev.f]
        + [m[k] for k in ("psi_planting_min", "psi_planting_max", "psi_receiving_min", "psi_receiving_max")]
        + [m[k] for k in ("VX_lowest", "mu_DEF_min", "mu_GHC_max")]
    )
    want = np.array(PINNED_SAMPLED[samples])
    np.testing.assert_allclose(got[:, :5], want[:, :5], rtol=1e-12, atol=1e-12)  # f1..f5
    np.testing.assert_allclose(got[:, 9:], want[:, 9:], rtol=1e-12, atol=1e-12)
    # the swing angles: the windows' ends are now anchor + offset (111 - 12 deg) instead of the
    # literal 99 deg, which may differ in the last bit
    np.testing.assert_allclose(got[:, 5:9], want[:, 5:9], rtol=0, atol=1e-14)


def test_bands_value_is_validated(paper_x):
    with pytest.raises(ValueError, match="'nearest'"):
        evaluate(paper_x, goals=Goals(bands="nearest"))


# ---------------------------------------------------------------------------------------------
# Issue 11, item 1: stages anchored to each design's lowest point
# ---------------------------------------------------------------------------------------------


def test_paper_fixed_stages_are_the_papers_windows():
    w = Stages.paper_fixed().windows(np.array([0.3, 4.0]))  # the anchor ignores the lowest point
    for key, deg in (("planting_lo", 99), ("planting_hi", 117), ("theta3_c", 9), ("receiving_lo", 0)):
        np.testing.assert_allclose(np.degrees(w[key]) % 360 if key == "receiving_lo" else np.degrees(w[key]),
                                   deg, atol=1e-9)  # fmt: skip
    np.testing.assert_allclose(np.degrees(w["receiving_hi"] - w["receiving_lo"]), 18, atol=1e-9)


def test_anchored_stages_follow_each_designs_lowest_point():
    """The windows used are the lowest point's offsets, per design, on the circle."""
    x = _assemblable_designs(60, seed=111)
    m = evaluate(x).metrics
    a = m["theta3_lowest"]
    assert np.ptp(np.degrees(a)) > 90  # the lowest points spread over the cycle
    turn = lambda d: (d + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    np.testing.assert_allclose(turn(m["planting_lo"] - (a - 12 * DEG)), 0, atol=1e-12)
    np.testing.assert_allclose(m["planting_hi"] - m["planting_lo"], 18 * DEG, atol=1e-12)
    np.testing.assert_allclose(turn(m["theta3_c"] - (a - 102 * DEG)), 0, atol=1e-12)
    np.testing.assert_allclose(turn(m["receiving_lo"] - (m["theta3_c"] - 9 * DEG)), 0, atol=1e-12)
    assert np.all((m["planting_lo"] >= 0) & (m["planting_lo"] < 2 * np.pi))


def _fine_swing(x, lo, hi, c, n=4001):
    """Independent swing extremes: theta10 from kinematics.solve on a fine grid spanning the
    window exactly, unwrapped, minus theta10 at c on the same branch. [rad]"""
    th = np.linspace(lo, hi, n)
    k = solve(x, th)
    t10 = np.unwrap(k.theta10[0])
    kc = solve(x, np.array([c]))
    t10c = kc.theta10[0, 0]
    t10c += 2 * np.pi * np.round((t10[0] - t10c) / (2 * np.pi))  # c and the window: < a turn apart
    return t10.min() - t10c, t10.max() - t10c


def test_swing_extremes_agree_with_an_independent_fine_grid():
    """The continuous planting-stage swing extremes against theta10 from kinematics.solve on
    4,001 points over each design's own window: within 1e-4 deg (the grid's own resolution)."""
    x = _assemblable_designs(12, seed=5)
    m = evaluate(x).metrics
    for n in range(len(x)):
        lo, hi = _fine_swing(x[n], m["planting_lo"][n], m["planting_hi"][n], m["theta3_c"][n])
        assert np.degrees(m["psi_planting_min"][n]) == pytest.approx(np.degrees(lo), abs=1e-4)
        assert np.degrees(m["psi_planting_max"][n]) == pytest.approx(np.degrees(hi), abs=1e-4)


def test_swing_angle_is_zero_at_c(paper_x):
    """psi(c) = 0 by definition: the swing angle over the samples, read at c, is 0."""
    ev = evaluate(paper_x, samples=3600)
    c = ev.metrics["theta3_c"][0]
    psi = swing_angle(ev.kinematics, Stages())[0]
    assert np.interp(c, ev.kinematics.theta3[0], psi) == pytest.approx(0.0, abs=1e-6)
    assert np.degrees(c) == pytest.approx(110.693 - 102.0, abs=1e-3)


@pytest.mark.parametrize(
    "stages, field",
    [
        (Stages(planting=(6 * DEG, -12 * DEG)), "planting"),
        (Stages(receiving=(0.0, 7.0)), "receiving"),
        (Stages(anchor=float("nan")), "anchor"),
    ],
)
def test_stages_are_validated(paper_x, stages, field):
    with pytest.raises(ValueError, match=f"Stages.{field}"):
        evaluate(paper_x, stages=stages)


# ---------------------------------------------------------------------------------------------
# Issue 11, item 1: acceptance metrics and graded acceptance constraints
# ---------------------------------------------------------------------------------------------


def test_acceptance_metrics_of_paper_x(paper_x):
    """Hand-checked figures of paper-x (section 4 and issue 11): with the paper's fixed windows
    the planting swing runs -2.26..2.40 deg; the smallest transmission angle at E is 30.0 deg;
    the hole width is 1.12 mm, largest at 60 mm depth; |vx| at the lowest point is 0.016 m/s at
    the sample 111 deg (sampled definition) and 0.0137 m/s at the continuous lowest point,
    crank 110.69 deg."""
    m = evaluate(paper_x, stages=PAPER_STAGES, acceptance=Acceptance()).metrics
    assert np.degrees(m["psi_planting_min"][0]) == pytest.approx(-2.26, abs=0.01)
    assert np.degrees(m["psi_planting_max"][0]) == pytest.approx(2.40, abs=0.01)
    assert np.degrees(m["swing_planting_range"][0]) == pytest.approx(4.67, abs=0.01)
    assert np.degrees(m["swing_planting_abs_max"][0]) == pytest.approx(2.40, abs=0.01)
    assert np.degrees(m["min_transmission_DEF"][0]) == pytest.approx(30.0, abs=0.05)
    assert np.degrees(m["min_transmission_GHC"][0]) == pytest.approx(60.3, abs=0.05)
    assert m["hole_width_max"][0] == pytest.approx(1.12, abs=0.01)
    assert m["hole_depth_at_max"][0] == pytest.approx(60.0)
    assert abs(m["VX_lowest"][0]) * 1e-3 == pytest.approx(0.0137, abs=0.0002)
    sampled = evaluate(paper_x, goals=SAMPLED, stages=PAPER_STAGES).metrics
    assert abs(sampled["VX_lowest"][0]) * 1e-3 == pytest.approx(0.016, abs=0.0005)
    # independently: the central difference of X_P at the continuous lowest point
    a = m["theta3_lowest"][0]
    k = solve(paper_x, np.array([a - 1e-5, a + 1e-5]))
    assert m["VX_lowest"][0] == pytest.approx(np.diff(k.X_P[0])[0] / (2e-5 / (2 * np.pi)), rel=1e-6)


def test_hole_width_sampled_and_continuous_agree(paper_x):
    """The continuous hole width at the depth of its maximum against the sampled one at 36,000."""
    m = evaluate(paper_x, acceptance=Acceptance()).metrics
    k = solve(paper_x, np.arange(36000) * (2 * np.pi / 36000))
    at_depth = hole_width_at_depth(k, m["hole_depth_at_max"][0])[0]
    assert m["hole_width_max"][0] == pytest.approx(at_depth, abs=1e-3)


class _Synthetic(Kinematics):
    """A path P(theta3) given in closed form: Y = -100 cos(theta3) (one dip at theta3 = 0,
    height 200 mm), absolute X = amp sin(k theta3) + 20 cos^2(theta3), the machine at rest (v = 0)."""

    def at(self, rows, theta3):
        return _synthetic(np.asarray(theta3, dtype=float)[:, None], self.amp_k)


def _synthetic(th, amp_k):
    amp, k = amp_k
    X = amp * np.sin(k * th) + 20 * np.cos(th) ** 2
    X1 = amp * k * np.cos(k * th) - 40 * np.cos(th) * np.sin(th)
    X2 = -amp * k * k * np.sin(k * th) - 40 * np.cos(2 * th)
    Y, Y1, Y2 = -100 * np.cos(th), 100 * np.sin(th), 100 * np.cos(th)
    w = 2 * np.pi  # [rad/s]: d/dt = w d/dtheta
    one = np.ones_like(th)
    kin = _Synthetic(
        theta3=th, t=th / w, B=0j * one[:, :1], C=0j * one[:, :1], D=0j * one, E=0j * one, F=0j * one,
        G=0j * one, H=0j * one, P=X + 1j * Y, vP=w * (X1 + 1j * Y1), aP=w * w * (X2 + 1j * Y2),
        omega9=0 * th, margin_DEF=one, margin_GHC=one, v=0.0, omega=w,
    )  # fmt: skip
    object.__setattr__(kin, "amp_k", amp_k)
    return kin


@pytest.mark.parametrize("samples", [90, 360])
def test_hole_width_of_a_path_that_retraces_itself_is_zero(samples):
    """Entry and exit branches at the same X for every depth: the hole width is 0. With the
    exit branch moved by amp sin(4 theta3) the width is |2 amp sin(4 theta3)|, largest (2 amp)
    at theta3 = 67.5 deg: depth 100 (1 - cos 67.5 deg) = 61.73 mm, inside 60..100 mm, where the
    refinement must find it."""
    th = np.arange(samples)[None, :] * (2 * np.pi / samples)
    flat = _synthetic(th, (0.0, 4.0))
    j, y = np.array([0]), np.array([-100.0])
    width, _ = hole_width_max(flat, j, y, (60.0, 100.0))
    assert width[0] == pytest.approx(0.0, abs=1e-9)
    moved = _synthetic(th, (0.3, 4.0))
    width, depth = hole_width_max(moved, j, y, (60.0, 100.0))
    assert width[0] == pytest.approx(0.6, abs=1e-9)
    assert depth[0] == pytest.approx(100 * (1 - np.cos(np.radians(67.5))), abs=1e-6)


def test_swing_range_invariant_to_the_reference_turn():
    """Moving c by a full turn (theta10(c) on another turn, 2 pi added) leaves the swing range
    and the largest |psi| unchanged; the range does not depend on c at all."""
    x = _assemblable_designs(20, seed=77)
    base = evaluate(x, acceptance=Acceptance()).metrics
    turned = evaluate(x, stages=Stages(receiving_point=(-102 + 360) * DEG), acceptance=Acceptance()).metrics
    other = evaluate(x, stages=Stages(receiving_point=-60 * DEG), acceptance=Acceptance()).metrics
    for key in ("swing_planting_range", "swing_planting_abs_max", "psi_planting_min", "psi_planting_max"):
        np.testing.assert_allclose(turned[key], base[key], atol=1e-12)
    np.testing.assert_allclose(other["swing_planting_range"], base["swing_planting_range"], atol=1e-12)


def test_acceptance_constraints_graded_and_finite():
    """Finite for every design, unassemblable ones included, and graded: no path column takes one
    value over many designs; the drive's is graded over the assemblable designs and 0 (adding
    nothing to the violation of the failing dead-point constraints) over the others."""
    x = random_designs(1500, seed=31)
    ev = evaluate(x, acceptance=Acceptance(drive_torque_peak_max=16.0), mass=MassModel())
    a = ev.g[:, 4:]
    assert a.shape == (1500, 7)
    assert np.all(np.isfinite(a))
    bad = ~ev.assemblable
    assert bad.sum() > 200
    for k in range(6):
        assert np.unique(np.round(a[bad, k], 9)).size > 0.8 * bad.sum(), ACCEPTANCE[k]
    good = ev.assemblable & np.isfinite(ev.dynamics["drive_torque_peak_N_m"])
    assert np.unique(np.round(a[good, 6], 9)).size > 0.8 * good.sum()
    assert np.all(a[np.isnan(ev.dynamics["drive_torque_peak_N_m"]), 6] == 0.0)
    assert constraint_names(Goals(), Acceptance()) == ("g1", "g2", "g3", "g4") + ACCEPTANCE


def test_acceptance_margins_follow_their_definitions(paper_x):
    acc = Acceptance()
    ev = evaluate(paper_x, acceptance=acc)
    m, a = ev.metrics, ev.g[0, 4:]
    assert a[0] == pytest.approx((m["swing_planting_abs_max"][0] - 3 * DEG) / (3 * DEG))
    assert a[1] == pytest.approx((m["swing_planting_range"][0] - 6 * DEG) / (6 * DEG))
    assert a[2] == pytest.approx((m["hole_width_max"][0] - 1.5) / 1.5)
    assert a[3] == pytest.approx((abs(m["VX_lowest"][0]) - 50.0) / 50.0)
    mu = min(m["min_transmission_DEF"][0], m["min_transmission_GHC"][0])
    assert a[4] == pytest.approx((30 * DEG - mu) / (30 * DEG))
    assert a[5] == pytest.approx((m["H"][0] - 450.0) / 450.0)
    assert a[6] == -1.0  # no drive limit: Acceptance()'s default
    assert np.all(a < 0)  # paper-x passes every limit (transmission by 0.03 deg)


@pytest.mark.parametrize(
    "acceptance, field",
    [
        (Acceptance(hole_depths=(100.0, 60.0)), "hole_depths"),
        (Acceptance(swing_abs_max=-1.0), "swing_abs_max"),
    ],
)
def test_acceptance_is_validated(paper_x, acceptance, field):
    with pytest.raises(ValueError, match=f"Acceptance.{field}"):
        evaluate(paper_x, acceptance=acceptance)


def test_summary_columns_carry_the_acceptance_verdicts(paper_x):
    """summary.columns: the acceptance metrics with units, the six margins and the verdicts;
    paper-x is accepted, a design taller than 450 mm fails only where it must."""
    from study.model.records import VERDICTS, columns

    x = random_designs(400, seed=12)
    ev = evaluate(np.vstack([paper_x, x]))
    cols = columns(ev)
    for name in ("swing_planting_range_deg", "swing_planting_abs_max_deg", "hole_width_max_mm",
                 "vx_at_lowest_m_s", "min_transmission_DEF_deg", "min_transmission_GHC_deg", "height_mm",
                 *ACCEPTANCE, *VERDICTS, "accepted"):  # fmt: skip
        assert name in cols, name
    assert cols["accepted"][0]
    tall = cols["height_mm"] > 450
    assert tall.any() and not cols["accept_height"][tall].any() and not cols["accepted"][tall].any()
    both = cols["accept_swing"] == ((cols["a_swing_abs"] <= 0) & (cols["a_swing_range"] <= 0))
    assert both.all()
    accepted = np.all([cols[v] for v in VERDICTS], axis=0) & cols["assemblable"]
    np.testing.assert_array_equal(cols["accepted"], accepted)
    assert np.degrees(ev.metrics["min_transmission_DEF"][0]) == pytest.approx(
        cols["min_transmission_DEF_deg"][0]
    )
