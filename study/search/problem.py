"""The five-objective problem for pymoo, with a run's archive and evaluation counters.

Variables are the core's design vector (l1..l9 [mm], theta1, theta2, alpha, beta, gamma [rad])
within the paper's bounds lb, ub (section 3.4); objectives f1..f5 [mm, mm, mm, deg, deg]; the
dead-point constraints g1..g4 <= 0 (graded, so pymoo never sees ties of a constant penalty).
One call evaluates the whole population through the compiled kernel.
"""

from __future__ import annotations

import time

import moocore
import numba as nb
import numpy as np
from pymoo.core.problem import Problem

from study.inputs.designs import bounds_deg, named_design_deg
from study.model.compiled import compressed
from study.model.dynamics import MassModel
from study.model.kernel import KERNEL_METRICS, evaluate_fg, fill_drive
from study.model.kinematics import Mechanism
from study.model.metrics import ACCEPTANCE, Acceptance, Goals, Stages
from study.model.units import to_core
from study.search.pareto import no_worse_everywhere_core
from study.search.retune import POSITION, SpacingProblem, range_grid

#: decimals of the grid on which the optimisers compare objectives: 1e-9 of their units (mm, deg;
#: for the compressed objectives, 1e-9 of c asinh(f / c), which is 1e-9 mm or deg near the goals)
SEARCH_DECIMALS_F = 9
#: decimals of the grid on which they compare constraint margins (dimensionless, normalised) [-]
SEARCH_DECIMALS_G = 12


def on_search_grid(F: np.ndarray, G: np.ndarray | None = None):
    """Objectives (and constraint margins) as the optimisers compare them: rounded to a fixed grid.

    Why: the search decides by comparisons (dominance, DE's replacement of a target by a better
    trial, pymoo's survival and tournaments, crowding), and a converging search compares designs
    whose values differ only in their last bits. Another C library's sin and cos (another machine)
    change those bits, and the search would turn a difference far below any physical meaning
    (1e-15 mm) into another trajectory and another archive. Rounded to 1e-9 mm / deg and 1e-12 of a
    margin, a difference of a few ulp changes what the search sees only where a value lies within
    it of a grid point, and most such changes fall below every comparison's resolution. This is the
    one place of the grid: ``MechanismProblem._evaluate`` (pymoo) and ``phases.de_phase`` (every DE
    phase) hand the optimisers these values, and an :class:`Archive` compares its designs on it; the
    archives, the stored rows and everything reported keep the unrounded values. NaN and inf stay
    as they are. -> F (and G) on the grid
    """
    Fg = _on_grid(F, SEARCH_DECIMALS_F)
    if G is None:
        return Fg
    return Fg, _on_grid(G, SEARCH_DECIMALS_G)


def _on_grid(a, decimals: int) -> np.ndarray:
    """``a`` rounded to ``decimals``; a finite value too large to round (a total violation of
    infinite margins, ``retune.violation``) becomes inf, without numpy's overflow warning."""
    with np.errstate(over="ignore"):
        return np.round(np.asarray(a, dtype=float), decimals)


def meets_all(G: np.ndarray) -> np.ndarray:
    """Whether designs meet every constraint of G (N, K) as the search sees them: on its grid
    (:func:`on_search_grid`), so a margin of 1e-13 is met. The test behind charging the drive
    and the range last: a design the search takes for feasible is charged both. (N,) bool"""
    return np.all(_on_grid(G, SEARCH_DECIMALS_G) <= 0, axis=1)


def random_designs(n: int, rng: np.random.Generator, bounds=None) -> np.ndarray:
    """``n`` designs drawn uniformly within the bounds lb, ub (``bounds``, core units: a
    configuration's ``Config.bounds_core()`` or a problem's ``(xl, xu)``; default the paper's),
    core units. (n, 14) [mm, rad]

    The one definition of a random design: tests, the benchmark and the search's random starts
    all draw through it, from a generator the caller seeds.
    """
    lb, ub = (to_core(b) for b in bounds_deg()) if bounds is None else bounds
    return lb + rng.random((n, lb.size)) * (ub - lb)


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


