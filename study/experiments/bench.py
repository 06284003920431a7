"""Benchmark: where the time goes (``make bench`` -> data/bench/, ``python -m study bench``).

Measures, in one run on one machine:
- designs per second of the compiled kernel (``study.model.kernel``; with the acceptance metrics;
  the plant spacings ``study.model.kernel_spacing``; the compiled dynamics
  ``study.model.kernel_dynamics``; the stored rows ``study.results.rows.design_frame``), the numpy reference
  (``study.model.metrics.evaluate``) and a plain per-design Python loop over the reference, for
  populations 10..100,000 and 90, 360, 3,600 crank samples (full evaluation: f1..f5 and g);
- peak memory per design of the kernel and of the reference (tracemalloc);
- for one NSGA-III run of the default configuration, the wall time per generation split into
  evaluation and everything else (pymoo's own bookkeeping);
- one complete default NSGA-III run (``study.search.hybrid.run``: hybrid phase and NSGA-III, the
  configuration ``data/study.toml``; ``--quick``: the same with a fifth of the generations) on
  one core with one numba thread, as a campaign worker runs it: evaluations per second and where
  its wall time goes (model, archive, DE step, pymoo, history, counters).

The slower paths are measured on as many designs as fit a time budget and say so in the column
``n_measured``; a rate is designs / best-of-repeats wall time. Nothing here asserts a time.
"""

from __future__ import annotations

import json
import os
import platform
import time
import tracemalloc

import numpy as np
import pandas as pd

from study.model.kernel import evaluate_fg
from study.model.metrics import evaluate
from study.search.problem import random_designs

POPULATIONS = (10, 100, 1_000, 10_000, 100_000)
SAMPLES = (90, 360, 3_600)


def _designs(n: int, seed: int = 0) -> np.ndarray:
    return random_designs(n, np.random.default_rng(seed))


