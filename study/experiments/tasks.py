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
    """
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        )  # fmt: skip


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
