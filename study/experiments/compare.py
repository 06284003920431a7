"""Evidence for the method: every algorithm on an equal evaluation budget, several seeds (issue 12).

``python -m study compare`` / ``make compare`` runs, for each study of the configuration (the
paper's five-objective problem, and the constrained engineering study where the configuration has
one) and each seed of ``[compare] seeds``:

- ``default-nsga2``, ``default-nsga3``: the study's own method (``study.search.hybrid.run``: the
  goal-directed DE phase, then R-NSGA-II / R-NSGA-III on the asinh-compressed objectives), its
  generations scaled so that it spends the common budget with the study's own split between the
  two phases (:func:`default_settings`);
- ``lib-nsga2``, ``lib-nsga3``, ``lib-unsga3``, ``lib-agemoea2``, ``lib-ctaea``, ``lib-smsemoa``:
  pymoo's algorithms as they come (pymoo's default operators and population sizes; the
  reference-direction algorithms on the study's Das-Dennis set of ``[nsga3] n_partitions``), on
  the same compressed objectives, from a random initial population drawn from the seed, until
  ``("n_eval", budget)``;
- ``de-phase``: the DE phase of the default method alone, on the whole budget;
- ``goal-attainment``: the paper's method (``study.search.baseline``) with f4, f5 in rad as fgoalattain
  saw them, weights 0.2, SLSQP then COBYLA; seed 0 starts from x0, every other seed from a random
  design. It stops when its solvers converge (a local method: it does not use the budget).

Every evaluated design goes through ``study.search.problem.make_problem`` (the study's problem: counters,
archive, evaluations to the first design of each kind), so every algorithm is measured on its
archive (every non-dominated feasible design it evaluated) with ``study.search.indicators``. pymoo stops
at the end of the generation that reaches the budget: the ``evaluations`` column says what each
run spent (at most one population more than the budget).

This module makes the runs; what is computed over the stored runs (IGD+, the union's hypervolume,
the summary and the pairs' tests) is :mod:`study.experiments.compare_stats`'s, outside a stored
run's identity (``identity.COMPARE_CODE``), so that a change there re-runs nothing.

Layout (generated, never committed)::

    data/compare/runs.parquet             one row per run: study, algorithm, seed, evaluations,
                                          the indicators, the evaluations to the first design of
                                          each kind, wall time
    data/compare/summary.parquet          median and IQR per (study, algorithm), Mann-Whitney U
                                          p-value and Vargha-Delaney A against each default
    data/compare/history.parquet          the archive's indicators over each run (convergence)
    data/compare/archive/study=S/algorithm=A/seed=N/archive.parquet   each run's archive f1..f5
"""

from __future__ import annotations

import math
import time
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.config import (
    COMPARE_ABLATIONS,
    COMPARE_ALGORITHMS,
    COMPARE_AT_TPE_BUDGET,
    COMPARE_DEFAULTS,
    COMPARE_ENGINEERING_ONLY,
    COMPARE_PEERS,
    RULES,
    validate_compare,
)
from study.inputs.designs import named_design_deg
from study.model.records import F_COLS
from study.model.units import to_core
from study.results.layout import Layout
from study.search.problem import random_designs

#: the indicators of every run (study.search.indicators), in the table's order
INDICATOR_COLUMNS = (
    "hv_beyond_paper",
    "hv_beyond_goals",
    "hv_beyond_union_nadir",
    "igd_plus",
    "closest_to_goals",
    "n_dominating_paper",
    "n_meeting_all_goals",
    "n_accepted",
    "n_beats_paper_everywhere",
)
# ---------------------------------------------------------------- settings


