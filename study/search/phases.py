"""The DE phases of a run and of the multi-spacing searches (:func:`de_phase`): several
differential-evolution populations, each along its own direction of the achievement scalarising
function, stepping together (one evaluation call per generation for all of them), with the
directions they follow (:func:`hybrid_directions`, :func:`everywhere_directions`). Used by a run
(``study.search.hybrid``), the growth toward a range of spacings (``study.search.reach``) and the
studies of ``study.experiments``; the trial designs come from ``study.search.de``.
"""

from __future__ import annotations

import numpy as np
from pymoo.util.ref_dirs import get_reference_directions

from study.search.de import de_trials
from study.search.problem import MechanismProblem, on_search_grid

__all__ = ["de_phase", "hybrid_directions", "everywhere_directions"]


def _violation(G: np.ndarray) -> np.ndarray:
    """pymoo's constraint violation: the sum of the positive g. [-]"""
    return np.maximum(G, 0.0).sum(axis=-1)


def de_phase(
    problem: MechanismProblem,
    start: np.ndarray,
    scales: np.ndarray,
    n_gen: int,
    rng: np.random.Generator,
    on_generation=None,
    least_violating: bool = False,
) -> np.ndarray:
    """Minimise ASF_d(x) = max_i f_i(x) / scales_d,i along D directions at once (DE/rand/1/bin).

    Every generation evaluates all D x P trial designs in one call of ``problem.evaluate_fg``
    (so the run's archive and counters see them all); the ASF and the violation are computed from
    F and G on the search's grid (``problem.on_search_grid``). Replacement as pymoo's DE: a trial
    replaces its target if it is feasible and the target is not, if both are infeasible and its
    constraint violation is smaller, or if both are feasible and its ASF is smaller; never a
    trial equal to a member of its population. ``n_gen`` counts the start population as the
    first generation, as pymoo does.

    Parameters
    ----------
    start : array (D, P, 14)
        Start populations. [mm, rad]
    scales : array (D, 5)
        w_d s per direction: the ASF's divisors. [mm, mm, mm, deg, deg]
    on_generation : callable, optional
        Called as ``on_generation(k)`` after the evaluation of generation k = 1 .. n_gen.
    least_violating : bool
        A direction without a feasible design gives its least violating one (the smallest
        constraint violation) instead of none: how close a search came (``make questions``).

    Returns
    -------
    array (k, 14)
        Per direction (in order), the best feasible design of the last population (smallest
        ASF, the first on ties); a direction without a feasible design gives none. [mm, rad]

    Notes
    -----
    One function: mutation, crossover, evaluation and replacement of all D populations are one
    vectorised generation; split, the (D, P, 14) state would travel through every piece.
    """
    D, P, n_var = start.shape
    if n_gen < 1 or P < 1:
        return np.empty((0, n_var))
    lb, ub = problem.xl, problem.xu

    def evaluate(X):
        F, G = on_search_grid(*problem.evaluate_fg(X.reshape(D * P, n_var)))
        asf = np.max(F.reshape(D, P, -1) / scales[:, None, :], axis=2)
        cv = _violation(G).reshape(D, P)
        return asf, cv

    X = start.copy()
    asf, cv = evaluate(X)
    if on_generation is not None:
        on_generation(1)
    for k in range(2, n_gen + 1):
        T = de_trials(X, lb, ub, rng)
        asf_t, cv_t = evaluate(T)
        feas, feas_t = cv <= 0, cv_t <= 0
        better = (~feas & ~feas_t & (cv_t < cv)) | (~feas & feas_t) | (feas & feas_t & (asf_t < asf))
        if better.any():  # pymoo never lets a duplicate of a population member in
            dup = np.all(T[:, :, None, :] == X[:, None, :, :], axis=3).any(axis=2)
            better &= ~dup
        X[better], asf[better], cv[better] = T[better], asf_t[better], cv_t[better]
        if on_generation is not None:
            on_generation(k)
    winners = []
    for d in range(D):
        ok = np.flatnonzero(cv[d] <= 0)
        if ok.size:
            winners.append(X[d, ok[np.argmin(asf[d, ok])]])
        elif least_violating:
            winners.append(X[d, np.argmin(cv[d])])
    return np.array(winners) if winners else np.empty((0, n_var))


def hybrid_directions(cfg: dict) -> np.ndarray:
    """Weights w of the hybrid phase, one row per direction. [-]"""
    h = cfg["hybrid"]
    u = get_reference_directions("das-dennis", 5, n_partitions=h["directions_partitions"])
    return h["direction_floor"] + (1.0 - h["direction_floor"]) * u


def everywhere_directions(cfg) -> np.ndarray:
    """Weights w of the engineering study's second DE phase (aimed at designs beating paper-x
    everywhere), one row per direction: Das-Dennis with ``[hybrid] everywhere_partitions``,
    floored like the first phase's. [-]"""
    h = cfg["hybrid"]
    u = get_reference_directions("das-dennis", 5, n_partitions=h.get("everywhere_partitions", 1))
    return h["direction_floor"] + (1.0 - h["direction_floor"]) * u