@nb.njit(cache=True)
def _covered5(PT: np.ndarray, QT: np.ndarray, strict: bool) -> np.ndarray:
    """For each column q of QT (5, n_q): is there a column p of PT (5, n_p) with p <= q in every
    row (and, with ``strict``, p != q)? Both sorted by their first row, so each q scans only the
    columns of PT whose first value is not larger, in branch-free blocks (they vectorise) until
    one covers it. ``<=`` is False with NaN: NaN never dominates, as with numpy."""
    n_p, n_q = PT.shape[1], QT.shape[1]
    out = np.zeros(n_q, dtype=np.bool_)
    r0, r1, r2, r3, r4 = PT[0], PT[1], PT[2], PT[3], PT[4]
    end = 0
    for i in range(n_q):
        q0, q1, q2, q3, q4 = QT[0, i], QT[1, i], QT[2, i], QT[3, i], QT[4, i]
        while end < n_p and r0[end] <= q0:
            end += 1
        for lo in range(0, end, 512):
            hi = min(lo + 512, end)
            s = 0
            if strict:
                for j in range(lo, hi):
                    le = (r0[j] <= q0) & (r1[j] <= q1) & (r2[j] <= q2) & (r3[j] <= q3) & (r4[j] <= q4)
                    ne = (r0[j] != q0) | (r1[j] != q1) | (r2[j] != q2) | (r3[j] != q3) | (r4[j] != q4)
                    s += le & ne
            else:
                for j in range(lo, hi):
                    s += (r0[j] <= q0) & (r1[j] <= q1) & (r2[j] <= q2) & (r3[j] <= q3) & (r4[j] <= q4)
            if s:
                out[i] = True
                break
    return out


def covered(P: np.ndarray, Q: np.ndarray, strict: bool) -> np.ndarray:
    """Rows of Q (n_q, 5) weakly dominated by (``strict``: dominated by) a row of P. (n_q,) bool"""
    if len(P) == 0 or len(Q) == 0:
        return np.zeros(len(Q), dtype=bool)
    p, q = np.argsort(P[:, 0], kind="stable"), np.argsort(Q[:, 0], kind="stable")
    out = np.empty(len(Q), dtype=bool)
    out[q] = _covered5(np.ascontiguousarray(P[p].T), np.ascontiguousarray(Q[q].T), strict)
    return out


