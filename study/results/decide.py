"""Choosing a design from a computed front (issue 11 item 5): decision rules and the default
recommendation.

A rule is an object with parameters and one verb, like pymoo's MCDM classes:
``rule.do(F)`` takes the objectives (n, 5) of candidate designs and returns a :class:`Ranking`
(positions best first, their scores, what the rule did). Rules never evaluate designs and never
read files; :func:`recommend` chains the filters an engineer applies before a rule (accepted,
robust to manufacturing tolerances, meeting all goals) on a front already read, and says why.

Rules
-----
``asf``
    Achievement scalarising function to a reference point r (default the goals, f = 0):
    ``max_i (f_i - r_i) / s_i``, s_i the spread of f_i over the candidates (so each objective
    counts in its own range), smallest first: the design that beats every goal by the largest
    common margin (Wierzbicki 1980).
``pseudo-weights``
    pymoo's pseudo-weights (Deb 2001): each design's normalised distance from the worst
    candidate in every objective, normalised to sum 1; the design whose pseudo-weights are
    closest (L1) to the given weights first.
``high-tradeoff``
    pymoo's high trade-off points: designs whose least gain per unit sacrifice against their
    neighbours is an upper outlier (knees of the front). Unranked among themselves; ordered by
    ASF after that.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.config import ROBUSTNESS_DEFAULTS
from study.model.records import F_COLS


@dataclass(frozen=True)
class Ranking:
    """What a rule returns: candidate positions best first, their scores, and a sentence."""

    order: np.ndarray  #: positions into the candidates, best first (may be fewer than n)
    score: np.ndarray  #: the rule's score of each ranked position (same length as order)
    reason: str


def _spread(F: np.ndarray) -> np.ndarray:
    s = np.ptp(F, axis=0) if len(F) > 1 else np.ones(F.shape[1])
    return np.where(s > 0, s, 1.0)


@dataclass(frozen=True)
class AchievementRule:
    """Achievement scalarising function max_i (f_i - r_i) / s_i, smallest first.

    Parameters
    ----------
    reference : 5 floats
        The reference point r. [mm, mm, mm, deg, deg] (default: the goals, f = 0)
    scales : 5 floats or None
        s; None takes the spread of each f over the candidates. [mm, mm, mm, deg, deg]
    """

    reference: tuple[float, ...] = (0.0,) * 5
    scales: tuple[float, ...] | None = None
    name = "asf"

    def do(self, F: np.ndarray) -> Ranking:
        F = np.asarray(F, dtype=float)
        s = _spread(F) if self.scales is None else np.asarray(self.scales, dtype=float)
        asf = np.max((F - np.asarray(self.reference)) / s, axis=1)
        order = np.argsort(asf, kind="stable")
        how = "s = spread of each f over them" if self.scales is None else f"s = {list(self.scales)}"
        ref = "the goals (f = 0)" if not any(self.reference) else f"r = {list(self.reference)}"
        return Ranking(
            order,
            asf[order],
            f"the smallest achievement-scalarising value max_i (f_i - r_i) / s_i to {ref} ({how})",
        )


@dataclass(frozen=True)
class PseudoWeightRule:
    """pymoo's pseudo-weights: the design whose pseudo-weight vector is nearest ``weights``."""

    weights: tuple[float, ...] = (0.2,) * 5
    name = "pseudo-weights"

    def do(self, F: np.ndarray) -> Ranking:
        F = np.asarray(F, dtype=float)
        w = np.asarray(self.weights, dtype=float)
        if w.shape != (5,) or np.any(w < 0) or w.sum() <= 0:
            raise InputError(f"pseudo-weights {list(self.weights)} must be 5 non-negative numbers, not all 0")
        ideal, nadir = F.min(axis=0), F.max(axis=0)
        span = np.where(nadir > ideal, nadir - ideal, 1.0)
        pw = (nadir - F) / span
        total = pw.sum(axis=1)
        pw = pw / np.where(total > 0, total, 1.0)[:, None]
        # a design at the worst value of every objective has no pseudo-weights: never chosen
        dist = np.where(total > 0, np.abs(pw - w / w.sum()).sum(axis=1), np.inf)
        order = np.argsort(dist, kind="stable")
        return Ranking(order, dist[order], f"pseudo-weights nearest {list(self.weights)} (L1 distance)")


@dataclass(frozen=True)
class HighTradeoffRule:
    """pymoo's high trade-off points (knees), then ordered by the ASF to the goals."""

    max_candidates: int = 3000  #: pymoo's search is O(n^2): the best this many by ASF are examined
    name = "high-tradeoff"

    def do(self, F: np.ndarray) -> Ranking:
        from pymoo.mcdm.high_tradeoff import HighTradeoffPoints

        F = np.asarray(F, dtype=float)
        by_asf = AchievementRule().do(F)
        pool = by_asf.order[: self.max_candidates]
        if len(pool) < 3:
            return Ranking(pool, by_asf.score[: len(pool)], "too few designs for trade-offs: by ASF")
        Fp = F[pool]
        lo, hi = Fp.min(axis=0), Fp.max(axis=0)
        knees = HighTradeoffPoints().do((Fp - lo) / np.where(hi > lo, hi - lo, 1.0))
        knees = np.array([], dtype=int) if knees is None else np.atleast_1d(knees).astype(int)
        knees = np.sort(knees)  # pool is in ASF order, so sorted positions keep that order
        return Ranking(
            pool[knees],
            by_asf.score[knees],
            f"pymoo's high trade-off points among the {len(pool)} best by ASF, in ASF order",
        )


