"""The search's variation operators (``study.search.operators``): pymoo's SBX and polynomial
mutation, and the DE's mutation, on a power that every machine computes alike."""

import inspect
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from pymoo.core.population import Population
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX as PymooSBX
from pymoo.operators.mutation.pm import PM as PymooPM
from pymoo.operators.mutation.pm import mut_pm

from study.inputs.config import load_config
from study.inputs.schema import COMPARE_LIBRARY
from study.model.compiled import power
from study.search import operators
from study.search.de import DE_MUTATION_ETA, polynomial


@settings(max_examples=300, deadline=None)
@given(st.floats(-690.0, 690.0), st.floats(-30.0, 30.0).filter(lambda b: abs(b) >= 1e-6))
def test_power_agrees_with_the_c_library(log_a, b):
    """Relative error below 1e-15 (1 + |b ln a|) against the C library's pow (the accuracy the
    docstring states), over bases from 1e-300 to 1e300 and |b ln a| up to 700."""
    assume(abs(b * log_a) <= 700.0)
    a = math.exp(log_a)
    ref = math.pow(a, b)
    assert abs(power(a, b) - ref) <= 1e-15 * (1.0 + abs(b * math.log(a))) * ref


def test_power_at_the_operators_exponents():
    """The operators' powers against the C library's pow: x**(1 / (eta + 1)) of x in [0, 2)
    (eta 15, 20 and 30) within an ulp; x**(eta + 1) of x in [0, 1) within the stated accuracy."""
    x = np.random.default_rng(1).uniform(0.0, 2.0, 50_000)
    for b in (1.0 / 16.0, 1.0 / 21.0, 1.0 / 31.0):
        ref = np.array([math.pow(v, b) for v in x])
        assert np.max(np.abs(power(x, b) - ref) / np.spacing(ref)) <= 1.0
    x = x[(x > 0.0) & (x < 1.0)]
    ref = np.array([math.pow(v, 21.0) for v in x])
    assert np.all(np.abs(power(x, 21.0) - ref) <= 1e-15 * (1.0 + 21.0 * np.abs(np.log(x))) * ref)


def test_power_special_values():
    assert power(0.0, 2.0) == 0.0 and power(0.0, -1.0) == math.inf
    assert power(math.inf, 2.0) == math.inf and power(math.inf, -2.0) == 0.0
    assert power(3.7, 0.0) == 1.0 and power(1.0, math.nan) == 1.0 and power(1.0, 1e300) == 1.0
    assert math.isnan(power(-1.0, 2.0)) and math.isnan(power(math.nan, 2.0))
    assert power(0.5, 1e4) == 0.0 and power(2.0, 2e3) == math.inf  # under- and overflow
    assert power(np.array([[4.0], [9.0]]), np.array([0.5, 1.0])).shape == (2, 2)  # a ufunc


def _problem(n_var=14, seed=0, fixed=()):
    """Bounds drawn from the seed; the variables ``fixed`` with equal bounds (pymoo leaves them)."""
    rng = np.random.default_rng(seed)
    xl, xu = rng.uniform(-10, 0, n_var), rng.uniform(1, 10, n_var)
    xu[list(fixed)] = xl[list(fixed)]
    return Problem(n_var=n_var, n_obj=2, xl=xl, xu=xu)


def _parameters(op) -> dict:
    return {k: getattr(v, "value", v) for k, v in vars(op).items()}


PYMOO_OPERATORS = {
    "SBX of NSGA-II": lambda: PymooSBX(eta=15, prob=0.9),
    "SBX of NSGA-III": lambda: PymooSBX(eta=30, prob=1.0),
    "SBX of C-TAEA (one offspring)": lambda: PymooSBX(n_offsprings=1, eta=30, prob=1.0),
    "PM": lambda: PymooPM(eta=20),
    "PM of MOEA/D": lambda: PymooPM(prob_var=None, eta=20),
    "PM, every variable": lambda: PymooPM(prob_var=1.0, eta=5),
}


