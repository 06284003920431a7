"""The one Dask task loop of the experiments: a local cluster sized to the machine, tasks
submitted once, each result handed to the caller as it arrives.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Callable
from dataclasses import dataclass


def local_cluster(n_workers: int):
    """A Dask cluster on this machine for the study's tasks: ``n_workers`` processes of one
    thread each, spawned, on the loopback interface, no dashboard. Start it within
    :func:`worker_environment`, as :func:`run_tasks` does, for workers that compute alike on
    every CPU.

    The workers keep glibc's own memory settings. Dask starts its workers with
    ``MALLOC_TRIM_THRESHOLD_=65536``, which hands freed memory back to the system at once and
    fixes the allocator's mmap threshold: every large temporary array then costs fresh pages.
    Measured on one run's archive (13,629 stored rows, ``design_frame``): 4.5 s with glibc's
    defaults, 8.0 s (3.8 s of it system (OS) time) with Dask's setting.
    """
    import dask
    from dask.distributed import LocalCluster

    settings = {
        "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
        # a fresh interpreter reads worker_environment's variables as it imports numpy; a forked
        # worker would inherit this process's numpy, loops and all
        "distributed.worker.multiprocessing-method": "spawn",
    }
    with dask.config.set(settings):
        return LocalCluster(
            n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        )  # fmt: skip


#: OpenBLAS's kernels for the workers, by machine: OpenBLAS picks its kernels by the CPU as it
#: loads, and numpy's switch does not reach it; Nehalem's need SSE4.2, the level of numpy's own
#: x86-64 baseline, so every CPU numpy runs on has them
OPENBLAS_BASELINE = {"x86_64": "Nehalem", "AMD64": "Nehalem"}


def worker_env() -> dict[str, str]:
    """The environment of the task loop's workers: numpy's baseline loops alone (every
    CPU-specific target of the installed numpy build switched off, ``NPY_DISABLE_CPU_FEATURES``)
    and, on x86-64, OpenBLAS's Nehalem kernels (``OPENBLAS_CORETYPE``, :data:`OPENBLAS_BASELINE`),
    so that a task computes the same on every CPU of its architecture.

    numpy picks loops by the CPU at import: its sorts (a SIMD quicksort on AVX2 and AVX-512
    machines, which orders equal keys otherwise) and its power, exp and log (SIMD approximations
    on AVX-512). The study's own operators and survivals do not depend on them
    (``study.search.operators``), but pymoo's feasibility split, which every survival uses, and
    the comparison's peers do (docs/decisions.md, "Reproducibility"); pymoo's NSGA-III solves
    with LAPACK, and the baseline's SLSQP uses BLAS.
    """
    import platform

    import numpy as np

    simd = np.show_config(mode="dicts").get("SIMD Extensions", {})
    targets = [*simd.get("found", []), *simd.get("not found", [])]
    env = {"NPY_DISABLE_CPU_FEATURES": " ".join(targets)} if targets else {}
    core = OPENBLAS_BASELINE.get(platform.machine())
    return {**env, "OPENBLAS_CORETYPE": core} if core else env


@contextlib.contextmanager
def worker_environment():
    """This process's environment with :func:`worker_env` while a local cluster lives, put back
    as it was afterwards. A nanny spawns its worker, and spawns it again after a crash, with this
    process's environment, where a value already set wins over Dask's own pre-spawn settings: so
    the values are set here, for the cluster's whole life."""
    env = worker_env()
    before = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield env
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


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
    with contextlib.ExitStack() as stack:  # closed in reverse: the client, the cluster, the environment
        if scheduler is None:
            n = workers or max(1, min(os.cpu_count() or 1, len(tasks)))
            stack.enter_context(worker_environment())
            client = stack.enter_context(Client(stack.enter_context(local_cluster(n))))
        else:
            client = stack.enter_context(Client(scheduler))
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