@dataclass(frozen=True)
class CompareSettings:
    """What one comparison runs (from ``[compare]``, overridable on the command line).

    The defaults are data/study.toml's ``[compare]`` values (a test checks it), so that a
    configuration without ``[compare]`` (a table built in code) compares alike; ``de_share`` is
    the exception: None, the study's own split, where the shipped file states 0.6 (a comparison
    built in code keeps the campaign's split unless it says otherwise)."""

    seeds: tuple[int, ...] = tuple(range(1, 22))  #: the paper study's seeds [-]
    budget: int = 60_000  #: evaluations per run [-]
    algorithms: tuple[str, ...] = COMPARE_ALGORITHMS
    budgets: dict = field(default_factory=dict)  #: per-algorithm budgets that differ, with reason
    every: int = 5  #: record the archive's indicators every this many generations [-]
    goal_attainment_maxiter: int = 100
    studies: tuple[str, ...] = ("paper",)
    de_share: float | None = None  #: the default method's DE share of the budget (None: the study's)
    #: per study, a table that replaces ``budget`` and ``de_share`` (``[compare.engineering]``; a
    #: table without ``de_share`` gives the study's own split)
    per_study: dict = field(default_factory=dict)

    def budget_of(self, algorithm: str, study: str = "paper") -> int:
        """Evaluations of one run: the algorithm's own cap, else the study's, else ``budget``
        (``default-nsga2-tpe-budget`` has opt-tpe's)."""
        if algorithm == COMPARE_AT_TPE_BUDGET:
            algorithm = "opt-tpe"
        return int(self.budgets.get(algorithm, self.per_study.get(study, {}).get("budget", self.budget)))

    def seeds_of(self, study: str = "paper") -> tuple[int, ...]:
        """The seeds of one study: its table's ``seeds`` (``[compare.engineering] seeds``), else
        ``seeds``."""
        return tuple(self.per_study.get(study, {}).get("seeds", self.seeds))

    def de_share_of(self, study: str = "paper") -> float | None:
        return self.per_study[study].get("de_share") if study in self.per_study else self.de_share


def settings_from(cfg, **override) -> CompareSettings:
    """The comparison's settings: ``[compare]`` of the configuration, then ``override`` (not None)."""
    c = dict(cfg.settings.get("compare", {}))
    validate_compare(c)
    studies = c.get("studies", available_studies(cfg))
    default = {f.name: f.default for f in fields(CompareSettings) if f.default is not MISSING}
    s = {
        "seeds": tuple(c.get("seeds", default["seeds"])),
        "budget": int(c.get("budget", default["budget"])),
        "algorithms": tuple(c.get("algorithms", default["algorithms"])),
        "budgets": dict(c.get("budgets", {})),
        "every": int(c.get("every", default["every"])),
        "goal_attainment_maxiter": int(c.get("goal_attainment_maxiter", default["goal_attainment_maxiter"])),
        "studies": tuple(s for s in studies if s in available_studies(cfg)),
        "de_share": c.get("de_share", default["de_share"]),
        "per_study": {st: dict(c[st]) for st in ("paper", "engineering") if st in c},
    }
    for key in ("budget", "seeds"):  # --budget, --seeds: one for every study
        if override.get(key) is not None:
            s["per_study"] = {
                st: {k: v for k, v in t.items() if k != key} for st, t in s["per_study"].items()
            }
    for t in s["per_study"].values():
        if "seeds" in t:
            t["seeds"] = tuple(t["seeds"])
    s.update({k: v for k, v in override.items() if v is not None})
    if override.get("budget") is not None:  # a smaller --budget caps an algorithm's own budget too
        s["budgets"] = {a: min(int(b), s["budget"]) for a, b in s["budgets"].items()}
    rule = RULES["compare"]["budget"]  # --budget against [compare] budget's declaration
    if not rule.holds(s["budget"]):
        raise InputError(f"--budget = {s['budget']!r} {rule.why()}")
    return CompareSettings(**s)


def available_studies(cfg) -> list[str]:
    """The studies of the configuration: ``[campaign] studies`` (default ["paper"]) where the
    configuration knows studies (``Config.for_study``), else ["paper"]."""
    if not hasattr(cfg, "for_study"):
        return ["paper"]
    return cfg.campaign_studies


def study_config(cfg, study: str):
    """The configuration of one study (the paper's problem is ``cfg`` itself)."""
    if study == "paper":
        return cfg
    if not hasattr(cfg, "for_study"):
        raise InputError(f"study {study!r} is not defined by this configuration")
    return cfg.for_study(study)


def default_settings(cfg, algorithm: str, budget: int, de_share: float | None = None) -> tuple[dict, dict]:
    """The ``[hybrid]`` and ``[nsgaX]`` sections of the default method scaled to ``budget``.

    The engineering study's extra DE phases (``study.search.hybrid.extra_phases``) keep their shares of
    ``budget``. Of the rest, the first DE phase gets ``de_share`` (default: its share in the
    study's configuration, 0.78 for NSGA-II, 0.71 for NSGA-III) in whole DE generations of all
    directions, the NSGA generations the remainder (rounded up to whole generations). With the
    study's own budget (by default 115,000 evaluations for NSGA-II and 126,250 for NSGA-III in the
    paper study, 307,000 and 318,250 in the engineering study) and share nothing changes.
    """
    from study.search.hybrid import extra_evaluations, extra_phases
    from study.search.phases import hybrid_directions

    h, a = dict(cfg["hybrid"]), dict(cfg[algorithm])
    per_de_gen = len(hybrid_directions(cfg)) * h["pop_size"]
    de_evals, nsga_evals = per_de_gen * h["n_gen"], a["pop_size"] * a["n_gen"]
    # the engineering study's extra DE phases keep their shares of the budget too
    total = de_evals + nsga_evals + extra_evaluations(cfg)
    for key in extra_phases(cfg):
        h[key] = max(1, int(round(h[key] * budget / total)))
    budget -= extra_evaluations(cfg, h)
    share = de_evals / max(1, de_evals + nsga_evals) if de_share is None else de_share
    h["n_gen"] = max(1, int(round(share * budget / per_de_gen)))
    a["n_gen"] = max(1, math.ceil((budget - h["n_gen"] * per_de_gen) / a["pop_size"]))
    return h, a