@pytest.mark.parametrize("name", PYMOO_OPERATORS)
@pytest.mark.parametrize("seed", range(20))
def test_the_study_operators_are_pymoos_but_for_the_last_bits(name, seed):
    """Of the same parents and the same generator: the same offspring to 1e-15 of the bounds' span,
    the same draws (the generators agree afterwards); parents on the bounds, equal parents and a
    variable with equal bounds included."""
    problem = _problem(seed=seed, fixed=(13,))
    rng = np.random.default_rng(100 + seed)
    X = rng.uniform(problem.xl, problem.xu, (40, problem.n_var))
    X[0, :3], X[1, 3:5], X[2:4, 5] = problem.xl[:3], problem.xu[3:5], X[4, 5]  # bounds, twins
    theirs = PYMOO_OPERATORS[name]()
    ours = operators._twin(theirs)
    assert type(ours) in (operators.SBX, operators.PM)
    kw = {"parents": np.arange(40).reshape(20, 2)} if "SBX" in name else {}
    r1, r2 = np.random.default_rng(seed), np.random.default_rng(seed)
    a = theirs.do(problem, Population.new(X=X), random_state=r1, **kw).get("X")
    b = ours.do(problem, Population.new(X=X), random_state=r2, **kw).get("X")
    assert a.shape == b.shape
    span = np.where(problem.xu > problem.xl, problem.xu - problem.xl, 1.0)
    assert np.max(np.abs(a - b) / span) <= 1e-15
    assert not np.isin(a, X).all()  # the operator made new values
    assert (b[:, 13] == problem.xl[13]).all()  # the variable with equal bounds as it was
    assert r1.random() == r2.random()


def test_the_polynomial_mutation_is_pymoos():
    """``de.polynomial`` (the DE's mutation and PM's) against pymoo's ``mut_pm`` with every
    variable mutated, the same uniform draws (pymoo's are the generator's after its mask)."""
    problem = _problem(n_var=6, seed=3)
    X = np.random.default_rng(4).uniform(problem.xl, problem.xu, (500, 6))
    theirs = mut_pm(X, problem.xl, problem.xu, np.full(500, DE_MUTATION_ETA), np.ones(500), False,
                    random_state=np.random.default_rng(5))  # fmt: skip
    rng = np.random.default_rng(5)
    rng.random((500, 6))  # mut_pm's mask (all True)
    ours = polynomial(X, problem.xl, problem.xu, rng.random((500, 6)), DE_MUTATION_ETA)
    assert np.max(np.abs(theirs - ours) / (problem.xu - problem.xl)) <= 1e-15


