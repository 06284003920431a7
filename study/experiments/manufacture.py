"""A design as the workshop makes it: rounded to a manufacturing step, the floor/ceiling rounding
that keeps the largest margin to the limits, and the tolerance each dimension needs
(issue 21; the sheet, ``study.documents.sheet``, puts them on one page). The settings are
``study.inputs.sheet_settings.SheetSettings`` (the ``[sheet]`` section of the configuration).

Lengths in mm and angles in degrees throughout (the human-facing design vector,
``study.model.units.DESIGN_COLUMNS``); the compiled kernel evaluates every candidate and every
manufactured copy, with the model, acceptance limits and crank samples of the study
configuration.

Tolerances. A manufactured copy of design x with tolerances t is x + e t, e uniform in
[-1, 1] per dimension (``study.experiments.sensitivity.copy_errors``: one seeded draw of
``[sheet] tolerance_samples`` copies). The share of copies that stay accepted is a step function
of t; with the same draw at every trial tolerance (common random numbers) each copy's error
direction is fixed and only its size grows, so the share falls as t grows wherever the accepted
region around x is star-shaped along those directions (it is, near an accepted design), and a
bisection on it converges to one edge. Each tolerance is located on a grid of
``resolution_mm`` / ``resolution_deg``: the share is >= ``min_share`` at the stated tolerance and
below it one resolution step further (:class:`Tolerances` keeps both shares), unless the search
reached its cap ``max_tolerance_mm`` / ``max_tolerance_deg`` with the share still held.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from study.errors import InputError
from study.experiments.sensitivity import accepted_of, copy_errors, margin
from study.experiments.spacing import (
    accepted_where_served,
    copies_constraints_at,
    copies_of,
    other_spacings,
    range_tolerance_share,
    serves_range,
    setting_column,
)
from study.inputs.sheet_settings import SheetSettings
from study.model.kernel import evaluate_fg
from study.model.metrics import constraint_names
from study.model.units import to_core
from study.results.decide import default_rule

# ---------------------------------------------------------------- rounding


def _grid(x_deg: np.ndarray, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nearest (halves rounded up), floor and ceiling multiples of ``steps``; a value
    within 1e-9 steps of a multiple is that multiple (no spurious floor/ceiling pair). [mm, deg]"""
    k = np.asarray(x_deg, dtype=float) / steps
    on = np.abs(k - np.round(k)) < 1e-9
    lo = np.where(on, np.round(k), np.floor(k))
    hi = np.where(on, np.round(k), np.ceil(k))
    near = np.where(on, np.round(k), np.floor(k + 0.5))
    return near * steps, lo * steps, hi * steps


@dataclass(frozen=True)
class Rounding:
    """A design rounded to the manufacturing steps: of every floor/ceiling choice, the one that
    keeps the largest margin to the limits.

    Attributes
    ----------
    exact : (14,)
        The design as given. [mm, deg]
    nearest : (14,)
        Each variable rounded to its nearest step (halves up). [mm, deg]
    nearest_accepted : bool
        Whether ``nearest`` is assemblable and accepted (kernel).
    made : (14,)
        What is built: of the accepted floor/ceiling choices the one with the largest margin
        (:func:`margin`; ties: the fewest changes from ``nearest``, then the first);
        ``nearest`` when no choice is accepted.
    made_accepted : bool
        Whether ``made`` is accepted.
    candidates, accepted_candidates : int
        Floor/ceiling choices evaluated (2^k, k the variables not on a step already) and how
        many of them are accepted.
    margin, nearest_margin : float
        The smallest graded margin of ``made`` and of ``nearest``: how far inside its limit the
        tightest criterion is, as a share of the limit (> 0 inside). [-]
    asf : float
        The achievement value of ``made`` to the goals. [-]
    rule : str
        The rule's description.
    """

    exact: np.ndarray
    nearest: np.ndarray
    nearest_accepted: bool
    made: np.ndarray
    made_accepted: bool
    candidates: int
    accepted_candidates: int
    margin: float
    nearest_margin: float
    asf: float
    rule: str

    @property
    def changed(self) -> list[int]:
        """Positions where ``made`` differs from ``nearest``. [-]"""
        return [int(j) for j in np.flatnonzero(self.made != self.nearest)]


#: at most this many floor/ceiling choices are evaluated in one kernel call (memory)
CANDIDATE_BATCH = 1 << 14


