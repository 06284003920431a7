"""The identity of stored results: the hashes that make results comparable (moved here from
``study.inputs.config``; the values are unchanged).

:func:`run_hash` covers the settings that change a run's result, the model and search code
(:data:`RUN_CODE`), the bounds and the design the reference points use; not the list of seeds or
algorithms (:data:`RUN_LIST_KEYS`), so adding a seed runs only the new one. A stored result whose
hash differs from the configuration's is stale.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from study.inputs.designs import named_design_deg
from study.inputs.loading import Config, resolved_acceptance
from study.search.problem import asks_range

#: the code that defines a run's results: every module of these packages (and these modules of the
#: results package, which build the stored rows); a change to any of them makes old results stale
RUN_CODE = ("model", "search", "results/rows.py", "results/fronts.py")
#: the code of the multi-spacing study beyond ``RUN_CODE``: a change makes its stored results stale
SPACING_CODE = ("experiments/spacing.py", "experiments/questions.py")
#: the code of the comparison's runs beyond ``RUN_CODE``: how each algorithm is made and run; a
#: change makes its stored runs stale (the workers' environment is part of a run's identity itself:
#: :func:`worker_env`)
COMPARE_CODE = ("experiments/compare.py", "experiments/compare_peers.py")
#: the code of the recommendation beyond ``RUN_CODE``: how a design is chosen from the fronts,
#: rounded, set at each spacing and judged as made; a change makes the stored recommendation stale
RECOMMEND_CODE = ("results/decide.py", "experiments/manufacture.py", "experiments/spacing.py",
                  "experiments/sensitivity.py", "inputs/sheet_settings.py")  # fmt: skip
#: the configuration's sections the recommendation does not read (``recommendation_hash``)
NOT_RECOMMENDING = ("compare",)
#: the ``[spacing]`` keys that change the engineering study's runs where it asks a grower's range
#: (``study.search.problem.range_problem``; otherwise outside the hash, as the whole section is)
RANGE_KEYS = ("range_mm", "check_step_mm", "adjustable", "gamma_step_deg", "receiving_shift_max_mm",
              "receiving_turn_max_deg", "lowest_shift_max_mm")  # fmt: skip
#: settings that choose which runs to do, not what a run gives: outside the hash
RUN_LIST_KEYS = ("algorithms", "seeds", "studies")


def _code_digest(parts: tuple[str, ...] = RUN_CODE) -> str:
    """SHA-256 of the code of ``parts`` (default ``RUN_CODE``): every file's path in the package
    and its bytes."""
    package = Path(__file__).resolve().parents[1]
    files = []
    for part in parts:
        path = package / part
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    digest = hashlib.sha256()
    for f in files:
        digest.update(f.relative_to(package).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return digest.hexdigest()


def _digest(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=float).encode()).hexdigest()[:16]


def model_identity(cfg: Config) -> dict:
    """What defines the problem and its evaluation: model sections (the height limit in mm, so a
    factor and the limit it gives hash alike), the bounds (``[bounds]`` over the default
    ones, as lists like before), the reference design
    (paper-x, whose objectives the reference points and dominance use), and the code."""
    lb, ub = cfg.bounds  # [bounds] over the default bounds
    model = {k: cfg.settings[k] for k in ("mechanism", "goals", "stages", "dynamics", "problem")
             if k in cfg.settings}  # fmt: skip
    model["acceptance"] = resolved_acceptance(cfg.settings)  # the height limit in mm
    return {
        "model": model,
        "lb": list(lb),
        "ub": list(ub),
        "paper_x": named_design_deg("paper-x").tolist(),
        "objects": [repr(cfg.mechanism), repr(cfg.goals), cfg.samples, cfg.compress],
        "code": _code_digest(),
    }


def run_hash(cfg: Config, algorithm: str) -> str:
    """Hash of what changes one run's result: the model identity, the search settings that run
    uses (campaign reference points, hybrid phase, its algorithm's section, history; the grower's
    range where the study asks one, ``RANGE_KEYS``), not the list of seeds or algorithms."""
    campaign = {k: v for k, v in cfg.settings["campaign"].items() if k not in RUN_LIST_KEYS}
    return _digest(
        {
            **model_identity(cfg),
            "study": cfg.study,
            "campaign": campaign,
            "hybrid": cfg.settings["hybrid"],
            "algorithm": algorithm,
            "algorithm_settings": cfg.settings[algorithm],
            "history": cfg.settings["history"],
            **({"range": {k: cfg.settings["spacing"][k] for k in RANGE_KEYS}} if asks_range(cfg) else {}),
        }
    )


def config_hash(cfg: Config) -> str:
    """Hash of the whole study: every run's hash and the baseline's settings (derived products)."""
    return _digest(
        {
            "runs": {a: run_hash(cfg, a) for a in sorted(cfg["campaign"]["algorithms"])},
            "seeds": sorted(cfg["campaign"]["seeds"]),
            "baseline": cfg.settings.get("baseline"),
        }
    )


def recommendation_hash(cfg: Config) -> str:
    """Hash of what changes the recommendation beyond the fronts it is chosen from: the
    configuration (the rule, ``[robustness]``, ``[sheet]``'s steps, ``[spacing]``'s range...; not
    :data:`NOT_RECOMMENDING`) and its code (``RUN_CODE`` and ``RECOMMEND_CODE``)."""
    config = {k: v for k, v in cfg.as_dict().items() if k not in NOT_RECOMMENDING}
    return _digest({"config": config, "code": _code_digest(RUN_CODE + RECOMMEND_CODE)})


def spacing_study_hash(cfg: Config, settings: Mapping) -> str:
    """Hash of what changes the multi-spacing study: the model identity, its own code
    (``SPACING_CODE``), ``[spacing]``, the DE phase's directions and scales (the keys of
    ``[hybrid]`` it uses) and its own budgets ``settings``."""
    used = ("directions_partitions", "direction_floor", "scales")
    hybrid = {k: cfg.settings["hybrid"].get(k) for k in used}
    return _digest({**model_identity(cfg), "spacing_code": _code_digest(SPACING_CODE), "hybrid": hybrid,
                    "spacing": cfg.settings.get("spacing"), "settings": dict(settings)})  # fmt: skip


def compare_code_digest() -> str:
    """SHA-256 of the comparison's own code (:data:`COMPARE_CODE`), part of a stored comparison
    run's identity (``study.experiments.compare.run_identity``)."""
    return _code_digest(COMPARE_CODE)


