"""How long a comparison's runs will take: the estimate ``python -m study compare`` prints
before it starts (``study.experiments.compare.run_compare``).

Apart from the comparison's code (``study.results.identity.COMPARE_CODE``), which is part of every
stored run's identity: a better estimate changes no run, so it must not make a resumed comparison
run its stored runs again.
"""

from __future__ import annotations

import time

import numpy as np

from study.search.problem import random_designs

#: a run's cost per evaluation over the model's bare cost on random designs (measured by
#: :func:`expected_seconds` as it starts), per study, for a run whose algorithm adds nothing of
#: note (:data:`OWN_COST_S`): the archive, the sorting, the DE phases. Measured 2026-12-24 (one run
#: of each at the comparison's budget, seed 1, one process on the 2-core machine, the workers'
#: environment; ``python -m study compare``'s first estimate had been the bare cost, 19 min for
#: runs that took over an hour): paper study 1.5 (de-phase) to 6.9 (abl-no-de), median 4.1 over
#: the study's method, its ablations and pymoo's NSGA-II, NSGA-III, U-NSGA-III and RVEA; the
#: engineering study 1.0 (default-nsga2) and 1.8 (lib-nsga2): there the designs a run evaluates
#: cost less than random ones (the bare cost measured 0.03 ms per design in the paper study, 0.08
#: ms in the engineering study, idle). [-]
RUN_OVERHEAD = {"paper": 4.0, "engineering": 1.5}

#: an algorithm's own cost per evaluation beyond such a run's, where it matters: Optuna's NSGA-II
#: sampler asks and tells one trial at a time, with its parents kept
#: (``compare_peers._parents_kept``): a 60,000-trial paper run took 64 s, 30,000 engineering
#: trials 28 s, idle, 2026-12-25, about 1 ms per trial against the model's 0.03..0.08 ms (without
#: the kept parents the cost grew with the trials: 117 s for those 30,000); pymoo's MOEA/D
#: evaluates one offspring per call (60,060-evaluation paper runs: median 58 s over 6 seeds at
#: nice 19 beside other jobs, 2026-12-25, about 1 ms per evaluation); Optuna's TPE samples each trial
#: from all told before it, and in the paper study, where more than half of the trials are
#: non-dominated in 5-D, its hypervolume subset selection grows with them: a 2,000-trial run took
#: 2,638 s (2,518 s of it in that selection) on the 2-core machine shared with two other jobs,
#: 2026-12-24, 1.3 s per trial on average at that budget (the cost per trial grows with the
#: trials: 7 ms over the first 100, about 3 s at 2,000); the engineering study's took 111 s
#: (median; most trials break a constraint). Measured as :data:`RUN_OVERHEAD` (per evaluation, the
#: paper study's and the engineering study's): pymoo's SMS-EMOA 5.0 and 0.76 ms (its hypervolume
#: contributions), SPEA2 0.74 and 0.19 ms, AGE-MOEA-II 0.49 and 0.27 ms, C-TAEA 0.42 and 0.17 ms
#: (their survivals grow with the non-dominated designs, many more in the paper study), jMetalPy's
#: NSGA-II 0.45 and 0.43 ms (a Python loop per solution, and its constrained-dominance ranking
#: over pairs); a plain run about 0.13 ms in both. An entry is one cost, or one per study [s]
OWN_COST_S = {
    "opt-nsga2": 0.001, "lib-moead": 0.001, "opt-tpe": {"paper": 1.3, "engineering": 0.055},
    "lib-smsemoa": {"paper": 0.0049, "engineering": 0.0006}, "lib-spea2": {"paper": 0.0006},
    "lib-agemoea2": {"paper": 0.00035, "engineering": 0.00015}, "lib-ctaea": {"paper": 0.0003},
    "jmetal-nsga2": 0.0003,
}  # fmt: skip


def own_cost_s(study: str, algorithm: str) -> float:
    """``algorithm``'s own cost per evaluation in ``study`` (:data:`OWN_COST_S`; 0 where not
    known). [s]"""
    cost = OWN_COST_S.get(algorithm, 0.0)
    return float(cost.get(study, 0.0) if isinstance(cost, dict) else cost)


def expected_seconds(cfg, settings, todo, workers: int, stored: list) -> tuple[float, str]:
    """A rough wall time of ``todo`` ((study, algorithm, seed) of ``settings``, a
    ``study.experiments.compare.CompareSettings``) on ``workers`` workers, and how it was
    estimated: seconds per evaluation of each (study, algorithm) from its stored runs where there
    are some; else the median of the study's stored runs of every algorithm; else the model's own
    cost measured now on 200 random designs times the study's :data:`RUN_OVERHEAD`; plus the
    algorithm's own where it is known (:func:`own_cost_s`). [s]"""
    from study.search.problem import make_problem

    per_eval, per_study = {}, {}
    for row in stored:
        if row.get("evaluations"):
            cost = row["wall_time_s"] / row["evaluations"]
            per_eval.setdefault((row["study"], row["algorithm"]), []).append(cost)
            per_study.setdefault(row["study"], []).append(cost)
    model = {}
    total, measured, alike = 0.0, 0, 0
    for study, algorithm, _ in todo:
        if (study, algorithm) in per_eval:
            cost = float(np.median(per_eval[(study, algorithm)]))
            measured += 1
        elif study in per_study:
            cost = float(np.median(per_study[study])) + own_cost_s(study, algorithm)
            alike += 1
        else:
            if study not in model:
                problem = make_problem(cfg.for_study(study))
                X = random_designs(200, np.random.default_rng(0))
                problem.evaluate_fg(X[:10])  # compiled
                t = time.perf_counter()
                problem.evaluate_fg(X)
                model[study] = (time.perf_counter() - t) / len(X)
            cost = model[study] * RUN_OVERHEAD.get(study, 1.0) + own_cost_s(study, algorithm)
        budget = settings.budget_of(algorithm, study) if algorithm != "goal-attainment" else 2_000
        total += cost * budget
    how = f"{measured} of {len(todo)} runs timed from stored runs of their algorithm"
    if alike:
        how += f", {alike} from the stored runs of their study"
    if model:
        costs = ", ".join(f"{s} {1e3 * c:.2f} ms" for s, c in model.items())
        how += f", the others from the model's cost ({costs} per design) and a typical run's overhead"
    return total / max(1, workers), how