class Archive:
    """Every non-dominated feasible design a run has seen (pymoo keeps only ``pop_size``).

    Definition: of all feasible designs added so far (every g <= 0), those that no other feasible
    design dominates in f1..f5 compared on the search's grid (:func:`on_search_grid`: a difference
    of last bits is no dominance); of designs with equal f1..f5 on that grid the first one added
    stays. Rows are in the order they were first added; their F and G are stored unrounded.

    Batches are buffered and merged every ``merge_every`` feasible designs (and whenever ``X``,
    ``F``, ``G`` or ``len`` is read, or :meth:`flush` is called). A merge filters the buffer
    among itself (moocore), then compares the survivors with the archive only where one could
    dominate the other (the first objective ordered), never the archive with itself.

    Parameters
    ----------
    merge_every : int
        Buffered feasible designs that trigger a merge. [-]
    """

    def __init__(self, merge_every: int = 4096, n_var: int = 14) -> None:
        self.merge_every = int(merge_every)
        self._X = np.empty((0, n_var))
        self._F = np.empty((0, 5))
        self._Fs = np.empty((0, 5))  # F on the search's grid, what the merges compare
        self._G: np.ndarray | None = None  # (0, K) once the first batch says K
        self._pending: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._n_pending = 0
        self.merge_s = 0.0  #: wall time spent merging [s]

    def add(self, X: np.ndarray, F: np.ndarray, G: np.ndarray) -> None:
        """Buffer a batch (designs (N, 14), objectives (N, 5), constraints (N, K)); merge when due."""
        if self._G is None:  # the first batch fixes the widths
            self._X, self._F = np.empty((0, X.shape[1])), np.empty((0, F.shape[1]))
            self._Fs = np.empty((0, F.shape[1]))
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
        Fs = on_search_grid(F)
        keep = np.flatnonzero(nondominated(Fs))  # the buffer among itself
        keep = keep[first_of_duplicates(Fs[keep])]
        X, F, Fs, G = X[keep], F[keep], Fs[keep], G[keep]
        if F.shape[1] == 5:
            new = ~covered(self._Fs, Fs, strict=False)  # dominated by, or equal to, an archive row
            X, F, Fs, G = X[new], F[new], Fs[new], G[new]
            stay = ~covered(Fs, self._Fs, strict=True)  # archive rows a new row dominates
        else:  # any other number of objectives: the union, filtered by moocore
            union = np.concatenate([self._Fs, Fs])
            idx = np.flatnonzero(nondominated(union))
            idx = idx[first_of_duplicates(union[idx])]
            stay, new = idx[idx < len(self._F)], idx[idx >= len(self._F)] - len(self._F)
            X, F, Fs, G = X[new], F[new], Fs[new], G[new]
        self._X = np.concatenate([self._X[stay], X])
        self._F = np.concatenate([self._F[stay], F])
        self._Fs = np.concatenate([self._Fs[stay], Fs])
        self._G = np.concatenate([self._G[stay], G])
        self.merge_s += time.perf_counter() - t0

    @property
    def X(self) -> np.ndarray:
        """Designs of the archive, core units. (m, n_var) [mm, rad]"""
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

    With ``served`` (the engineering study when ``[spacing] range_mm`` is wider than the
    configured spacing: a ``study.search.retune.SpacingProblem`` over the grower's range), the
    variables are the 14 design variables and then one setting of the adjustable variables per
    other spacing of the range (``served``'s layout and bounds), and one constraint more, last:
    the range (:meth:`range_margin`).
    """

    def __init__(
        self,
        samples: int = 360,
        mechanism: Mechanism = Mechanism(),
        goals: Goals = Goals(),
        compress: np.ndarray | None = None,
        stages: Stages = Stages(),
        acceptance: Acceptance = Acceptance(),
        constrained: bool = False,
        mass: MassModel = MassModel(),
        bounds: tuple[np.ndarray, np.ndarray] | None = None,
        served: SpacingProblem | None = None,
    ):
        # the search bounds lb, ub, core units: the configuration's ([bounds]), default the paper's
        lb, ub = (to_core(b) for b in bounds_deg()) if bounds is None else map(np.asarray, bounds)
        self.n_dead = len(goals.constraint_names)
        n_constr = self.n_dead + (len(ACCEPTANCE) if constrained else 0) + (served is not None)
        if served is not None:  # the settings at the range's other spacings follow the design
            lb, ub = np.concatenate([lb, served.xl[14:]]), np.concatenate([ub, served.xu[14:]])
        super().__init__(n_var=lb.size, n_obj=5, n_ieq_constr=n_constr, xl=lb, xu=ub)
        self.served = served
        self.samples, self.mechanism, self.goals = samples, mechanism, goals
        self.stages, self.acceptance, self.constrained = stages, acceptance, constrained
        self.mass = mass
        self.compress = None if compress is None else np.asarray(compress, dtype=float)
        x_paper = to_core(named_design_deg("paper-x"))[None, :]
        self.f_paper, _, self.a_paper = self._kernel(x_paper)
        self.f_paper, self.a_paper = self.f_paper[0], self.a_paper[0]
        self.archive = Archive(n_var=self.n_var)
        self.everywhere = Archive(n_var=self.n_var)  #: better than paper-x in f1..f5, no worse in acceptance
        #: with ``served``: the designs that meet every constraint at the configured spacing, the
        #: range's aside (where a run's growth toward the range starts, ``hybrid.toward_range``)
        self.at_configured = Archive(n_var=self.n_var)
        self.n_evals = 0
        self.model_s = 0.0  #: wall time in the model (kernel) [s]
        self.bookkeeping_s = 0.0  #: wall time in the first-found checks and buffering [s]
        self.first_dominating: int | None = None
        self.first_meeting_goals: int | None = None
        self.first_everywhere: int | None = None

    def _kernel(self, x: np.ndarray, dynamics_rows: np.ndarray | None = None):
        A = np.empty((x.shape[0], len(KERNEL_METRICS)))
        F, G = evaluate_fg(x, self.mechanism, self.goals, self.samples, self.stages, self.acceptance, A,
                           self.mass, dynamics_rows)  # fmt: skip
        return F, G, A

    def evaluate_fg(self, x: np.ndarray, all_dynamics: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate and book-keep a batch (any caller: pymoo or the hybrid phase).

        Every evaluation computes the acceptance metrics too (the kernel's ``metrics_out``): the
        constrained (engineering) study passes their graded margins to the search as constraints,
        and every run keeps the designs that beat paper-x everywhere (better in f1..f5 and no worse
        in each acceptance metric, ``study.search.pareto.no_worse_everywhere_core``) in its own
        archive. The dynamics (about half of an evaluation's cost) are computed with
        ``all_dynamics`` for every design; otherwise only where they can matter: for the designs
        that could beat paper-x everywhere (feasible and better in f1..f5) and, in the constrained
        study, for those that meet every other constraint on the search's grid
        (:func:`meets_all`; the drive is charged last: a design that fails a dead-point or a path
        criterion gets a drive margin of 0, no violation added, so its ranking among infeasible
        designs is by its other violations; decision "The drive is charged"). The others carry
        nan in the drive's metrics.
        Returns F and the constraints the search sees (g1..g4, plus the acceptance margins when
        constrained, and the range's last with ``served``).
        """
        t0 = time.perf_counter()
        design = x[:, :14]  # the settings of a grower's range (if any) follow the design
        F, G_all, A = self._kernel(design, None if all_dynamics else np.zeros(len(x), dtype=bool))
        if not all_dynamics:
            could = np.all(G_all[:, : self.n_dead] <= 0, axis=1) & dominates(F, self.f_paper)
            if self.constrained:
                could |= meets_all(G_all[:, :-1])
            fill_drive(design, could, self.mechanism, self.mass, self.samples, self.acceptance, G_all, A)
            G_all[~could, -1] = 0.0
        if self.served is not None:
            G_all = np.hstack([G_all, self.range_margin(x, G_all, A)[:, None]])
            at = meets_all(G_all[:, :-1])
            if at.any():
                self.at_configured.add(x[at], F[at], G_all[at, :-1])
        self.last_metrics = A  #: the batch's acceptance metrics (``kernel.KERNEL_METRICS``)
        G = G_all if self.constrained else G_all[:, : self.n_dead]
        t1 = time.perf_counter()
        feasible = np.all(G <= 0, axis=1)
        k_dom = np.flatnonzero(feasible & dominates(F, self.f_paper))
        k_goal = np.flatnonzero(feasible & np.all(F <= 0, axis=1))
        every = (
            np.all(G_all[:, : self.n_dead] <= 0, axis=1)
            & dominates(F, self.f_paper)
            & no_worse_everywhere_core(A, self.a_paper)
        )
        if self.first_dominating is None and k_dom.size:
            self.first_dominating = self.n_evals + int(k_dom[0]) + 1
        if self.first_meeting_goals is None and k_goal.size:
            self.first_meeting_goals = self.n_evals + int(k_goal[0]) + 1
        if self.first_everywhere is None and every.any():
            self.first_everywhere = self.n_evals + int(np.argmax(every)) + 1
        self.n_evals += x.shape[0]
        merged = self.archive.merge_s + self.everywhere.merge_s
        self.archive.add(x, F, G)
        if every.any():
            self.everywhere.add(x[every], F[every], G[every])
        self.model_s += t1 - t0
        self.bookkeeping_s += (
            time.perf_counter() - t1 - (self.archive.merge_s + self.everywhere.merge_s - merged)
        )
        return F, G

    def range_margin(self, x: np.ndarray, G: np.ndarray, A: np.ndarray) -> np.ndarray:
        """The range's constraint of designs x (N, n_var) whose constraints at the configured
        spacing are G (N, K) and kernel metrics A: charged last, as the drive is. A design that
        meets every constraint at the configured spacing gets the total violation of its settings
        at the range's other spacings (``SpacingProblem.others_violation``: every criterion and
        the path in place, against the design's own setting), 0 where it serves them all; any
        other design 0, so its ranking is by its other violations. (N,) [-]"""
        out = np.zeros(len(x))
        ok = meets_all(G)
        if ok.any():
            out[ok] = self.served_violation(x[ok], A[ok])
        return out

    def served_violation(self, x: np.ndarray, A: np.ndarray) -> np.ndarray:
        """The total violation of designs x (N, n_var) at the range's other spacings, each setting
        judged against where the design's own setting has the path (from A (N, ...), its kernel
        metrics at the configured spacing): ``SpacingProblem.others_violation``. (N,) [-]"""
        return self.served.others_violation(x, A[:, POSITION])

    def seen_by_algorithm(self, F: np.ndarray) -> np.ndarray:
        """The objectives as the algorithm sees them: f, or c asinh(f / c) with ``compress``.

        asinh is strictly increasing, so dominance (and the Pareto set) is unchanged (in floating
        point up to values a few ulp apart, which may round to one); it only
        changes distances: within about c of the goals f stays as it is, far from them it is
        compressed logarithmically, so crowding and normalisation are not ruled by the huge
        range of the far side (f2 alone spans hundreds of mm within the bounds).
        """
        return F if self.compress is None else compressed(F, self.compress)

    def raw(self, F_seen: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`seen_by_algorithm`: back to f1..f5. [mm, mm, mm, deg, deg]"""
        return F_seen if self.compress is None else compressed(F_seen, self.compress, inverse=True)

    def _evaluate(self, x, out, *args, **kwargs):
        F, G = self.evaluate_fg(x)
        out["F"], out["G"] = on_search_grid(self.seen_by_algorithm(F), G)


def make_problem(cfg) -> MechanismProblem:
    """The problem of a study configuration (``study.inputs.config.Config``): its operating point,
    goals, stages, acceptance limits, sampling, compression and bounds; the engineering study
    searches under the acceptance criteria, and, where ``[spacing] range_mm`` is wider than the
    configured spacing, at every ``check_step_mm`` of the range too (issue 27 item 3: one setting
    per other spacing as extra variables, ``served``). The one place where a configuration
    becomes a problem."""
    return MechanismProblem(
        cfg.samples, cfg.mechanism, cfg.goals, compress=cfg.compress, stages=cfg.stages,
        acceptance=cfg.acceptance, constrained=cfg.constrained, mass=cfg.mass, bounds=cfg.bounds_core(),
        served=range_problem(cfg),
    )  # fmt: skip


def range_problem(cfg) -> SpacingProblem | None:
    """The grower's range as the engineering study asks it: the multi-spacing problem over
    ``[spacing] range_mm`` every ``check_step_mm`` (``study.search.retune.range_grid``), or None
    where the range is the configured spacing alone or the study is not constrained (the paper
    study judges the path's shape only)."""
    return SpacingProblem(cfg, spacings=range_grid(cfg)) if asks_range(cfg) else None


def asks_range(cfg) -> bool:
    """Whether the study of ``cfg`` asks a grower's range (:func:`range_problem` is not None)."""
    return bool(cfg.constrained) and len(range_grid(cfg)) > 1
