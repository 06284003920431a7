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

import hashlib
import json
import logging
import os
import platform
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from . import __version__
from .designs import InputError, bounds_deg, data_dir, to_core
from .files import read_meta, write_parquet
from .metrics import evaluate
from .problem import dominates, nondominated, paper_objectives
from .search import ALGORITHMS, VARIANTS, RunResult, hv_normalise
from .summary import columns

# ---------------------------------------------------------------- configuration


def load_config(path: str | os.PathLike | None = None) -> dict:
    """Read and validate the study configuration (``data/study.toml`` by default)."""
    path = Path(path) if path else data_dir() / "study.toml"
    try:
        with open(path, "rb") as fh:
            cfg = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"configuration file {str(path)!r} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"configuration file {str(path)!r} is not valid TOML: {exc}") from None
    validate_config(cfg)
    return cfg


def validate_config(cfg: dict) -> None:
    """Raise InputError naming the first bad setting, before any run starts."""
    from pymoo.util.ref_dirs import get_reference_directions

    def need(section, key):
        try:
            return cfg[section][key]
        except KeyError:
            raise InputError(f"configuration: missing [{section}] {key}") from None

    algorithms = need("campaign", "algorithms")
    for a in algorithms:
        if a not in ALGORITHMS:
            raise InputError(f"configuration: unknown algorithm {a!r}; known: {', '.join(ALGORITHMS)}")
    seeds = need("campaign", "seeds")
    if not seeds or any(not isinstance(s, int) or s < 0 for s in seeds):
        raise InputError(f"configuration: seeds must be non-negative integers, got {seeds!r}")
    for section in [*algorithms, "hybrid"]:
        for key in ("pop_size", "n_gen"):
            v = need(section, key)
            if not isinstance(v, int) or v < (1 if key == "pop_size" else 0):
                raise InputError(f"configuration: [{section}] {key} = {v!r} must be a non-negative integer")
    for a in algorithms:
        variant = cfg[a].get("variant", "plain")
        if variant not in VARIANTS:
            raise InputError(f"configuration: [{a}] variant = {variant!r}; known: {', '.join(VARIANTS)}")
    n_points = 1 + ("beyond_paper" in cfg["campaign"])
    for key in ("aspiration", "beyond_paper"):
        if key in cfg["campaign"] and len(cfg["campaign"][key]) != 5:
            raise InputError(f"configuration: [campaign] {key} needs 5 values (f1..f5)")
    if "nsga3" in algorithms:
        c = cfg["nsga3"]
        n_dirs = len(get_reference_directions("das-dennis", 5, n_partitions=need("nsga3", "n_partitions")))
        if c.get("variant", "plain") == "reference-point":
            expected = n_points * n_dirs + 5
            if c["pop_size"] != expected:
                raise InputError(
                    f"configuration: [nsga3] pop_size = {c['pop_size']}, but R-NSGA-III with"
                    f" {n_points} reference points x {n_dirs} directions + 5 has {expected}"
                )
        elif c["pop_size"] < n_dirs:
            raise InputError(
                f"configuration: [nsga3] pop_size = {c['pop_size']} is smaller than its"
                f" {n_dirs} reference directions"
            )
    if need("history", "every") < 1:
        raise InputError(f"configuration: [history] every = {cfg['history']['every']!r} must be >= 1")
    ideal, nadir = np.asarray(need("history", "ideal")), np.asarray(need("history", "nadir"))
    if ideal.shape != (5,) or nadir.shape != (5,) or np.any(nadir <= ideal):
        raise InputError("configuration: [history] ideal and nadir need 5 values each, nadir > ideal")
    if len(need("hybrid", "scales")) != 5 or min(cfg["hybrid"]["scales"]) <= 0:
        raise InputError(
            f"configuration: [hybrid] scales = {cfg['hybrid']['scales']!r} need 5 positive values"
        )
    compress = cfg["problem"].get("compress")
    if compress is not None and (len(compress) != 5 or min(compress) <= 0):
        raise InputError(f"configuration: [problem] compress = {compress!r} needs 5 positive values")
    samples = need("problem", "samples")
    if not isinstance(samples, int) or samples < 8:
        raise InputError(f"configuration: [problem] samples = {samples!r} must be an integer >= 8")
    lb, ub = bounds_deg()
    if np.any(lb > ub):
        k = int(np.argmax(lb > ub))
        raise InputError(f"bounds: lb > ub for variable {k + 1} ({lb[k]} > {ub[k]})")


