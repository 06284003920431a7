"""The one Dask task loop of the experiments: a local cluster sized to the machine, tasks
submitted once, each result handed to the caller as it arrives.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass


@contextlib.contextmanager
def local_cluster(n_workers: int):
    """A Dask cluster on this machine for the study's tasks, while the ``with`` block lasts:
    ``n_workers`` processes of one thread each, spawned, on the loopback interface, no dashboard,
    each computing in the environment :func:`~study.results.identity.worker_env` gives.

    That environment and the cluster's Dask settings hold in this process for the cluster's whole
    life and are put back afterwards: a nanny spawns its worker, and spawns it again after a
    crash, with this process's environment (where a value already set wins over Dask's own
    pre-spawn settings) and with the Dask settings of that moment. Spawned, not forked, so that a
    worker reads the variables as it imports numpy (a forked one would inherit this process's
    numpy, loops and all). ``NPY_ENABLE_CPU_FEATURES`` is unset meanwhile: numpy refuses to import
    with both it and ``NPY_DISABLE_CPU_FEATURES`` set.

    The workers keep glibc's own memory settings. Dask starts its workers with
    ``MALLOC_TRIM_THRESHOLD_=65536``, which hands freed memory back to the system at once and
    fixes the allocator's mmap threshold: every large temporary array then costs fresh pages.
    Measured on one run's archive (13,629 stored rows, ``design_frame``): 4.5 s with glibc's
    defaults, 8.0 s (3.8 s of it system (OS) time) with Dask's setting.
    """
    import dask
    from dask.distributed import LocalCluster

    env = worker_environ()
    settings = {
        "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
        "distributed.worker.multiprocessing-method": "spawn",
    }
    before = {k: os.environ.get(k) for k in env}
    try:
        _set_environ(env)
        with dask.config.set(settings), LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        ) as cluster:  # fmt: skip
            yield cluster
    finally:
        _set_environ(before)


def worker_environ() -> dict[str, str | None]:
    """What a process that computes as the task loop's workers do needs in its environment:
    :func:`~study.results.identity.worker_env`'s values, and ``NPY_ENABLE_CPU_FEATURES`` unset
    (None), which numpy refuses beside ``NPY_DISABLE_CPU_FEATURES``."""
    from study.results.identity import worker_env

    return {**worker_env(), "NPY_ENABLE_CPU_FEATURES": None}


def _set_environ(values: dict[str, str | None]) -> None:
    """This process's environment variables set to ``values`` (None: unset)."""
    for k, v in values.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


def unlike_workers(client) -> list[str]:
    """The workers of ``client``'s cluster whose environment is not
    :func:`~study.results.identity.worker_env`'s (a scheduler of the user's own, whose workers
    were started otherwise): their runs may differ from the local cluster's on another CPU."""
    from study.results.identity import worker_env

    want = worker_env()
    got = client.run(lambda: {k: os.environ.get(k) for k in want})
    return sorted(w for w, env in got.items() if env != want)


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
    n = 0
    with contextlib.ExitStack() as stack:  # closed in reverse: the client, then the cluster
        if scheduler is None:
            n = workers or max(1, min(os.cpu_count() or 1, len(tasks)))
            client = stack.enter_context(Client(stack.enter_context(local_cluster(n))))
        else:
            client = stack.enter_context(Client(scheduler))
            odd = unlike_workers(client)
            if odd:
                from study.results.identity import worker_env

                print(f"warning: {len(odd)} workers of {scheduler} do not run in the study's worker"
                      f" environment {worker_env()} (started otherwise): their runs may differ from"
                      " a local cluster's on another CPU", file=sys.stderr)  # fmt: skip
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
    return n
