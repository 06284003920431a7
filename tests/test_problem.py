"""The pymoo problem: shapes, bounds, the compressed view, the archive (issue 4)."""

import numpy as np
from conftest import random_designs
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from study.inputs.designs import bounds_deg
from study.model.metrics import evaluate
from study.model.units import to_core
from study.search.problem import Archive, MechanismProblem, dominates, nondominated, on_search_grid

# ---------------------------------------------------------------- the reference definitions
# The archive and the non-dominated filter as they were defined before moocore (issue 10): the
# new ones must give exactly the same rows, in the same order.


def reference_nondominated(F):
    n = F.shape[0]
    keep = np.ones(n, dtype=bool)
    for start in range(0, n, 512):
        block = F[start : start + 512]
        le = np.all(F[None, :, :] <= block[:, None, :], axis=2)
        lt = np.any(F[None, :, :] < block[:, None, :], axis=2)
        keep[start : start + 512] = ~np.any(le & lt, axis=1)
    return keep


class ReferenceArchive:
    def __init__(self, k=4, m=5):
        self.X, self.F, self.G = np.empty((0, 14)), np.empty((0, m)), np.empty((0, k))

    def add(self, X, F, G):
        feasible = np.all(G <= 0, axis=1)
        if not feasible.any():
            return
        X, F, G = X[feasible], F[feasible], G[feasible]
        keep = reference_nondominated(F)
        X, F, G = X[keep], F[keep], G[keep]
        if len(self.F):
            le = np.all(self.F[None, :, :] <= F[:, None, :], axis=2)
            lt = np.any(self.F[None, :, :] < F[:, None, :], axis=2)
            eq = np.all(self.F[None, :, :] == F[:, None, :], axis=2)
            new = ~np.any((le & lt) | eq, axis=1)
            X, F, G = X[new], F[new], G[new]
            if not len(F):
                return
            le = np.all(F[None, :, :] <= self.F[:, None, :], axis=2)
            lt = np.any(F[None, :, :] < self.F[:, None, :], axis=2)
            stay = ~np.any(le & lt, axis=1)
            self.X, self.F, self.G = self.X[stay], self.F[stay], self.G[stay]
        _, first = np.unique(F, axis=0, return_index=True)
        first.sort()
        self.X = np.vstack([self.X, X[first]])
        self.F = np.vstack([self.F, F[first]])
        self.G = np.vstack([self.G, G[first]])


@st.composite
def batches(draw):
    """Objective rows on a coarse grid (many ties and exact duplicates), some infeasible rows,
    split into batches; X numbers the rows so that the test sees which duplicate was kept."""
    n = draw(st.integers(1, 400))
    levels = draw(st.integers(2, 6))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    m = draw(st.sampled_from([5, 5, 3]))  # 5 objectives (the compiled merge), or another number
    F = rng.integers(0, levels, size=(n, m)).astype(float)
    if draw(st.booleans()):  # a few repeated rows on top of the grid's own duplicates
        F[rng.integers(0, n, n // 4)] = F[rng.integers(0, n, n // 4)]
    k = draw(st.integers(1, 6))
    G = rng.normal(-1.0, 1.0, size=(n, k))
    X = np.repeat(np.arange(n, dtype=float)[:, None], 14, axis=1)
    cuts = np.sort(rng.integers(0, n + 1, draw(st.integers(0, 8))))
    return X, F, G, cuts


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
    np.testing.assert_allclose(out["F"], ev.f, rtol=1e-9, atol=1e-9)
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


@settings(max_examples=200, deadline=None)
@given(batches(), st.integers(1, 600))
def test_archive_equals_the_reference_definition(data, merge_every):
    """Same rows, same order, first-seen duplicates, for any buffering of the batches."""
    X, F, G, cuts = data
    new, ref = Archive(merge_every=merge_every), ReferenceArchive(k=G.shape[1], m=F.shape[1])
    for part in np.split(np.arange(len(F)), cuts):
        new.add(X[part], F[part], G[part])
        ref.add(X[part], F[part], G[part])
    np.testing.assert_array_equal(new.X, ref.X)
    np.testing.assert_array_equal(new.F, ref.F)
    np.testing.assert_array_equal(new.G, ref.G)
    assert len(new) == len(ref.F)


@settings(max_examples=100, deadline=None)
@given(batches())
def test_nondominated_equals_the_reference_definition(data):
    _, F, _, _ = data
    np.testing.assert_array_equal(nondominated(F), reference_nondominated(F))


def test_archive_keeps_the_first_of_equal_rows_across_merges():
    arch = Archive(merge_every=1)
    f = np.array([[1.0, 2.0, 3.0, 4.0, 5.0]])
    arch.add(np.zeros((1, 14)), f, -np.ones((1, 4)))
    arch.add(np.ones((2, 14)), np.vstack([f, f]), -np.ones((2, 4)))
    np.testing.assert_array_equal(arch.X, np.zeros((1, 14)))
    arch.add(np.full((1, 14), 2.0), f - 1.0, -np.ones((1, 4)))  # dominates the first
    np.testing.assert_array_equal(arch.X, np.full((1, 14), 2.0))


def test_archive_on_kernel_designs_equals_the_reference():
    """Real objective values of random designs, in population-sized batches, as a run adds them.
    The archive compares its designs on the search's grid (``on_search_grid``) and stores the
    values: the reference definition gets the values on that grid. (On the raw values the two
    differ wherever two designs straddle a grid point by a few ulp: here f2 = 280 mm, the lower band
    a whole turn, for many designs.)"""
    p = MechanismProblem(samples=90)
    ref = ReferenceArchive()
    x = random_designs(3000, seed=5)
    for part in np.array_split(x, 20):
        F, G = p.evaluate_fg(part)
        ref.add(part, *on_search_grid(F, G))
    np.testing.assert_array_equal(p.archive.X, ref.X)
    np.testing.assert_array_equal(on_search_grid(p.archive.F), ref.F)


def test_constrained_problem_charges_the_drive_last():
    """The engineering problem computes the drive only where it can matter (decision "The drive is
    charged"): a design meeting every other constraint gets the drive margin every design would
    get (``all_dynamics``); a design failing another constraint (and unable to beat paper-x) gets
    0; the other margins are those with every dynamics computed."""
    from study.inputs.config import load_config
    from study.inputs.designs import named_design_deg
    from study.search.problem import make_problem

    rng = np.random.default_rng(19)
    problem = make_problem(load_config().for_study("engineering"))
    lb, ub = problem.xl, problem.xu
    paper = to_core(named_design_deg("paper-x"))
    near = np.clip(paper + rng.normal(0, 0.01, (64, 14)) * (ub - lb), lb, ub)  # mostly feasible
    x = np.concatenate([near, lb + rng.random((64, 14)) * (ub - lb)])
    _, G_all = problem.evaluate_fg(x, all_dynamics=True)
    F, G = problem.evaluate_fg(x)
    others_ok = np.all(G_all[:, :-1] <= 0, axis=1)
    could = np.all(G_all[:, : problem.n_dead] <= 0, axis=1) & dominates(F, problem.f_paper)
    assert others_ok.any() and (~others_ok & ~could).any()
    np.testing.assert_array_equal(G[:, :-1], G_all[:, :-1])
    np.testing.assert_array_equal(G[others_ok | could, -1], G_all[others_ok | could, -1])
    assert np.all(G[~others_ok & ~could, -1] == 0.0)
