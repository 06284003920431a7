"""Reproducible by construction (issue 28 item 1): the same configuration and seeds give the same
archives whatever numba's cache holds, in whatever order the kernels were compiled and for
whatever CPU numba generates code; a difference of a few ulp in the model's values (another
machine's C library) does not become another archive."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import study.search.hybrid as hybrid
import study.search.problem as problem
from study.inputs.config import load_config
from study.search.problem import Archive, on_search_grid

TINY = Path(__file__).with_name("tiny_study.toml")
ROOT = Path(__file__).resolve().parents[1]


def test_svml_is_off():
    """numba would vectorise the loops' sin, cos ... through Intel's SVML where it is installed,
    with results that change with the vector width of the CPU it generates code for."""
    import numba

    import study  # noqa: F401 -- sets NUMBA_DISABLE_INTEL_SVML before numba reads it

    assert os.environ.get("NUMBA_DISABLE_INTEL_SVML") == "1" or not numba.config.USING_SVML
    assert not numba.config.USING_SVML


def _numpy_dispatch_off() -> dict:
    """The environment that turns off numpy's CPU dispatch above its baseline (the loops an older
    CPU would run), or {} where numpy dispatches nothing more on this machine."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # numpy 1
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    present = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    return {"NPY_DISABLE_CPU_FEATURES": " ".join(present)} if present else {}


SEEN = """
import hashlib, numpy as np
from study.model.compiled import compressed
F = np.random.default_rng(0).normal(0.0, 100.0, (20_000, 5)); c = np.array([5.0, 5.0, 5.0, 5.0, 10.0])
seen = compressed(F, c)
for a in (seen, compressed(seen, c, inverse=True)):
    print(hashlib.sha1(a.tobytes()).hexdigest())
"""


def test_what_the_algorithms_see_does_not_depend_on_numpys_cpu_dispatch():
    """numpy picks its transcendental loops by the CPU (AVX-512 machines get SIMD approximations):
    on an AVX-512 machine its arcsinh differs from the other loop in the last bit for some 8 % of
    the arguments, so what the algorithms saw depended on the CPU. The compression is the C
    library's asinh (``compiled.compressed``): the same bits with numpy's dispatch on and off
    (with ``np.arcsinh`` in SEEN this test fails on such a machine)."""
    F = np.random.default_rng(0).normal(0.0, 100.0, (20_000, 5))
    c = np.array([5.0, 5.0, 5.0, 5.0, 10.0])
    p = problem.MechanismProblem.__new__(problem.MechanismProblem)
    p.compress = c
    assert p.seen_by_algorithm(F).tobytes() == problem.compressed(F, c).tobytes()
    seen = problem.compressed(F, c)
    assert p.raw(seen).tobytes() == problem.compressed(seen, c, inverse=True).tobytes()
    assert problem.compressed(F[0], c).tobytes() == seen[0].tobytes()  # one design: its columns
    with pytest.raises(ValueError):
        problem.compressed(F[:, :3], c)  # a c per column, or one for all
    off = _numpy_dispatch_off()
    if not off:
        pytest.skip("numpy dispatches no loop above its baseline on this CPU: nothing to switch off")

    def hashes(extra):
        env = {**os.environ, "PYTHONPATH": str(ROOT), **extra}
        out = subprocess.run([sys.executable, "-c", SEEN], cwd=ROOT, timeout=600, check=True,
                             capture_output=True, text=True, env=env)  # fmt: skip
        return out.stdout.split()

    on, without = hashes({}), hashes(off)
    assert on == without


