"""The campaign: every (study, algorithm, seed) run as a Dask task, results as Parquet
(``make pareto``), in the folders of ``study.results.layout``.

Every file is written to a temporary name and renamed. A run whose front file exists with the
same run hash is done and is not run again; a file of another configuration stops the campaign
with a message.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.experiments.spacing import ensure_spacing_study, spacing_rows
from study.experiments.tasks import Task, run_tasks
from study.inputs.config import Config
from study.model.records import F_COLS
from study.model.units import DESIGN_COLUMNS
from study.results.identity import baseline_hash, config_hash, recommendation_hash, run_hash
from study.results.layout import Layout, StudyFolder
from study.results.rows import design_frame
from study.results.store import UnreadableResult, read_meta, read_table, results_lock, versions, write_parquet
from study.search.hybrid import RunResult, hv_normalise
from study.search.problem import paper_objectives, range_problem


def done_runs(folder: StudyFolder, cfg: Config) -> set[tuple[str, int]]:
    """Runs already finished with this configuration; stop on results of another one.

    A run is done when its front file (written last) is readable and carries the run hash of
    ``cfg`` for its algorithm (``study.results.identity.run_hash``: the seeds are not part of it, so
    adding a seed keeps the finished runs). A front file that cannot be read (truncated, not
    Parquet) is named and its run is run again. A front of another configuration or model code
    stops the campaign: results are never mixed.
    """
    done = set()
    for path in folder.run_files("pareto"):
        try:
            meta = read_meta(path)
        except UnreadableResult as exc:
            print(f"warning: {exc}; that run is run again", file=sys.stderr)
            continue
        algorithm = meta.get("algorithm")
        expected = run_hash(cfg, algorithm) if algorithm in cfg.settings else None
        if meta.get("config_hash") != expected:
            raise InputError(
                f"{path} was made with another configuration or model code (hash"
                f" {meta.get('config_hash')}, now {expected}); remove the old results (make clean)"
                " or pass --out DIR"
            )
        done.add((algorithm, int(meta["seed"])))
    return done


# ---------------------------------------------------------------- one task


@dataclass
class TaskResult:
    """What a Dask task sends back: the run and its stored rows, built on the worker."""

    run: RunResult
    front: pd.DataFrame  #: ``design_frame`` of the run's final front
    archive: pd.DataFrame  #: ``design_frame`` of the run's archive
    everywhere: pd.DataFrame  #: ``design_frame`` of the designs beating paper-x everywhere
    frames_s: float  #: wall time spent building the two frames [s]
    frames_cpu_s: float = 0.0  #: CPU time of the same [s]


def run_task(cfg: Config, algorithm: str, seed: int) -> TaskResult:
    """A Dask task: one run on one core (numba kept to one thread in the worker), and the
    Parquet rows of its front and archive, so that storage runs in parallel on the workers."""
    import numba

    from study.search.hybrid import run

    numba.set_num_threads(1)
    r = run(cfg, algorithm, seed)
    t, c = time.perf_counter(), time.process_time()
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    served = range_problem(cfg)

    def rows(z: np.ndarray) -> pd.DataFrame:
        # the design's columns; with a grower's range, each other spacing's setting and verdicts too
        return design_frame(z, cfg, f_paper) if served is None else spacing_rows(served, z)

    front, archive, everywhere = rows(r.X), rows(r.archive_X), rows(r.everywhere_X)
    return TaskResult(r, front, archive, everywhere, time.perf_counter() - t, time.process_time() - c)


def store_run(folder: StudyFolder, cfg: Config, task: TaskResult) -> dict:
    """Write a run's archive, history and front (the front last: it marks the run done)."""
    r, front, archive, everywhere = task.run, task.front, task.archive, task.everywhere
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    meta = {
        "study": cfg.study, "algorithm": r.algorithm, "seed": r.seed, "config": cfg.as_dict(),
        "config_hash": run_hash(cfg, r.algorithm),
        "versions": versions(), "evaluations": r.n_evals, "hybrid_evaluations": r.hybrid_evals,
        "wall_time_s": r.wall_s, "time_split_s": r.timings, "frames_time_s": task.frames_s,
        "frames_cpu_s": task.frames_cpu_s,
        "evaluations_to_first_dominating_paper": r.first_dominating,
        "evaluations_to_first_meeting_all_goals": r.first_meeting_goals,
        "evaluations_to_first_beating_paper_everywhere": r.first_everywhere,
        "front_size": len(front), "archive_size": len(archive), "everywhere_size": len(everywhere),
        "archive_accepted": int(archive["accepted"].sum()),
        "front_dominating_paper": int(front["dominates_paper"].sum()),
        "front_meeting_all_goals": int(front["meets_all_goals"].sum()),
        "archive_dominating_paper": int(archive["dominates_paper"].sum()),
        "archive_meeting_all_goals": int(archive["meets_all_goals"].sum()),
        "paper_f": f_paper,
    }  # fmt: skip
    # convergence on the archive over the whole run: the DE phase's records, then the NSGA's
    de = pd.DataFrame(r.archive_history)
    de = de[de["phase"] != "nsga"] if "phase" in de else de
    history = pd.concat(
        [de.assign(phase="de"), pd.DataFrame(r.history).assign(phase="nsga")], ignore_index=True
    )
    snaps = [pd.DataFrame(s, columns=F_COLS).assign(record=k) for k, s in enumerate(r.snapshots)]
    snapshot_df = pd.concat(snaps, ignore_index=True) if snaps else pd.DataFrame()
    for kind, df in (("archive", archive), ("everywhere", everywhere), ("snapshots", snapshot_df),
                     ("history", history), ("pareto", front)):  # fmt: skip
        write_parquet(df, folder.run_file(kind, r.algorithm, r.seed), meta)
    return meta