#: the modules whose code defines a run's results: a change to any of them makes old results stale
MODEL_MODULES = ("kinematics.py", "metrics.py", "kernel.py", "problem.py", "search.py")


def config_hash(cfg: dict) -> str:
    """Short hash of what makes results comparable: the configuration, the bounds and the code
    of the model and the search (``MODEL_MODULES``)."""
    lb, ub = bounds_deg()
    here = Path(__file__).parent
    code = hashlib.sha256(b"".join((here / m).read_bytes() for m in MODEL_MODULES)).hexdigest()
    text = json.dumps({"cfg": cfg, "lb": lb.tolist(), "ub": ub.tolist(), "code": code}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def versions() -> dict[str, str]:
    import numba
    import pymoo

    return {
        "study": __version__, "pymoo": pymoo.__version__, "numpy": np.__version__,
        "numba": numba.__version__, "pandas": pd.__version__, "pyarrow": pa.__version__,
        "python": platform.python_version(),
    }  # fmt: skip


# ---------------------------------------------------------------- Parquet


def design_frame(x: np.ndarray, samples: int, f_paper: np.ndarray, chunk: int = 128) -> pd.DataFrame:
    """Columns of N designs (core units): design, f, g, metrics, flags. Units in every name.

    Every value comes from the reference path (``study.metrics.evaluate``), in chunks of
    ``chunk`` designs (they bound the (chunk, samples) complex arrays' memory; each design's
    values do not depend on the others in its chunk).
    """
    empty = len(x) == 0
    if empty:  # the same columns, no rows: evaluate one placeholder design and drop it
        x = to_core(bounds_deg()[0])[None, :]
    parts = []
    for start in range(0, len(x), chunk):
        ev = evaluate(x[start : start + chunk], samples=samples)
        df = pd.DataFrame(columns(ev))
        df["dominates_paper"] = ev.assemblable & dominates(ev.F, f_paper)
        df["meets_all_goals"] = ev.assemblable & np.all(ev.F <= 0, axis=1)
        parts.append(df)
    df = parts[0] if len(parts) == 1 else pd.concat(parts, ignore_index=True)
    return df.iloc[:0] if empty else df


# ---------------------------------------------------------------- paths


def run_dir(root: Path, kind: str, algorithm: str, seed: int) -> Path:
    return root / kind / f"algorithm={algorithm}" / f"seed={seed}"


def front_path(root: Path, algorithm: str, seed: int) -> Path:
    return run_dir(root, "pareto", algorithm, seed) / "front.parquet"


def done_runs(root: Path, cfg: dict, chash: str) -> set[tuple[str, int]]:
    """Runs already finished with this configuration; stop on results of another one."""
    done = set()
    for path in sorted((root / "pareto").glob("algorithm=*/seed=*/front.parquet")):
        meta = read_meta(path)
        if meta.get("config_hash") != chash:
            raise InputError(
                f"{path} was made with another configuration or model code (hash"
                f" {meta.get('config_hash')}, now {chash}); remove the old results (make clean)"
                " or pass --out DIR"
            )
        done.add((meta["algorithm"], int(meta["seed"])))
    return done


# ---------------------------------------------------------------- one task


@dataclass
class TaskResult:
    """What a Dask task sends back: the run and its stored rows, built on the worker."""

    run: RunResult
    front: pd.DataFrame  #: ``design_frame`` of the run's final front
    archive: pd.DataFrame  #: ``design_frame`` of the run's archive
    frames_s: float  #: wall time spent building the two frames [s]
    frames_cpu_s: float = 0.0  #: CPU time of the same [s]


def run_task(cfg: dict, algorithm: str, seed: int) -> TaskResult:
    """A Dask task: one run on one core (numba kept to one thread in the worker), and the
    Parquet rows of its front and archive, so that storage runs in parallel on the workers."""
    import numba

    from .search import run

    numba.set_num_threads(1)
    r = run(cfg, algorithm, seed)
    t, c = time.perf_counter(), time.process_time()
    samples = cfg["problem"]["samples"]
    f_paper = paper_objectives(samples)
    front, archive = design_frame(r.X, samples, f_paper), design_frame(r.archive_X, samples, f_paper)
    return TaskResult(r, front, archive, time.perf_counter() - t, time.process_time() - c)


def store_run(root: Path, cfg: dict, chash: str, task: TaskResult) -> dict:
    """Write a run's archive, history and front (the front last: it marks the run done)."""
    r, front, archive = task.run, task.front, task.archive
    f_paper = paper_objectives(cfg["problem"]["samples"])
    meta = {
        "algorithm": r.algorithm, "seed": r.seed, "config": cfg, "config_hash": chash,
        "versions": versions(), "evaluations": r.n_evals, "hybrid_evaluations": r.hybrid_evals,
        "wall_time_s": r.wall_s, "time_split_s": r.timings, "frames_time_s": task.frames_s,
        "frames_cpu_s": task.frames_cpu_s,
        "evaluations_to_first_dominating_paper": r.first_dominating,
        "evaluations_to_first_meeting_all_goals": r.first_meeting_goals,
        "front_size": len(front), "archive_size": len(archive),
        "front_dominating_paper": int(front["dominates_paper"].sum()),
        "front_meeting_all_goals": int(front["meets_all_goals"].sum()),
        "archive_dominating_paper": int(archive["dominates_paper"].sum()),
        "archive_meeting_all_goals": int(archive["meets_all_goals"].sum()),
        "paper_f": f_paper,
    }  # fmt: skip
    history = pd.DataFrame(r.history)
    snaps = [
        pd.DataFrame(s, columns=[f"f{i + 1}" for i in range(5)]).assign(record=k)
        for k, s in enumerate(r.snapshots)
    ]
    snapshot_df = pd.concat(snaps, ignore_index=True) if snaps else pd.DataFrame()
    write_parquet(archive, run_dir(root, "archive", r.algorithm, r.seed) / "archive.parquet", meta)
    write_parquet(snapshot_df, run_dir(root, "snapshots", r.algorithm, r.seed) / "snapshots.parquet", meta)
    write_parquet(history, run_dir(root, "history", r.algorithm, r.seed) / "history.parquet", meta)
    write_parquet(front, front_path(root, r.algorithm, r.seed), meta)
    return meta


# ---------------------------------------------------------------- the campaign


def run_campaign(
    cfg: dict,
    root: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> list[dict]:
    """Run every missing (algorithm, seed) of ``cfg`` through Dask and store them under ``root``.

    Parameters
    ----------
    scheduler : str or None
        Address of an existing Dask scheduler; None starts a local cluster on the loopback
        interface (no dashboard), sized to the machine, and stops it at the end.
    """
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    chash = config_hash(cfg)
    done = done_runs(root, cfg, chash)
    todo = [
        (a, s) for a in cfg["campaign"]["algorithms"] for s in cfg["campaign"]["seeds"] if (a, s) not in done
    ]
    metas = []
    if todo:
        cluster = None
        if scheduler is None:
            n = workers or max(1, min(os.cpu_count() or 1, len(todo)))
            cluster = LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None, silence_logs=logging.ERROR,
            )  # fmt: skip
            client = Client(cluster)
        else:
            client = Client(scheduler)
        try:
            futures = [
                client.submit(run_task, cfg, a, s, key=f"run-{a}-{s}-{chash}", pure=False) for a, s in todo
            ]
            if not baseline_done(root, chash):  # last in the queue: it fills a worker's idle tail
                futures.append(client.submit(baseline_task, cfg, key=f"baseline-{chash}", pure=False))
            bar = tqdm(total=len(todo), desc="runs", unit="run", disable=not progress)
            for fut in as_completed(futures):
                task = fut.result()
                if isinstance(task, pd.DataFrame):
                    ensure_baseline(cfg, root, chash, task)
                    continue
                r = task.run
                metas.append(store_run(root, cfg, chash, task))
                bar.update(1)
                bar.set_postfix_str(f"{r.algorithm} seed {r.seed}: {r.wall_s:.0f}s")
            bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    ensure_baseline(cfg, root, chash)
    finalise(cfg, root, chash)
    return metas


def baseline_path(root: Path) -> Path:
    return root / "baseline" / "goal_attainment.parquet"


def baseline_frame(cfg: dict) -> pd.DataFrame:
    """The paper's goal attainment solved again (``study.baseline``): its stored rows."""
    from .baseline import goal_attainment

    b = cfg["baseline"]
    samples = cfg["problem"]["samples"]
    results = goal_attainment(weights=b["weights"], maxiter=b["maxiter"], samples=samples)
    df = design_frame(np.array([r["x"] for r in results]), samples, paper_objectives(samples))
    for key in ("method", "attain_factor", "message", "evaluations"):
        df[key] = [r[key] for r in results]
    return df


def baseline_task(cfg: dict) -> pd.DataFrame:
    """A Dask task: :func:`baseline_frame` on one core (numba kept to one thread)."""
    import numba

    numba.set_num_threads(1)
    return baseline_frame(cfg)


def baseline_done(root: Path, chash: str) -> bool:
    path = baseline_path(root)
    return path.exists() and read_meta(path).get("config_hash") == chash


def ensure_baseline(cfg: dict, root: Path, chash: str, df: pd.DataFrame | None = None) -> pd.DataFrame:
    """The baseline's rows, stored once per config; ``df``: already computed (by a task)."""
    path = baseline_path(root)
    if baseline_done(root, chash):
        return pd.read_parquet(path)
    if df is None:
        df = baseline_frame(cfg)
    write_parquet(df, path, {"config_hash": chash, "config": cfg, "versions": versions()})
    return df


def finalise(cfg: dict, root: Path, chash: str) -> dict:
    """IGD+ against the union of all fronts; the recommended design; a campaign summary."""
    from pymoo.indicators.igd_plus import IGDPlus

    fronts = load_fronts(root)
    F_all = fronts[[f"f{i}" for i in range(1, 6)]].to_numpy()
    ideal, nadir = np.asarray(cfg["history"]["ideal"]), np.asarray(cfg["history"]["nadir"])
    union = F_all[nondominated(F_all)] if len(F_all) else F_all
    igd = IGDPlus(hv_normalise(union, ideal, nadir)) if len(union) else None
    for path in sorted((root / "history").glob("algorithm=*/seed=*/history.parquet")):
        hist = pd.read_parquet(path)
        meta = read_meta(path)
        snap_path = run_dir(root, "snapshots", meta["algorithm"], meta["seed"]) / "snapshots.parquet"
        snap = pd.read_parquet(snap_path)
        values = []
        for k in range(len(hist)):
            s = snap.loc[snap["record"] == k, [f"f{i}" for i in range(1, 6)]].to_numpy()
            values.append(float(igd(hv_normalise(s, ideal, nadir))) if igd is not None and len(s) else np.nan)
        hist["igd_plus"] = values
        write_parquet(hist, path, {**meta, "igd_plus_reference_size": int(len(union))})
    rec = recommend(fronts)
    n_runs = int(fronts.groupby(["algorithm", "seed"], observed=True).ngroups) if len(fronts) else 0
    summary = {"config_hash": chash, "runs": n_runs,
               "front_designs": int(len(fronts)),
               "dominating_paper": int(fronts["dominates_paper"].sum()) if len(fronts) else 0,
               "meeting_all_goals": int(fronts["meets_all_goals"].sum()) if len(fronts) else 0,
               "recommended": rec["reason"]}  # fmt: skip
    write_parquet(
        rec["row"], root / "recommended.parquet", {**summary, "config": cfg, "versions": versions()}
    )
    return summary


def load_fronts(root: Path) -> pd.DataFrame:
    """Every run's front as one DataFrame (``algorithm`` and ``seed`` from the partitions)."""
    df = pd.read_parquet(root / "pareto")
    df["algorithm"] = df["algorithm"].astype(str)
    df["seed"] = df["seed"].astype(int)
    return df


def recommend(fronts: pd.DataFrame) -> dict:
    """The recommended design of the combined front, with the reason it was picked.

    Rule: among the designs that meet all five goals (every f <= 0), the one with the best
    (smallest) achievement-scalarising value max_i f_i / s_i, s_i the spread of f_i over those
    designs (so each objective counts in its own range): the design that exceeds every goal by
    the largest common margin. If no design meets all goals, the same rule over all feasible
    front designs, said in the reason.
    """
    fcols = [f"f{i}" for i in range(1, 6)]
    pool = fronts[fronts["meets_all_goals"]] if fronts["meets_all_goals"].any() else fronts
    meets = bool(fronts["meets_all_goals"].any())
    F = pool[fcols].to_numpy()
    spread = np.ptp(F, axis=0) if len(F) > 1 else np.ones(5)
    spread = np.where(spread > 0, spread, 1.0)
    asf = np.max(F / spread, axis=1)
    k = int(np.argmin(asf))
    row = pool.iloc[[k]].copy()
    among = (
        f"among the {len(pool)} front designs that meet all five goals"
        if meets
        else f"no front design meets all five goals; among all {len(pool)} front designs"
    )
    reason = (
        f"{among}, the smallest achievement-scalarising value max_i f_i / s_i = {asf[k]:.4g}"
        " (s = spread of each f over them)"
    )
    row["asf"] = asf[k]
    row["reason"] = reason
    return {"row": row.reset_index(drop=True), "reason": reason}
