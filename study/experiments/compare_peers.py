"""The comparison's peers from other libraries (issue 30): Optuna and jMetalPy.

Each runs on the study's problem (``study.search.problem.make_problem``): every design a peer
asks for is evaluated by ``MechanismProblem.evaluate_fg`` (one kernel call per batch), so the
run's archive and counters see it exactly as they see pymoo's and the default method's designs.
The peers see what pymoo's algorithms see: the compressed objectives
(``MechanismProblem.seen_by_algorithm``) and the constraints g (every g <= 0 feasible).

- ``opt-nsga2``: Optuna's ``NSGAIISampler`` (its defaults: population 50, uniform crossover,
  mutation 1 / n_var) with the constraints; one generation is asked, evaluated in one
  batch and told; the last generation is cut to the budget, so a run spends exactly its budget.
  Its parents are looked up once per generation (``_parents_kept``: the same trials).
- ``opt-tpe``: Optuna's ``TPESampler(multivariate=True)`` with the constraints, one trial
  at a time (TPE is sequential: each trial is sampled from the ones told before it), at its own
  smaller budget (``[compare.budgets] opt-tpe``: TPE is made for expensive evaluations, a few
  hundred to a few thousand trials, and its sampling cost grows with the trials told).
- ``jmetal-nsga2``: jMetalPy's ``NSGAII`` (an implementation independent of pymoo's), with the
  operators of its own examples: SBX (probability 0.9, index 20), polynomial mutation
  (probability 1 / n_var, index 20), population and offspring 100, until
  ``StoppingByEvaluations(budget)`` (it stops after the generation that reaches it); its
  population is evaluated in one batch per generation (an ``Evaluator``). jMetalPy counts a
  constraint as violated when it is negative: it is given -g. Its ranking is Deb's constrained
  dominance (``DominanceWithConstraintsComparator``, as jMetalPy's constrained examples set it):
  NSGAII's default ``DominanceComparator`` compares the objectives alone, so without it the run
  ignored every constraint.

Optuna's constraints: its samplers' ``constraints_func`` is deprecated since Optuna 5.0 ("Use
``optuna.trial.Trial.set_constraint`` instead", a FutureWarning; removal announced for 7.0).
Each trial gets its g1.. by ``Trial.set_constraint`` before it is told; the samplers read them
from the trial (``FrozenTrial.constraints``) where they read ``constraints_func``'s values, and
rank a trial with any value > 0 as infeasible. Such a trial is told as complete with its values:
the archive does not take it, it counts as an evaluation, and no trial is pruned or failed.

Seeds: ``seed`` goes to the sampler (Optuna) or to the one generator of a jMetalPy run, given to
its algorithm and to its operators (jMetalPy 1.10's operators built without one make an unseeded
generator of their own, which the algorithm does not replace); the run records it. Neither draws
from Python's or numpy's global generators. These libraries are imported
here only (the ``compare`` extra, ``pip install .[compare]``), so ``make all`` needs none.
"""

from __future__ import annotations

import numpy as np

from study.errors import InputError
from study.search.indicators import archive_indicators
from study.search.problem import make_problem

OPTUNA_NSGA2_POPULATION = 50  #: Optuna's NSGAIISampler default population [-]
JMETAL_POPULATION = 100  #: jMetalPy NSGA-II population and offspring [-]
TPE_RECORD_EVERY = 10  #: opt-tpe: trials per "generation" of the history records [-]


class _Recorder:
    """The archive's indicators every ``step`` evaluations (the comparison's history)."""

    def __init__(self, problem, ideal, step: int):
        self.problem, self.ideal, self.step = problem, np.asarray(ideal, dtype=float), max(1, int(step))
        self.rows: list[dict] = []
        self.next = 1

    def record(self) -> None:
        ind = archive_indicators(self.problem.archive.F, self.problem.f_paper, self.ideal)
        self.rows.append({"evaluations": self.problem.n_evals, **ind})

    def after_batch(self) -> None:
        if self.problem.n_evals >= self.next:
            self.record()
            while self.next <= self.problem.n_evals:
                self.next = self.step if self.next == 1 else self.next + self.step


def _parents_kept(sampler):
    """``sampler`` (Optuna's ``NSGAIISampler``) with each generation's parents looked up once:
    Optuna 5.1 looks them up again for every trial it samples, among every trial of the study
    (``BaseGASampler.get_parent_population``), so a run's cost grew with the square of its
    trials (hours per engineering run of 318,250). What it samples does not change: the first
    lookup of a generation is Optuna's selection, in its order; every later one gives the same
    trials in the study's order (a completed trial does not change), which is their trial
    numbers' in Optuna's in-memory storage, so the kept list is the first one sorted by number.
    Kept per study and generation. Test:
    ``tests/test_compare.py::test_optuna_nsga2_with_its_parents_kept_asks_what_optunas_own_asks``.
    """
    own, kept = sampler.get_parent_population, {}

    def get_parent_population(study, generation: int):
        key = (study._study_id, generation)
        if key in kept:
            return kept[key]
        parents = own(study, generation)
        kept[key] = sorted(parents, key=lambda t: t.number)
        return parents

    sampler.get_parent_population = get_parent_population
    return sampler