def round_design(x_deg: np.ndarray, cfg, s: SheetSettings) -> Rounding:
    """Round a design to the steps of ``s``: every floor/ceiling choice of the variables (2^14 =
    16,384 at most, evaluated by the compiled kernel, the drive included) is judged, and the
    accepted one with the largest margin to the limits (:func:`margin`) is made: the nearest
    rounding is one of them, and where it is accepted but close to a limit another choice keeps
    the made design further inside (issue 27: judge the design as it will be made).

    Parameters
    ----------
    x_deg : (14,)
        The design. [mm, deg]
    cfg : study.inputs.config.Config
        Model, acceptance limits and crank samples; ``[hybrid] scales`` for the achievement value.
    s : SheetSettings
        The steps.
    """
    x_deg = np.asarray(x_deg, dtype=float)
    nearest, lo, hi = _grid(x_deg, s.steps)
    free = np.flatnonzero(lo != hi)
    bits = (np.arange(1 << free.size)[:, None] >> np.arange(free.size)[None, :]) & 1
    X = np.repeat(nearest[None, :], len(bits), axis=0)
    X[:, free] = np.where(bits == 1, hi[free], lo[free])
    G = np.concatenate([evaluate_fg(to_core(X[i : i + CANDIDATE_BATCH]), cfg.mechanism, cfg.goals,
                                    cfg.samples, cfg.stages, cfg.acceptance, mass=cfg.mass)[1]
                        for i in range(0, len(X), CANDIDATE_BATCH)])  # fmt: skip
    ok = accepted_of(G)
    m = margin(G)
    near_row = int(np.flatnonzero(np.all(X == nearest, axis=1))[0])
    if ok.any():
        changes = np.sum(X != nearest, axis=1)
        pick = int(np.lexsort((changes, -np.where(ok, m, -np.inf)))[0])
    else:
        pick = near_row
    F, _ = evaluate_fg(to_core(X[pick]), cfg.mechanism, cfg.goals, cfg.samples)
    ranking = default_rule(cfg).do(F)
    return Rounding(
        exact=x_deg, nearest=nearest, nearest_accepted=bool(ok[near_row]), made=X[pick].copy(),
        made_accepted=bool(ok[pick]), candidates=len(X), accepted_candidates=int(ok.sum()),
        margin=float(m[pick]), nearest_margin=float(m[near_row]), asf=float(ranking.score[0]),
        rule=ranking.reason,
    )  # fmt: skip


# ---------------------------------------------------------------- tolerances


@dataclass(frozen=True)
class Tolerances:
    """The tolerance each dimension needs to keep ``min_share`` of the copies accepted.

    Attributes
    ----------
    design : (14,)
        The design the copies are made of. [mm, deg]
    one_at_a_time : (14,)
        Each dimension's tolerance with the other 13 exact: a multiple of ``resolution``. [mm, deg]
    share : (14,)
        The share of copies accepted at ``one_at_a_time``. [-] (>= min_share)
    share_above : (14,)
        The share one resolution step above it. [-] (< min_share unless ``capped``)
    capped : (14,) bool
        The share still held at the search's cap: the tolerance is at least the cap.
    factor : float
        The common factor k (a multiple of ``FACTOR_RESOLUTION``, at most 1) with which every
        dimension at once may take k times its one-at-a-time tolerance. [-]
    share_together, share_together_above : float
        The share with all 14 at k times their tolerances, and at k + ``FACTOR_RESOLUTION``. [-]
    resolution : (14,)
        The grid of the bisection. [mm, deg]
    samples, seed : int
        The copies and the seed of their errors. [-]
    min_share : float
        [-]
    limited_by : tuple of str
        Per dimension, the constraint the copies one resolution step wider fail most often
        (``study.model.metrics.constraint_names``: g1..g4 the dead points, a_* the acceptance
        criteria, then ``retune.PLACEMENT``: the path's place on the frame at another spacing); ""
        where the tolerance is capped.
    limited_at_mm : tuple of float
        Per dimension, the spacing at which they fail it most often [mm] (nan where capped).
    served_mm : tuple of float
        The spacings every copy is judged at, each with its made setting [mm].
    """

    design: np.ndarray
    one_at_a_time: np.ndarray
    share: np.ndarray
    share_above: np.ndarray
    capped: np.ndarray
    factor: float
    share_together: float
    share_together_above: float
    resolution: np.ndarray
    samples: int
    seed: int
    min_share: float
    limited_by: tuple[str, ...] = ()
    limited_at_mm: tuple[float, ...] = ()
    served_mm: tuple[float, ...] = ()

    @property
    def together(self) -> np.ndarray:
        """Each dimension's tolerance when all are made to tolerance at once. [mm, deg] (14,)"""
        return self.factor * self.one_at_a_time


