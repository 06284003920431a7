"""The pymoo problem: shapes, bounds, the compressed view, the archive (issue 4)."""

import numpy as np
from conftest import random_designs
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from study.designs import bounds_deg, to_core
from study.metrics import evaluate
from study.problem import Archive, MechanismProblem, dominates, nondominated

# objective values on a 1e-3 grid (mm or deg): asinh is strictly increasing in exact arithmetic,
# but in floating point two values a few ulp apart (or subnormal) may round to one
F_ROWS = arrays(
    np.float64, st.tuples(st.integers(2, 30), st.just(5)), elements=st.integers(-500_000, 500_000)
).map(lambda a: a / 1000.0)


def test_problem_shapes_and_bounds():
    p = MechanismProblem(samples=90)
    lb, ub = (to_core(b) for b in bounds_deg())
    np.testing.assert_array_equal(p.xl, lb)
    np.testing.assert_array_equal(p.xu, ub)
    out = {}
    x = random_designs(50, seed=1)
    p._evaluate(x, out)
    assert out["F"].shape == (50, 5) and out["G"].shape == (50, 4)
    ev = evaluate(x, samples=90, stages=None)
    np.testing.assert_allclose(out["F"], ev.F, rtol=1e-9, atol=1e-9)
    assert p.n_evals == 50


@settings(max_examples=50, deadline=None)
@given(F_ROWS)
def test_compression_keeps_dominance(F):
    p = MechanismProblem(samples=16, compress=np.full(5, 5.0))
    S = p.seen_by_algorithm(F)
    np.testing.assert_allclose(p.raw(S), F, rtol=1e-12, atol=1e-9)
    for i in range(len(F)):
        np.testing.assert_array_equal(dominates(F, F[i]), dominates(S, S[i]))
    np.testing.assert_array_equal(nondominated(F), nondominated(S))


@settings(max_examples=30, deadline=None)
@given(F_ROWS, st.integers(1, 5))
def test_archive_is_the_nondominated_union_of_its_batches(F, n_batches):
    arch = Archive()
    X = np.arange(len(F) * 14, dtype=float).reshape(len(F), 14)
    G = -np.ones((len(F), 4))
    for part in np.array_split(np.arange(len(F)), n_batches):
        arch.add(X[part], F[part], G[part])
    expected = np.unique(F[nondominated(F)], axis=0)
    np.testing.assert_array_equal(np.unique(arch.F, axis=0), expected)
    assert not dominates(arch.F, arch.F[0]).any()


def test_archive_drops_infeasible():
    arch = Archive()
    arch.add(np.zeros((2, 14)), np.array([[0.0] * 5, [1.0] * 5]), np.array([[1.0] * 4, [-1.0] * 4]))
    np.testing.assert_array_equal(arch.F, [[1.0] * 5])