RULES = {"asf": AchievementRule, "pseudo-weights": PseudoWeightRule, "high-tradeoff": HighTradeoffRule}


def make_rule(name: str, weights: tuple[float, ...] | None = None):
    """The rule of that name (``RULES``), with ``weights`` for pseudo-weights."""
    if name not in RULES:
        raise InputError(f"--rule {name!r} is unknown; known: {', '.join(RULES)}")
    if name == "pseudo-weights" and weights is not None:
        return PseudoWeightRule(tuple(weights))
    return RULES[name]()


def select(front: pd.DataFrame, where: str | None) -> pd.DataFrame:
    """Rows of ``front`` that satisfy a pandas query expression (``--where``), or all of them."""
    if not where:
        return front
    try:
        out = front.query(where, engine="python")
    except Exception as exc:  # a malformed expression or an unknown column
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(
            f"--where {where!r} is not a valid expression over the front's columns: {msg}"
        ) from None
    if not isinstance(out, pd.DataFrame) or len(out.columns) != len(front.columns):
        raise InputError(f"--where {where!r} must be a condition on rows (e.g. 'height_mm < 350')")
    return out


def default_rule(cfg) -> AchievementRule:
    """The study's default decision rule: the ASF to the goals with fixed scales in engineering
    units, the hybrid phase's ``[hybrid] scales`` (10 mm, 10 mm, 20 mm, 10 deg, 10 deg by
    default), so a miss of 1 mm in d1 weighs what a miss of 2 mm in d2 does, whatever the
    spread of the front (the spread of a 40,000-design front is ruled by its far side)."""
    return AchievementRule(scales=tuple(float(v) for v in cfg["hybrid"]["scales"]))


#: the default demand on robustness (``[robustness] min_share``): share of tolerance Monte Carlo
#: samples still accepted
MIN_TOLERANCE_SHARE = ROBUSTNESS_DEFAULTS["min_share"]


def default_recommendation(front: pd.DataFrame, cfg) -> dict:
    """:func:`recommend` with the study's default rule and its ``[robustness] min_share``."""
    return recommend(front, default_rule(cfg), float(cfg["robustness"]["min_share"]))


def recommend_over_studies(fronts: Mapping[str, pd.DataFrame], cfg) -> dict:
    """The recommendation of a campaign (``ROOT/recommended.parquet``): :func:`default_recommendation`
    over the union of every study's global front, in the order given, each row with its
    ``study``; the rule and the robustness demand of ``cfg``."""
    union = pd.concat([front.assign(study=study) for study, front in fronts.items()], ignore_index=True)
    return default_recommendation(union, cfg)


def recommend(front: pd.DataFrame, rule=AchievementRule(), min_share: float = MIN_TOLERANCE_SHARE) -> dict:
    """The recommended design of a front, and why (the default decision of the study).

    Filters, each applied only where it leaves at least one design (and said in the reason):
    accepted designs (``accepted``, the practical limits of ``[acceptance]``); among them, where
    the front says (``accepted_at_every_spacing``: the engineering study with a grower's range,
    ``[spacing] range_mm``), those that serve every spacing of the range with the settings the
    search found; among them those that stay accepted under manufacturing tolerances
    (``tolerance_share`` >= ``min_share``, computed by the campaign); among them those meeting
    all five goals; then ``rule``.

    Returns
    -------
    dict
        ``row`` (a one-row DataFrame with ``score`` and ``reason``), ``reason``, ``pool`` (the
        number of candidates the rule chose from), ``meets_all_goals`` and ``accepted`` (bool).
    """
    if front.empty:
        raise InputError("the front is empty: nothing to choose from")
    pool, said = front, []
    accepted = "accepted" in pool and bool(pool["accepted"].any())
    if "accepted" in pool:
        if accepted:
            pool = pool[pool["accepted"]]
            said.append(f"{len(pool)} accepted designs")
        else:
            said.append("no accepted design; all designs")
    if accepted and "accepted_at_every_spacing" in pool:  # the engineering study asked a grower's range
        serving = pool[pool["accepted_at_every_spacing"].fillna(False).astype(bool)]
        if len(serving):
            pool = serving
            said.append(f"{len(pool)} of them serve the grower's range with the settings found")
        else:
            said.append("none serves the grower's range with the settings found")
    if accepted and "tolerance_share" in pool:
        robust = pool[pool["tolerance_share"] >= min_share]
        if len(robust):
            pool = robust
            said.append(f"{len(pool)} of them stay accepted in >= {min_share:.0%} of tolerance samples")
        else:
            said.append(f"none stays accepted in {min_share:.0%} of tolerance samples")
    meets = bool(pool["meets_all_goals"].any())
    if meets:
        pool = pool[pool["meets_all_goals"]]
        said.append(f"{len(pool)} of them meet all five goals")
    else:
        said.append("none meets all five goals: the closest")
    ranking = rule.do(pool[F_COLS].to_numpy(dtype=float))
    if not len(ranking.order):
        ranking = AchievementRule().do(pool[F_COLS].to_numpy(dtype=float))
    k = int(ranking.order[0])
    reason = "; ".join(said) + f"; by {ranking.reason}: {ranking.score[0]:.4g}"
    row = pool.iloc[[k]].copy()
    row["score"] = ranking.score[0]
    row["reason"] = reason
    return {
        "row": row.reset_index(drop=True),
        "reason": reason,
        "pool": len(pool),
        "meets_all_goals": meets,
        "accepted": accepted,
    }