# ---------------------------------------------------------------- one run


@dataclass
class CompareRun:
    """What one comparison run returns to the driver (arrays, no files)."""

    study: str
    algorithm: str
    seed: int
    budget: int
    evaluations: int
    archive_F: np.ndarray
    archive_X: np.ndarray
    history: pd.DataFrame
    first_dominating: int | None
    first_meeting_goals: int | None
    wall_s: float
    de_evaluations: int | None = None  #: evaluations of the DE phase (default runs)
    note: str = ""


def _lib_algorithm(name: str, cfg, rng: np.random.Generator):
    """A pymoo algorithm as it comes (defaults but the reference directions and the sampling),
    made the same on every machine as the study's own are (``study.search.operators.strict``)."""
    from pymoo.algorithms.moo.age2 import AGEMOEA2
    from pymoo.algorithms.moo.ctaea import CTAEA
    from pymoo.algorithms.moo.moead import MOEAD
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.algorithms.moo.nsga3 import NSGA3
    from pymoo.algorithms.moo.rvea import RVEA
    from pymoo.algorithms.moo.sms import SMSEMOA
    from pymoo.algorithms.moo.spea2 import SPEA2
    from pymoo.algorithms.moo.unsga3 import UNSGA3
    from pymoo.util.ref_dirs import get_reference_directions

    from study.search.operators import strict

    ref_dirs = get_reference_directions("das-dennis", 5, n_partitions=cfg["nsga3"]["n_partitions"])
    # pymoo's default population sizes: 100, or one per reference direction
    size = {a: len(ref_dirs) for a in ("lib-nsga3", "lib-ctaea", "lib-moead", "lib-rvea")}.get(name, 100)
    initial = random_designs(size, rng, cfg.bounds_core())
    make = {
        "lib-nsga2": lambda: NSGA2(sampling=initial),
        "lib-nsga3": lambda: NSGA3(ref_dirs=ref_dirs, sampling=initial),
        "lib-unsga3": lambda: UNSGA3(ref_dirs=ref_dirs, pop_size=100, sampling=initial),
        "lib-agemoea2": lambda: AGEMOEA2(sampling=initial),
        "lib-ctaea": lambda: CTAEA(ref_dirs=ref_dirs, sampling=initial),
        "lib-smsemoa": lambda: SMSEMOA(sampling=initial),
        "lib-moead": lambda: MOEAD(ref_dirs=ref_dirs, sampling=initial),
        "lib-rvea": lambda: RVEA(ref_dirs=ref_dirs, sampling=initial),
        "lib-spea2": lambda: SPEA2(sampling=initial),
    }
    return strict(make[name]())


#: lib-moead's penalty per unit of constraint violation. pymoo's MOEAD refuses a problem with
#: constraints ("This implementation of MOEAD does not support any constraints", an assertion
#: in its ``_setup``; the constraint-aware replacement is commented out there as "not tested
#: enough"). pymoo's remedy, the meta problem ``pymoo.constraints.as_penalty.
#: ConstraintsAsPenalty`` (F + penalty x CV, the constraints removed), fails in pymoo 0.6.2 with
#: more than one objective (it reshapes the (N,) violations to F's (N, 5)): :class:`_Penalised`
#: does the same sum. pymoo's default penalty, 0.1, is small against the compressed objectives'
#: spread (about 25 between the bounds): an infeasible design would beat feasible ones; 100
#: makes a violation of 0.25 outweigh the whole spread. The run's problem still sees g, so its
#: archive keeps feasible designs only. [-]
MOEAD_PENALTY = 100.0