def baseline_hash(cfg: Config) -> str:
    """Hash of what changes the goal-attainment baseline: the model identity, its settings and the
    workers' environment, whose OpenBLAS kernels move SLSQP's end point (:func:`worker_env`)."""
    return _digest(
        {**model_identity(cfg), "baseline": cfg.settings.get("baseline"), "worker_env": worker_env()}
    )


#: OpenBLAS's kernels for the workers, by machine: OpenBLAS picks its kernels by the CPU as it
#: loads, and numpy's switch does not reach it; Nehalem's need SSE4.2, the level of numpy's own
#: x86-64 baseline, so every CPU numpy runs on has them
OPENBLAS_BASELINE = {"x86_64": "Nehalem", "AMD64": "Nehalem"}


def worker_env() -> dict[str, str]:
    """The environment the task loop's workers compute in (``study.experiments.tasks``), part of
    the identity of what they make: numpy's baseline loops alone (every CPU-specific target of the
    installed numpy build switched off, ``NPY_DISABLE_CPU_FEATURES``) and, on x86-64, OpenBLAS's
    Nehalem kernels (``OPENBLAS_CORETYPE``, :data:`OPENBLAS_BASELINE`), so that a task computes
    the same on every CPU of its architecture. A Dask cluster of the user's own must start its
    workers with these values.

    numpy picks loops by the CPU at import: its sorts (a SIMD quicksort on AVX2 and AVX-512
    machines, which orders equal keys otherwise) and its power, exp and log (SIMD approximations
    on AVX-512). The study's own operators and sorts do not depend on them
    (``study.search.operators``); pymoo's feasibility split, which every survival calls (the
    study's too), and the comparison's peers do (docs/decisions.md, "Reproducibility"); pymoo's
    NSGA-III solves with LAPACK, and the baseline's SLSQP uses BLAS.
    """
    import platform

    import numpy as np

    simd = np.show_config(mode="dicts").get("SIMD Extensions", {})
    targets = [*simd.get("found", []), *simd.get("not found", [])]
    env = {"NPY_DISABLE_CPU_FEATURES": " ".join(targets)} if targets else {}
    core = OPENBLAS_BASELINE.get(platform.machine())
    return {**env, "OPENBLAS_CORETYPE": core} if core else env