def _rate(fn, n: int, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return n / best


def _reference(x, samples):
    for start in range(0, len(x), 2_000):  # chunks bound the (N, M) complex arrays' memory
        evaluate(x[start : start + 2_000], samples=samples, stages=None)


def _loop(x, samples):
    for row in x:
        evaluate(row, samples=samples, stages=None)


def _peak_bytes(fn) -> int:
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def throughput(quick: bool) -> pd.DataFrame:
    """Designs per second per method, population and sample count."""
    budget = {"kernel": 10**9, "reference": 4e5 if quick else 4e6, "loop": 2e4 if quick else 1e5}
    pops = POPULATIONS[:4] if quick else POPULATIONS
    samples_list = (90, 360) if quick else SAMPLES
    rows = []
    evaluate_fg(_designs(4), samples=90)  # compile (or load the cache) outside the timings
    for samples in samples_list:
        for n in pops:
            x = _designs(n, seed=n)
            for method, fn in (("kernel", evaluate_fg), ("reference", _reference), ("loop", _loop)):
                m = int(max(1, min(n, budget[method] // samples)))
                xm = x[:m]
                call = (
                    (lambda xm=xm, fn=fn, s=samples: fn(xm, samples=s))
                    if method == "kernel"
                    else (lambda xm=xm, fn=fn, s=samples: fn(xm, s))
                )
                rate = _rate(call, m, repeats=3 if m * samples < 4e6 else 1)
                rows.append(
                    {
                        "method": method,
                        "population": n,
                        "samples": samples,
                        "n_measured": m,
                        "designs_per_s": rate,
                    }
                )
    return pd.DataFrame(rows)


def model_rates(n: int = 10_000, samples: int = 360) -> dict[str, float]:
    """Designs per second of the compiled parts at population ``n``: f and g alone, f and g with
    the acceptance metrics (the engineering study's evaluation), the plant spacings
    (``study.model.kernel_spacing``; every design searched for its accepted interval, as if every
    one were accepted: the most work per design) and the dynamics
    (``study.model.kernel_dynamics``) with the default mass model."""
    from study.model.dynamics import MassModel
    from study.model.kernel import KERNEL_METRICS
    from study.model.kernel_dynamics import dynamics_metrics
    from study.model.kernel_spacing import spacing_metrics
    from study.model.kinematics import Mechanism
    from study.model.metrics import Acceptance

    x = _designs(n, seed=5)
    acc = np.empty((n, len(KERNEL_METRICS)))
    every = np.ones(n, dtype=bool)
    calls = {
        "kernel_designs_per_s": lambda: evaluate_fg(x, samples=samples),
        "kernel_acceptance_designs_per_s": lambda: evaluate_fg(
            x, samples=samples, acceptance=Acceptance(), metrics_out=acc
        ),
        "kernel_spacing_designs_per_s": lambda: spacing_metrics(x, Mechanism(), Acceptance(), samples, every),
        "kernel_dynamics_designs_per_s": lambda: dynamics_metrics(x, Mechanism(), MassModel(), samples),
    }
    for call in calls.values():  # compile (or load the cache) outside the timings
        call()
    return {key: _rate(call, n, repeats=3) for key, call in calls.items()}


def rows_rate(n: int = 2_000) -> dict[str, float]:
    """Designs per second of the stored rows (``study.results.rows.design_frame``: every column
    from the kernels, the verdicts against paper-x) for ``n`` random designs with the default
    configuration (``data/study.toml``)."""
    from study.inputs.config import load_config
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives

    cfg = load_config()
    x = _designs(n, seed=7)
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    design_frame(x[:8], cfg, f_paper)  # compile (or load the caches) outside the timings
    return {"rows_designs_per_s": _rate(lambda: design_frame(x, cfg, f_paper), n, repeats=3)}


def memory(n: int = 1_000, samples: int = 360) -> dict[str, float]:
    """Peak traced memory per design [bytes] of kernel and reference, population n."""
    x = _designs(n, seed=3)
    evaluate_fg(x[:4], samples=samples)
    return {
        "kernel_bytes_per_design": _peak_bytes(lambda: evaluate_fg(x, samples=samples)) / n,
        "reference_bytes_per_design": _peak_bytes(lambda: evaluate(x, samples=samples, stages=None)) / n,
    }


def generation_split(n_gen: int) -> dict[str, float]:
    """Wall time per generation of one NSGA-III run (default configuration, random start),
    split into evaluation and the rest. [s]"""
    from pymoo.optimize import minimize

    from study.inputs.config import load_config
    from study.search.hybrid import make_algorithm
    from study.search.problem import make_problem

    cfg = load_config()
    problem = make_problem(cfg)
    initial = random_designs(cfg["nsga3"]["pop_size"], np.random.default_rng(0))
    alg = make_algorithm("nsga3", cfg, initial, problem)
    t = time.perf_counter()
    minimize(problem, alg, ("n_gen", n_gen), seed=0)
    total = time.perf_counter() - t
    return {
        "nsga3_generations": n_gen,
        "nsga3_pop_size": cfg["nsga3"]["pop_size"],
        "generation_s": total / n_gen,
        "generation_eval_s": problem.model_s / n_gen,
        "generation_archive_s": problem.bookkeeping_s / n_gen,
        "generation_other_s": (total - problem.model_s - problem.bookkeeping_s) / n_gen,
        "evaluation_share": problem.model_s / total,
    }


#: components of a run's wall time, as ``study.search.hybrid.run`` measures them: key -> label
RUN_PARTS = {
    "model_s": "model (compiled kernel)",
    "archive_s": "archive merges",
    "counters_s": "first-found counters, archive buffer",
    "de_step_s": "DE step (hybrid phase, numpy)",
    "pymoo_s": "pymoo (NSGA-III operators, survival)",
    "history_s": "history records",
}


def run_split(quick: bool) -> dict:
    """One default NSGA-III run on one core, one numba thread: rate and time split. [s, 1/s]"""
    import copy

    import numba

    from study.inputs.config import load_config
    from study.search.hybrid import run

    cfg = copy.deepcopy(load_config())
    if quick:  # the same configuration, a fifth of the generations
        for section in ("hybrid", "nsga3"):
            cfg[section]["n_gen"] = max(2, cfg[section]["n_gen"] // 5)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        r = run(cfg, "nsga3", 1)
    finally:
        numba.set_num_threads(threads)
    t = r.timings
    out = {
        "run_algorithm": "nsga3",
        "run_hybrid_generations": cfg["hybrid"]["n_gen"],
        "run_nsga3_generations": cfg["nsga3"]["n_gen"],
        "run_evaluations": r.n_evals,
        "run_wall_s": r.wall_s,
        "run_cpu_s": t["cpu_s"],  # the process's CPU time: wall_s on an otherwise idle core
        "run_evals_per_s": r.n_evals / r.wall_s,
        "run_model_share": t["model_s"] / r.wall_s,
        "run_archive_size": len(r.archive_X),
    }
    for key in RUN_PARTS:
        out[f"run_{key}"] = t[key]
    out["run_other_s"] = r.wall_s - sum(t[k] for k in RUN_PARTS)
    return out


def machine() -> dict:
    from study.results.store import versions

    return {
        "cpu_count": os.cpu_count(),
        "machine": platform.machine(),
        "processor": platform.processor(),
        "versions": versions(),
    }


def run_bench(quick: bool = False) -> tuple[pd.DataFrame, dict]:
    """All measurements: the throughput table and a summary dict."""
    table = throughput(quick)
    pick = lambda m: float(  # noqa: E731
        table.query("method == @m and population == 10000 and samples == 360")["designs_per_s"].iloc[0]
    )
    summary = {
        **model_rates(),
        **rows_rate(),
        "reference_designs_per_s": pick("reference"),
        "loop_designs_per_s": pick("loop"),
        **memory(),
        **generation_split(10 if quick else 60),
        **run_split(quick),
        **machine(),
        "quick": quick,
    }
    summary["kernel_over_reference"] = summary["kernel_designs_per_s"] / summary["reference_designs_per_s"]
    return table, summary


def markdown(table: pd.DataFrame, summary: dict) -> str:
    """The benchmark as a Markdown report."""
    wide = table.pivot_table(index=["samples", "population"], columns="method", values="designs_per_s")
    lines = [
        "# Benchmark",
        "",
        f"Machine: {summary['cpu_count']} CPUs ({summary['machine']}), versions "
        + ", ".join(f"{k} {v}" for k, v in summary["versions"].items())
        + ".",
        "",
        f"- kernel / reference at population 10,000, 360 samples: {summary['kernel_over_reference']:.1f}x"
        f" ({summary['kernel_designs_per_s']:,.0f} vs {summary['reference_designs_per_s']:,.0f} designs/s;"
        f" per-design loop {summary['loop_designs_per_s']:,.0f} designs/s)",
        f"- compiled, population 10,000, 360 samples: f and g {summary['kernel_designs_per_s']:,.0f},"
        f" with the acceptance metrics {summary['kernel_acceptance_designs_per_s']:,.0f}, the plant"
        f" spacings {summary['kernel_spacing_designs_per_s']:,.0f}, the dynamics"
        f" {summary['kernel_dynamics_designs_per_s']:,.0f} designs/s",
        f"- the stored rows (every column and verdict, `design_frame`, the default configuration),"
        f" 2,000 designs: {summary['rows_designs_per_s']:,.0f} designs/s",
        f"- peak memory per design (population 1,000, 360 samples): kernel"
        f" {summary['kernel_bytes_per_design']:,.0f} B,"
        f" reference {summary['reference_bytes_per_design']:,.0f} B",
        f"- NSGA-III (population {summary['nsga3_pop_size']}, {summary['nsga3_generations']} generations"
        f" from a random start), per generation: {summary['generation_s'] * 1e3:.1f} ms, of which"
        f" evaluation {summary['generation_eval_s'] * 1e3:.1f} ms ({summary['evaluation_share']:.0%}),"
        f" the run's archive {summary['generation_archive_s'] * 1e3:.1f} ms and pymoo's bookkeeping"
        f" {summary['generation_other_s'] * 1e3:.1f} ms",
        "",
        f"One default NSGA-III run (seed 1, {summary['run_hybrid_generations']} hybrid and"
        f" {summary['run_nsga3_generations']} NSGA-III generations, one core, one numba thread):"
        f" {summary['run_evaluations']:,} evaluations in {summary['run_wall_s']:.1f} s"
        f" ({summary['run_cpu_s']:.1f} s CPU),"
        f" {summary['run_evals_per_s']:,.0f} evaluations/s; the model's share"
        f" {summary['run_model_share']:.0%}; archive {summary['run_archive_size']:,} designs.",
        "",
        "| where a run's time goes | s | share |",
        "|---|---:|---:|",
        *(
            f"| {label} | {summary[f'run_{key}']:.2f} | {summary[f'run_{key}'] / summary['run_wall_s']:.1%} |"
            for key, label in {**RUN_PARTS, "other_s": "other (set-up, final front)"}.items()
        ),
        "",
        f"pymoo's part is {summary['run_pymoo_s'] / max(summary['run_nsga3_generations'], 1) * 1e3:.1f} ms"
        f" per NSGA-III generation of {summary['nsga3_pop_size']} designs, mostly its per-individual"
        " bookkeeping (Population.get/set, split_by_feasibility), which grows with the population, not"
        " with the model; the model's share rises with larger evaluation batches per generation.",
        "",
        "Designs per second (full evaluation of f1..f5 and g):",
        "",
        "| samples | population | kernel | reference | loop |",
        "|---:|---:|---:|---:|---:|",
    ]
    for (samples, pop), row in wide.iterrows():
        lines.append(
            f"| {samples} | {pop:,} | {row.get('kernel', np.nan):,.0f} | {row.get('reference', np.nan):,.0f}"
            f" | {row.get('loop', np.nan):,.0f} |"
        )
    lines.append("")
    return "\n".join(lines)


def write_bench(out_dir, quick: bool = False) -> dict:
    """Run the benchmark and write bench.md and bench.parquet into ``out_dir``."""
    from pathlib import Path

    from study.results.store import write_parquet, write_text_atomic

    table, summary = run_bench(quick)
    out = Path(out_dir)
    write_parquet(table, out / "bench.parquet", summary)
    write_text_atomic(out / "bench.md", markdown(table, summary))
    return summary


def as_json(summary: dict) -> str:
    return json.dumps(summary, indent=2, default=str)
