"""The campaign: every (algorithm, seed) run as a Dask task, results as Parquet (``make pareto``).

Layout (generated, never committed)::

    data/pareto/algorithm=A/seed=S/front.parquet      final non-dominated feasible designs
    data/archive/algorithm=A/seed=S/archive.parquet   every non-dominated feasible design seen
    data/history/algorithm=A/seed=S/history.parquet   convergence per recorded generation
    data/snapshots/algorithm=A/seed=S/snapshots.parquet  the front at each record (for IGD+)
    data/baseline/goal_attainment.parquet             the paper's method, solved again
    data/recommended.parquet                          the recommended design and its reason

``pandas.read_parquet("data/pareto")`` gives one DataFrame of every run's front. Every file is
written to a temporary name and renamed. A run whose front file exists with the same
configuration hash is done and is not run again; a file of another configuration stops the
campaign with a message.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing as mp
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from . import __version__
from .config import Config, baseline_hash, config_hash, load_config, run_hash, validate_config  # noqa: F401
from .designs import DESIGN_COLUMNS, InputError, bounds_deg, to_core
from .files import read_meta, write_parquet
from .kernel import KERNEL_METRICS, evaluate_fg
from .metrics import Evaluation, evaluate
from .problem import dominates, paper_objectives
from .search import RunResult, hv_normalise
from .summary import F_COLS, columns

# ---------------------------------------------------------------- configuration
# load_config, validate_config, config_hash live in study.config (imported above).


def versions() -> dict[str, str]:
    import numba
    import pymoo

    return {
        "study": __version__, "pymoo": pymoo.__version__, "numpy": np.__version__,
        "numba": numba.__version__, "pandas": pd.__version__, "pyarrow": pa.__version__,
        "python": platform.python_version(),
    }  # fmt: skip


# ---------------------------------------------------------------- Parquet


def reference_row(cfg: Config) -> pd.Series:
    """Paper-x's columns at the configured operating point: the reference of
    ``beats_paper_everywhere``."""
    from .designs import named_design_deg

    ev = evaluate_rows(to_core(named_design_deg("paper-x"))[None, :], cfg)
    return pd.DataFrame(columns(ev, cfg.acceptance)).iloc[0]


def evaluate_rows(x: np.ndarray, cfg: Config) -> Evaluation:
    """The reference evaluation (``study.metrics.evaluate``) of N designs to store, with the
    model of ``cfg`` and the hole width from the compiled kernel.

    The hole width is about three quarters of the reference path's cost; the kernel computes
    the same quantity (tested against ``metrics.hole_width_max``) over
    ``cfg.acceptance.hole_depths``. With ``[goals] bands = "sampled"`` (which the kernel does
    not compute) the reference computes it too.
    """
    hole = None
    if cfg.goals.bands == "continuous":
        acc = np.empty((len(x), len(KERNEL_METRICS)))
        evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=acc)
        hole = acc[:, KERNEL_METRICS.index("hole_width_max")]
    return evaluate(
        x, **cfg.model, samples=cfg.samples, hole_depths=cfg.acceptance.hole_depths, hole_width=hole
    )


def design_frame(x: np.ndarray, cfg: Config, f_paper: np.ndarray, chunk: int = 256) -> pd.DataFrame:
    """Columns of N designs (core units): design, f, g, metrics, flags. Units in every name.

    Every value comes from the reference path with the model of ``cfg`` (``evaluate_rows``: the
    hole width from the kernel); the verdicts ``accepted`` (the limits of ``cfg.acceptance``),
    ``dominates_paper``, ``meets_all_goals`` and ``beats_paper_everywhere`` (better than paper-x
    in f1..f5 and no worse in each acceptance metric, ``study.fronts.no_worse_everywhere``), in
    chunks of ``chunk`` designs (they bound the (chunk, samples) complex arrays' memory; each
    design's values do not depend on the others in its chunk).
    """
    empty = len(x) == 0
    if empty:  # the same columns, no rows: evaluate one placeholder design and drop it
        x = to_core(bounds_deg()[0])[None, :]
    from .fronts import no_worse_everywhere

    paper = reference_row(cfg)
    parts = []
    for start in range(0, len(x), chunk):
        ev = evaluate_rows(x[start : start + chunk], cfg)
        df = pd.DataFrame(columns(ev, cfg.acceptance))
        df["dominates_paper"] = ev.assemblable & dominates(ev.f, f_paper)
        df["meets_all_goals"] = ev.assemblable & np.all(ev.f <= 0, axis=1)
        df["beats_paper_everywhere"] = df["dominates_paper"] & no_worse_everywhere(df, paper)
        parts.append(df)
    df = parts[0] if len(parts) == 1 else pd.concat(parts, ignore_index=True)
    return df.iloc[:0] if empty else df


# ---------------------------------------------------------------- paths


def run_dir(root: Path, kind: str, algorithm: str, seed: int) -> Path:
    return root / kind / f"algorithm={algorithm}" / f"seed={seed}"


def front_path(root: Path, algorithm: str, seed: int) -> Path:
    return run_dir(root, "pareto", algorithm, seed) / "front.parquet"


def done_runs(root: Path, cfg: Config) -> set[tuple[str, int]]:
    """Runs already finished with this configuration; stop on results of another one.

    A run is done when its front file (written last) is readable and carries the run hash of
    ``cfg`` for its algorithm (``study.config.run_hash``: the seeds are not part of it, so adding
    a seed keeps the finished runs). A front file that cannot be read (truncated, not Parquet) is
    named and its run is run again. A front of another configuration or model code stops the
    campaign: results are never mixed.
    """
    from .files import UnreadableResult

    done = set()
    for path in sorted((root / "pareto").glob("algorithm=*/seed=*/front.parquet")):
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

    from .search import run

    numba.set_num_threads(1)
    r = run(cfg, algorithm, seed)
    t, c = time.perf_counter(), time.process_time()
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    front, archive = design_frame(r.X, cfg, f_paper), design_frame(r.archive_X, cfg, f_paper)
    everywhere = design_frame(r.everywhere_X, cfg, f_paper)
    return TaskResult(r, front, archive, everywhere, time.perf_counter() - t, time.process_time() - c)


def store_run(root: Path, cfg: Config, task: TaskResult) -> dict:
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
    snaps = [
        pd.DataFrame(s, columns=[f"f{i + 1}" for i in range(5)]).assign(record=k)
        for k, s in enumerate(r.snapshots)
    ]
    snapshot_df = pd.concat(snaps, ignore_index=True) if snaps else pd.DataFrame()
    write_parquet(archive, run_dir(root, "archive", r.algorithm, r.seed) / "archive.parquet", meta)
    write_parquet(everywhere, run_dir(root, "everywhere", r.algorithm, r.seed) / "everywhere.parquet", meta)
    write_parquet(snapshot_df, run_dir(root, "snapshots", r.algorithm, r.seed) / "snapshots.parquet", meta)
    write_parquet(history, run_dir(root, "history", r.algorithm, r.seed) / "history.parquet", meta)
    write_parquet(front, front_path(root, r.algorithm, r.seed), meta)
    return meta


# ---------------------------------------------------------------- the campaign


def study_root(root: Path, study: str) -> Path:
    """Results folder of a study: the paper's problem in ``root`` itself (so
    ``pandas.read_parquet("data/pareto")`` stays the paper's), the others in ``root/STUDY``."""
    return root if study == "paper" else root / study


def run_campaign(
    cfg: Config,
    root: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> list[dict]:
    """Run every missing (study, algorithm, seed) of ``cfg`` through Dask, store each study under
    its folder (:func:`study_root`), derive each study's global front, and choose the recommended
    design from all studies.

    Holds the lock of every study's results folder (:func:`study.files.results_lock`) for the whole
    campaign: a second campaign on the same folder stops at once and names the holder.

    Parameters
    ----------
    scheduler : str or None
        Address of an existing Dask scheduler; None starts a local cluster on the loopback
        interface (no dashboard), sized to the machine, and stops it at the end.
    """
    from .files import results_lock

    studies = [cfg.for_study(s) for s in cfg["campaign"].get("studies", ["paper"])]
    with contextlib.ExitStack() as stack:
        for c in studies:
            stack.enter_context(results_lock(study_root(root, c.study)))
        tasks = []
        for c in studies:
            done = done_runs(study_root(root, c.study), c)
            a_s = [(a, s) for a in c["campaign"]["algorithms"] for s in c["campaign"]["seeds"]]
            tasks += [(c, a, s) for a, s in a_s if (a, s) not in done]
        paper = next((c for c in studies if c.study == "paper"), None)
        baseline = paper if paper is not None and not baseline_done(root, paper) else None
        metas = _run_tasks(tasks, root, scheduler, workers, progress, baseline) if tasks else []
        for c in studies:
            r = study_root(root, c.study)
            if c.study == "paper":
                ensure_baseline(c, r)
            if any(m["study"] == c.study for m in metas) or not _up_to_date(c, r):
                finalise(c, r, config_hash(c), workers)
        if metas or not _recommended_up_to_date(studies, root):
            write_recommended(studies, root)
    return metas


def local_cluster(n_workers: int):
    """A Dask cluster on this machine for the study's tasks: ``n_workers`` processes of one
    thread each, on the loopback interface, no dashboard.

    The workers keep glibc's own memory settings. Dask starts its workers with
    ``MALLOC_TRIM_THRESHOLD_=65536``, which hands freed memory back to the system at once and
    fixes the allocator's mmap threshold: every large temporary array then costs fresh pages.
    Measured on one run's archive (13,629 stored rows, ``design_frame``): 4.5 s with glibc's
    defaults, 8.0 s (3.8 s of it system (OS) time) with Dask's setting.
    """
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        )  # fmt: skip


def _run_tasks(
    tasks: list, root: Path, scheduler, workers, progress, baseline: Config | None = None
) -> list[dict]:
    """Every (study config, algorithm, seed) as a Dask task, and the paper study's baseline when
    ``baseline`` (its configuration) is given; each result stored as it arrives."""
    from dask.distributed import Client, as_completed
    from tqdm import tqdm

    cluster = None
    if scheduler is None:
        n = workers or max(1, min(os.cpu_count() or 1, len(tasks)))
        cluster = local_cluster(n)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    metas = []
    try:
        futures = {
            client.submit(run_task, c, a, s, key=f"run-{c.study}-{a}-{s}-{run_hash(c, a)}", pure=False): c
            for c, a, s in tasks
        }
        if baseline is not None:  # last in the queue: it fills a worker's idle tail
            futures[client.submit(baseline_task, baseline, key=f"baseline-{baseline_hash(baseline)}",
                                  pure=False)] = baseline  # fmt: skip
        bar = tqdm(total=len(tasks), desc="runs", unit="run", disable=not progress)
        for fut in as_completed(futures):
            c = futures[fut]
            task = fut.result()
            if isinstance(task, pd.DataFrame):
                ensure_baseline(c, root, task)
                continue
            r = task.run
            metas.append(store_run(study_root(root, c.study), c, task))
            bar.update(1)
            bar.set_postfix_str(f"{c.study} {r.algorithm} seed {r.seed}: {r.wall_s:.0f}s")
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return metas


def _inputs_of_summary(cfg: Config, root: Path) -> list:
    """What a study's derived products (global front with its tolerance shares, IGD+) are
    computed from: the runs, the baseline, and the ``[robustness]`` check."""
    runs = sorted(done_runs(root, cfg))
    extra = [baseline_hash(cfg)] if cfg.study == "paper" else []
    return [[a, s, run_hash(cfg, a)] for a, s in runs] + extra + [dict(cfg["robustness"])]


def _meta_or_none(path: Path) -> dict | None:
    from .files import UnreadableResult

    try:
        return read_meta(path) if path.exists() else None
    except UnreadableResult:
        return None


def _up_to_date(cfg: Config, root: Path) -> bool:
    """True when a study's derived products exist and were made from exactly its stored runs:
    then a `make pareto` with nothing to run touches no file (and `make report` rebuilds nothing)."""
    meta = _meta_or_none(root / "front" / "front.parquet")
    return meta is not None and meta.get("inputs") == _inputs_of_summary(cfg, root)


def _recommended_up_to_date(studies: list[Config], root: Path) -> bool:
    meta = _meta_or_none(root / "recommended.parquet")
    inputs = [_meta_or_none(study_root(root, c.study) / "front" / "front.parquet") for c in studies]
    return meta is not None and None not in inputs and meta.get("inputs") == [m["inputs"] for m in inputs]


def baseline_path(root: Path) -> Path:
    return root / "baseline" / "goal_attainment.parquet"


def baseline_frame(cfg: Config) -> pd.DataFrame:
    """The paper's goal attainment solved again (``study.baseline``): its stored rows."""
    from .baseline import goal_attainment

    b = cfg["baseline"]
    results = goal_attainment(
        weights=b["weights"], maxiter=b["maxiter"], samples=cfg.samples,
        mechanism=cfg.mechanism, goals=cfg.goals,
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


def baseline_done(root: Path, cfg: Config) -> bool:
    """True when the stored baseline was made with this configuration's model and settings."""
    from .files import UnreadableResult

    path = baseline_path(root)
    try:
        return path.exists() and read_meta(path).get("config_hash") == baseline_hash(cfg)
    except UnreadableResult as exc:
        print(f"warning: {exc}; the baseline is computed again", file=sys.stderr)
        return False


def ensure_baseline(cfg: Config, root: Path, df: pd.DataFrame | None = None) -> pd.DataFrame:
    """The baseline's rows, stored once per configuration; ``df``: already computed (by a task)."""
    path = baseline_path(root)
    if df is None and baseline_done(root, cfg):
        return pd.read_parquet(path)
    if df is None:
        df = baseline_frame(cfg)
    write_parquet(
        df, path, {"config_hash": baseline_hash(cfg), "config": cfg.as_dict(), "versions": versions()}
    )
    return df


def finalise(cfg: Config, root: Path, chash: str, workers: int | None = None) -> dict:
    """A study's derived products: its global Pareto front (``front/front.parquet``, the counts
    in its metadata) and IGD+ of every history against it (on ``workers`` processes, default
    one per core). Returns the study's summary."""
    from .fronts import global_front

    archives = load_runs(root, "archive")
    front = with_tolerance_share(global_front(archives), cfg)
    everywhere = global_front(load_runs(root, "everywhere"))
    summary = {
        "study": cfg.study, "config_hash": chash, "inputs": _inputs_of_summary(cfg, root),
        "set": "global Pareto front: the non-dominated union of every run's archive",
        "runs": sorted({f"{a}/{s}" for a, s in zip(archives["algorithm"], archives["seed"])}),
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
        root / "everywhere_front" / "everywhere_front.parquet",
        {**summary, "config": cfg.as_dict()},
    )
    write_parquet(
        front, root / "front" / "front.parquet", {**summary, "config": cfg.as_dict(), "versions": versions()}
    )
    F_front = front[F_COLS].to_numpy()
    ideal, nadir = np.asarray(cfg["history"]["ideal"]), np.asarray(cfg["history"]["nadir"])
    paths = sorted((root / "history").glob("algorithm=*/seed=*/history.parquet"))
    reference = hv_normalise(F_front, ideal, nadir)
    jobs = [(path, root, reference, ideal, nadir) for path in paths]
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


def _history_igd_plus(path: Path, root: Path, reference: np.ndarray, ideal, nadir) -> None:
    """Add ``igd_plus`` (of each record's front against the study's global Pareto front,
    ``reference``, both normalised) to one run's history file."""
    from pymoo.indicators.igd_plus import IGDPlus

    from .files import read_table

    hist, hmeta = read_table(path), read_meta(path)
    snap = read_table(run_dir(root, "snapshots", hmeta["algorithm"], hmeta["seed"]) / "snapshots.parquet")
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
    within the tolerances that stay accepted (``study.sensitivity.tolerance_share``); NaN for the
    others."""
    from .decide import default_rule
    from .sensitivity import tolerance_share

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


def load_front(root: Path) -> pd.DataFrame:
    """A study's global Pareto front (``front/``); a missing or damaged file is named."""
    from .files import read_table

    return read_table(root / "front")


#: the headline counts of a study, from its global front
COUNTS = ("runs", "archive_rows", "front_designs", "dominating_paper", "meeting_all_goals")


def write_recommended(studies: list[Config], root: Path) -> dict:
    """The recommended design, chosen from the global fronts of all studies
    (``study.decide.recommend``), written to ``root/recommended.parquet`` with every study's
    counts and the reason in its metadata."""
    from .decide import default_recommendation

    fronts, metas = [], []
    for c in studies:
        r = study_root(root, c.study)
        fronts.append(load_front(r).assign(study=c.study))
        metas.append(read_meta(r / "front" / "front.parquet"))
    rec = default_recommendation(pd.concat(fronts, ignore_index=True), studies[0])
    paper = next((m for m in metas if m["study"] == "paper"), metas[0])
    summary = {
        **{k: paper[k] for k in COUNTS},
        "counted_set": f"the {paper['study']} study's global Pareto front (the non-dominated union of its"
        " runs' archives)",
        "studies": {m["study"]: {k: v for k, v in m.items() if k not in ("config", "versions", "inputs")}
                    for m in metas},
        "inputs": [m["inputs"] for m in metas],
        "recommended": rec["reason"], "recommended_study": str(rec["row"]["study"].iloc[0]),
    }  # fmt: skip
    write_parquet(rec["row"], root / "recommended.parquet", {**summary, "config": studies[0].as_dict(),
                                                              "versions": versions()})  # fmt: skip
    return summary


def load_runs(root: Path, kind: str) -> pd.DataFrame:
    """Every run's file of one kind (``pareto``, ``archive``, ``history``) as one DataFrame, with
    ``algorithm`` (str) and ``seed`` (int) from the partition folders; a damaged file is named."""
    from .files import read_table

    df = read_table(root / kind)
    df["algorithm"] = df["algorithm"].astype(str)
    df["seed"] = df["seed"].astype(int)
    return df


def load_fronts(root: Path) -> pd.DataFrame:
    """Every run's final front as one DataFrame (``algorithm`` and ``seed`` from the partitions)."""
    return load_runs(root, "pareto")