def _penalised(problem, penalty: float):
    """``problem`` without constraints for pymoo: F seen + penalty x (sum of the positive g), as
    ``ConstraintsAsPenalty``; every evaluation goes through ``problem.evaluate_fg``."""
    from pymoo.core.problem import Problem

    class _Penalised(Problem):
        def __init__(self):
            super().__init__(n_var=problem.n_var, n_obj=problem.n_obj, n_ieq_constr=0,
                             xl=problem.xl, xu=problem.xu)  # fmt: skip

        def _evaluate(self, x, out, *args, **kwargs):
            F, G = problem.evaluate_fg(np.atleast_2d(x))
            cv = np.maximum(G, 0.0).sum(axis=1)
            out["F"] = problem.seen_by_algorithm(F) + penalty * cv[:, None]

    return _Penalised()


class _ArchiveHistory:
    """Records the archive's indicators every ``every`` generations (a pymoo callback)."""

    def __init__(self, problem, every: int, ideal: np.ndarray):
        from pymoo.core.callback import Callback

        self.problem, self.every, self.ideal = problem, every, ideal
        self.rows: list[dict] = []
        outer = self

        class _CB(Callback):
            def notify(self, algorithm):
                if algorithm.n_gen % outer.every == 0 or algorithm.n_gen == 1:
                    outer.record()

        self.callback = _CB()

    def record(self) -> None:
        from study.search.indicators import archive_indicators

        ind = archive_indicators(self.problem.archive.F, self.problem.f_paper, self.ideal)
        self.rows.append({"evaluations": self.problem.n_evals, **ind})


def run_one(cfg, study: str, algorithm: str, seed: int, settings: CompareSettings) -> CompareRun:
    """One comparison run, deterministic in ``seed`` (a Dask task: one core, one numba thread)."""
    import numba

    numba.set_num_threads(1)
    t0 = time.perf_counter()
    scfg = study_config(cfg, study)
    budget = settings.budget_of(algorithm, study)
    ideal = np.asarray(scfg["history"]["ideal"], dtype=float)
    if algorithm in (*COMPARE_DEFAULTS, "de-phase", COMPARE_AT_TPE_BUDGET, *COMPARE_ABLATIONS):
        run = _run_default(scfg, algorithm, seed, budget, settings.de_share_of(study))
    elif algorithm == "goal-attainment":
        run = _run_goal_attainment(scfg, seed, settings)
    elif algorithm in COMPARE_PEERS:
        run = _run_peer(scfg, algorithm, seed, budget, settings.every, ideal)
    else:
        run = _run_library(scfg, algorithm, seed, budget, settings.every, ideal)
    run.study, run.wall_s = study, time.perf_counter() - t0
    run.budget = 0 if algorithm == "goal-attainment" else budget  # a local method: no budget
    return run


def ablation_config(cfg, algorithm: str):
    """The configuration of the default method (NSGA-II) that ``algorithm`` runs: the study's own
    for the defaults, ``de-phase`` and ``default-nsga2-tpe-budget``; for an ablation variant the
    study's configuration with one part switched off by its own keys (no new code path):

    - ``abl-no-de``: no DE phase at all (``[hybrid] n_gen``, ``everywhere_n_gen`` and
      ``attainment_n_gen`` 0; the generations go to R-NSGA-II: :func:`_run_default`);
    - ``abl-no-refpoints``: ``[nsga2] variant = "plain"`` (NSGA-II after the DE phases);
    - ``abl-no-compress``: ``[problem] compress`` removed (the algorithms see f1..f5 as they are);
    - ``abl-no-everywhere``: ``[hybrid] everywhere_n_gen = 0``;
    - ``abl-no-attainment``: ``[hybrid] attainment_n_gen = 0``;
    - ``abl-random-start``: ``[hybrid] start_from_archive = false``.

    The budget stays: :func:`default_settings` shares it among the phases that remain.
    """
    hybrid, changes = dict(cfg["hybrid"]), {}
    if algorithm == "abl-no-de":
        hybrid.update(everywhere_n_gen=0, attainment_n_gen=0)
    elif algorithm == "abl-no-refpoints":
        changes["nsga2"] = {**cfg["nsga2"], "variant": "plain"}
    elif algorithm == "abl-no-compress":
        changes["problem"] = {k: v for k, v in cfg["problem"].items() if k != "compress"}
    elif algorithm == "abl-no-everywhere":
        hybrid["everywhere_n_gen"] = 0
    elif algorithm == "abl-no-attainment":
        hybrid["attainment_n_gen"] = 0
    elif algorithm == "abl-random-start":
        hybrid["start_from_archive"] = False
    if hybrid == dict(cfg["hybrid"]) and not changes:
        return cfg
    out = cfg.replace(hybrid=hybrid, **changes)
    if getattr(cfg, "study", None) is not None and hasattr(out, "for_study"):
        out = out.for_study(cfg.study)  # replace() rebuilds the paper's study
    return out