#: the grid of the common factor of the tolerances together [-]
FACTOR_RESOLUTION = 0.001


def _one_at_a_time(e: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """The deviations of the copies with one dimension j in error at a time, e[:, j] tol[j],
    dimension-major. (14 n, 14) [mm, deg]"""
    n, d = e.shape
    D = np.zeros((d, n, d))
    for j in range(d):
        D[j, :, j] = e[:, j] * tol[j]
    return D.reshape(-1, d)


def _shares_one(x_deg: np.ndarray, tol: np.ndarray, e: np.ndarray, cfg, settings=()) -> np.ndarray:
    """Per dimension j: the share of copies x + e[:, j] tol[j] (only j in error) accepted. (14,)"""
    n, d = e.shape
    return accepted_where_served(cfg, x_deg, _one_at_a_time(e, tol), settings).reshape(d, n).mean(axis=1)


def _limiting(x_deg: np.ndarray, tol: np.ndarray, e: np.ndarray, cfg, settings=()) -> list[tuple[str, float]]:
    """Per dimension j: the constraint and the spacing [mm] at which the most copies with only j
    in error (at ``tol[j]``) fail (("", nan) where none fails; ties to the configured spacing):
    over the configured spacing and every spacing of ``settings`` with its made setting, where
    the path's place on the frame counts too (``retune.PLACEMENT``). Each spacing's failures are
    counted over all the copies, those another spacing rejects too. (14,)"""
    from study.search.retune import PLACEMENT

    n, d = e.shape
    D = _one_at_a_time(e, tol)
    X = x_deg[None, :] + D
    _, G = evaluate_fg(to_core(X), cfg.mechanism, cfg.goals, cfg.samples, cfg.stages,
                       cfg.acceptance, mass=cfg.mass)  # fmt: skip
    at = [(float(cfg.mechanism.spacing), G)]
    others = other_spacings(cfg, settings)
    if others:
        copies = copies_of(cfg, x_deg, D)
        at += [
            (m["spacing_mm"], copies_constraints_at(cfg, m["spacing_mm"], copies, m["x_deg"])) for m in others
        ]
    names = [*constraint_names(cfg.goals, cfg.acceptance), *PLACEMENT]
    counts = []  # (spacing, (d, K)) failures per dimension and constraint
    for spacing, G in at:
        bad = G.reshape(d, n, -1) > 0
        bad[:, :, :4] |= G.reshape(d, n, -1)[:, :, :4] >= 0
        counts.append((spacing, bad.sum(axis=1)))
    out = []
    for j in range(d):
        spacing, c = max(((s, c[j]) for s, c in counts), key=lambda sc: sc[1].max())
        out.append((names[int(c.argmax())], spacing) if c.max() > 0 else ("", float("nan")))
    return out


def _share_all(x_deg: np.ndarray, tol: np.ndarray, e: np.ndarray, cfg, settings=()) -> float:
    """The share of copies x + e tol (every dimension in error) accepted. [-]"""
    return float(accepted_where_served(cfg, x_deg, e * tol[None, :], settings).mean())


def find_tolerances(x_deg: np.ndarray, cfg, s: SheetSettings, settings: list[dict] = ()) -> Tolerances:
    """The tolerance each dimension needs so that at least ``s.min_share`` of the manufactured
    copies stay accepted, one dimension at a time (bisection on the share, common random numbers,
    all 14 dimensions in one kernel call per step and spacing), and the common factor of all 14
    together. A
    copy is accepted where it is accepted at the configured spacing and at every spacing of
    ``settings`` with its made setting (``spacing.accepted_where_served``: the spacings the sheet
    says the design serves).

    Parameters
    ----------
    x_deg : (14,)
        An accepted design (InputError otherwise: no tolerance keeps it accepted). [mm, deg]
    cfg : study.inputs.config.Config
        Model, acceptance limits and crank samples.
    s : SheetSettings
        Copies, seed, share, resolution and cap.
    settings : list of dict
        ``spacing_mm`` and the made setting ``x_deg`` (14,) [mm, deg] of each spacing served,
        every one accepted (``sheet.served_settings``: the sheet's); none: the configured spacing
        alone.
    """
    x_deg = np.asarray(x_deg, dtype=float)
    exact = np.zeros((1, len(x_deg)))
    for judged, where in (((), ""), (settings, " at every spacing of its settings")):
        if not accepted_where_served(cfg, x_deg, exact, judged)[0]:
            raise InputError(f"the design is not accepted{where}: no tolerance keeps it accepted")
    e = copy_errors(s.seed, s.tolerance_samples)
    res = s.resolutions
    # integer bisection on the grid k * res: share(lo) >= min_share > share(hi), or hi is the cap
    lo = np.zeros(len(res), dtype=np.int64)
    hi = np.floor(s.caps / res + 1e-9).astype(np.int64)
    share_lo = np.ones(len(res))
    share_hi = _shares_one(x_deg, hi * res, e, cfg, settings)
    capped = share_hi >= s.min_share
    lo[capped], share_lo[capped] = hi[capped], share_hi[capped]
    while np.any(~capped & (hi - lo > 1)):
        mid = np.where(~capped & (hi - lo > 1), (lo + hi) // 2, lo)
        share_mid = _shares_one(x_deg, mid * res, e, cfg, settings)
        up = ~capped & (hi - lo > 1) & (share_mid >= s.min_share)
        down = ~capped & (hi - lo > 1) & (share_mid < s.min_share)
        lo[up], share_lo[up] = mid[up], share_mid[up]
        hi[down], share_hi[down] = mid[down], share_mid[down]
    tol = lo * res
    limited = _limiting(x_deg, np.where(capped, 0.0, hi * res), e, cfg, settings)
    limited = [("", float("nan")) if c else at for c, at in zip(capped, limited)]
    # the common factor on its own grid, within [0, 1]
    top = round(1.0 / FACTOR_RESOLUTION)
    k_lo, k_hi = 0, top
    s_lo, s_hi = 1.0, _share_all(x_deg, tol, e, cfg, settings)
    if s_hi >= s.min_share:
        k_lo, s_lo = k_hi, s_hi
        s_hi = _share_all(x_deg, tol * (1.0 + FACTOR_RESOLUTION), e, cfg, settings)
    while k_hi - k_lo > 1:
        mid = (k_lo + k_hi) // 2
        sm = _share_all(x_deg, tol * mid * FACTOR_RESOLUTION, e, cfg, settings)
        if sm >= s.min_share:
            k_lo, s_lo = mid, sm
        else:
            k_hi, s_hi = mid, sm
    return Tolerances(
        design=x_deg, one_at_a_time=tol, share=share_lo,
        share_above=np.where(capped, np.nan, share_hi), capped=capped,
        factor=k_lo * FACTOR_RESOLUTION, share_together=s_lo, share_together_above=s_hi,
        resolution=res, samples=s.tolerance_samples, seed=s.seed, min_share=s.min_share,
        limited_by=tuple(name for name, _ in limited), limited_at_mm=tuple(s for _, s in limited),
        served_mm=tuple(sorted({float(cfg.mechanism.spacing), *(m["spacing_mm"] for m in settings)})),
    )  # fmt: skip


def share_one(
    x_deg: np.ndarray, j: int, tol: float, cfg, s: SheetSettings, settings: list[dict] = ()
) -> float:
    """The share of the copies of :func:`find_tolerances` accepted with dimension ``j`` alone
    made to +-``tol`` (the same copies' errors, judged at the same spacings). [-]"""
    e = copy_errors(s.seed, s.tolerance_samples)
    d = np.zeros_like(e)
    d[:, j] = e[:, j] * tol
    return float(accepted_where_served(cfg, np.asarray(x_deg, dtype=float), d, settings).mean())


# ---------------------------------------------------------------- general tolerances (ISO 2768-1)

#: ISO 2768-1 permissible deviations of linear dimensions: (upper end of the nominal range [mm],
#: fine "f" [mm], medium "m" [mm]); the ranges start above 0.5 mm
ISO2768_LINEAR = ((3.0, 0.05, 0.1), (6.0, 0.05, 0.1), (30.0, 0.1, 0.2), (120.0, 0.15, 0.3),
                  (400.0, 0.2, 0.5), (1000.0, 0.3, 0.8), (2000.0, 0.5, 1.2), (4000.0, 0.5, 2.0))  # fmt: skip
#: ISO 2768-1 permissible deviations of angles by the shorter leg: (upper end of its length [mm],
#: deviation [deg]), the same for f and m (1°, 30', 20', 10', 5')
ISO2768_ANGULAR = ((10.0, 1.0), (50.0, 0.5), (120.0, 1 / 3), (400.0, 1 / 6), (np.inf, 1 / 12))
#: the legs of each angle of the design vector: theta1 (AB = l1), theta2 (AC = l2), alpha (DE = l4,
#: DG = l7), beta (GH = l9, GP = l10), gamma (the cranks l3, l6); indices into l1..l9, 9 for l10
ANGLE_LEGS = {9: (0,), 10: (1,), 11: (3, 6), 12: (8, 9), 13: (2, 5)}


def iso2768_tolerances(x_deg: np.ndarray, tolerance_class: str, l10: float = 300.0) -> np.ndarray:
    """The general tolerances of ISO 2768-1 class "f" (fine) or "m" (medium) of a design's 14
    dimensions: each length by its nominal size, each angle by its shorter leg. (14,) [mm, deg]"""
    k = {"f": 1, "m": 2}[tolerance_class]
    x_deg = np.asarray(x_deg, dtype=float)
    lengths = np.append(x_deg[:9], l10)
    out = np.empty(14)
    for j in range(9):
        out[j] = next(row[k] for row in ISO2768_LINEAR if x_deg[j] <= row[0])
    for j, legs in ANGLE_LEGS.items():
        out[j] = next(dev for top, dev in ISO2768_ANGULAR if min(lengths[list(legs)]) <= top)
    return out


def iso2768_shares(x_deg: np.ndarray, cfg, s: SheetSettings, settings: list[dict] = ()) -> dict[str, float]:
    """The share of manufactured copies accepted under ISO 2768-1 class f and class m: the copies'
    errors of the sheet's Monte Carlo (``copy_errors(s.seed, s.tolerance_samples)``) scaled by each
    dimension's general tolerance, judged at the configured spacing and at every spacing of
    ``settings`` with its made setting (:func:`find_tolerances`). {"f": share, "m": share} [-]"""
    e = copy_errors(s.seed, s.tolerance_samples)
    x_deg = np.asarray(x_deg, dtype=float)
    l10 = float(cfg.mechanism.l10)
    return {c: float(accepted_where_served(cfg, x_deg, e * iso2768_tolerances(x_deg, c, l10)[None, :],
                                           settings).mean()) for c in ("f", "m")}  # fmt: skip


def iso2768_class(shares: dict[str, float], min_share: float) -> str | None:
    """The coarsest ISO 2768-1 class ("m", then "f") that keeps ``min_share`` of the copies
    accepted (:func:`iso2768_shares`), or None: the design needs tighter tolerances."""
    return next((c for c in ("m", "f") if shares.get(c, 0.0) >= min_share), None)


# ---------------------------------------------------------------- the recommendation as made

#: at most this many exact candidates, in the rule's order, are rounded before the search gives up
MADE_TRIES = 50


@dataclass(frozen=True)
class Made:
    """One candidate as made (:func:`judge_made`)."""

    rounding: Rounding  #: its rounding to the sheet's steps
    serves: bool  #: accepted as made, and (a grower's range) served at every spacing of it
    share: float  #: its copies accepted: at every spacing of the range where it serves it [-]
    settings: list  #: its made setting at each spacing of the range (``spacing.serves_range``)


def judge_made(exact: np.ndarray, cfg, s: SheetSettings, found=None, min_share: float = 0.0) -> Made:
    """The exact design exact (14,) [mm, deg] as made: rounded by :func:`round_design`, the share
    of its copies accepted at the configured spacing (``sensitivity.tolerance_share``); where
    ``[spacing] range_mm`` is wider and that share reaches ``min_share``, whether it serves every
    spacing of the range with made settings (``spacing.serves_range``, ``found``: the stored row
    of the exact design) and the share of its copies accepted at every one
    (``spacing.range_tolerance_share``)."""
    from study.experiments.sensitivity import tolerance_share
    from study.search.retune import range_grid

    r = round_design(exact, cfg, s)
    share = float(tolerance_share(r.made[None, :], cfg)[0]) if r.made_accepted else 0.0
    serves, settings = r.made_accepted, []
    if serves and len(range_grid(cfg)) > 1:
        if share < min_share:
            return Made(r, False, share, [])
        serves, settings = serves_range(cfg, r.made, s.steps, s.seed, found)
        share = range_tolerance_share(cfg, r.made, settings) if serves else share
    return Made(r, serves, share, settings)


def made_recommendation(fronts, cfg, tries: int = MADE_TRIES) -> dict:
    """The recommendation as the workshop makes it (issue 27 item 4): the default rule's
    candidates over the union of the global fronts (``decide.recommend_over_studies``), in its
    order; each is rounded to ``[sheet]``'s steps by :func:`round_design` (the largest margin),
    and the first whose made design is accepted, keeps ``[robustness] min_share`` of its
    manufactured copies accepted (``tolerance_share`` of the made values) and, where ``[spacing]
    range_mm`` is wider than the configured spacing, serves every ``check_step_mm`` of it with
    a made setting (``spacing.serves_range``, which tries the settings the engineering search
    stored with the exact design too) and keeps that share of its copies accepted at every one
    of them with those settings (``spacing.range_tolerance_share``: its ``tolerance_share``)
    is recommended, with its made setting at each spacing of
    the range (``gamma_at_S_deg``, ...: the sheet's). Its
    row is the made design's, evaluated anew (``results.rows.design_frame``), with the exact
    design beside it (``exact_l1_mm``, ...), ``made_margin`` [-], ``tolerance_share`` of the made
    design, ``score`` and ``reason``. Where none of the first ``tries`` survives rounding, the
    exact recommendation is returned and its reason says so.

    Parameters
    ----------
    fronts : mapping of study name -> DataFrame
        The global fronts, as ``decide.recommend_over_studies`` takes them.
    cfg : study.inputs.config.Config
        The model, ``[robustness]`` and ``[sheet]``.
    """
    from study.model.units import DESIGN_COLUMNS
    from study.results.decide import recommend_over_studies
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives
    from study.search.retune import Adjustment, range_grid

    s = SheetSettings.from_config(cfg)
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    grid = range_grid(cfg)
    wide = len(grid) > 1  # a grower's range beyond the configured spacing: served with made settings
    span = f"{grid[0]:g}..{grid[-1]:g} mm every {cfg['spacing']['check_step_mm']:g} mm"
    min_share = float(cfg["robustness"]["min_share"])
    cols = list(DESIGN_COLUMNS)
    remaining = {k: f.reset_index(drop=True) for k, f in fronts.items()}
    first = None
    for attempt in range(tries):
        try:
            rec = recommend_over_studies(remaining, cfg)
        except InputError:  # every candidate tried
            break
        if first is None:
            first = rec
        row = rec["row"]
        exact = row[cols].to_numpy(dtype=float)[0]
        m = judge_made(exact, cfg, s, row.iloc[0], min_share)
        r, share, settings = m.rounding, m.share, m.settings
        if m.serves and share >= min_share:
            made = design_frame(to_core(r.made)[None, :], cfg, f_paper)
            made[cols] = r.made[None, :]  # the drawing's numbers, not their round trip through radians
            for m in settings:  # the made setting at each spacing of the range, for the sheet
                for name in Adjustment.of(cfg).names:
                    made[setting_column(name, m["spacing_mm"])] = m["x_deg"][cols.index(name)]
            for c in cols:
                made[f"exact_{c}"] = exact[cols.index(c)]
            made["made_margin"], made["tolerance_share"] = r.margin, share
            made["study"], made["score"] = row["study"].iloc[0], row["score"].iloc[0]
            reason = (f"{rec['reason']}; as made: rounded to {s.step_mm:g} mm / {s.step_deg:g}° with the"
                      f" largest margin of its {r.candidates:,} floor/ceiling choices ({r.margin:.1%} of a"
                      f" limit for its tightest criterion), {share:.0%} of its copies accepted"
                      + (f" at every spacing, serving {span} with made settings" if wide else "")
                      + (f"; {attempt} ranked before it failed as made" if attempt else ""))  # fmt: skip
            made["reason"] = reason
            return {**rec, "row": made, "reason": reason, "made": True, "tries": attempt + 1}
        study = row["study"].iloc[0]
        f = remaining[study]
        keep = ~np.all(f[cols].to_numpy(dtype=float) == exact[None, :], axis=1)
        remaining[study] = f[keep].reset_index(drop=True)
        if not len(remaining[study]):
            remaining.pop(study)
        if not remaining:
            break
    if first is None:
        raise InputError("the fronts are empty: nothing to choose from")
    kept = f"keeps {min_share:.0%} of its copies accepted"
    kept += f" at every spacing and serves {span}" if wide else ""
    reason = f"{first['reason']}; none of the first {tries} stays accepted as made, {kept}: the exact design"
    row = first["row"].assign(reason=reason)
    return {**first, "row": row, "reason": reason, "made": False, "tries": tries}
