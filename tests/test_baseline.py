"""The paper's goal attainment solved again (study.search.baseline): one path whatever the BLAS
threads, since SLSQP's path from the unassemblable x0 is chaotic."""

import json
import os
import subprocess
import sys

import pytest

SCRIPT = """
import contextlib, json, sys
import study.search.baseline as b
if sys.argv[1] == "unguarded":
    b.threadpool_limits = lambda n: contextlib.nullcontext()
r = b.goal_attainment(maxiter=int(sys.argv[2]), samples=90)
print(json.dumps([[float(v) for v in d["x"]] + [d["attain_factor"], d["evaluations"]] for d in r]))
"""


def solve(threads: int, guard: str = "guarded", maxiter: int = 400) -> list:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": str(threads), "OMP_NUM_THREADS": str(threads)}
    p = subprocess.run([sys.executable, "-c", SCRIPT, guard, str(maxiter)], capture_output=True,
                       text=True, env=env, timeout=600)  # fmt: skip
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


@pytest.mark.slow
def test_the_baseline_does_not_depend_on_the_blas_threads():
    assert solve(1) == solve(2)


@pytest.mark.slow
def test_without_the_guard_the_blas_threads_move_it():
    """The control: the guard is what makes the two agree (else the test above could not fail)."""
    assert solve(1, "unguarded") != solve(2, "unguarded")
