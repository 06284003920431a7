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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.config import COMPARE_ALGORITHMS, COMPARE_DEFAULTS, validate_compare
from study.inputs.designs import named_design_deg
from study.model.records import F_COLS
from study.model.units import to_core
from study.results.layout import Layout
from study.search.problem import random_designs

#: the indicators of every run (study.search.indicators), in the table's order
INDICATOR_COLUMNS = (
    "hv_beyond_paper",
    "hv_beyond_goals",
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
    """What one comparison runs (from ``[compare]``, overridable on the command line)."""

    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    budget: int = 30_000  #: evaluations per run [-]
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
        """Evaluations of one run: the algorithm's own cap, else the study's, else ``budget``."""
        return int(self.budgets.get(algorithm, self.per_study.get(study, {}).get("budget", self.budget)))

    def de_share_of(self, study: str = "paper") -> float | None:
        return self.per_study[study].get("de_share") if study in self.per_study else self.de_share


def settings_from(cfg, **override) -> CompareSettings:
    """The comparison's settings: ``[compare]`` of the configuration, then ``override`` (not None)."""
    c = dict(cfg.settings.get("compare", {}))
    validate_compare(c)
    studies = c.get("studies", available_studies(cfg))
    s = {
        "seeds": tuple(c.get("seeds", CompareSettings.seeds)),
        "budget": int(c.get("budget", CompareSettings.budget)),
        "algorithms": tuple(c.get("algorithms", COMPARE_ALGORITHMS)),
        "budgets": dict(c.get("budgets", {})),
        "every": int(c.get("every", CompareSettings.every)),
        "goal_attainment_maxiter": int(
            c.get("goal_attainment_maxiter", CompareSettings.goal_attainment_maxiter)
        ),
        "studies": tuple(s for s in studies if s in available_studies(cfg)),
        "de_share": c.get("de_share"),
        "per_study": {st: dict(c[st]) for st in ("paper", "engineering") if st in c},
    }
    if override.get("budget") is not None:  # --budget: one budget for every study
        s["per_study"] = {
            st: {k: v for k, v in t.items() if k != "budget"} for st, t in s["per_study"].items()
        }
    s.update({k: v for k, v in override.items() if v is not None})
    if s["budget"] < 1:
        raise InputError(f"--budget {s['budget']} must be at least 1")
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
    from study.search.hybrid import extra_evaluations, extra_phases, hybrid_directions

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
    """A pymoo algorithm as it comes (defaults but the reference directions and the sampling)."""
    from pymoo.algorithms.moo.age2 import AGEMOEA2
    from pymoo.algorithms.moo.ctaea import CTAEA
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.algorithms.moo.nsga3 import NSGA3
    from pymoo.algorithms.moo.sms import SMSEMOA
    from pymoo.algorithms.moo.unsga3 import UNSGA3
    from pymoo.util.ref_dirs import get_reference_directions

    ref_dirs = get_reference_directions("das-dennis", 5, n_partitions=cfg["nsga3"]["n_partitions"])
    # pymoo's default population sizes: 100, or one per reference direction
    size = {"lib-nsga3": len(ref_dirs), "lib-ctaea": len(ref_dirs)}.get(name, 100)
    initial = random_designs(size, rng)
    make = {
        "lib-nsga2": lambda: NSGA2(sampling=initial),
        "lib-nsga3": lambda: NSGA3(ref_dirs=ref_dirs, sampling=initial),
        "lib-unsga3": lambda: UNSGA3(ref_dirs=ref_dirs, pop_size=100, sampling=initial),
        "lib-agemoea2": lambda: AGEMOEA2(sampling=initial),
        "lib-ctaea": lambda: CTAEA(ref_dirs=ref_dirs, sampling=initial),
        "lib-smsemoa": lambda: SMSEMOA(sampling=initial),
    }
    return make[name]()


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
    if algorithm in COMPARE_DEFAULTS or algorithm == "de-phase":
        run = _run_default(scfg, algorithm, seed, budget, settings.de_share_of(study))
    elif algorithm == "goal-attainment":
        run = _run_goal_attainment(scfg, seed, settings)
    else:
        run = _run_library(scfg, algorithm, seed, budget, settings.every, ideal)
    run.study, run.wall_s = study, time.perf_counter() - t0
    run.budget = 0 if algorithm == "goal-attainment" else budget  # a local method: no budget
    return run


def _run_default(cfg, algorithm: str, seed: int, budget: int, de_share: float | None) -> CompareRun:
    from study.search.hybrid import run

    base = algorithm.removeprefix("default-") if algorithm in COMPARE_DEFAULTS else "nsga2"
    h, a = default_settings(cfg, base, budget, de_share)
    if algorithm == "de-phase":
        # the DE phase alone on the whole budget; the one NSGA generation left only evaluates the
        # DE phase's winners with random designs (the initial population), pop_size evaluations
        from study.search.hybrid import extra_evaluations, hybrid_directions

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
    minimize(problem, alg, ("n_eval", budget), seed=seed, callback=hist.callback)
    hist.record()
    return CompareRun(
        study="",
        algorithm=algorithm,
        seed=seed,
        budget=budget,
        evaluations=problem.n_evals,
        archive_F=problem.archive.F.copy(),
        archive_X=problem.archive.X.copy(),
        history=pd.DataFrame(hist.rows),
        first_dominating=problem.first_dominating,
        first_meeting_goals=problem.first_meeting_goals,
        wall_s=0.0,
    )


def goal_attainment_start(seed: int) -> np.ndarray:
    """The start of a goal-attainment run: x0 for seed 0, else a random design from the seed."""
    if seed == 0:
        return to_core(named_design_deg("x0"))
    return random_designs(1, np.random.default_rng(seed))[0]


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
        x0=goal_attainment_start(seed),
        evaluate=problem.evaluate_fg,
    )
    ideal = np.asarray(cfg["history"]["ideal"], dtype=float)
    hist = pd.DataFrame(
        [{"evaluations": problem.n_evals, **archive_indicators(problem.archive.F, problem.f_paper, ideal)}]
    )
    note = "; ".join(
        f"{r['method']}: gamma {r['attain_factor']:.3g}, {r['evaluations']} evals" for r in results
    )
    return CompareRun(
        study="",
        algorithm="goal-attainment",
        seed=seed,
        budget=0,
        evaluations=problem.n_evals,
        archive_F=problem.archive.F.copy(),
        archive_X=problem.archive.X.copy(),
        history=hist,
        first_dominating=problem.first_dominating,
        first_meeting_goals=problem.first_meeting_goals,
        wall_s=0.0,
        note=note,
    )