def test_every_pymoo_algorithm_the_study_runs_draws_with_the_study_operators(monkeypatch):
    """The study's own (NSGA-II / III, plain and aimed) and every ``lib-*`` peer: SBX and PM are the
    study's, with the parameters pymoo gives the same algorithm (eta, probabilities, offspring)."""
    from study.experiments.compare import _lib_algorithm
    from study.search import hybrid
    from study.search.problem import make_problem

    cfg = load_config(Path(__file__).with_name("tiny_study.toml"))
    problem = make_problem(cfg)
    initial = np.tile((problem.xl + problem.xu) / 2, (4, 1))
    configs = [(n, cfg) for n in ("nsga2", "nsga3")]
    for n in ("nsga2", "nsga3"):  # the other variant of each
        other = "plain" if cfg[n].get("variant", "plain") != "plain" else "reference-point"
        configs.append((n, cfg.replace(**{n: {**cfg[n], "variant": other}})))

    def made():
        return ([hybrid.make_algorithm(n, c, initial, problem) for n, c in configs]
                + [_lib_algorithm(n, cfg, np.random.default_rng(0)) for n in COMPARE_LIBRARY])  # fmt: skip

    ours = made()
    monkeypatch.setattr(hybrid, "strict", lambda a: a)
    monkeypatch.setattr(operators, "strict", lambda a: a)
    theirs = made()
    assert len({type(a) for a in ours}) == len(COMPARE_LIBRARY) + 2  # NSGA-II, -III and R-variants
    for a, b in zip(ours, theirs):
        for op in ("crossover", "mutation"):
            mine, pymoos = getattr(a.mating, op), getattr(b.mating, op)
            assert type(mine) is {"crossover": operators.SBX, "mutation": operators.PM}[op], type(a).__name__
            assert type(pymoos).__module__.startswith("pymoo.")
            assert _parameters(mine) == _parameters(pymoos), type(a).__name__
        twin = {"RNSGA2": operators.RankAndModifiedCrowdingSurvival, "NSGA2": operators.RankAndCrowding}
        assert type(a.survival) is twin.get(type(a).__name__, type(b.survival)), type(a).__name__
        assert isinstance(a.survival, type(b.survival))  # a twin is pymoo's class, specialised
        if type(a).__name__ == "RNSGA2":
            assert a.survival.ref_points.tobytes() == b.survival.ref_points.tobytes()
            assert a.survival.epsilon == b.survival.epsilon
            assert a.survival.normalization == b.survival.normalization


def test_the_stable_sorts_are_numpys_sort_with_ties_in_index_order():
    """R-NSGA-II's survival runs pymoo's own code with only ``np.argsort`` stable: ties keep their
    index order (on every machine), everything else is numpy's."""
    keys = np.random.default_rng(0).integers(0, 5, (300, 3)).astype(float)
    sorts = operators._StableSorts("numpy")
    for axis in (0, 1, -1):
        assert np.array_equal(
            sorts.argsort(keys, axis=axis, kind="quicksort"), np.argsort(keys, axis=axis, kind="stable")
        )
    assert sorts.sqrt is np.sqrt and sorts.inf == np.inf
    pymoos = operators._rnsga2.RankAndModifiedCrowdingSurvival._do
    assert operators.RankAndModifiedCrowdingSurvival._do.__code__ is pymoos.__code__
    assert operators._rnsga2.np is np  # pymoo's module is left as it is
    twins = ((operators.RankAndModifiedCrowdingSurvival, operators._rnsga2.RankAndModifiedCrowdingSurvival),
             (operators.RankAndCrowding, operators._PymooRankAndCrowding))  # fmt: skip
    for ours, theirs in twins:
        assert inspect.signature(ours._do) == inspect.signature(theirs._do)  # keyword-only defaults too


@pytest.mark.parametrize("seed", range(5))
def test_the_randomized_sort_is_pymoos_where_keys_differ_and_stable_where_they_tie(seed):
    """NSGA-II's survival sorts the crowding distances after a random permutation: without ties
    the study's twin gives pymoo's order and leaves the generator as pymoo's does; with ties, equal
    keys come in the permutation's order."""
    from pymoo.util.randomized_argsort import randomized_argsort

    A = np.random.default_rng(seed).random(200)
    for order in ("ascending", "descending"):
        r1, r2 = np.random.default_rng(seed), np.random.default_rng(seed)
        theirs = randomized_argsort(A, order=order, method="numpy", random_state=r1)
        assert np.array_equal(operators._randomized_argsort(A, order=order, random_state=r2), theirs)
        assert r1.random() == r2.random()
    ties = np.round(A * 3)
    P = np.random.default_rng(seed).permutation(200)
    got = operators._randomized_argsort(ties, random_state=np.random.default_rng(seed))
    assert np.array_equal(got, P[np.argsort(ties[P], kind="stable")])
    assert sorted(operators._randomized_argsort(ties)) == list(range(200))  # a generator of its own
    with pytest.raises(ValueError, match="quicksort"):
        operators._randomized_argsort(A, method="quicksort", random_state=np.random.default_rng(0))