MADE = """
import hashlib, numpy as np
from pymoo.core.population import Population
from pymoo.core.problem import Problem
from study.search.de import de_trials
from study.model.compiled import power
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.rnsga2 import RNSGA2
from study.search.operators import PM, SBX, strict
rng = np.random.default_rng(0)
p = Problem(n_var=14, n_obj=2, xl=rng.uniform(-10, 0, 14), xu=rng.uniform(1, 10, 14))
X = rng.uniform(p.xl, p.xu, (200, 14))
sbx = SBX(eta=15, prob=0.9).do(p, Population.new(X=X), parents=np.arange(200).reshape(100, 2),
                              random_state=np.random.default_rng(1)).get("X")
pm = PM(eta=20, prob_var=0.5).do(p, Population.new(X=X), random_state=np.random.default_rng(2)).get("X")
de = de_trials(X.reshape(4, 50, 14), p.xl, p.xu, np.random.default_rng(3))
x = rng.uniform(0.0, 2.0, 100_000)
# R-NSGA-II's survival of 400 designs with many equal objective values (a coarse grid)
p5 = Problem(n_var=14, n_obj=5, xl=p.xl, xu=p.xu)
pop = Population.new(X=rng.random((400, 14)), F=np.round(4.0 * rng.random((400, 5))) / 4.0)
pop.set("CV", np.zeros((400, 1)))
alg = strict(RNSGA2(ref_points=np.array([[0.2] * 5, [0.6, 0.1, 0.5, 0.3, 0.2]]), epsilon=0.01, pop_size=100))
kept = alg.survival.do(p5, pop, n_survive=100, random_state=np.random.default_rng(4)).get("X")
# and NSGA-II's, with many equal crowding distances (the infinite ones of each front's extremes)
kept2 = strict(NSGA2()).survival.do(p5, pop, n_survive=100, random_state=np.random.default_rng(5)).get("X")
for a in (sbx, pm, de, power(x, 1.0 / 21.0), power(x, 21.0), kept, kept2):
    print(hashlib.sha1(np.ascontiguousarray(a).tobytes()).hexdigest())
"""


def test_the_designs_the_operators_make_do_not_depend_on_the_cpu(tmp_path):
    """SBX, polynomial mutation and the DE's trials draw with ``study.model.compiled.power``, and
    the survivals of R-NSGA-II and NSGA-II sort stably: the same bits and survivors with numpy's CPU
    dispatch off and with numba generating code for a generic CPU (no FMA, SSE2 only). With
    ``np.power`` in the operators, or pymoo's own survival, the first differs on an AVX-512
    machine; the second holds for any code without fused or vector-library arithmetic."""

    def hashes(extra):
        env = {**os.environ, "PYTHONPATH": str(ROOT), **extra}
        out = subprocess.run([sys.executable, "-c", MADE], cwd=ROOT, timeout=600, check=True,
                             capture_output=True, text=True, env=env)  # fmt: skip
        return out.stdout.split()

    here = hashes({})
    assert len(here) == 7
    assert hashes({"NUMBA_CPU_NAME": "generic", "NUMBA_CACHE_DIR": str(tmp_path)}) == here
    off = _numpy_dispatch_off()
    if off:  # on a CPU where numpy dispatches nothing above its baseline there is nothing to switch off
        assert hashes(off) == here


def _workers_loops_and_kernels():  # in a worker
    import numpy  # noqa: F401  (its OpenBLAS loaded)
    import scipy.linalg  # noqa: F401  (scipy's)
    import threadpoolctl
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    active = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    blas = [i for i in threadpoolctl.threadpool_info() if i["internal_api"] == "openblas"]
    return active, {i.get("architecture") for i in blas}


@pytest.mark.parametrize("parent", [
    # values of this process's own, which must not reach the workers (numpy refuses to import
    # with both of its variables set)
    {"NPY_DISABLE_CPU_FEATURES": "AVX512_ICL", "OPENBLAS_CORETYPE": "Haswell",
     "NPY_ENABLE_CPU_FEATURES": "X86_V3"},
    {"NPY_DISABLE_CPU_FEATURES": None, "OPENBLAS_CORETYPE": None, "NPY_ENABLE_CPU_FEATURES": None},
], ids=["set", "unset"])  # fmt: skip
def test_the_task_loops_workers_run_numpys_baseline_loops_and_openblass_baseline_kernels(monkeypatch, parent):
    """pymoo's feasibility split and the comparison's peers sort and raise to powers with numpy,
    and NSGA-III and the baseline call OpenBLAS (pymoo's MOEA/D, AGE-MOEA2, RVEA and NSGA-III and
    the ablation abl-no-de gave other archives with numpy's dispatch off, NSGA-III with another
    OpenBLAS kernel: decisions "Reproducibility"): every worker of the task loop runs numpy's
    baseline loops and, on x86-64, OpenBLAS's Nehalem kernels, whatever the CPU and whatever this
    process's environment says, and this process's environment is put back afterwards."""
    import platform

    from study.experiments.tasks import Task, run_tasks
    from study.results.identity import worker_env

    for k, v in parent.items():
        if v is None:
            monkeypatch.delenv(k, raising=False)
        else:
            monkeypatch.setenv(k, v)
    got = []
    task = Task(_workers_loops_and_kernels, (), "loops")
    run_tasks([task], lambda task, r: got.append(r), workers=1, progress=False)
    ((active, kernels),) = got
    assert active == []
    if platform.machine() in ("x86_64", "AMD64"):
        assert worker_env()["OPENBLAS_CORETYPE"] == "Nehalem" and kernels == {"Nehalem"}
    assert {k: os.environ.get(k) for k in parent} == parent


