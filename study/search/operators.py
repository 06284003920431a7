"""What the search's pymoo algorithms draw and sort with, the same on every machine.

pymoo's simulated binary crossover (SBX) and polynomial mutation (PM), and the polynomial mutation
of the study's DE (``study.search.de``), raise to powers as they draw offspring; the survivals of
R-NSGA-II and NSGA-II sort their crowding, in which ties are common. numpy picks the loops of both
by the CPU: its power loop (AVX-512 machines get a SIMD approximation) and its default sort (a SIMD
quicksort on AVX-512 and AVX2 machines, which orders equal keys otherwise than the plain one). The
search grid hides last bits in what the algorithms *see*, but it does not reach the designs they
*make* or the order of equal keys: a run's archive differed between CPU families
(docs/decisions.md, "Reproducibility").

- :class:`SBX` and :class:`PM` draw the same random numbers in the same order as pymoo 0.6.2's and
  compute the same formulas, with :func:`study.model.compiled.power` (IEEE 754's +, -, *, / alone)
  for the powers; PM mutates by ``study.search.de.polynomial``, as the DE does.
- :class:`RankAndModifiedCrowdingSurvival` is pymoo's R-NSGA-II survival, its own code, run with
  numpy's sorts stable: equal keys keep their index order, which every machine's sort agrees on;
  where no keys are equal it is pymoo's to the bit. :class:`RankAndCrowding`, NSGA-II's, likewise
  (its sort of the crowding distances after a random permutation, stable).

:func:`strict` puts them into a pymoo algorithm in place of pymoo's own, with the same
parameters: every pymoo algorithm the study runs (its own and the comparison's ``lib-*`` peers)
is made through it.
"""

from __future__ import annotations

import types

import numpy as np
from pymoo.algorithms.moo import rnsga2 as _rnsga2
from pymoo.core.variable import get
from pymoo.operators.crossover.binx import mut_binomial
from pymoo.operators.crossover.sbx import SBX as _PymooSBX
from pymoo.operators.crossover.sbx import SimulatedBinaryCrossover as _PymooSimulatedBinaryCrossover
from pymoo.operators.mutation.pm import PM as _PymooPM
from pymoo.operators.mutation.pm import PolynomialMutation as _PymooPolynomialMutation
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding as _PymooRankAndCrowding
from pymoo.util import default_random_state

from study.model.compiled import power
from study.search.de import polynomial


def _betaq(beta, eta, rand):
    """SBX's spread factor for the distances ``beta`` to a bound (pymoo's ``calc_betaq``). [-]"""
    alpha = 2.0 - power(beta, -(eta + 1.0))
    root = 1.0 / (eta + 1.0)
    return np.where(rand <= 1.0 / alpha, power(rand * alpha, root), power(1.0 / (2.0 - rand * alpha), root))


def cross_sbx(X, xl, xu, eta, prob_var, prob_bin, random_state, eps=1.0e-14):
    """pymoo 0.6.2's ``cross_sbx`` (the same draws, in the same order), with :func:`power`.

    X (2, n_matings, n_var) parents; eta, prob_var, prob_bin (n_matings, 1). -> offspring, as X"""
    _, n_matings, n_var = X.shape
    cross = random_state.random((n_matings, n_var)) < prob_var
    cross[np.abs(X[0] - X[1]) <= eps] = False  # parents too close: no crossover
    cross[:, xl == xu] = False
    p1, p2 = X[0][cross], X[1][cross]
    sm = p1 < p2
    y1, y2 = np.where(sm, p1, p2), np.where(sm, p2, p1)
    lo = np.repeat(xl[None, :], n_matings, axis=0)[cross]
    hi = np.repeat(xu[None, :], n_matings, axis=0)[cross]
    eta = eta.repeat(n_var, axis=1)[cross]
    prob_bin = prob_bin.repeat(n_var, axis=1)[cross]
    rand = random_state.random(len(eta))
    delta = y2 - y1
    c1 = 0.5 * ((y1 + y2) - _betaq(1.0 + (2.0 * (y1 - lo) / delta), eta, rand) * delta)
    c2 = 0.5 * ((y1 + y2) + _betaq(1.0 + (2.0 * (hi - y2) / delta), eta, rand) * delta)
    child1, child2 = np.where(sm, c1, c2), np.where(sm, c2, c1)
    swap = np.bitwise_xor(random_state.random(len(prob_bin)) < prob_bin, X[0, cross] > X[1, cross])
    child1, child2 = np.where(swap, (child2, child1), (child1, child2))
    Q = np.copy(X)
    Q[0, cross], Q[1, cross] = child1, child2
    return np.clip(Q, xl, xu)


class SBX(_PymooSBX):
    """pymoo's SBX (its parameters and defaults) drawing with :func:`cross_sbx`."""

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        _, n_matings, _ = X.shape
        eta, prob_var, prob_exch, prob_bin = get(
            self.eta, self.prob_var, self.prob_exch, self.prob_bin, size=(n_matings, 1)
        )
        prob_bin[random_state.random((len(prob_bin), 1)) > prob_exch] = 0.0
        Q = cross_sbx(X.astype(float), problem.xl, problem.xu, eta, prob_var, prob_bin, random_state)
        if self.n_offsprings == 1:
            first = random_state.random(size=n_matings) < 0.5
            Q[0, first] = Q[1, first]
            Q = Q[[0]]
        return Q