# ---------------------------------------------------------------- verdicts of the constrained study


def verdict_counts(cfg, X: np.ndarray, F: np.ndarray) -> dict[str, float]:
    """``n_accepted`` and ``n_beats_paper_everywhere`` of an archive, from the study's stored rows'
    verdicts (``study.results.rows.design_frame`` columns ``accepted`` and ``beats_paper_everywhere``);
    NaN for a verdict the rows do not carry (yet).

    Both are counted among the archive's designs that dominate paper-x or meet all five goals (the
    reference path with the acceptance metrics takes about 6 ms per design, too slow for whole
    archives): exact for ``beats_paper_everywhere`` (it implies dominating paper-x), a count of
    the accepted designs of interest for ``accepted``.
    """
    from study.results.rows import design_frame
    from study.search.problem import dominates, paper_objectives

    names = {"n_accepted": "accepted", "n_beats_paper_everywhere": "beats_paper_everywhere"}
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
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


# ---------------------------------------------------------------- statistics


def vargha_delaney_a(x: np.ndarray, y: np.ndarray) -> float:
    """Vargha-Delaney A: the probability that a value of ``x`` exceeds one of ``y`` (ties count
    half). 0.5 no difference; 0.71 / 0.64 / 0.56 large / medium / small effects (Vargha and
    Delaney 2000). [-]"""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if not len(x) or not len(y):
        return float("nan")
    gt = (x[:, None] > y[None, :]).sum()
    eq = (x[:, None] == y[None, :]).sum()
    return float((gt + 0.5 * eq) / (len(x) * len(y)))


def statistics(
    runs: pd.DataFrame, indicators=("hv_beyond_paper", "hv_beyond_goals", "igd_plus", "closest_to_goals")
) -> pd.DataFrame:
    """Median, quartiles per (study, algorithm, indicator), and each algorithm against each default:
    Vargha-Delaney A (of the algorithm over the default; for IGD+ and closest_to_goals lower is
    better: A < 0.5 means the algorithm is better) and the two-sided Mann-Whitney U p-value
    (scipy)."""
    from scipy.stats import mannwhitneyu

    indicators = [i for i in indicators if i in runs]  # results written before an indicator existed
    rows = []
    for (study, algorithm), g in runs.groupby(["study", "algorithm"], sort=False):
        for ind in indicators:
            x = g[ind].to_numpy(dtype=float)
            x = x[np.isfinite(x)]
            row = {
                "study": study,
                "algorithm": algorithm,
                "indicator": ind,
                "runs": len(x),
                "median": np.median(x) if len(x) else np.nan,
                "q25": np.quantile(x, 0.25) if len(x) else np.nan,
                "q75": np.quantile(x, 0.75) if len(x) else np.nan,
            }
            for d in COMPARE_DEFAULTS:
                y = runs.loc[(runs["study"] == study) & (runs["algorithm"] == d), ind].to_numpy(dtype=float)
                y = y[np.isfinite(y)]
                key = d.replace("-", "_")
                row[f"a_vs_{key}"] = vargha_delaney_a(x, y)
                if len(x) and len(y) and algorithm != d:
                    same = np.all(x == x[0]) and np.all(y == x[0])
                    row[f"p_vs_{key}"] = (
                        1.0 if same else float(mannwhitneyu(x, y, alternative="two-sided").pvalue)
                    )
                else:
                    row[f"p_vs_{key}"] = np.nan
            rows.append(row)
    out = pd.DataFrame(rows)
    out["iqr"] = out["q75"] - out["q25"]
    return out


