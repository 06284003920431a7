"""Quality indicators of a set of designs, measured in the region of interest (issue 12 item 2).

All indicators take the objective values f1..f5 [mm, mm, mm, deg, deg] of **feasible** designs
(a run's archive: every non-dominated feasible design it evaluated) and are pure numpy/moocore.

The box. A hypervolume needs a reference point (the worst corner) and, to be comparable between
problems and to stay bounded, an ideal corner beyond which further gain stops counting:

- ``hv_beyond_paper``: the box from paper-x's own f1..f5 (its design evaluated by this model) to the
  ideal corner ``ideal`` (the configuration's ``[history] ideal``, -100 mm, -20 mm, -100 mm,
  -30 deg, -30 deg by default: a path 400 mm tall is no better for planting than one 400 mm tall
  and more, f2 cannot fall below -20 mm, and so on);
- ``hv_beyond_goals``: the box from the goals f = 0 to the same ideal corner.

Objectives are clipped at the ideal corner (``max(f, ideal)``) and mapped to [0, 1] by the box,
``z = (max(f, ideal) - ideal) / (reference - ideal)``; only designs strictly better than the
reference in all five objectives (all z < 1) have volume. The hypervolume of z with reference
point 1 is therefore the share of the box that the set dominates: a value in [0, 1], 1 only if a
design reaches the ideal corner in every objective, 0 if no design is better than the reference in
all five. It never falls when designs are added (an archive's value is non-decreasing over a run).

IGD+ (Ishibuchi et al. 2015) is measured in the same normalised box beyond paper-x, against a
reference set (the non-dominated union of every run's archive, restricted to the box): 0 when the
set reaches every reference point, larger when it falls short.
"""

from __future__ import annotations

import moocore
import numpy as np

from study.errors import InputError

#: names of the indicators :func:`archive_indicators` returns, in order
INDICATORS = ("hv_beyond_paper", "hv_beyond_goals", "n_dominating_paper", "n_meeting_all_goals")


def _check(F: np.ndarray, reference: np.ndarray, ideal: np.ndarray):
    F = np.asarray(F, dtype=float).reshape(-1, 5)
    reference, ideal = np.asarray(reference, dtype=float), np.asarray(ideal, dtype=float)
    if reference.shape != (5,) or ideal.shape != (5,):
        raise InputError(f"reference {reference.tolist()} and ideal {ideal.tolist()} need 5 values each")
    if np.any(ideal >= reference):
        k = int(np.argmax(ideal >= reference))
        raise InputError(
            f"ideal corner f{k + 1} = {ideal[k]} must lie below the reference f{k + 1} = {reference[k]}"
        )
    if not np.all(np.isfinite(F)):
        raise InputError("objective values must be finite (only feasible designs have indicators)")
    return F, reference, ideal


def box_normalise(F: np.ndarray, reference: np.ndarray, ideal: np.ndarray) -> np.ndarray:
    """Objectives clipped at the ideal corner and mapped by the box: 0 at ``ideal``, 1 at
    ``reference`` (values above 1 lie outside the box, on the worse side). [-] (N, 5)

    Parameters
    ----------
    F : array (N, 5)
        f1..f5. [mm, mm, mm, deg, deg]
    reference, ideal : array (5,)
        The box's worst and best corner, ``ideal < reference``. [mm, mm, mm, deg, deg]
    """
    F, reference, ideal = _check(F, reference, ideal)
    return (np.maximum(F, ideal) - ideal) / (reference - ideal)


def hv_in_box(F: np.ndarray, reference: np.ndarray, ideal: np.ndarray) -> float:
    """Share of the box between ``reference`` and ``ideal`` dominated by the designs F. [-] in [0, 1]

    Objectives are clipped at ``ideal`` (gain beyond it does not count); designs not strictly
    better than ``reference`` in every objective add nothing.
    """
    Z = box_normalise(F, reference, ideal)
    Z = Z[np.all(Z < 1.0, axis=1)]
    if not len(Z):
        return 0.0
    return float(min(1.0, moocore.hypervolume(Z, ref=np.ones(5))))


def hv_beyond_paper(F: np.ndarray, f_paper: np.ndarray, ideal: np.ndarray) -> float:
    """Hypervolume of the designs beyond paper-x: the share of the box from paper-x's f1..f5 to the
    ideal corner that F dominates. [-] in [0, 1]

    Parameters
    ----------
    F : array (N, 5)
        f1..f5 of feasible designs. [mm, mm, mm, deg, deg]
    f_paper : array (5,)
        paper-x's f1..f5 in this model. [mm, mm, mm, deg, deg]
    ideal : array (5,)
        The ideal corner, below ``f_paper`` in every objective. [mm, mm, mm, deg, deg]
    """
    return hv_in_box(F, f_paper, ideal)