def _run_default(cfg, algorithm: str, seed: int, budget: int, de_share: float | None) -> CompareRun:
    from study.search.hybrid import run

    base = algorithm.removeprefix("default-") if algorithm in COMPARE_DEFAULTS else "nsga2"
    cfg = ablation_config(cfg, algorithm)
    h, a = default_settings(cfg, base, budget, de_share)
    if algorithm == "abl-no-de":  # the R-NSGA-II phase alone on the whole budget
        h["n_gen"] = 0
        a["n_gen"] = max(1, math.ceil(budget / a["pop_size"]))
    if algorithm == "de-phase":
        # the DE phase alone on the whole budget; the one NSGA generation left only evaluates the
        # DE phase's winners with random designs (the initial population), pop_size evaluations
        from study.search.hybrid import extra_evaluations
        from study.search.phases import hybrid_directions

        per_de_gen = len(hybrid_directions(cfg)) * h["pop_size"]
        # the engineering study's extra DE phases keep their (scaled) shares
        extra = extra_evaluations(cfg, h)
        h["n_gen"] = max(1, math.ceil((budget - a["pop_size"] - extra) / per_de_gen))
        a["n_gen"] = 1
    scaled = cfg.replace(hybrid=h, **{base: a})
    if getattr(cfg, "study", None) is not None and hasattr(scaled, "for_study"):
        scaled = scaled.for_study(cfg.study)  # replace() rebuilds the paper's study
    r = run(scaled, base, seed)
    hist = pd.DataFrame(r.archive_history)  # the archive's indicators, DE phase included
    return CompareRun(
        study="",
        algorithm=algorithm,
        seed=seed,
        budget=budget,
        evaluations=r.n_evals,
        archive_F=r.archive_F,
        archive_X=r.archive_X,
        history=hist,
        first_dominating=r.first_dominating,
        first_meeting_goals=r.first_meeting_goals,
        wall_s=r.wall_s,
        de_evaluations=r.hybrid_evals,
    )


def _run_library(cfg, algorithm: str, seed: int, budget: int, every: int, ideal) -> CompareRun:
    from pymoo.optimize import minimize

    from study.search.problem import make_problem

    problem = make_problem(cfg)
    alg = _lib_algorithm(algorithm, cfg, np.random.default_rng(seed))
    hist = _ArchiveHistory(problem, every, ideal)
    searched = problem
    if algorithm == "lib-moead":  # evaluations still go through ``problem`` (its archive, counters)
        searched = _penalised(problem, MOEAD_PENALTY)
    termination = ("n_eval", budget)
    if algorithm == "lib-rvea":  # RVEA turns n_eval into generations one short of the budget
        termination = ("n_gen", 1 + math.ceil((budget - alg.pop_size) / alg.n_offsprings))
    note = ""
    try:
        minimize(searched, alg, termination, seed=seed, callback=hist.callback)
    except ZeroDivisionError:
        # pymoo 0.6.2's AGE-MOEA-II survival divides by a front's zero curvature estimate
        # (upstream issue 751, open): the run ends there, its archive so far is its result
        if algorithm != "lib-agemoea2":
            raise
        note = (f"stopped by pymoo's AGE-MOEA-II survival (ZeroDivisionError, pymoo issue 751) after"
                f" {problem.n_evals} of {budget} evaluations")  # fmt: skip
    hist.record()
    return _finished(problem, algorithm, seed, budget, hist.rows, note)


def _run_peer(cfg, algorithm: str, seed: int, budget: int, every: int, ideal) -> CompareRun:
    from study.experiments.compare_peers import run_peer

    problem, rows, note, _ = run_peer(cfg, algorithm, seed, budget, every, ideal)
    return _finished(problem, algorithm, seed, budget, rows, note)


def _finished(problem, algorithm: str, seed: int, budget: int, rows, note: str = "") -> CompareRun:
    """The run of a library algorithm, a peer or goal attainment from its problem's archive and
    counters and its history (rows or a frame; its study and wall time set by the caller)."""
    return CompareRun(
        study="", algorithm=algorithm, seed=seed, budget=budget, evaluations=problem.n_evals,
        archive_F=problem.archive.F.copy(), archive_X=problem.archive.X.copy(), history=pd.DataFrame(rows),
        first_dominating=problem.first_dominating, first_meeting_goals=problem.first_meeting_goals,
        wall_s=0.0, note=note,
    )  # fmt: skip


def goal_attainment_start(seed: int, bounds=None) -> np.ndarray:
    """The start of a goal-attainment run: x0 for seed 0, else a random design from the seed
    within ``bounds`` (core units; default the paper's)."""
    if seed == 0:
        return to_core(named_design_deg("x0"))
    return random_designs(1, np.random.default_rng(seed), bounds)[0]