def test_a_scheduler_whose_workers_run_otherwise_is_named(capsys):
    """A cluster of the user's own whose workers were not started in the workers' environment
    computes with its CPU's loops: the task loop says so on stderr, and still runs the tasks."""
    from dask.distributed import LocalCluster

    from study.experiments.tasks import Task, run_tasks

    got = []
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        run_tasks([Task(abs, (-2,), "abs")], lambda task, r: got.append(r),
                  scheduler=cluster.scheduler_address, progress=False)  # fmt: skip
    assert got == [2]
    assert "warning: 1 workers of" in capsys.readouterr().err


def test_the_search_grid():
    F = np.array([[1.0 + 1e-12, -3.0000000004, np.nan, np.inf, 280.0 * (1 + 4e-16)]])
    G = np.array([[2e-13, -2e-13, 0.5 + 1e-15]])
    Fg, Gg = on_search_grid(F, G)
    np.testing.assert_array_equal(Fg, [[1.0, -3.0, np.nan, np.inf, 280.0]])
    np.testing.assert_array_equal(Gg, [[0.0, 0.0, 0.5]])
    assert F[0, 0] == 1.0 + 1e-12  # not in place
    np.testing.assert_array_equal(on_search_grid(F), Fg)


def test_the_archive_compares_on_the_grid_and_stores_the_values():
    """A design worse than another by last bits only is the same design to the archive: the first
    stays, with its unrounded values."""
    a = Archive()
    F = np.array([[1.0, 2.0, 3.0, 4.0, 5.0]])
    a.add(np.zeros((1, 14)), F, np.full((1, 4), -1.0))
    a.add(np.ones((1, 14)), F * (1 - 2e-16), np.full((1, 4), -1.0))  # "better" by an ulp
    a.add(np.full((1, 14), 2.0), F - [[0, 0, 0, 0, 1e-6]], np.full((1, 4), -1.0))  # better by 1e-6
    assert len(a) == 1 and a.X[0, 0] == 2.0
    np.testing.assert_array_equal(a.F, F - [[0, 0, 0, 0, 1e-6]])


def _ulp_noise(kernel, ulps: int):
    """``kernel`` with F and G off by up to ``ulps`` ulp, a fixed function of the design (as another
    C library's sin and cos would be)."""

    def evaluate(x, *args, **kwargs):
        F, G = kernel(x, *args, **kwargs)
        h = np.ascontiguousarray(x).view(np.uint64).sum(axis=1, dtype=np.uint64)[:, None]
        out = []
        for V, mult in ((F, 2654435761), (G, 2246822519)):
            col = np.arange(V.shape[1], dtype=np.uint64)
            k = ((h * np.uint64(mult) + col * np.uint64(40503)) >> np.uint64(7)) % np.uint64(2 * ulps + 1)
            out.append(V * (1.0 + np.finfo(float).eps * (k.astype(float) - ulps)))
        return tuple(out)

    return evaluate


@pytest.mark.parametrize("algorithm", ["nsga2", "nsga3"])
def test_a_few_ulp_in_the_model_give_the_same_run(monkeypatch, algorithm):
    """The tiny paper study's runs with the model's values off by up to 4 ulp: the same archive, row
    for row, and the same final population (without the archive's grid, seed 2 of NSGA-II kept one
    design more: two designs' f2 of exactly 280 mm split by an ulp)."""
    cfg = load_config(TINY).for_study("paper")
    for seed in (1, 2):
        monkeypatch.setattr(problem, "evaluate_fg", problem.evaluate_fg)
        a = hybrid.run(cfg, algorithm, seed)
        monkeypatch.setattr(problem, "evaluate_fg", _ulp_noise(problem.evaluate_fg, 4))
        b = hybrid.run(cfg, algorithm, seed)
        monkeypatch.undo()
        assert len(a.archive_X) > 20
        np.testing.assert_array_equal(a.archive_X, b.archive_X)
        np.testing.assert_array_equal(a.X, b.X)
        assert a.n_evals == b.n_evals
        assert not np.array_equal(a.archive_F, b.archive_F)  # the noise reached the values


# ---------------------------------------------------------------- fresh processes, other compile histories

