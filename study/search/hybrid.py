"""One optimisation run: a goal-attainment hybrid phase, then NSGA-II or NSGA-III (pymoo).

Why a hybrid phase. Plain NSGA-II and NSGA-III from random starts spread their fronts over the
huge range the five objectives span within the bounds (f2 alone runs from -20 to several hundred
mm) and do not reach the small region where every goal is met. The phase below aims a few
independent searches at the goals first, each along its own direction, and gives the NSGA its
winners together with random designs; the NSGA then spreads them into a front. The problem is
unchanged: five objectives, the paper's bounds, no goal turned into a constraint, no seeding with
the paper's design. All designs evaluated in either phase count toward the run's evaluations.

Hybrid phase. For each direction u of a Das-Dennis set in 5-D, with weights
w = floor + (1 - floor) u, differential evolution (DE/rand/1/bin with pymoo's DE operators and
replacement, :func:`study.search.phases.de_phase`) minimises the achievement scalarising function
ASF(x) = max_i f_i(x) / (w_i s_i) (goals 0, scales s from the configuration) under the same
constraints g <= 0, starting from random designs drawn with the run's seed. The directions'
populations are independent but step together: one generation of all of them is one
evaluation of every trial design (15 x 40 = 600 in the default configuration).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.algorithms.moo.rnsga2 import RNSGA2
from pymoo.algorithms.moo.rnsga3 import RNSGA3
from pymoo.core.callback import Callback
from pymoo.indicators.hv import HV
from pymoo.optimize import minimize
from pymoo.util.ref_dirs import get_reference_directions

from study.inputs.config import ALGORITHMS
from study.search.indicators import archive_indicators
from study.search.operators import strict
from study.search.phases import de_phase, everywhere_directions, hybrid_directions
from study.search.problem import (
    MechanismProblem,
    dominates,
    make_problem,
    meets_all,
    nondominated,
    on_search_grid,
    random_designs,
)
from study.search.reach import ReachSettings, directions, grow, warm
from study.search.retune import asf


@dataclass
class RunResult:
    """Everything a run produced, as arrays (the campaign writes them)."""

    algorithm: str
    seed: int
    X: np.ndarray  #: final non-dominated feasible designs, core units (n, 14)
    archive_X: np.ndarray  #: every non-dominated feasible design seen (m, 14)
    archive_F: np.ndarray = field(default_factory=lambda: np.empty((0, 5)))  #: their f1..f5 (m, 5)
    everywhere_X: np.ndarray = field(default_factory=lambda: np.empty((0, 14)))  #: beating paper-x everywhere
    history: dict[str, list] = field(default_factory=dict)  #: per recorded generation
    snapshots: list[np.ndarray] = field(default_factory=list)  #: front F at each record
    n_evals: int = 0
    first_dominating: int | None = None
    first_meeting_goals: int | None = None
    first_everywhere: int | None = None
    wall_s: float = 0.0
    hybrid_evals: int = 0
    #: the archive's indicators (study.search.indicators.archive_indicators) over the whole run, DE phase
    #: included: ``phase`` ("de" or "nsga"), ``evaluations`` and one list per indicator
    archive_history: dict[str, list] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)  #: where the wall time went [s]


class _BeyondPaper:
    """The run's problem seen from paper-x: f - f_paper-x, under its constraints and "no worse than
    paper-x" in each acceptance metric and the drive's (``study.search.pareto.no_worse_margins``).
    Every evaluation goes through the run's problem (with the dynamics of every design), so its
    archives and counters see it. Duck-types what :func:`~study.search.phases.de_phase` reads."""

    def __init__(self, problem: MechanismProblem):
        self.problem, self.xl, self.xu, self.n_var = problem, problem.xl, problem.xu, problem.n_var

    def evaluate_fg(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        from study.search.pareto import no_worse_margins

        F, G = self.problem.evaluate_fg(x, all_dynamics=True)
        margins = no_worse_margins(self.problem.last_metrics, self.problem.a_paper)
        return F - self.problem.f_paper, np.hstack([G, margins])


class _AtEverySpacing:
    """The run's problem as its goal-attainment phase sees it where the study asks a grower's
    range (``MechanismProblem.served``): the range judged at every design, not charged last, so
    that the phase is led toward designs that serve it from its first generation (the
    multi-spacing study's way). A design that meets every constraint at the configured spacing
    already carries the range's violation (``MechanismProblem.range_margin``); any other gets it
    here, from the metrics of its evaluation (``last_metrics``). Every evaluation goes through the
    run's problem, so its archives and counters see it. Duck-types what
    :func:`~study.search.phases.de_phase` reads."""

    def __init__(self, problem: MechanismProblem):
        self.problem, self.xl, self.xu, self.n_var = problem, problem.xl, problem.xu, problem.n_var

    def evaluate_fg(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        F, G = self.problem.evaluate_fg(x)
        rest = ~meets_all(G[:, :-1])
        if rest.any():
            G[rest, -1] = self.problem.served_violation(x[rest], self.problem.last_metrics[rest])
        return F, G


def hv_normalise(F: np.ndarray, ideal: np.ndarray, nadir: np.ndarray) -> np.ndarray:
    """Map objectives into the fixed normalisation shared by all runs. [-]"""
    return (F - ideal) / (nadir - ideal)


def record_archive(problem: MechanismProblem, ideal: np.ndarray, result: RunResult, phase: str) -> dict:
    """Append the archive's indicators now to ``result.archive_history``; return them."""
    ind = archive_indicators(problem.archive.F, problem.f_paper, ideal)
    ah = result.archive_history
    ah.setdefault("phase", []).append(phase)
    ah.setdefault("evaluations", []).append(problem.n_evals)
    for key, value in ind.items():
        ah.setdefault(key, []).append(value)
    return ind


class _History(Callback):
    def __init__(self, problem: MechanismProblem, every: int, ideal, nadir, result: RunResult):
        super().__init__()
        self.problem, self.every, self.result = problem, every, result
        self.ideal, self.nadir = np.asarray(ideal), np.asarray(nadir)
        self.hv = HV(ref_point=np.full(5, 1.1))
        self.seconds = 0.0  #: wall time spent recording [s]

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
        for key, value in record_archive(self.problem, self.ideal, self.result, "nsga").items():
            h.setdefault(key, []).append(value)
        self.result.snapshots.append(front)

    def notify(self, algorithm):
        if algorithm.n_gen % self.every == 0 or algorithm.n_gen == 1:
            t, merged = time.perf_counter(), self.problem.archive.merge_s
            pop = algorithm.pop
            self.record(algorithm.n_gen, self.problem.raw(pop.get("F")), pop.get("G"))
            # the archive's merge (for its size) is counted as the archive's time
            self.seconds += time.perf_counter() - t - (self.problem.archive.merge_s - merged)


def make_algorithm(name: str, cfg: dict, initial: np.ndarray, problem: MechanismProblem):
    """NSGA-II or NSGA-III, plain or aimed at the goal point, started from ``initial``.

    ``variant = "reference-point"`` uses pymoo's R-NSGA-II (crowding replaced by the distance to
    the goal point f = 0, epsilon clustering) and R-NSGA-III (reference directions shrunk around
    the goal point by ``mu``); pymoo's default operators (SBX, polynomial mutation) otherwise,
    on a power every machine computes alike (``study.search.operators.strict``).
    """
    return strict(_pymoo_algorithm(name, cfg, initial, problem))


def _pymoo_algorithm(name: str, cfg: dict, initial: np.ndarray, problem: MechanismProblem):
    c = cfg[name] if name in ALGORITHMS else {}
    goal = on_search_grid(problem.seen_by_algorithm(aspiration_points(cfg, problem.f_paper)))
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


def _join(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Two sets of winners (k, 14), either possibly empty, one after the other."""
    return np.vstack([a, b]) if len(a) and len(b) else (a if len(a) else b)


def archive_starts(initial: np.ndarray, k: int, problem: MechanismProblem, rng: np.random.Generator):
    """The NSGA's initial population with its rows after the first ``k`` (the DE winners) taken
    from the run's own archive: its designs better than paper-x in all five objectives, a random
    choice (``rng``) where there are more than rows; random designs stay where there are fewer.
    Only paper-x's objective values enter, never its design. [mm, rad] (pop_size, 14)"""
    problem.archive.flush()
    beyond = np.flatnonzero(dominates(problem.archive.F, problem.f_paper))
    n = min(len(beyond), len(initial) - k)
    if n <= 0:
        return initial
    out = initial.copy()
    out[k : k + n] = problem.archive.X[rng.choice(beyond, n, replace=False)]
    return out


def toward_range(cfg, problem: MechanismProblem, start: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The goal-attainment phase's start populations (D, P, n_var) where the study asks a
    grower's range (``problem.served``): the designs that serve the widest part of the range
    the growth reaches from the configured spacing, a check step at a time
    (``study.search.reach.grow``, with the reach study's budget per step), each with its setting
    at every spacing of the range (the nearest spacing it serves), cycled and perturbed. The
    growth's first step starts half from the designs the run found so far that meet every
    constraint at the configured spacing (``problem.at_configured``, those nearest the goals
    along ``[hybrid] attainment_scales``), half from random designs: the first lead nearer the
    goals, the second serve a wide range more often (decision "The engineering study asks a
    grower's range"). ``start`` (random designs) stays where the growth serves not even the
    configured spacing. Its evaluations count toward the run's (``problem.n_evals``): each
    judges one mechanism with its settings at every spacing of a step's grid, as one
    evaluation of the run's problem does at the range's."""
    served, s = problem.served, ReachSettings()
    problem.at_configured.flush()
    X, F = problem.at_configured.X, problem.at_configured.F
    half = len(directions(cfg, s)) * s.pop_size // 2
    # stable: designs of equal ASF in the archive's order, not in the order of the CPU's sort
    nearest = np.argsort(asf(F, np.asarray(cfg["hybrid"]["attainment_scales"], dtype=float)), kind="stable")
    seeds = np.vstack([X[nearest[:half], :14], random_designs(half, rng, (problem.xl[:14], problem.xu[:14]))])
    g = grow(cfg, served.adjustment, tuple(cfg["spacing"]["range_mm"]), s, rng, start=seeds)
    problem.n_evals += g.evaluations
    if not len(g.feasible):
        return start
    return warm(served, g.feasible, g.served, start.shape[:2], rng)


def extra_phases(cfg) -> dict[str, int]:
    """The engineering study's DE phases after the first, each by the ``[hybrid]`` key of its
    generations, with its number of populations (of ``[hybrid] pop_size`` each); empty for the
    paper study and for a phase switched off (0 generations). [-]

    - ``everywhere_n_gen``: aimed at designs beating paper-x everywhere (``_BeyondPaper``), one
      population per direction of :func:`everywhere_directions`;
    - ``attainment_n_gen``: aimed at the goals along one direction, ``attainment_scales``
      (goal attainment: max_i f_i / s_i), ``attainment_populations`` independent populations.
    """
    h = cfg["hybrid"]
    if not getattr(cfg, "constrained", False):
        return {}
    phases = {"everywhere_n_gen": len(everywhere_directions(cfg)),
              "attainment_n_gen": h.get("attainment_populations", 0)}  # fmt: skip
    return {k: n for k, n in phases.items() if h.get(k, 0) > 0 and n > 0}


def extra_evaluations(cfg, hybrid: dict | None = None) -> int:
    """Evaluations of the engineering study's extra DE phases (:func:`extra_phases`) with the
    generations of ``hybrid`` (default ``cfg["hybrid"]``). [-]"""
    h = cfg["hybrid"] if hybrid is None else hybrid
    return sum(n * h["pop_size"] * h[key] for key, n in extra_phases(cfg).items())


def run(cfg: dict, algorithm: str, seed: int) -> RunResult:
    """One complete run: hybrid phase, then the NSGA generations. Deterministic in ``seed``.

    Why it is long: it is the run's script, in the order the run takes (random starts, the DE
    phases, the archive starts, the NSGA generations, the result), and every draw from the run's
    one generator happens here in that order; moving a step out would hide which draw comes
    first, and the order is what keeps a seed's results the same.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    problem = make_problem(cfg)
    empty = np.empty(
        (0, problem.n_var)
    )  # 14 design variables, and the range's settings with [spacing] range_mm
    result = RunResult(algorithm=algorithm, seed=seed, X=empty, archive_X=empty, everywhere_X=empty)
    hist = _History(
        problem, cfg["history"]["every"], cfg["history"]["ideal"], cfg["history"]["nadir"], result
    )
    rng = np.random.default_rng(seed)
    pop_size = cfg[algorithm]["pop_size"]
    bounds = (problem.xl, problem.xu)  # the configuration's [bounds]
    initial = random_designs(pop_size, rng, bounds)

    h = cfg["hybrid"]
    weights = hybrid_directions(cfg)
    start = np.array([random_designs(h["pop_size"], rng, bounds) for _ in weights])  # (D, P, 14)
    de_rng = np.random.default_rng(int(rng.integers(2**31)))
    ideal, every = np.asarray(cfg["history"]["ideal"], dtype=float), cfg["history"]["every"]

    de_record_s = [0.0]  # wall time of the DE phase's records, the archive's merges not included [s]

    def record_de() -> None:
        t, merged = time.perf_counter(), problem.archive.merge_s
        record_archive(problem, ideal, result, "de")
        de_record_s[0] += time.perf_counter() - t - (problem.archive.merge_s - merged)

    def on_de_generation(k: int) -> None:
        if k == 1 or k % every == 0 or k == h["n_gen"]:
            record_de()

    t1 = time.perf_counter()
    scales = weights * np.asarray(h["scales"], dtype=float)
    winners = de_phase(problem, start, scales, h["n_gen"], de_rng, on_generation=on_de_generation)
    extra = extra_phases(cfg)
    if "everywhere_n_gen" in extra:
        # the engineering study also aims straight at designs that beat paper-x everywhere
        # (better in f1..f5, no worse in each acceptance metric): DE on f - f_paper-x under
        # those constraints, along its own few directions, from random starts
        w2 = everywhere_directions(cfg)
        start2 = np.array([random_designs(h["pop_size"], rng, bounds) for _ in w2])
        scales2 = w2 * np.asarray(h["scales"], dtype=float)
        winners = _join(
            winners, de_phase(_BeyondPaper(problem), start2, scales2, h["everywhere_n_gen"], de_rng)
        )
    if "attainment_n_gen" in extra:
        # and at the goals along one goal-attainment direction, under the acceptance
        # constraints (and a grower's range, judged at every design), with independent
        # populations from random starts
        n = extra["attainment_n_gen"]
        start3 = np.array([random_designs(h["pop_size"], rng, bounds) for _ in range(n)])
        scales3 = np.tile(np.asarray(h["attainment_scales"], dtype=float), (n, 1))
        aimed = problem
        if problem.served is not None:  # a grower's range: reached from the configured spacing
            aimed = _AtEverySpacing(problem)
            start3 = toward_range(cfg, problem, start3, np.random.default_rng(int(rng.integers(2**31))))
        winners = _join(winners, de_phase(aimed, start3, scales3, h["attainment_n_gen"], de_rng))
    if extra:
        record_de()  # the archive at the end of all DE phases
    t2 = time.perf_counter()  # every DE phase, the engineering study's extra ones included
    de_spent = problem.model_s + problem.bookkeeping_s + problem.archive.merge_s
    result.hybrid_evals = problem.n_evals
    if len(winners):
        initial[: len(winners)] = winners[:pop_size]
    if extra and h.get("start_from_archive", False):
        initial = archive_starts(initial, len(winners), problem, rng)

    alg = make_algorithm(algorithm, cfg, initial, problem)
    t3 = time.perf_counter()
    res = minimize(problem, alg, ("n_gen", cfg[algorithm]["n_gen"]), seed=seed, callback=hist)
    problem.archive.flush()
    t4 = time.perf_counter()
    pop = res.pop
    F, G, X = problem.raw(pop.get("F")), pop.get("G"), pop.get("X")
    feasible = np.all(G <= 0, axis=1)
    X, F = X[feasible], F[feasible]
    keep = nondominated(F) if len(F) else np.zeros(0, dtype=bool)
    result.X = X[keep]
    result.archive_X, result.archive_F = problem.archive.X, problem.archive.F
    result.everywhere_X = problem.everywhere.X
    result.first_everywhere = problem.first_everywhere
    result.n_evals = problem.n_evals
    result.first_dominating = problem.first_dominating
    result.first_meeting_goals = problem.first_meeting_goals
    result.wall_s = time.perf_counter() - t0
    spent = problem.model_s + problem.bookkeeping_s + problem.archive.merge_s
    result.timings = {
        "model_s": problem.model_s,
        "archive_s": problem.archive.merge_s,
        "counters_s": problem.bookkeeping_s,
        "de_step_s": (t2 - t1) - de_spent - de_record_s[0],
        "history_s": hist.seconds + de_record_s[0],
        "pymoo_s": (t4 - t3) - (spent - de_spent) - hist.seconds,
        "wall_s": result.wall_s,
        "cpu_s": time.process_time() - c0,  # this process's CPU time: the run's cost on a busy machine
    }
    return result