def _run_goal_attainment(cfg, seed: int, settings: CompareSettings) -> CompareRun:
    from study.model.metrics import DEG
    from study.search.baseline import goal_attainment
    from study.search.indicators import archive_indicators
    from study.search.problem import make_problem

    problem = make_problem(cfg)
    b = cfg.settings.get("baseline", {})
    scale = np.array([1.0, 1.0, 1.0, DEG, DEG])  # f4, f5 in rad, as fgoalattain saw theta10
    results = goal_attainment(
        weights=b.get("weights", (0.2,) * 5),
        maxiter=settings.goal_attainment_maxiter,
        samples=cfg.samples,
        mechanism=cfg.mechanism,
        goals=cfg.goals,
        objective_scale=scale,
        x0=goal_attainment_start(seed, cfg.bounds_core()),
        evaluate=problem.evaluate_fg,
        bounds=cfg.bounds_core(),
    )
    ideal = np.asarray(cfg["history"]["ideal"], dtype=float)
    hist = pd.DataFrame(
        [{"evaluations": problem.n_evals, **archive_indicators(problem.archive.F, problem.f_paper, ideal)}]
    )
    note = "; ".join(
        f"{r['method']}: gamma {r['attain_factor']:.3g}, {r['evaluations']} evals" for r in results
    )
    return _finished(problem, "goal-attainment", seed, 0, hist, note)


# ---------------------------------------------------------------- verdicts of the constrained study


def verdict_counts(cfg, X: np.ndarray, F: np.ndarray) -> dict[str, float]:
    """``n_accepted`` and ``n_beats_paper_everywhere`` of an archive, from the study's stored rows'
    verdicts (``study.results.rows.design_frame`` columns ``accepted`` and ``beats_paper_everywhere``);
    NaN for a verdict the rows do not carry (yet).

    Both are counted among the archive's designs that dominate paper-x or meet all five goals (the
    stored rows of whole archives, about 0.25 ms per design from the kernels, cost more than the
    comparison needs): exact for ``beats_paper_everywhere`` (it implies dominating paper-x), a
    count of the accepted designs of interest for ``accepted``.
    """
    from study.results.rows import design_frame
    from study.search.problem import dominates, paper_objectives

    names = {"n_accepted": "accepted", "n_beats_paper_everywhere": "beats_paper_everywhere"}
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    X = X[:, :14]  # the design; the settings of a grower's range (if any) are not judged here
    X = X[dominates(F, f_paper) | np.all(F <= 0, axis=1)] if len(X) else X
    columns = set(design_frame(X[:0], cfg, f_paper).columns)
    if not any(c in columns for c in names.values()):
        return {k: float("nan") for k in names}
    df = design_frame(X, cfg, f_paper) if len(X) else None
    return {
        k: (float("nan") if c not in columns else 0.0 if df is None else float(df[c].sum()))
        for k, c in names.items()
    }


def run_task(
    cfg, study: str, algorithm: str, seed: int, settings: CompareSettings
) -> tuple[dict, pd.DataFrame, np.ndarray]:
    """A Dask task: one run, its row of indicators (IGD+ still missing), history and archive F."""
    from study.search.indicators import archive_indicators, closest_to_goals

    r = run_one(cfg, study, algorithm, seed, settings)
    scfg = study_config(cfg, study)
    from study.search.problem import paper_objectives

    f_paper = paper_objectives(scfg.samples, scfg.mechanism, scfg.goals)
    ideal = np.asarray(scfg["history"]["ideal"], dtype=float)
    row = {
        "study": study,
        "algorithm": algorithm,
        "seed": seed,
        "evaluations": r.evaluations,
        "budget": r.budget,
        **archive_indicators(r.archive_F, f_paper, ideal),
        "closest_to_goals": closest_to_goals(r.archive_F, attainment_scales(scfg)),
        **verdict_counts(scfg, r.archive_X, r.archive_F),
        "evaluations_to_first_dominating_paper": r.first_dominating,
        "evaluations_to_first_meeting_all_goals": r.first_meeting_goals,
        "archive_size": len(r.archive_F),
        "wall_time_s": r.wall_s,
        "de_evaluations": r.de_evaluations,
        "note": r.note,
    }
    hist = r.history.assign(study=study, algorithm=algorithm, seed=seed)
    de_end = de_phase_end(hist, r.de_evaluations)
    row["hv_beyond_paper_de_end"] = de_end
    return row, hist, r.archive_F