def add_igd_plus(runs: pd.DataFrame, archives: dict) -> pd.DataFrame:
    """IGD+ of every run against the non-dominated union of all runs' archives of its study, in
    the normalised box beyond paper-x (``study.search.indicators.igd_plus``)."""
    from study.search.indicators import igd_plus, igd_reference

    runs = runs.copy()
    runs["igd_plus"] = np.nan
    for study, g in runs.groupby("study"):
        f_paper, ideal = archives[study]["f_paper"], archives[study]["ideal"]
        union = np.vstack([archives[study]["F"][k] for k in g.index] or [np.empty((0, 5))])
        ref = igd_reference(union, f_paper, ideal)
        for k in g.index:
            runs.loc[k, "igd_plus"] = igd_plus(archives[study]["F"][k], ref, f_paper, ideal)
        archives[study]["reference_size"] = len(ref)
    return runs


# ---------------------------------------------------------------- the comparison


def tasks(settings: CompareSettings) -> list[tuple[str, str, int]]:
    """(study, algorithm, seed) of every run, slowest algorithms first (better packing on workers)."""
    order = {"lib-smsemoa": 0, "lib-agemoea2": 1}
    out = []
    for study in settings.studies:
        for a in sorted(settings.algorithms, key=lambda a: order.get(a, 2)):
            seeds = (0, *settings.seeds) if a == "goal-attainment" else settings.seeds
            out += [(study, a, s) for s in seeds]
    return out


def run_compare(
    cfg, root: Path, settings: CompareSettings, workers: int | None = None, progress: bool = True
) -> dict:
    """Run every (study, algorithm, seed) of ``settings`` as Dask tasks; write ``root/compare``.

    The files (archives, history, summary, then ``runs.parquet``, which marks the comparison done)
    are written from one metadata dictionary built from every run: the function is long because
    it keeps that one dictionary beside the writes that share it.

    Returns
    -------
    dict
        The metadata written into every file: settings, configuration, versions, wall time.
    """
    from study.experiments.tasks import Task, run_tasks
    from study.inputs.config import config_hash
    from study.results.store import results_lock, versions, write_parquet
    from study.search.problem import paper_objectives

    out = Layout(root).compare
    todo = tasks(settings)
    t0 = time.perf_counter()
    results = []

    def collect(task: Task, result) -> str:
        row = result[0]
        results.append(result)
        return f"{row['study']} {row['algorithm']} seed {row['seed']}: {row['wall_time_s']:.0f}s"

    with results_lock(out):
        jobs = [Task(run_task, (cfg, st, a, s, settings), f"compare-{st}-{a}-{s}") for st, a, s in todo]
        n = run_tasks(jobs, collect, workers=workers, progress=progress, desc="compare")
        results.sort(key=lambda r: (r[0]["study"], COMPARE_ALGORITHMS.index(r[0]["algorithm"]), r[0]["seed"]))
        runs = pd.DataFrame([r[0] for r in results])
        archives = {}
        for study in settings.studies:
            scfg = study_config(cfg, study)
            archives[study] = {
                "f_paper": paper_objectives(scfg.samples, scfg.mechanism, scfg.goals),
                "ideal": np.asarray(scfg["history"]["ideal"], dtype=float),
                "F": {},
            }
        for k, (row, _, F) in enumerate(results):
            archives[row["study"]]["F"][k] = F
        runs = add_igd_plus(runs, archives)
        summary = statistics(runs)
        meta = {
            "settings": {
                **settings.__dict__,
                "seeds": list(settings.seeds),
                "algorithms": list(settings.algorithms),
                "studies": list(settings.studies),
            },
            "config": cfg.as_dict(),
            "config_hash": config_hash(cfg),
            "versions": versions(),
            "wall_time_s": time.perf_counter() - t0,
            "workers": n,
            "igd_plus_reference": "non-dominated union of every run's archive of the study, beyond paper-x",
            "igd_plus_reference_size": {s: archives[s].get("reference_size", 0) for s in archives},
            "box": {
                s: {"reference": archives[s]["f_paper"].tolist(), "ideal": archives[s]["ideal"].tolist()}
                for s in archives
            },
        }
        for row, _, F in results:
            write_parquet(
                pd.DataFrame(F, columns=F_COLS),
                Layout(root).compare_archive(row["study"], row["algorithm"], row["seed"]),
                {"study": row["study"], "algorithm": row["algorithm"], "seed": row["seed"]},
            )
        history = pd.concat([r[1] for r in results if len(r[1])], ignore_index=True)
        write_parquet(history, out / "history.parquet", meta)
        write_parquet(summary, out / "summary.parquet", meta)
        meta["wall_time_s"] = time.perf_counter() - t0
        write_parquet(runs, out / "runs.parquet", meta)  # last: marks the comparison done
    return meta
