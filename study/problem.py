"""The five-objective problem for pymoo, with a run's archive and evaluation counters.

Variables are the core's design vector (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad])
within the paper's bounds lb, ub (section 3.4); objectives f1..f5 [mm, mm, mm, deg, deg]; the
dead-point constraints g1..g4 <= 0 (graded, so pymoo never sees ties of a constant penalty).
One call evaluates the whole population through the compiled kernel.
"""

from __future__ import annotations

import time

import numpy as np
from pymoo.core.problem import Problem

from .designs import bounds_deg, named_design_deg, to_core
from .kernel import evaluate_fg
from .kinematics import Mechanism
from .metrics import Goals


def paper_objectives(
    samples: int = 360, mechanism: Mechanism = Mechanism(), goals: Goals = Goals()
) -> np.ndarray:
    """f1..f5 of the paper's design (its vector X, ``paper-x``) in this model, at the given
    operating point and goals: the reference of dominance and of the reference points. (5,)"""
    return evaluate_fg(to_core(named_design_deg("paper-x")), mechanism, goals, samples)[0][0]


def dominates(F: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Rows of F that Pareto-dominate ``ref`` (no worse in all, better in one). (N,) bool"""
    return np.all(F <= ref, axis=1) & np.any(F < ref, axis=1)


def nondominated(F: np.ndarray) -> np.ndarray:
    """Mask of the non-dominated rows of F (duplicates all kept). (N,) bool"""
    n = F.shape[0]
    keep = np.ones(n, dtype=bool)
    for start in range(0, n, 512):  # chunks bound the (chunk, N, 5) comparison's memory
        block = F[start : start + 512]
        le = np.all(F[None, :, :] <= block[:, None, :], axis=2)
        lt = np.any(F[None, :, :] < block[:, None, :], axis=2)
        keep[start : start + 512] = ~np.any(le & lt, axis=1)
    return keep


class Archive:
    """Every non-dominated feasible design a run has seen (pymoo keeps only pop_size)."""

    def __init__(self) -> None:
        self.X = np.empty((0, 14))
        self.F = np.empty((0, 5))
        self.G = np.empty((0, 4))

    def add(self, X: np.ndarray, F: np.ndarray, G: np.ndarray) -> None:
        """Merge a batch: O(archive x batch), never the archive against itself."""
        feasible = np.all(G <= 0, axis=1)
        if not feasible.any():
            return
        X, F, G = X[feasible], F[feasible], G[feasible]
        keep = nondominated(F)
        X, F, G = X[keep], F[keep], G[keep]
        if len(self.F):
            # new points dominated by, or equal to, an archive member are dropped
            le = np.all(self.F[None, :, :] <= F[:, None, :], axis=2)
            lt = np.any(self.F[None, :, :] < F[:, None, :], axis=2)
            eq = np.all(self.F[None, :, :] == F[:, None, :], axis=2)
            new = ~np.any((le & lt) | eq, axis=1)
            X, F, G = X[new], F[new], G[new]
            if not len(F):
                return
            # archive members dominated by a surviving new point leave
            le = np.all(F[None, :, :] <= self.F[:, None, :], axis=2)
            lt = np.any(F[None, :, :] < self.F[:, None, :], axis=2)
            stay = ~np.any(le & lt, axis=1)
            self.X, self.F, self.G = self.X[stay], self.F[stay], self.G[stay]
        _, first = np.unique(F, axis=0, return_index=True)  # exact duplicates within the batch
        first.sort()
        self.X = np.vstack([self.X, X[first]])
        self.F = np.vstack([self.F, F[first]])
        self.G = np.vstack([self.G, G[first]])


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
        self.f_paper = paper_objectives(samples, mechanism, goals)
        self.archive = Archive()
        self.n_evals = 0
        self.model_s = 0.0  #: wall time in the model (kernel) [s]
        self.bookkeeping_s = 0.0  #: wall time in the archive and first-found checks [s]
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
        self.archive.add(x, F, G)
        self.model_s += t1 - t0
        self.bookkeeping_s += time.perf_counter() - t1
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