# ---------------------------------------------------------------- the campaign


def run_campaign(
    cfg: Config,
    root: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> list[dict]:
    """Run every missing (study, algorithm, seed) of ``cfg`` through Dask, store each study under
    its folder (``Layout.study``), derive each study's global front, and choose the recommended
    design from all studies; then the multi-spacing study when ``[campaign] studies`` lists it
    and its stored results are missing or stale (``spacing.ensure_spacing_study``).

    Holds the lock of every study's results folder (:func:`study.results.store.results_lock`) for the whole
    campaign: a second campaign on the same folder stops at once and names the holder.

    Parameters
    ----------
    scheduler : str or None
        Address of an existing Dask scheduler; None starts a local cluster on the loopback
        interface (no dashboard), sized to the machine, and stops it at the end.
    """
    layout = Layout(root)
    studies = [cfg.for_study(s) for s in cfg.campaign_studies]
    with contextlib.ExitStack() as stack:
        for name in [c.study for c in studies] + (["spacing"] if cfg.runs_spacing_study else []):
            stack.enter_context(results_lock(layout.study(name).root))
        tasks = []
        for c in studies:
            done = done_runs(layout.study(c.study), c)
            a_s = [(a, s) for a in c["campaign"]["algorithms"] for s in c["campaign"]["seeds"]]
            tasks += [(c, a, s) for a, s in a_s if (a, s) not in done]
        paper = next((c for c in studies if c.study == "paper"), None)
        baseline = paper if paper is not None and not baseline_done(layout.study("paper"), paper) else None
        # the baseline in a worker even when it is the only task: the worker's environment is part
        # of its identity (its OpenBLAS kernels move SLSQP's end point)
        queued = tasks or baseline is not None
        metas = _run_tasks(tasks, layout, scheduler, workers, progress, baseline) if queued else []
        for c in studies:
            r = layout.study(c.study)
            if c.study == "paper":
                ensure_baseline(c, r)
            if any(m["study"] == c.study for m in metas) or not _up_to_date(c, r):
                finalise(c, r, config_hash(c), workers)
        if metas or not _recommended_up_to_date(studies, layout):
            write_recommended(studies, layout)
        if cfg.runs_spacing_study:
            ensure_spacing_study(cfg, root)
    return metas


def _run_tasks(
    tasks: list, layout: Layout, scheduler, workers, progress, baseline: Config | None = None
) -> list[dict]:
    """Every (study config, algorithm, seed) as a Dask task, and the paper study's baseline when
    ``baseline`` (its configuration) is given; each result stored as it arrives."""
    jobs = [Task(run_task, (c, a, s), f"run-{c.study}-{a}-{s}-{run_hash(c, a)}") for c, a, s in tasks]
    if baseline is not None:  # last in the queue: it fills a worker's idle tail
        jobs.append(Task(baseline_task, (baseline,), f"baseline-{baseline_hash(baseline)}"))
    metas = []

    def store(job: Task, result) -> str | None:
        c = job.args[0]
        if job.fn is baseline_task:
            ensure_baseline(c, layout.study("paper"), result)
            return None
        metas.append(store_run(layout.study(c.study), c, result))
        r = result.run
        return f"{c.study} {r.algorithm} seed {r.seed}: {r.wall_s:.0f}s"

    run_tasks(jobs, store, scheduler=scheduler, workers=workers, progress=progress,
              counted=lambda job: job.fn is not baseline_task)  # fmt: skip
    return metas


def _inputs_of_summary(cfg: Config, folder: StudyFolder) -> list:
    """What a study's derived products (global front with its tolerance shares, IGD+) are
    computed from: the runs, the baseline, and the ``[robustness]`` check."""
    runs = sorted(done_runs(folder, cfg))
    extra = [baseline_hash(cfg)] if cfg.study == "paper" else []
    return [[a, s, run_hash(cfg, a)] for a, s in runs] + extra + [dict(cfg["robustness"])]


def _meta_or_none(path: Path) -> dict | None:
    try:
        return read_meta(path) if path.exists() else None
    except UnreadableResult:
        return None


def _up_to_date(cfg: Config, folder: StudyFolder) -> bool:
    """True when a study's derived products exist and were made from exactly its stored runs:
    then a `make pareto` with nothing to run touches no file (and `make report` rebuilds nothing)."""
    meta = _meta_or_none(folder.front)
    return meta is not None and meta.get("inputs") == _inputs_of_summary(cfg, folder)


def _recommended_up_to_date(studies: list[Config], layout: Layout) -> bool:
    """Whether the stored recommendation was chosen from the stored fronts, with this
    configuration and this code (``identity.recommendation_hash``)."""
    meta = _meta_or_none(layout.recommended)
    inputs = [_meta_or_none(layout.study(c.study).front) for c in studies]
    return (meta is not None and None not in inputs and meta.get("inputs") == [m["inputs"] for m in inputs]
            and meta.get("recommendation_hash") == recommendation_hash(studies[0]))  # fmt: skip


def baseline_frame(cfg: Config) -> pd.DataFrame:
    """The paper's goal attainment solved again (``study.search.baseline``): its stored rows."""
    from study.search.baseline import goal_attainment

    b = cfg["baseline"]
    results = goal_attainment(
        weights=b["weights"], maxiter=b["maxiter"], samples=cfg.samples,
        mechanism=cfg.mechanism, goals=cfg.goals, bounds=cfg.bounds_core(),
    )  # fmt: skip
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    df = design_frame(np.array([r["x"] for r in results]), cfg, f_paper)
    for key in ("method", "attain_factor", "message", "evaluations"):
        df[key] = [r[key] for r in results]
    return df


def baseline_task(cfg: Config) -> pd.DataFrame:
    """A Dask task: :func:`baseline_frame` on one core (numba kept to one thread)."""
    import numba

    numba.set_num_threads(1)
    return baseline_frame(cfg)


def baseline_done(folder: StudyFolder, cfg: Config) -> bool:
    """True when the stored baseline was made with this configuration's model and settings."""
    path = folder.baseline
    try:
        return path.exists() and read_meta(path).get("config_hash") == baseline_hash(cfg)
    except UnreadableResult as exc:
        print(f"warning: {exc}; the baseline is computed again", file=sys.stderr)
        return False


def ensure_baseline(cfg: Config, folder: StudyFolder, df: pd.DataFrame | None = None) -> pd.DataFrame:
    """The baseline's rows, stored once per configuration; ``df``: already computed (by a task)."""
    path = folder.baseline
    if df is None and baseline_done(folder, cfg):
        return pd.read_parquet(path)
    if df is None:
        df = baseline_frame(cfg)
    write_parquet(
        df, path, {"config_hash": baseline_hash(cfg), "config": cfg.as_dict(), "versions": versions()}
    )
    return df


def finalise(cfg: Config, folder: StudyFolder, chash: str, workers: int | None = None) -> dict:
    """A study's derived products: its global Pareto front (``front/front.parquet``, the counts
    in its metadata) and IGD+ of every history against it (on ``workers`` processes, default
    one per core). Returns the study's summary."""
    from study.results.fronts import global_front

    archives = folder.load_runs("archive")
    front = with_tolerance_share(global_front(archives), cfg)
    everywhere = global_front(folder.load_runs("everywhere"))
    summary = {
        "study": cfg.study, "config_hash": chash, "inputs": _inputs_of_summary(cfg, folder),
        "set": "global Pareto front: the non-dominated union of every run's archive",
        # every stored run, an empty archive's too (from its partition folders)
        "runs": sorted({f"{p.parent.parent.name.split('=', 1)[1]}/{p.parent.name.split('=', 1)[1]}"
                        for p in folder.run_files("archive")}),  # fmt: skip
        "archive_rows": int(len(archives)),
        "front_designs": int(len(front)),
        "dominating_paper": int(front["dominates_paper"].sum()),
        "meeting_all_goals": int(front["meets_all_goals"].sum()),
        "accepted": int(front["accepted"].sum()),
        "beating_paper_everywhere": int(front["beats_paper_everywhere"].sum()),
        "everywhere_designs": int(len(everywhere)),
        "everywhere_set": "the non-dominated union of the runs' everywhere datasets",
        "everywhere_meeting_all_goals": int(everywhere["meets_all_goals"].sum()),
    }  # fmt: skip
    write_parquet(
        everywhere,
        folder.everywhere_front,
        {**summary, "config": cfg.as_dict()},
    )
    write_parquet(front, folder.front, {**summary, "config": cfg.as_dict(), "versions": versions()})
    F_front = front[F_COLS].to_numpy()
    ideal, nadir = np.asarray(cfg["history"]["ideal"]), np.asarray(cfg["history"]["nadir"])
    paths = folder.run_files("history")
    reference = hv_normalise(F_front, ideal, nadir)
    jobs = [(path, folder, reference, ideal, nadir) for path in paths]
    workers = min(len(jobs), workers or os.cpu_count() or 1)
    if workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        # IGD+ against a front of tens of thousands of designs is most of this step: one
        # process per worker, each run's history on its own (the results do not depend on it);
        # fresh interpreters (spawn), not forks of a process that ran Dask's and Arrow's threads
        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
            list(pool.map(_history_igd_plus, *zip(*jobs)))
    else:
        for job in jobs:
            _history_igd_plus(*job)
    return summary


def _history_igd_plus(path: Path, folder: StudyFolder, reference: np.ndarray, ideal, nadir) -> None:
    """Add ``igd_plus`` (of each record's front against the study's global Pareto front,
    ``reference``, both normalised) to one run's history file."""
    from pymoo.indicators.igd_plus import IGDPlus

    hist, hmeta = read_table(path), read_meta(path)
    snap = read_table(folder.run_file("snapshots", hmeta["algorithm"], hmeta["seed"]))
    igd = IGDPlus(reference) if len(reference) else None
    values = []
    for k in range(len(hist)):
        s = snap.loc[snap["record"] == k, F_COLS].to_numpy()
        values.append(float(igd(hv_normalise(s, ideal, nadir))) if igd is not None and len(s) else np.nan)
    hist["igd_plus"] = values
    write_parquet(hist, path, {**hmeta, "igd_plus_reference": "global Pareto front",
                               "igd_plus_reference_size": int(len(reference))})  # fmt: skip


def with_tolerance_share(front: pd.DataFrame, cfg: Config) -> pd.DataFrame:
    """The front with ``tolerance_share``: for its accepted designs (at most
    ``[robustness] max_designs``, those the default rule ranks first), the share of manufactured copies
    within the tolerances that stay accepted (``study.experiments.sensitivity.tolerance_share``); NaN for the
    others."""
    from study.experiments.sensitivity import tolerance_share
    from study.results.decide import default_rule

    front = front.copy()
    front["tolerance_share"] = np.nan
    acc = np.flatnonzero(front["accepted"].to_numpy()) if len(front) else np.zeros(0, dtype=int)
    most = int(cfg["robustness"]["max_designs"])
    if len(acc) > most:
        order = default_rule(cfg).do(front.iloc[acc][F_COLS].to_numpy(dtype=float)).order
        acc = acc[order[:most]]
    if len(acc):
        x_deg = front.iloc[acc][list(DESIGN_COLUMNS)].to_numpy(dtype=float)
        front.iloc[acc, front.columns.get_loc("tolerance_share")] = tolerance_share(x_deg, cfg)
    return front


#: the headline counts of a study, from its global front
COUNTS = ("runs", "archive_rows", "front_designs", "dominating_paper", "meeting_all_goals")


def write_recommended(studies: list[Config], layout: Layout) -> dict:
    """The recommended design as made, chosen from the global fronts of all studies
    (``study.experiments.manufacture.made_recommendation``: the rule of
    ``study.results.decide.recommend_over_studies``, which ``python -m study choose`` with no
    options calls too, then the first candidate that stays accepted and robust when rounded to
    the sheet's steps), written to ``root/recommended.parquet`` with every study's counts and the reason in
    its metadata."""
    from study.experiments.manufacture import made_recommendation

    rec = made_recommendation(layout.study_fronts([c.study for c in studies]), studies[0])
    metas = [read_meta(layout.study(c.study).front) for c in studies]
    paper = next((m for m in metas if m["study"] == "paper"), metas[0])
    summary = {
        **{k: paper[k] for k in COUNTS},
        "counted_set": f"the {paper['study']} study's global Pareto front (the non-dominated union of its"
        " runs' archives)",
        "studies": {m["study"]: {k: v for k, v in m.items() if k not in ("config", "versions", "inputs")}
                    for m in metas},
        "inputs": [m["inputs"] for m in metas],
        "recommended": rec["reason"], "recommended_study": str(rec["row"]["study"].iloc[0]),
        "recommendation_hash": recommendation_hash(studies[0]),
    }  # fmt: skip
    write_parquet(rec["row"], layout.recommended, {**summary, "config": studies[0].as_dict(),
                                                              "versions": versions()})  # fmt: skip
    return summary