def attainment_scales(cfg) -> np.ndarray:
    """The scales of the ``closest_to_goals`` indicator: ``[hybrid] attainment_scales`` (the
    engineering study's goal-attainment direction), else 10, 1, 10, 1, 1. [mm, mm, mm, deg, deg]"""
    return np.asarray(cfg["hybrid"].get("attainment_scales", [10.0, 1.0, 10.0, 1.0, 1.0]), dtype=float)


def de_phase_end(hist: pd.DataFrame, de_evaluations: int | None) -> float:
    """The archive's hv_beyond_paper at the end of the DE phase (its last record of phase "de", or
    the first record at or after the phase's last evaluation), NaN for a run without a DE phase."""
    if de_evaluations is None or "hv_beyond_paper" not in hist or not len(hist):
        return float("nan")
    if "phase" in hist and (hist["phase"] == "de").any():
        return float(hist.loc[hist["phase"] == "de", "hv_beyond_paper"].iloc[-1])
    after = hist[hist["evaluations"] >= de_evaluations]
    return float(after["hv_beyond_paper"].iloc[0]) if len(after) else float("nan")


# ---------------------------------------------------------------- the comparison


def tasks(settings: CompareSettings) -> list[tuple[str, str, int]]:
    """(study, algorithm, seed) of every run, slowest algorithms first (better packing on workers);
    the engineering study's own ablation variants only there (``COMPARE_ENGINEERING_ONLY``)."""
    order = {"lib-smsemoa": 0, "lib-agemoea2": 1, "opt-nsga2": 2, "lib-moead": 3}
    out = []
    for study in settings.studies:
        for a in sorted(settings.algorithms, key=lambda a: order.get(a, 9)):
            if a in COMPARE_ENGINEERING_ONLY and study != "engineering":
                continue
            seeds = settings.seeds_of(study)
            seeds = (0, *seeds) if a == "goal-attainment" else seeds
            out += [(study, a, s) for s in seeds]
    return out


def run_identity(cfg, settings: CompareSettings, study: str, algorithm: str) -> dict:
    """What makes a stored run of (study, algorithm) the one these settings would run: the
    configuration's hash (the model's and the search's code in it), the comparison's own code, the
    workers' environment, the run's budget and the settings it reads. A stored run with another
    identity is run again."""
    from study.results.identity import compare_code_digest, config_hash, worker_env

    return {
        "config_hash": config_hash(cfg),
        "compare_code": compare_code_digest(),
        "worker_env": worker_env(),
        "study": study,
        "algorithm": algorithm,
        "budget": settings.budget_of(algorithm, study),
        "every": settings.every,
        "de_share": settings.de_share_of(study),
        "goal_attainment_maxiter": settings.goal_attainment_maxiter,
    }


def _stored_run(path: Path, parts: tuple[Path, Path], identity: dict):
    """A run stored by an earlier (possibly killed) comparison at ``path`` with its ``parts``
    (``Layout.compare_run_parts``), if it has ``identity``: (row, history, archive F), else None."""
    from study.results.store import read_meta, read_table

    archive, history = parts
    if not (path.exists() and archive.exists() and history.exists()):
        return None
    try:
        if read_meta(path).get("identity") != identity:
            return None
        row = read_table(path).iloc[0].to_dict()
        row = {k: (None if not isinstance(v, str) and pd.isna(v) else v) for k, v in row.items()}
        return row, read_table(history), read_table(archive)[list(F_COLS)].to_numpy(dtype=float)
    except Exception:  # a damaged file of a killed run: run it again
        return None


