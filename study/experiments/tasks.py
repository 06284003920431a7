"""The one Dask task loop of the experiments: a local cluster sized to the machine, tasks
submitted once, each result handed to the caller as it arrives.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from dataclasses import dataclass


def local_cluster(n_workers: int):
    """A Dask cluster on this machine for the study's tasks: ``n_workers`` processes of one
    thread each, on the loopback interface, no dashboard.

    The workers keep glibc's own memory settings. Dask starts its workers with
    ``MALLOC_TRIM_THRESHOLD_=65536``, which hands freed memory back to the system at once and
    fixes the allocator's mmap threshold: every large temporary array then costs fresh pages.
    Measured on one run's archive (13,629 stored rows, ``design_frame``): 4.5 s with glibc's
    defaults, 8.0 s (3.8 s of it system (OS) time) with Dask's setting.

    The workers run numpy's baseline loops (:func:`numpy_baseline_env`), so that a run comes out
    the same on every CPU its numpy build runs on. The nannies set the variable in this process
    too as they spawn; it is put back as it was once the workers are up.
    """
    import dask
    from dask.distributed import LocalCluster

    spawn = "distributed.nanny.pre-spawn-environ."
    settings = {spawn + "MALLOC_TRIM_THRESHOLD_": None}
    settings.update({spawn + k: v for k, v in numpy_baseline_env().items()})
    before = {k: os.environ.get(k) for k in numpy_baseline_env()}
    try:
        with dask.config.set(settings):
            return LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None, silence_logs=logging.ERROR,
            )  # fmt: skip
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def numpy_baseline_env() -> dict[str, str]:
    """The environment in which numpy runs its baseline loops alone: every CPU-specific loop its
    build could dispatch to switched off (``NPY_DISABLE_CPU_FEATURES``; {} where it has none).

    numpy picks loops by the CPU at import: its sorts (a SIMD quicksort on AVX2 and AVX-512
    machines, which orders equal keys otherwise) and its power, exp and log (SIMD approximations
    on AVX-512). The study's own algorithms do not depend on them (``study.search.operators``),
    but the comparison's peers do, in many places (pymoo's MOEA/D, AGE-MOEA2, RVEA and NSGA-III,
    jMetalPy's NSGA-II: docs/decisions.md, "Reproducibility"). The baseline (X86_V2 on x86-64 for
    numpy 2.4's wheels) is the same code on every CPU of its architecture.
    """
    import numpy as np

    simd = np.show_config(mode="dicts").get("SIMD Extensions", {})
    targets = [*simd.get("found", []), *simd.get("not found", [])]
    return {"NPY_DISABLE_CPU_FEATURES": " ".join(targets)} if targets else {}


@dataclass(frozen=True)
class Task:
    """One unit of work for a worker: ``fn(*args)``, named by ``key`` (unique in one loop)."""

    fn: Callable
    args: tuple
    key: str


def run_tasks(
    tasks: list[Task],
    on_result: Callable[[Task, object], str | None],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    desc: str = "runs",
    counted: Callable[[Task], bool] = lambda task: True,
) -> int:
    """Run every task on Dask and hand each result to ``on_result`` as it arrives.

    Parameters
    ----------
    tasks : list of Task
        Submitted in this order (a task meant to fill a worker's idle tail goes last).
    on_result : callable
        ``on_result(task, result)``, called in the main process in the order the results
        arrive; returns the progress bar's note for that task (or None).
    scheduler : str or None
        Address of an existing Dask scheduler; None starts :func:`local_cluster` with
        ``workers`` processes (default: one per core, at most one per task) and stops it.
    counted : callable
        Which tasks the progress bar counts.

    Returns
    -------
    int
        The number of workers of the local cluster (0 with an external scheduler).
    """
    from dask.distributed import Client, as_completed
    from tqdm import tqdm

    if not tasks:
        return 0
    cluster, n = None, 0
    if scheduler is None:
        n = workers or max(1, min(os.cpu_count() or 1, len(tasks)))
        cluster = local_cluster(n)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = {client.submit(t.fn, *t.args, key=t.key, pure=False): t for t in tasks}
        bar = tqdm(total=sum(map(counted, tasks)), desc=desc, unit="run", disable=not progress)
        for fut in as_completed(futures):
            task = futures[fut]
            note = on_result(task, fut.result())
            if counted(task):
                bar.update(1)
            if note:
                bar.set_postfix_str(note)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return n
