"""Differential evolution's operators as pymoo's DE applies them (DE/rand/1/bin, then its
polynomial mutation), vectorised over D independent populations: the hybrid phase
(``study.search.phases.de_phase``), re-tuning (``study.search.retune``) and the multi-spacing
study draw their trial designs here.
"""

from __future__ import annotations

import numpy as np

from study.model.compiled import power

#: pymoo 0.6.2's DE defaults (``pymoo.algorithms.soo.nonconvex.de.Variant``): F = 0.5 for every
#: trial (no dither, no jitter), and polynomial mutation (eta 20) of 10 % of the trials, each
#: variable with probability 1 / n_var, at least one; the crossover rate CR is the study's 0.9.
DE_F = 0.5
DE_CR = 0.9
DE_MUTATION_PROB = 0.1
DE_MUTATION_ETA = 20.0


def polynomial(x, lo, hi, u, eta):
    """Deb's polynomial mutation of x within [lo, hi] (lo < hi) by the uniform draws u and the
    index eta, as pymoo's ``mut_pm`` computes it, with :func:`study.model.compiled.power`; clipped
    to the bounds. [core units] (the shape of x)"""
    d1, d2 = (x - lo) / (hi - lo), (hi - x) / (hi - lo)
    e = eta + 1.0
    p = 1.0 / e
    low = power(2.0 * u + (1.0 - 2.0 * u) * power(1.0 - d1, e), p) - 1.0
    high = 1.0 - power(2.0 * (1.0 - u) + 2.0 * (u - 0.5) * power(1.0 - d2, e), p)
    return np.clip(x + np.where(u <= 0.5, low, high) * (hi - lo), lo, hi)


def _polynomial_mutation(X: np.ndarray, lb: np.ndarray, ub: np.ndarray, rng: np.random.Generator) -> None:
    """pymoo's PM with DE's settings, in place on the rows of X (n, n_var) it picks (its powers
    every machine's alike: :func:`polynomial`)."""
    n, n_var = X.shape
    rows = np.flatnonzero(rng.random(n) <= DE_MUTATION_PROB)
    if not rows.size:
        return
    mut = rng.random((rows.size, n_var)) < min(0.5, 1.0 / n_var)
    none = ~mut.any(axis=1)
    mut[np.flatnonzero(none), rng.integers(n_var, size=int(none.sum()))] = True
    r, j = np.nonzero(mut)
    X[rows[r], j] = polynomial(X[rows[r], j], lb[j], ub[j], rng.random(r.shape), DE_MUTATION_ETA)


def de_trials(X: np.ndarray, lb: np.ndarray, ub: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """DE/rand/1/bin trial vectors of D independent populations at once, as pymoo's DE makes them.

    For target i: donor = x_r0 + F (x_r1 - x_r2), r0, r1, r2 distinct and not i (drawn with
    replacement only when the population has fewer than 4 members); a donor component outside
    the bounds is drawn uniformly between the bound and x_r0 (pymoo's ``repair_random_init``);
    binomial crossover with CR takes at least one component from the donor; then pymoo's
    polynomial mutation of DE (see ``DE_MUTATION_PROB``).

    Parameters
    ----------
    X : array (D, P, n_var)
        D populations of P designs each. [core units]
    lb, ub : array (n_var,)
        Bounds. [core units]

    Returns
    -------
    array (D, P, n_var)
        The trial designs, within the bounds. [core units]
    """
    D, P, n_var = X.shape
    keys = rng.random((D, P, P))
    keys[:, np.arange(P), np.arange(P)] = np.inf  # the target itself comes last
    order = np.argsort(keys, axis=2)
    others = max(P - 1, 1)
    r = order[:, :, [k % others for k in range(3)]]  # (D, P, 3)
    d = np.arange(D)[:, None]
    base, a, b = X[d, r[..., 0]], X[d, r[..., 1]], X[d, r[..., 2]]
    donor = base + DE_F * (a - b)
    low, high = donor < lb, donor > ub
    if low.any():
        donor[low] = (lb + rng.random(donor.shape) * (base - lb))[low]
    if high.any():
        donor[high] = (ub - rng.random(donor.shape) * (ub - base))[high]
    cross = rng.random((D, P, n_var)) < DE_CR
    none = ~cross.any(axis=2)
    dd, pp = np.nonzero(none)
    cross[dd, pp, rng.integers(n_var, size=dd.size)] = True
    trial = np.where(cross, donor, X)
    flat = trial.reshape(D * P, n_var)
    _polynomial_mutation(flat, lb, ub, rng)
    return flat.reshape(D, P, n_var)
