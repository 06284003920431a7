"""One optimisation run: a goal-attainment hybrid phase, then NSGA-II or NSGA-III (pymoo).

Why a hybrid phase. Plain NSGA-II and NSGA-III from random starts spread their fronts over the
huge range the five objectives span within the bounds (f2 alone runs from -20 to several hundred
mm) and do not reach the small region where every goal is met. The phase below aims a few
independent searches at the goals first, each along its own direction, and gives the NSGA its
winners together with random designs; the NSGA then spreads them into a front. The problem is
unchanged: five objectives, the paper's bounds, no goal turned into a constraint, no seeding with
the paper's design. All designs evaluated in either phase count toward the run's evaluations.

Hybrid phase. For each direction u of a Das-Dennis set in 5-D, with weights
w = floor + (1 - floor) u, differential evolution (pymoo DE/rand/1/bin) minimises the achievement
scalarising function ASF(x) = max_i f_i(x) / (w_i s_i) (goals 0, scales s from the
configuration) under the same constraints g <= 0, starting from random designs drawn with the
run's seed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.algorithms.moo.rnsga2 import RNSGA2
from pymoo.algorithms.moo.rnsga3 import RNSGA3
from pymoo.algorithms.soo.nonconvex.de import DE
from pymoo.core.callback import Callback
from pymoo.core.problem import Problem
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize
from pymoo.util.ref_dirs import get_reference_directions

from .indicators import archive_indicators
from .problem import MechanismProblem, make_problem, nondominated

ALGORITHMS = ("nsga2", "nsga3")


@dataclass
class RunResult:
    """Everything a run produced, as arrays (the campaign writes them)."""

    algorithm: str
    seed: int
    X: np.ndarray  #: final non-dominated feasible designs, core units (n, 14)
    archive_X: np.ndarray  #: every non-dominated feasible design seen (m, 14)
    history: dict[str, list] = field(default_factory=dict)  #: per recorded generation
    snapshots: list[np.ndarray] = field(default_factory=list)  #: front F at each record
    n_evals: int = 0
    first_dominating: int | None = None
    first_meeting_goals: int | None = None
    wall_s: float = 0.0
    hybrid_evals: int = 0


class _ASF(Problem):
    """Single-objective view of the mechanism problem along one direction."""

    def __init__(self, inner: MechanismProblem, scale: np.ndarray):
        super().__init__(
            n_var=inner.n_var, n_obj=1, n_ieq_constr=inner.n_ieq_constr, xl=inner.xl, xu=inner.xu
        )
        self.inner, self.scale = inner, scale

    def _evaluate(self, x, out, *args, **kwargs):
        F, G = self.inner.evaluate_fg(x)
        out["F"] = np.max(F / self.scale, axis=1)
        out["G"] = G


def hv_normalise(F: np.ndarray, ideal: np.ndarray, nadir: np.ndarray) -> np.ndarray:
    """Map objectives into the fixed normalisation shared by all runs. [-]"""
    return (F - ideal) / (nadir - ideal)


class _History(Callback):
    def __init__(self, problem: MechanismProblem, every: int, ideal, nadir, result: RunResult):
        super().__init__()
        self.problem, self.every, self.result = problem, every, result
        self.ideal, self.nadir = np.asarray(ideal), np.asarray(nadir)
        self.hv = HV(ref_point=np.full(5, 1.1))

    def record(self, n_gen: int, F: np.ndarray, G: np.ndarray) -> None:
        feasible = np.all(G <= 0, axis=1)
        front = F[feasible]
        front = front[nondominated(front)] if front.size else front
        h = self.result.history
        h.setdefault("generation", []).append(n_gen)
        h.setdefault("evaluations", []).append(self.problem.n_evals)
        h.setdefault("hypervolume", []).append(
            float(self.hv(hv_normalise(front, self.ideal, self.nadir))) if len(front) else 0.0
        )
        h.setdefault("n_nondominated", []).append(len(front))
        h.setdefault("archive_size", []).append(len(self.problem.archive.F))
        # convergence measured on the archive (issue 12 item 3): never falls within a run
        for key, value in archive_indicators(self.problem.archive.F, self.problem.f_paper, self.ideal).items():
            h.setdefault(key, []).append(value)
        self.result.snapshots.append(front)

    def notify(self, algorithm):
        if algorithm.n_gen % self.every == 0 or algorithm.n_gen == 1:
            pop = algorithm.pop
            self.record(algorithm.n_gen, self.problem.raw(pop.get("F")), pop.get("G"))


VARIANTS = ("plain", "reference-point")


def make_algorithm(name: str, cfg: dict, initial: np.ndarray, problem: MechanismProblem):
    """NSGA-II or NSGA-III, plain or aimed at the goal point, started from ``initial``.

    ``variant = "reference-point"`` uses pymoo's R-NSGA-II (crowding replaced by the distance to
    the goal point f = 0, epsilon clustering) and R-NSGA-III (reference directions shrunk around
    the goal point by ``mu``); pymoo's default operators (SBX, polynomial mutation) otherwise.
    """
    c = cfg[name] if name in ALGORITHMS else {}
    goal = problem.seen_by_algorithm(aspiration_points(cfg, problem.f_paper))
    if name == "nsga2":
        if c.get("variant", "plain") == "reference-point":
            return RNSGA2(
                ref_points=goal, epsilon=c["epsilon"], normalization=c["normalization"],
                pop_size=c["pop_size"], sampling=initial,
            )  # fmt: skip
        return NSGA2(pop_size=c["pop_size"], sampling=initial)
    if name == "nsga3":
        ref_dirs = get_reference_directions("das-dennis", 5, n_partitions=c["n_partitions"])
        if c.get("variant", "plain") == "reference-point":
            return RNSGA3(ref_points=goal, pop_per_ref_point=len(ref_dirs), mu=c["mu"], sampling=initial)
        return NSGA3(ref_dirs=ref_dirs, pop_size=c["pop_size"], sampling=initial)
    raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(ALGORITHMS)}")


def aspiration_points(cfg: dict, f_paper: np.ndarray) -> np.ndarray:
    """Reference points of the reference-point variants. [mm, mm, mm, deg, deg] (k, 5)

    ``aspiration`` lies beyond the goals (f = 0) in every objective; ``beyond_paper`` is a
    margin below the paper's own objective values (its design evaluated by this model), so the
    algorithms also aim at designs that are better than the paper's in all five objectives.
    Only objective values enter, never the paper's design itself.
    """
    c = cfg["campaign"]
    points = [np.asarray(c["aspiration"], dtype=float)]
    if "beyond_paper" in c:
        points.append(f_paper - np.asarray(c["beyond_paper"], dtype=float))
    return np.array(points)


def hybrid_directions(cfg: dict) -> np.ndarray:
    """Weights w of the hybrid phase, one row per direction. [-]"""
    h = cfg["hybrid"]
    u = get_reference_directions("das-dennis", 5, n_partitions=h["directions_partitions"])
    return h["direction_floor"] + (1.0 - h["direction_floor"]) * u


def run(cfg: dict, algorithm: str, seed: int) -> RunResult:
    """One complete run: hybrid phase, then the NSGA generations. Deterministic in ``seed``."""
    t0 = time.perf_counter()
    problem = make_problem(cfg)
    result = RunResult(algorithm=algorithm, seed=seed, X=np.empty((0, 14)), archive_X=np.empty((0, 14)))
    hist = _History(
        problem, cfg["history"]["every"], cfg["history"]["ideal"], cfg["history"]["nadir"], result
    )
    rng = np.random.default_rng(seed)
    pop_size = cfg[algorithm]["pop_size"]
    lb, ub = problem.xl, problem.xu
    initial = lb + rng.random((pop_size, 14)) * (ub - lb)

    h = cfg["hybrid"]
    scales = np.asarray(h["scales"], dtype=float)
    winners = []
    for w in hybrid_directions(cfg):
        start = lb + rng.random((h["pop_size"], 14)) * (ub - lb)
        de = DE(pop_size=h["pop_size"], sampling=start, variant="DE/rand/1/bin", CR=0.9)
        res = minimize(_ASF(problem, w * scales), de, ("n_gen", h["n_gen"]), seed=int(rng.integers(2**31)))
        if res.X is not None:
            winners.append(np.atleast_2d(res.X)[0])
    result.hybrid_evals = problem.n_evals
    if winners:
        initial[: len(winners)] = np.array(winners)[:pop_size]

    alg = make_algorithm(algorithm, cfg, initial, problem)
    res = minimize(problem, alg, ("n_gen", cfg[algorithm]["n_gen"]), seed=seed, callback=hist)
    pop = res.pop
    F, G, X = problem.raw(pop.get("F")), pop.get("G"), pop.get("X")
    feasible = np.all(G <= 0, axis=1)
    X, F = X[feasible], F[feasible]
    keep = nondominated(F) if len(F) else np.zeros(0, dtype=bool)
    result.X = X[keep]
    result.archive_X = problem.archive.X
    result.n_evals = problem.n_evals
    result.first_dominating = problem.first_dominating
    result.first_meeting_goals = problem.first_meeting_goals
    result.wall_s = time.perf_counter() - t0
    return result