COMPILE_OTHERS_FIRST = """
import numpy as np
from study.inputs.config import load_config
from study.model.kernel_dynamics import dynamics_metrics
from study.model.kernel_spacing import spacing_metrics
from study.search.problem import random_designs
cfg = load_config()
x = random_designs(20, np.random.default_rng(3))
spacing_metrics(x, cfg.mechanism, cfg.acceptance, cfg.samples, np.ones(len(x), bool))
dynamics_metrics(x, cfg.mechanism, cfg.mass, cfg.samples)
"""


def _campaign(out: Path, cache: Path, **env) -> dict[str, pd.DataFrame]:
    """The tiny campaign in a fresh process with numba's cache in ``cache``: every table it wrote
    (the runs' archives, fronts, histories, the global fronts, the baseline)."""
    e = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT), **env}
    subprocess.run(
        [sys.executable, "-m", "study", "pareto", "--config", str(TINY), "--out", str(out), "--workers", "1",
         "--no-progress"], env=e, cwd=ROOT, capture_output=True, text=True, timeout=1800, check=True,
    )  # fmt: skip
    files = sorted(out.rglob("*.parquet"))
    assert files
    return {str(f.relative_to(out)): pd.read_parquet(f) for f in files}


@pytest.mark.slow
def test_the_tiny_campaign_is_the_same_whatever_was_compiled_before_and_for_whatever_cpu(tmp_path):
    """Three fresh processes: an empty numba cache; a cache into which the spacing and the dynamics
    kernels were compiled first (by another process); NUMBA_CPU_NAME=generic (no FMA, SSE2) with
    numpy's CPU dispatch off: the same archives, row for row, bit for bit. (With the kernels' former
    fastmath flags the path's bits differed between the first and the last; with numpy's power in the
    operators or pymoo's own R-NSGA-II survival, the last differed on an AVX-512 machine.) Each
    compiles the kernels: about 2 minutes each."""
    empty = _campaign(tmp_path / "empty", tmp_path / "cache-empty")
    others = tmp_path / "cache-others"
    subprocess.run([sys.executable, "-c", COMPILE_OTHERS_FIRST], cwd=ROOT, timeout=900, check=True,
                   env={**os.environ, "NUMBA_CACHE_DIR": str(others), "PYTHONPATH": str(ROOT)})  # fmt: skip
    after = _campaign(tmp_path / "after", others)
    # an older CPU: numba's code for a generic one, numpy's loops of its baseline
    older = {"NUMBA_CPU_NAME": "generic", **_numpy_dispatch_off()}
    generic = _campaign(tmp_path / "generic", tmp_path / "cache-generic", **older)
    assert set(empty) == set(after) == set(generic)
    assert sum(len(df) for name, df in empty.items() if "archive" in name) > 100
    for name, df in empty.items():
        for other in (after, generic):
            o = other[name]
            assert list(o.columns) == list(df.columns), name
            for col in df.columns:
                a, b = df[col].to_numpy(), o[col].to_numpy()
                if a.dtype.kind == "f":
                    assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), (name, col)
                else:
                    assert np.array_equal(a, b), (name, col)


@pytest.mark.slow
def test_the_baselines_slsqp_ends_where_it_ends_whatever_the_blas_threads():
    """Issue 28 item 1: the paper's method (SLSQP from x0) gave another end point with OpenBLAS's
    thread count and the process it ran in; run with one BLAS thread it ends at the same bits in
    fresh processes started with 1 and 2 threads and with numpy's BLAS warmed by other work first."""
    code = (
        "import sys, numpy as np\n"
        "if sys.argv[1] == 'warm':\n"
        "    a = np.random.default_rng(0).random((400, 400)); (a @ a).sum()\n"
        "from study.search.baseline import goal_attainment\n"
        "r = goal_attainment(maxiter=25, samples=90)[0]\n"
        "print(r['method'], r['x'].tobytes().hex(), r['evaluations'])\n"
    )
    out = set()
    for threads, warm in (("1", "cold"), ("2", "cold"), ("2", "warm")):
        env = {**os.environ, "OPENBLAS_NUM_THREADS": threads, "OMP_NUM_THREADS": threads}
        run = subprocess.run([sys.executable, "-c", code, warm], env=env, capture_output=True, text=True,
                             check=True)  # fmt: skip
        out.add(run.stdout.strip().splitlines()[-1])
    assert len(out) == 1 and next(iter(out)).startswith("SLSQP"), out