class PM(_PymooPM):
    """pymoo's polynomial mutation (its parameters and defaults) drawing with :func:`polynomial`."""

    def _do(self, problem, X, params=None, *args, random_state=None, **kwargs):
        X = X.astype(float)
        eta = get(self.eta, size=len(X))
        prob = self.get_prob_var(problem, size=len(X))
        xl, xu = problem.xl, problem.xu
        mut = mut_binomial(
            len(X), X.shape[1], prob, at_least_once=self.at_least_once, random_state=random_state
        )
        mut[:, xl == xu] = False
        lo = np.repeat(xl[None, :], len(X), axis=0)[mut]
        hi = np.repeat(xu[None, :], len(X), axis=0)[mut]
        eta = np.tile(eta[:, None], (1, X.shape[1]))[mut]
        x = X[mut]
        Xp = X.copy()
        Xp[mut] = polynomial(x, lo, hi, random_state.random(x.shape), eta)
        return np.clip(Xp, xl, xu)


class _StableSorts(types.ModuleType):
    """numpy, with ``argsort`` stable whatever kind a caller asks for (ties in index order)."""

    def __getattr__(self, name):
        return getattr(np, name)

    @staticmethod
    def argsort(a, axis=-1, kind=None, order=None, **kwargs):
        return np.argsort(a, axis=axis, kind="stable", order=order)


def _with_stable_sorts(function, **names):
    """``function``'s own code with its global ``np`` bound to :class:`_StableSorts` and the global
    ``names`` to the values given (pymoo's module itself is left as it is): a sort it calls as
    ``np.argsort`` or through a name given is stable; one it reaches otherwise (a method
    ``a.argsort()``, a helper of another module) is not, so each twin's test names what it
    sorts. pymoo is pinned (``pymoo==0.6.2`` in ``pyproject.toml``). -> a new function"""
    scope = {**function.__globals__, "np": _StableSorts("numpy"), **names}
    new = types.FunctionType(
        function.__code__, scope, function.__name__, function.__defaults__, function.__closure__
    )
    new.__kwdefaults__ = dict(function.__kwdefaults__ or {}) or None  # keyword-only defaults
    new.__annotations__ = dict(function.__annotations__)
    new.__qualname__, new.__doc__ = function.__qualname__, function.__doc__
    return new


@default_random_state
def _randomized_argsort(A, method="numpy", order="ascending", random_state=None):
    """pymoo's ``randomized_argsort`` (method "numpy": a random permutation, then a sort), the sort
    stable: ties in the permutation's order, which the generator alone decides."""
    if method != "numpy":
        raise ValueError(f"randomized_argsort: method {method!r}; the study's twin has 'numpy' only")
    P = random_state.permutation(len(A))
    I = P[np.argsort(A[P], kind="stable")]  # noqa: E741
    return I if order == "ascending" else np.flip(I, axis=0)


class RankAndModifiedCrowdingSurvival(_rnsga2.RankAndModifiedCrowdingSurvival):
    """pymoo's R-NSGA-II survival (its code, parameters and state) with numpy's sorts stable."""

    _do = _with_stable_sorts(_rnsga2.RankAndModifiedCrowdingSurvival._do)


class RankAndCrowding(_PymooRankAndCrowding):
    """pymoo's NSGA-II survival (its code, parameters and state) with its randomized sort stable."""

    _do = _with_stable_sorts(_PymooRankAndCrowding._do, randomized_argsort=_randomized_argsort)


#: pymoo's classes and the study's twin of each
_TWINS = {
    _PymooSBX: SBX,
    _PymooSimulatedBinaryCrossover: SBX,
    _PymooPM: PM,
    _PymooPolynomialMutation: PM,
    _rnsga2.RankAndModifiedCrowdingSurvival: RankAndModifiedCrowdingSurvival,
    _PymooRankAndCrowding: RankAndCrowding,
}


def _twin(op):
    """The study's twin of a pymoo object, with its parameters and state; others as they are."""
    twin = _TWINS.get(type(op))
    if twin is None:
        return op
    ours = twin.__new__(twin)
    ours.__dict__.update(vars(op))
    return ours


def strict(algorithm):
    """``algorithm`` with pymoo's SBX and PM in its mating, and (R-)NSGA-II's survival, replaced by
    the study's twins, with the same parameters (in place; an algorithm without them unchanged).
    -> algorithm"""
    mating = getattr(algorithm, "mating", None)
    for name in ("crossover", "mutation"):
        if hasattr(mating, name):
            setattr(mating, name, _twin(getattr(mating, name)))
    if hasattr(algorithm, "survival"):
        algorithm.survival = _twin(algorithm.survival)
    return algorithm
