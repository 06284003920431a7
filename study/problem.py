"""The five-objective problem for pymoo, with a run's archive and evaluation counters.

Variables are the core's design vector (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad])
within the paper's bounds lb, ub (section 3.4); objectives f1..f5 [mm, mm, mm, deg, deg]; the
dead-point constraints g1..g4 <= 0 (graded, so pymoo never sees ties of a constant penalty).
One call evaluates the whole population through the compiled kernel.
"""

from __future__ import annotations

import time

import moocore
import numpy as np
from pymoo.core.problem import Problem

from .designs import bounds_deg, named_design_deg, to_core
from .kernel import evaluate_fg
from .kinematics import Mechanism
from .metrics import Goals


def paper_objectives(samples: int = 360) -> np.ndarray:
    """f1..f5 of the paper's design (its vector X, ``paper-x``) in this model. (5,)"""
    return evaluate_fg(to_core(named_design_deg("paper-x")), samples=samples)[0][0]


def dominates(F: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Rows of F that Pareto-dominate ``ref`` (no worse in all, better in one). (N,) bool"""
    return np.all(F <= ref, axis=1) & np.any(F < ref, axis=1)


def nondominated(F: np.ndarray) -> np.ndarray:
    """Mask of the non-dominated rows of F (duplicates all kept). (N,) bool

    A row is dominated when another row is no worse in every column and better in one; equal
    rows do not dominate each other. Computed by moocore (Kung's algorithm, O(N log^3 N) in 5-D).
    """
    F = np.asarray(F, dtype=float)
    if len(F) == 0:
        return np.zeros(0, dtype=bool)
    return moocore.is_nondominated(F, keep_weakly=True)


def first_of_duplicates(F: np.ndarray) -> np.ndarray:
    """Indices of the first occurrence of every distinct row of F, in their order. (k,) int"""
    if len(F) == 0:
        return np.zeros(0, dtype=int)
    _, first = np.unique(F, axis=0, return_index=True)
    first.sort()
    return first


class Archive:
    """Every non-dominated feasible design a run has seen (pymoo keeps only ``pop_size``).

    Definition: of all feasible designs added so far (every g <= 0), those that no other feasible
    design dominates in f1..f5; of designs with exactly equal f1..f5 the first one added stays.
    Rows are in the order they were first added.

    Batches are buffered and merged every ``merge_every`` designs (and whenever ``X``, ``F``,
    ``G`` or ``len`` is read, or :meth:`flush` is called): a merge first filters the buffered
    designs among themselves, then filters the union of the archive and the survivors with
    moocore, so its cost grows like (archive + buffer) log^3, not archive x batch.

    Parameters
    ----------
    merge_every : int
        Buffered feasible designs that trigger a merge. [-]
    """

    def __init__(self, merge_every: int = 4096) -> None:
        self.merge_every = int(merge_every)
        self._X = np.empty((0, 14))
        self._F = np.empty((0, 5))
        self._G: np.ndarray | None = None  # (0, K) once the first batch says K
        self._pending: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._n_pending = 0
        self.merge_s = 0.0  #: wall time spent merging [s]

    def add(self, X: np.ndarray, F: np.ndarray, G: np.ndarray) -> None:
        """Buffer a batch (designs (N, 14), objectives (N, 5), constraints (N, K)); merge when due."""
        if self._G is None:  # the first batch fixes the widths
            self._X, self._F = np.empty((0, X.shape[1])), np.empty((0, F.shape[1]))
            self._G = np.empty((0, G.shape[1]))
        feasible = np.all(G <= 0, axis=1)
        if feasible.any():
            self._pending.append((X[feasible], F[feasible], G[feasible]))
            self._n_pending += int(feasible.sum())
        if self._n_pending >= self.merge_every:
            self.flush()

    def flush(self) -> None:
        """Merge every buffered design into the archive."""
        if not self._pending:
            return
        t0 = time.perf_counter()
        X, F, G = (np.concatenate(parts) for parts in zip(*self._pending))
        self._pending, self._n_pending = [], 0
        keep = nondominated(F)  # the buffer among itself: usually most of it goes here
        X, F, G = X[keep], F[keep], G[keep]
        # the archive first, so that an exact duplicate keeps the row seen first
        X = np.concatenate([self._X, X])
        F = np.concatenate([self._F, F])
        G = np.concatenate([self._G, G])
        keep = nondominated(F)
        idx = np.flatnonzero(keep)
        idx = idx[first_of_duplicates(F[idx])]
        self._X, self._F, self._G = X[idx], F[idx], G[idx]
        self.merge_s += time.perf_counter() - t0

    @property
    def X(self) -> np.ndarray:
        """Designs of the archive, core units. (m, 14) [mm, rad]"""
        self.flush()
        return self._X

    @property
    def F(self) -> np.ndarray:
        """Their f1..f5. (m, 5) [mm, mm, mm, deg, deg]"""
        self.flush()
        return self._F

    @property
    def G(self) -> np.ndarray:
        """Their constraints, all <= 0. (m, K) [-]"""
        self.flush()
        return self._G if self._G is not None else np.empty((0, 0))

    def __len__(self) -> int:
        self.flush()
        return len(self._F)


class MechanismProblem(Problem):
    """pymoo problem: 14 variables, f1..f5, g1..g4, whole population per call.

    Counts evaluations and notes when the first design dominating the paper's and the first
    meeting all goals (every f <= 0) appeared; keeps an :class:`Archive`.
    """

    def __init__(
        self,
        samples: int = 360,
        mechanism: Mechanism = Mechanism(),
        goals: Goals = Goals(),
        compress: np.ndarray | None = None,
    ):
        lb, ub = (to_core(b) for b in bounds_deg())
        super().__init__(n_var=14, n_obj=5, n_ieq_constr=len(goals.constraint_names), xl=lb, xu=ub)
        self.samples, self.mechanism, self.goals = samples, mechanism, goals
        self.compress = None if compress is None else np.asarray(compress, dtype=float)
        self.f_paper = paper_objectives(samples)
        self.archive = Archive()
        self.n_evals = 0
        self.model_s = 0.0  #: wall time in the model (kernel) [s]
        self.bookkeeping_s = 0.0  #: wall time in the first-found checks and buffering [s]
        self.first_dominating: int | None = None
        self.first_meeting_goals: int | None = None

    def evaluate_fg(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate and book-keep a batch (any caller: pymoo or the hybrid phase)."""
        t0 = time.perf_counter()
        F, G = evaluate_fg(x, self.mechanism, self.goals, self.samples)
        t1 = time.perf_counter()
        feasible = np.all(G <= 0, axis=1)
        k_dom = np.flatnonzero(feasible & dominates(F, self.f_paper))
        k_goal = np.flatnonzero(feasible & np.all(F <= 0, axis=1))
        if self.first_dominating is None and k_dom.size:
            self.first_dominating = self.n_evals + int(k_dom[0]) + 1
        if self.first_meeting_goals is None and k_goal.size:
            self.first_meeting_goals = self.n_evals + int(k_goal[0]) + 1
        self.n_evals += x.shape[0]
        merged = self.archive.merge_s
        self.archive.add(x, F, G)
        self.model_s += t1 - t0
        self.bookkeeping_s += time.perf_counter() - t1 - (self.archive.merge_s - merged)
        return F, G

    def seen_by_algorithm(self, F: np.ndarray) -> np.ndarray:
        """The objectives as the algorithm sees them: f, or c asinh(f / c) with ``compress``.

        asinh is strictly increasing, so dominance (and the Pareto set) is unchanged (in floating
        point up to values a few ulp apart, which may round to one); it only
        changes distances: within about c of the goals f stays as it is, far from them it is
        compressed logarithmically, so crowding and normalisation are not ruled by the huge
        range of the far side (f2 alone spans hundreds of mm within the bounds).
        """
        return F if self.compress is None else self.compress * np.arcsinh(F / self.compress)

    def raw(self, F_seen: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`seen_by_algorithm`: back to f1..f5. [mm, mm, mm, deg, deg]"""
        return F_seen if self.compress is None else self.compress * np.sinh(F_seen / self.compress)

    def _evaluate(self, x, out, *args, **kwargs):
        F, out["G"] = self.evaluate_fg(x)
        out["F"] = self.seen_by_algorithm(F)
