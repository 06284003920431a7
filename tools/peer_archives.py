"""Each algorithm of the comparison once, at a small budget, with its archive's designs hashed:
run it twice under two environments (numpy's CPU dispatch off, numba's code for another CPU, ...)
and compare the two outputs to see which algorithms a machine's CPU reaches.

    python tools/peer_archives.py OUT.json [BUDGET] [SEED]

Both studies; every algorithm of ``schema.COMPARE_ALGORITHMS`` but Optuna's TPE (its 2,000
trials take most of an hour in the paper study) and the goal attainment (a local method); the
engineering study's own ablation variants there only. Each line: study, algorithm, the SHA-256
of the archive's X (first 16 hex digits), its designs, the evaluations. The runs are made in
this process, as the comparison's tasks are made in a worker: here numpy's loops and OpenBLAS's
kernels are the CPU's unless the environment says otherwise (``study.results.identity.worker_env``
gives what the workers get).
"""

from __future__ import annotations

import hashlib
import json
import sys

import numpy as np

from study.experiments.compare import run_one, settings_from
from study.inputs.config import load_config
from study.inputs.schema import COMPARE_ALGORITHMS, COMPARE_ENGINEERING_ONLY


def main(out: str, budget: int = 6000, seed: int = 1) -> None:
    cfg = load_config("data/study.toml")
    settings = settings_from(cfg, budget=budget, seeds=[seed])
    skip = {"opt-tpe", "goal-attainment"}
    found = {}
    for study in ("paper", "engineering"):
        for algorithm in COMPARE_ALGORITHMS:
            if algorithm in skip or (algorithm in COMPARE_ENGINEERING_ONLY and study != "engineering"):
                continue
            run = run_one(cfg, study, algorithm, seed, settings)
            X = np.ascontiguousarray(run.archive_X)
            digest = hashlib.sha256(X.tobytes()).hexdigest()[:16]
            found[f"{study} {algorithm}"] = [digest, len(X), run.evaluations]
            print(study, algorithm, digest, len(X), run.evaluations, flush=True)
    with open(out, "w") as fh:
        json.dump(found, fh, indent=1)


if __name__ == "__main__":
    main(sys.argv[1], *(int(a) for a in sys.argv[2:4]))