def _run_optuna(problem, sampler, budget: int, batch: int, recorder: _Recorder):
    """Ask, evaluate (one batch) and tell until ``budget`` trials; returns the Optuna study."""
    import optuna
    from optuna.distributions import FloatDistribution

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = {f"x{k}": FloatDistribution(float(lo), float(hi)) for k, (lo, hi) in
             enumerate(zip(problem.xl, problem.xu))}  # fmt: skip
    study = optuna.create_study(directions=["minimize"] * problem.n_obj, sampler=sampler)
    while problem.n_evals < budget:
        trials = [study.ask(space) for _ in range(min(batch, budget - problem.n_evals))]
        X = np.array([[t.params[k] for k in space] for t in trials])
        F, G = problem.evaluate_fg(X)
        for t, f, g in zip(trials, problem.seen_by_algorithm(F), G):
            for k, v in enumerate(g):
                t.set_constraint(f"g{k + 1}", float(v))
            study.tell(t, [float(v) for v in f])
        recorder.after_batch()
    return study


def _run_jmetal(problem, seed: int, budget: int, recorder: _Recorder):
    """jMetalPy's NSGA-II on ``problem``, each generation one batch; returns the algorithm."""
    import logging

    from jmetal.algorithm.multiobjective.nsgaii import NSGAII
    from jmetal.core.problem import FloatProblem
    from jmetal.operator.crossover import SBXCrossover
    from jmetal.operator.mutation import PolynomialMutation
    from jmetal.util.comparator import DominanceWithConstraintsComparator
    from jmetal.util.evaluator import Evaluator
    from jmetal.util.termination_criterion import StoppingByEvaluations

    def evaluate(solutions) -> None:
        X = np.array([s.variables for s in solutions], dtype=float)
        F, G = problem.evaluate_fg(X)
        for s, f, g in zip(solutions, problem.seen_by_algorithm(F), G):
            s.objectives = [float(v) for v in f]
            s.constraints = [float(-v) for v in g]  # jMetalPy: negative is violated
        recorder.after_batch()

    class Mechanism(FloatProblem):
        def __init__(self):
            super().__init__()
            self.lower_bound = [float(v) for v in problem.xl]
            self.upper_bound = [float(v) for v in problem.xu]

        def number_of_objectives(self) -> int:
            return problem.n_obj

        def number_of_constraints(self) -> int:
            return problem.n_ieq_constr

        def evaluate(self, solution):
            evaluate([solution])
            return solution

        def name(self) -> str:
            return "double five-bar planting mechanism"

    class Batch(Evaluator):
        def evaluate(self, solution_list, _problem):
            evaluate(solution_list)
            return solution_list

    logging.getLogger("jmetal").setLevel(logging.WARNING)  # its DEBUG lines for every generation
    n_var = problem.n_var
    # one generator for the run, given to the operators too: jMetalPy 1.10's operators make an
    # unseeded generator of their own when built without one, and the algorithm hands its
    # generator only to operators that have none (``thread_rng_into_operators``), so theirs
    # stayed unseeded and two runs of one seed parted after the first generation
    rng = np.random.default_rng(seed)
    algorithm = NSGAII(
        problem=Mechanism(), population_size=JMETAL_POPULATION, offspring_population_size=JMETAL_POPULATION,
        mutation=PolynomialMutation(probability=1.0 / n_var, distribution_index=20.0, rng=rng),
        crossover=SBXCrossover(probability=0.9, distribution_index=20.0, rng=rng),
        termination_criterion=StoppingByEvaluations(max_evaluations=budget),
        population_evaluator=Batch(), rng=rng, dominance_comparator=DominanceWithConstraintsComparator(),
    )  # fmt: skip
    algorithm.run()
    return algorithm


def run_peer(cfg, algorithm: str, seed: int, budget: int, every: int, ideal):
    """One run of a peer: the run's problem, its history rows, a note and the library's own result
    (the Optuna study, the jMetalPy algorithm). Deterministic in ``seed``.

    The history is the archive's indicators every ``every`` generations (opt-tpe: every ``every``
    x 10 trials) and at the end.
    """
    problem = make_problem(cfg)
    if algorithm in ("opt-nsga2", "opt-tpe"):
        try:
            import optuna
        except ImportError as exc:  # the extra is not installed
            raise InputError(f"{algorithm} needs optuna: pip install '.[compare]' ({exc})") from exc
        if algorithm == "opt-nsga2":
            batch = OPTUNA_NSGA2_POPULATION
            sampler = _parents_kept(optuna.samplers.NSGAIISampler(population_size=batch, seed=seed))
        else:
            batch = 1
            sampler = optuna.samplers.TPESampler(multivariate=True, seed=seed)
        step = every * (OPTUNA_NSGA2_POPULATION if batch > 1 else TPE_RECORD_EVERY)
        recorder = _Recorder(problem, ideal, step)
        result = _run_optuna(problem, sampler, budget, batch, recorder)
        states = sorted({t.state.name for t in result.trials})
        infeasible = sum(any(v > 0 for v in t.constraints.values()) for t in result.trials)
        note = (f"optuna {optuna.__version__}: {len(result.trials)} trials ({', '.join(states)}),"
                f" {infeasible} infeasible")  # fmt: skip
    elif algorithm == "jmetal-nsga2":
        try:
            import jmetal  # noqa: F401
        except ImportError as exc:
            raise InputError(f"{algorithm} needs jmetalpy: pip install '.[compare]' ({exc})") from exc
        from importlib.metadata import version

        recorder = _Recorder(problem, ideal, every * JMETAL_POPULATION)
        result = _run_jmetal(problem, seed, budget, recorder)
        note = f"jmetalpy {version('jmetalpy')}"
    else:
        raise InputError(f"unknown peer {algorithm!r}")
    if not recorder.rows or recorder.rows[-1]["evaluations"] != problem.n_evals:
        recorder.record()
    return problem, recorder.rows, note, result
