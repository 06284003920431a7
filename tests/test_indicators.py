"""Indicators in the region of interest (study.search.indicators): analytic volumes, properties, bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from study.errors import InputError
from study.search.indicators import (
    archive_indicators,
    box_normalise,
    hv_beyond_goals,
    hv_beyond_paper,
    hv_in_box,
    igd_plus,
    igd_reference,
    n_dominating,
    n_meeting_goals,
)

# paper-x's f1..f5 in this model (rounded; any reference above the ideal corner does) and the
# configuration's ideal corner (data/study.toml [history] ideal)
F_PAPER = np.array([0.396, -7.268, -16.502, -7.164, 15.315])
IDEAL = np.array([-100.0, -20.0, -100.0, -30.0, -30.0])
WIDTH = F_PAPER - IDEAL


def at(z):
    """Objective values at normalised box coordinates z (0 ideal, 1 paper-x)."""
    return IDEAL + np.asarray(z, dtype=float) * WIDTH


def test_one_design_dominates_a_box_of_its_own():
    # a single point at z dominates the box [z, 1]^5: volume prod(1 - z)
    z = np.array([0.5, 0.2, 0.9, 0.0, 0.75])
    assert hv_beyond_paper(at(z)[None, :], F_PAPER, IDEAL) == pytest.approx(np.prod(1 - z), rel=1e-12)


def test_two_designs_by_inclusion_exclusion():
    a, b = np.array([0.1, 0.6, 0.3, 0.5, 0.2]), np.array([0.4, 0.2, 0.5, 0.1, 0.3])
    expected = np.prod(1 - a) + np.prod(1 - b) - np.prod(1 - np.maximum(a, b))
    assert hv_beyond_paper(at(np.stack([a, b])), F_PAPER, IDEAL) == pytest.approx(expected, rel=1e-12)


def test_gain_beyond_the_ideal_corner_does_not_count():
    # a path 500 mm tall (f1 = -200 mm) counts as one 400 mm tall (f1 = -100 mm, the corner)
    z = np.array([0.0, 0.5, 0.5, 0.5, 0.5])
    far = at(z)
    far[0] = -200.0
    assert hv_beyond_paper(far[None, :], F_PAPER, IDEAL) == pytest.approx(0.5**4)
    assert hv_beyond_paper((IDEAL - 50.0)[None, :], F_PAPER, IDEAL) == pytest.approx(1.0)


def test_designs_not_better_than_the_reference_in_all_five_add_nothing():
    worse = at([0.1, 0.1, 0.1, 0.1, 1.0])  # equal to paper-x in f5
    assert hv_beyond_paper(worse[None, :], F_PAPER, IDEAL) == 0.0
    assert hv_beyond_paper(F_PAPER[None, :], F_PAPER, IDEAL) == 0.0
    assert hv_beyond_paper(np.empty((0, 5)), F_PAPER, IDEAL) == 0.0


def test_beyond_goals_uses_the_box_from_zero():
    f = 0.5 * IDEAL  # halfway between the goals and the ideal corner in every objective
    assert hv_beyond_goals(f[None, :], IDEAL) == pytest.approx(0.5**5)
    # paper-x misses f1 and f5: no volume beyond the goals
    assert hv_beyond_goals(F_PAPER[None, :], IDEAL) == 0.0


designs = st.lists(
    st.lists(st.floats(-0.5, 1.5, allow_nan=False), min_size=5, max_size=5), min_size=0, max_size=25
)


@settings(max_examples=60, deadline=None)
@given(designs, designs)
def test_value_in_unit_interval_and_never_falls_when_designs_join(a, b):
    A, B = at(np.array(a).reshape(-1, 5)), at(np.array(b).reshape(-1, 5))
    hv_a = hv_beyond_paper(A, F_PAPER, IDEAL)
    hv_ab = hv_beyond_paper(np.vstack([A, B]), F_PAPER, IDEAL)
    assert 0.0 <= hv_a <= hv_ab + 1e-12 and hv_ab <= 1.0  # up to round-off of the volume sum
    ind_a, ind_ab = (
        archive_indicators(A, F_PAPER, IDEAL),
        archive_indicators(np.vstack([A, B]), F_PAPER, IDEAL),
    )
    assert ind_a["hv_beyond_goals"] <= ind_ab["hv_beyond_goals"] + 1e-12
    assert ind_a["n_dominating_paper"] <= ind_ab["n_dominating_paper"]


@settings(max_examples=40, deadline=None)
@given(designs)
def test_dominated_designs_do_not_change_the_value(a):
    A = at(np.array(a).reshape(-1, 5))
    worse = A + 1.0  # each dominated by its original
    assert hv_beyond_paper(np.vstack([A, worse]), F_PAPER, IDEAL) == pytest.approx(
        hv_beyond_paper(A, F_PAPER, IDEAL), abs=1e-12
    )


def test_counts():
    F = np.stack([F_PAPER - 1.0, F_PAPER, F_PAPER + np.array([-1, 0, 0, 0, 0]), -np.ones(5), np.zeros(5)])
    assert n_dominating(F, F_PAPER) == 2  # paper-x itself does not dominate paper-x; (-1,...) does not
    assert n_meeting_goals(F) == 2  # -1 in all and exactly 0 in all


def test_igd_plus_zero_on_the_reference_and_the_shortfall_elsewhere():
    F = at(np.array([[0.2, 0.3, 0.4, 0.5, 0.6], [0.6, 0.5, 0.4, 0.3, 0.2]]))
    ref = igd_reference(F, F_PAPER, IDEAL)
    assert len(ref) == 2
    assert igd_plus(F, ref, F_PAPER, IDEAL) == pytest.approx(0.0, abs=1e-12)
    # only the first design, 0.1 short of the second reference point in one coordinate... and
    # the second reference point's distance from the first design: max(a - r, 0) per coordinate
    a, r = np.array([0.2, 0.3, 0.4, 0.5, 0.6]), np.array([0.6, 0.5, 0.4, 0.3, 0.2])
    expected = 0.5 * (0.0 + np.linalg.norm(np.maximum(a - r, 0.0)))
    assert igd_plus(F[:1], ref, F_PAPER, IDEAL) == pytest.approx(expected, rel=1e-12)
    assert np.isnan(igd_plus(F, np.empty((0, 5)), F_PAPER, IDEAL))


def test_box_normalise_maps_the_corners():
    Z = box_normalise(np.stack([IDEAL, F_PAPER, IDEAL - 7.0]), F_PAPER, IDEAL)
    np.testing.assert_allclose(Z, [np.zeros(5), np.ones(5), np.zeros(5)], atol=1e-15)


def test_bad_box_and_bad_values_are_named():
    with pytest.raises(InputError, match="f2"):
        hv_in_box(np.zeros((1, 5)), np.zeros(5), np.array([-1.0, 0.0, -1.0, -1.0, -1.0]))
    with pytest.raises(InputError, match="finite"):
        hv_beyond_paper(np.full((1, 5), np.nan), F_PAPER, IDEAL)
    with pytest.raises(InputError, match="5 values"):
        hv_in_box(np.zeros((1, 5)), np.zeros(4), IDEAL)


def test_closest_to_goals_reference_values():
    from study.search.indicators import closest_to_goals

    s = [10.0, 1.0, 10.0, 1.0, 1.0]
    F = np.array([[-50.0, 2.0, 5.0, 0.1, 0.3], [-80.0, 0.5, 8.0, 0.2, 0.7]])  # 2.0 and 0.8 by hand
    assert closest_to_goals(F, s) == pytest.approx(0.8)
    assert closest_to_goals(np.array([[-1.0, -2.0, -3.0, -0.5, -0.1]]), s) == pytest.approx(-0.1)  # all met
    assert np.isnan(closest_to_goals(np.empty((0, 5)), s))
