"""The stored rows: the columns of N designs, with their verdicts, as every result file holds them.

Every value comes from the compiled kernels (``study.model.kernel``, ``kernel_dynamics``,
``kernel_spacing``) with the model of the configuration; with ``[goals] bands = "sampled"``,
which the kernel does not compute, from the reference model (``study.model.metrics.evaluate``)
with the compiled dynamics. Units in every column name (``study.model.records``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from study.inputs.config import Config
from study.inputs.designs import bounds_deg, named_design_deg
from study.model.kernel import KERNEL_METRICS, PATH_METRICS, ROW_METRICS, evaluate_fg
from study.model.kernel_dynamics import DYNAMICS_METRICS, dynamics_metrics
from study.model.kinematics import as_design_array
from study.model.metrics import Evaluation, evaluate
from study.model.records import columns
from study.model.units import to_core
from study.results.fronts import no_worse_everywhere
from study.search.problem import dominates


def reference_row(cfg: Config) -> pd.Series:
    """Paper-x's columns at the configured operating point: the reference of
    ``beats_paper_everywhere``."""
    ev = evaluate_rows(to_core(named_design_deg("paper-x"))[None, :], cfg)
    return pd.DataFrame(columns(ev, cfg.acceptance, cfg.mechanism, cfg.samples)).iloc[0]


def from_kernels(cfg: Config) -> bool:
    """Whether the stored rows of ``cfg`` come from the kernels: every ``[goals] bands`` but
    "sampled", which the kernel does not compute."""
    return cfg.goals.bands == "continuous"


def _dynamics(x: np.ndarray, cfg: Config) -> dict[str, np.ndarray]:
    """The dynamics columns of N designs from the compiled kernel (``kernel_dynamics``)."""
    D = dynamics_metrics(x, cfg.mechanism, cfg.mass, cfg.samples)
    return {name: D[:, k] for k, name in enumerate(DYNAMICS_METRICS)}


def kernel_evaluation(x: np.ndarray, cfg: Config) -> Evaluation:
    """The evaluation of N designs to store, from the compiled kernels, with the model of ``cfg``
    (``goals.bands`` "continuous"): f, g1..g4 (g5), every metric a stored row takes (``kernel``'s
    ``PATH_METRICS`` and ``ROW_METRICS``, the stage windows of ``cfg.stages``) and the dynamics.
    The same values as :func:`reference_evaluation` (tested to 1e-9, ``tests/test_rows.py``);
    no kinematics over the cycle (``Evaluation.kinematics`` None).
    """
    x = np.ascontiguousarray(as_design_array(x))
    A = np.empty((len(x), len(KERNEL_METRICS)))
    R = np.empty((len(x), len(ROW_METRICS)))
    F, G = evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A,
                       rows_out=R, dynamics_rows=np.zeros(len(x), dtype=bool))  # fmt: skip
    m = {name: R[:, k] for k, name in enumerate(ROW_METRICS)}
    for name in (*PATH_METRICS, "Y_lowest"):
        m[name] = A[:, KERNEL_METRICS.index(name)]
    m.update(cfg.stages.windows(m["theta3_lowest"]))
    g = G[:, : 4 + (cfg.goals.min_transmission is not None)]
    return Evaluation(x=x, f=F, g=g, metrics=m, kinematics=None, dynamics=_dynamics(x, cfg))


def evaluate_rows(x: np.ndarray, cfg: Config) -> Evaluation:
    """The evaluation of N designs to store: :func:`kernel_evaluation`, or with ``[goals] bands =
    "sampled"`` (which the kernel does not compute) :func:`reference_evaluation`."""
    return kernel_evaluation(x, cfg) if from_kernels(cfg) else reference_evaluation(x, cfg)


def reference_evaluation(x: np.ndarray, cfg: Config) -> Evaluation:
    """The reference evaluation (``study.model.metrics.evaluate``) of N designs to store, with the
    model of ``cfg``, the dynamics (and with ``[goals] bands = "continuous"`` the hole width) from
    the compiled kernels: the stored rows with ``bands = "sampled"``, and the reference
    :func:`kernel_evaluation` is tested against (``tests/test_rows.py``).

    The hole width is about three quarters of the reference path's cost, and the reference
    dynamics cost as much again; the kernels compute the same quantities (tested against
    ``metrics.hole_width_max`` and ``dynamics.cycle_metrics``) over
    ``cfg.acceptance.hole_depths`` and with ``cfg.mass``. With ``[goals] bands = "sampled"``
    (which the kernel does not compute) the reference computes the hole width too.
    """
    hole = None
    if from_kernels(cfg):
        acc = np.empty((len(x), len(KERNEL_METRICS)))
        evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=acc,
                    dynamics_rows=np.zeros(len(x), dtype=bool))  # fmt: skip
        hole = acc[:, KERNEL_METRICS.index("hole_width_max")]
    return evaluate(
        x, **cfg.model, samples=cfg.samples, hole_depths=cfg.acceptance.hole_depths,
        hole_width_max=hole, dynamics=_dynamics(x, cfg),
    )  # fmt: skip


#: designs per chunk of ``design_frame``: the reference path's (chunk, samples) complex arrays
#: bound its memory; the kernels' memory is per design, and larger batches keep both cores busy
#: (numba's static schedule over 256 designs of unequal cost leaves one waiting)
CHUNK = {"reference": 256, "kernels": 4096}


def design_frame(x: np.ndarray, cfg: Config, f_paper: np.ndarray, chunk: int | None = None) -> pd.DataFrame:
    """Columns of N designs (core units): design, f, g, metrics, flags. Units in every name.

    Every value comes from the kernels with the model of ``cfg`` (``evaluate_rows``; the reference
    path with ``[goals] bands = "sampled"``); the verdicts ``accepted`` (the limits of
    ``cfg.acceptance``), ``dominates_paper``, ``meets_all_goals`` and ``beats_paper_everywhere``
    (better than paper-x in f1..f5 and no worse in each acceptance metric,
    ``study.results.fronts.no_worse_everywhere``), in chunks of ``chunk`` designs (default
    ``CHUNK`` of the path; each design's values do not depend on the others in its chunk,
    ``tests/test_rows.py``).
    """
    if chunk is None:
        chunk = CHUNK["kernels" if from_kernels(cfg) else "reference"]
    empty = len(x) == 0
    if empty:  # the same columns, no rows: evaluate one placeholder design and drop it
        x = to_core(bounds_deg()[0])[None, :]
    paper = reference_row(cfg)
    parts = []
    for start in range(0, len(x), chunk):
        ev = evaluate_rows(x[start : start + chunk], cfg)
        df = pd.DataFrame(columns(ev, cfg.acceptance, cfg.mechanism, cfg.samples))
        df["dominates_paper"] = ev.assemblable & dominates(ev.f, f_paper)
        df["meets_all_goals"] = ev.assemblable & np.all(ev.f <= 0, axis=1)
        df["beats_paper_everywhere"] = df["dominates_paper"] & no_worse_everywhere(df, paper)
        parts.append(df)
    df = parts[0] if len(parts) == 1 else pd.concat(parts, ignore_index=True)
    return df.iloc[:0] if empty else df