def run_compare(
    cfg,
    root: Path,
    settings: CompareSettings,
    workers: int | None = None,
    progress: bool = True,
    log=None,
) -> dict:
    """Run every (study, algorithm, seed) of ``settings`` as Dask tasks; write ``root/compare``.

    Resumable: each run is written as it arrives (``Layout.compare_run``,
    its row, history and the archive's F beside it), so a killed comparison continues with the
    runs it lacks; a stored run whose identity (:func:`run_identity`) differs is run again.
    ``log`` (e.g. ``print``) gets the runs to do and the expected time before the start.

    The files (archives, history, summary, then ``runs.parquet``, which marks the comparison done)
    are written from one metadata dictionary built from every run: the function is long because
    it keeps that one dictionary beside the writes that share it.

    Returns
    -------
    dict
        The metadata written into every file: settings, configuration, versions, wall time.
    """
    import os

    from study.experiments.compare_stats import add_igd_plus, pairwise, statistics
    from study.experiments.compare_time import expected_seconds
    from study.experiments.tasks import Task, run_tasks
    from study.results.identity import config_hash
    from study.results.store import results_lock, versions, write_parquet
    from study.search.problem import paper_objectives

    layout = Layout(root)
    out = layout.compare
    t0 = time.perf_counter()
    results = []

    def collect(task: Task, result) -> str:
        row, hist, F = result
        results.append(result)
        path = layout.compare_run(row["study"], row["algorithm"], row["seed"])
        where = {"study": row["study"], "algorithm": row["algorithm"], "seed": row["seed"]}
        ident = {"identity": identities[(row["study"], row["algorithm"])], **where}
        archive, history = layout.compare_run_parts(row["study"], row["algorithm"], row["seed"])
        write_parquet(pd.DataFrame(F, columns=F_COLS), archive, where)
        write_parquet(hist, history, where)
        write_parquet(pd.DataFrame([row]), path, ident)  # last: marks the run done
        return f"{row['study']} {row['algorithm']} seed {row['seed']}: {row['wall_time_s']:.0f}s"

    with results_lock(out):
        # once, before any run: a file of the comparison's code edited while it runs must not
        # give the runs made before the edit the new code's identity
        identities = {(st, a): run_identity(cfg, settings, st, a) for st, a, _ in tasks(settings)}
        todo = []
        for st, a, s in tasks(settings):
            stored = _stored_run(layout.compare_run(st, a, s), layout.compare_run_parts(st, a, s),
                                 identities[(st, a)])  # fmt: skip
            if stored is None:
                todo.append((st, a, s))
            else:
                results.append(stored)
        n_workers = workers or max(1, min(os.cpu_count() or 1, len(todo) or 1))
        if log is not None:
            seconds, how = expected_seconds(cfg, settings, todo, n_workers, [r[0] for r in results])
            log(f"compare: {len(todo)} runs to do, {len(results)} stored; expected about"
                f" {seconds / 60:.0f} min on {n_workers} workers ({how})")  # fmt: skip
        jobs = [Task(run_task, (cfg, st, a, s, settings), f"compare-{st}-{a}-{s}") for st, a, s in todo]
        n = run_tasks(jobs, collect, workers=n_workers, progress=progress, desc="compare")
        results.sort(key=lambda r: (r[0]["study"], COMPARE_ALGORITHMS.index(r[0]["algorithm"]), r[0]["seed"]))
        runs = pd.DataFrame([r[0] for r in results])
        archives = {}
        for study in settings.studies:
            scfg = study_config(cfg, study)
            archives[study] = {
                "f_paper": paper_objectives(scfg.samples, scfg.mechanism, scfg.goals),
                "ideal": np.asarray(scfg["history"]["ideal"], dtype=float),
                "nadir": np.asarray(scfg["history"]["nadir"], dtype=float),
                "F": {},
            }
        for k, (row, _, F) in enumerate(results):
            archives[row["study"]]["F"][k] = F
        runs = add_igd_plus(runs, archives)
        summary = statistics(runs)
        pairs = pairwise(runs, COMPARE_DEFAULTS)
        meta = {
            "settings": {
                **settings.__dict__,
                "seeds": list(settings.seeds),
                "algorithms": list(settings.algorithms),
                "studies": list(settings.studies),
                "per_study": {
                    st: {k: list(v) if isinstance(v, tuple) else v for k, v in t.items()}
                    for st, t in settings.per_study.items()
                },  # fmt: skip
            },
            "config": cfg.as_dict(),
            "config_hash": config_hash(cfg),
            "versions": versions(),
            "wall_time_s": time.perf_counter() - t0,
            "workers": n,
            "runs_done_now": len(todo),
            "igd_plus_reference": "non-dominated union of every run's archive of the study, beyond paper-x",
            "igd_plus_reference_size": {s: archives[s].get("reference_size", 0) for s in archives},
            "union_nadir": {s: archives[s].get("union_nadir") for s in archives},
            "box": {
                s: {"reference": archives[s]["f_paper"].tolist(), "ideal": archives[s]["ideal"].tolist()}
                for s in archives
            },
        }
        for row, _, F in results:
            write_parquet(
                pd.DataFrame(F, columns=F_COLS),
                layout.compare_archive(row["study"], row["algorithm"], row["seed"]),
                {"study": row["study"], "algorithm": row["algorithm"], "seed": row["seed"]},
            )
        history = pd.concat([r[1] for r in results if len(r[1])], ignore_index=True)
        write_parquet(history, layout.compare_history, meta)
        write_parquet(summary, out / "summary.parquet", meta)
        write_parquet(pairs, out / "pairs.parquet", meta)
        meta["wall_time_s"] = time.perf_counter() - t0
        write_parquet(runs, out / "runs.parquet", meta)  # last: marks the comparison done
    return meta