def hv_beyond_goals(F: np.ndarray, ideal: np.ndarray, goals: np.ndarray | None = None) -> float:
    """Hypervolume of the designs beyond the goals: the share of the box from f = 0 (every goal
    met exactly) to the ideal corner that F dominates. [-] in [0, 1]

    Parameters
    ----------
    F : array (N, 5)
        f1..f5 of feasible designs. [mm, mm, mm, deg, deg]
    ideal : array (5,)
        The ideal corner, below 0 in every objective. [mm, mm, mm, deg, deg]
    goals : array (5,), optional
        The box's worst corner (default 0: the goals f <= 0). [mm, mm, mm, deg, deg]
    """
    return hv_in_box(F, np.zeros(5) if goals is None else goals, ideal)


def n_dominating(F: np.ndarray, reference: np.ndarray) -> int:
    """How many rows of F Pareto-dominate ``reference`` (no worse in all five, better in one). [-]"""
    F = np.asarray(F, dtype=float).reshape(-1, 5)
    return int(np.sum(np.all(F <= reference, axis=1) & np.any(F < reference, axis=1)))


def closest_to_goals(F: np.ndarray, scales) -> float:
    """How close the best of the designs F comes to meeting all five goals: the smallest
    max_i f_i / s_i (goal attainment with the goals f = 0; <= 0 meets them all; lower is better).
    NaN for no design. [-]

    Parameters
    ----------
    scales : array (5,)
        s, positive (``[hybrid] attainment_scales``: 10, 1, 10, 1, 1). [mm, mm, mm, deg, deg]
    """
    F = np.asarray(F, dtype=float).reshape(-1, 5)
    return float(np.min(np.max(F / np.asarray(scales, dtype=float), axis=1))) if len(F) else float("nan")


def n_meeting_goals(F: np.ndarray) -> int:
    """How many rows of F meet all five goals (every f <= 0). [-]"""
    F = np.asarray(F, dtype=float).reshape(-1, 5)
    return int(np.sum(np.all(F <= 0.0, axis=1)))


def archive_indicators(F: np.ndarray, f_paper: np.ndarray, ideal: np.ndarray) -> dict[str, float]:
    """The indicators of one set of feasible designs (a run's archive), keyed as :data:`INDICATORS`.

    The function a run's history recording calls: every value is non-decreasing as designs join
    an archive (the hypervolumes because the archive's dominated region only grows; the counts
    because a design dominating paper-x or meeting the goals leaves the archive only for one that
    dominates it, and so dominates paper-x or meets the goals too).
    """
    return {
        "hv_beyond_paper": hv_beyond_paper(F, f_paper, ideal),
        "hv_beyond_goals": hv_beyond_goals(F, ideal),
        "n_dominating_paper": n_dominating(F, f_paper),
        "n_meeting_all_goals": n_meeting_goals(F),
    }


def igd_reference(F_union: np.ndarray, f_paper: np.ndarray, ideal: np.ndarray) -> np.ndarray:
    """The IGD+ reference set: the non-dominated designs of a union of archives that lie beyond
    paper-x, normalised by the box (clipped at the ideal corner). [-] (M, 5)"""
    Z = box_normalise(F_union, f_paper, ideal)
    Z = Z[np.all(Z < 1.0, axis=1)]
    if not len(Z):
        return Z
    Z = np.unique(Z, axis=0)
    return Z[moocore.is_nondominated(Z)]


def igd_plus(F: np.ndarray, reference_set: np.ndarray, f_paper: np.ndarray, ideal: np.ndarray) -> float:
    """IGD+ of the designs F against a reference set from :func:`igd_reference`, in the normalised
    box beyond paper-x. [-] (NaN when the reference set or F is empty.)

    IGD+ = mean over reference points r of min over designs a of ||max(a - r, 0)||: it only counts
    by how much a design falls short of r, so it is Pareto-compliant (weakly).
    """
    reference_set = np.asarray(reference_set, dtype=float).reshape(-1, 5)
    if not len(reference_set):
        return float("nan")
    Z = box_normalise(F, f_paper, ideal)
    if not len(Z):
        return float("nan")
    return float(moocore.igd_plus(Z, ref=reference_set))
