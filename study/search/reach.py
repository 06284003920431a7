"""The widest connected interval of plant spacings one mechanism serves, grown one check step at a
time (issue 27): the search behind the reach study (``study.experiments.spacing.widest_interval``:
which adjustment buys which range) and the engineering study's start toward a grower's range
(``study.search.hybrid``: a wide range is reached from the configured spacing outward, not from
random designs at once).

At each step a multi-spacing DE (:func:`study.search.phases.de_phase` along Das-Dennis
directions, the least violating design kept) runs on the grid of the interval one step wider,
started from the feasible designs of the step before (:func:`warm`); a side whose step finds no
design accepted at every spacing of its grid, in its ``ReachSettings.retries`` further attempts
too, is closed (a wider interval only adds constraints).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from study.inputs.config import Config
from study.search.phases import de_phase, everywhere_directions
from study.search.problem import Archive
from study.search.retune import Adjustment, SpacingProblem, check_grid, violation

__all__ = ["ReachSettings", "Tracked", "warm", "Growth", "directions", "grow"]


@dataclass(frozen=True)
class ReachSettings:
    """Budget of the search for the widest interval of spacings one mechanism serves (issue 27
    item 2), per adjustment set and expansion step (every search seeded)."""

    seed: int = 1  #: one search per adjustment set, its generator seeded by this
    pop_size: int = 16  #: DE population per direction
    n_gen: int = 60  #: DE generations of each expansion step
    directions: int = 1  #: Das-Dennis partitions of its directions in 5-D (1: 5 directions)
    #: further attempts at a step no design served before its side is closed, the k-th with
    #: (k + 1) x ``n_gen`` generations and the last attempt's least violating design in its start
    retries: int = 0


class Tracked:
    """The problem as ``de_phase`` sees it, keeping every feasible design in an archive and the
    least violating design seen."""

    def __init__(self, problem: SpacingProblem):
        self.problem, self.xl, self.xu, self.n_var = problem, problem.xl, problem.xu, problem.n_var
        self.archive = Archive()
        self.closest, self.closest_violation = None, np.inf

    def evaluate_fg(self, z):
        F, G = self.problem.evaluate_fg(z)
        self.archive.add(z, F, G)
        v = violation(G)
        k = int(np.argmin(v))
        if v[k] < self.closest_violation:
            self.closest, self.closest_violation = z[k].copy(), float(v[k])
        return F, G


def warm(problem: SpacingProblem, feasible: np.ndarray, old: SpacingProblem | None, shape, rng,
         extra: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """Start populations (D, P, n_var) of ``problem``: the designs ``feasible`` of ``old`` (their
    setting at each spacing of ``problem`` taken from the nearest spacing ``old`` serves) and the
    designs ``extra`` (already in ``problem``'s layout), cycled, every copy after the first
    perturbed by 1 % of each variable's range; uniform random designs where there are none."""
    D, P = shape
    lb, ub = problem.xl, problem.xu
    parts = [] if extra is None or not len(extra) else [extra]
    if old is not None and len(feasible):
        k = len(problem.adjustment.names)
        served = np.array((problem.cfg.mechanism.spacing, *old.others))
        z = np.empty((len(feasible), problem.n_var))
        z[:, :14] = feasible[:, :14]
        for j, s in enumerate(problem.others):
            near = int(np.argmin(np.abs(served - s)))  # 0: the configured spacing's own setting
            own = feasible[:, problem.adjustment.index]
            z[:, 14 + j * k : 14 + (j + 1) * k] = (
                own if near == 0 else feasible[:, 14 + (near - 1) * k : 14 + near * k]
            )
        parts.append(z)
    if not parts:
        return lb + rng.random((D, P, problem.n_var)) * (ub - lb)
    z = np.concatenate(parts)[: D * P]
    start = z[np.arange(D * P) % len(z)]
    noise = rng.normal(0.0, 0.01, start.shape) * (ub - lb)
    noise[: len(z)] = 0.0
    return np.clip(start + noise, lb, ub).reshape(D, P, problem.n_var)


def directions(cfg: Config, s: ReachSettings) -> np.ndarray:
    """The weights of a growth step's DE populations, one row per direction: the everywhere
    phase's floored Das-Dennis set with ``s.directions`` partitions. [-]"""
    return everywhere_directions({"hybrid": {**cfg["hybrid"], "everywhere_partitions": s.directions}})


@dataclass
class Growth:
    """What :func:`grow` reached: the interval ``lo``..``hi`` served [mm], the problem of its grid
    (``served``) and its designs accepted at every spacing of it (``feasible``, empty where not
    even the configured spacing is served), per side the problem of the first interval not
    served and its least violating design (``failed``; both sides the configured spacing's
    where that fails), and the evaluations spent."""

    lo: float
    hi: float
    served: SpacingProblem
    feasible: np.ndarray
    failed: dict[str, tuple[SpacingProblem, np.ndarray]]
    evaluations: int


def grow(
    cfg: Config, adjustment: Adjustment, limits: tuple[float, float], s: ReachSettings,
    rng: np.random.Generator, start: np.ndarray | None = None,
    extra: Callable[[SpacingProblem], np.ndarray | None] | None = None,
    first: tuple[float, float] | None = None,
) -> Growth:  # fmt: skip
    """Grow the interval of spacings served with ``adjustment`` from the configured spacing,
    every ``[spacing] check_step_mm``, below first (growers plant rapeseed below the paper's
    300 mm), then above, in turn, within ``limits`` [mm]; where ``first`` [mm] is given, within
    it first, until both its sides close, then on within ``limits`` on each side that closed at
    ``first``'s end rather than on a step no design served (``first`` changes nothing where the
    configured spacing lies outside it); a step no design serves is tried ``s.retries`` times
    more before its side closes. ``start`` (N, 14) [mm, rad],
    optional: designs the first step starts from instead of random ones; ``extra(problem)``,
    optional: further designs in every step's start population, in that step's layout."""
    s0, step = float(cfg.mechanism.spacing), float(cfg["spacing"]["check_step_mm"])
    h = cfg["hybrid"]
    W = directions(cfg, s)
    evaluations = 0

    def attempt(a: float, b: float, feasible, old, n_gen: int, closest=None):
        nonlocal evaluations
        problem = SpacingProblem(cfg, adjustment, check_grid(a, b, step))
        tracked = Tracked(problem)
        given = (None if closest is None else closest[None, :], None if extra is None else extra(problem))
        more = [e for e in given if e is not None and len(e)]
        z0 = warm(problem, feasible, old, (len(W), s.pop_size), rng, np.concatenate(more) if more else None)
        de_phase(tracked, z0, W * np.asarray(h["scales"], dtype=float), n_gen, rng, least_violating=True)
        evaluations += problem.n_evals
        return problem, tracked

    def step_of(a: float, b: float, feasible, old):
        """One step, tried again ``s.retries`` times (each longer) while no design serves it."""
        problem, tracked = attempt(a, b, feasible, old, s.n_gen)
        for k in range(s.retries):
            if len(tracked.archive):
                break
            problem, tracked = attempt(a, b, feasible, old, (k + 2) * s.n_gen, tracked.closest)
        return problem, tracked

    lo = hi = s0
    at_s0 = SpacingProblem(cfg, adjustment, [s0])
    served, tracked = step_of(s0, s0, *((np.empty((0, 14)), None) if start is None else (start, at_s0)))
    feasible = tracked.archive.X
    if not len(feasible):
        return Growth(lo, hi, served, feasible, dict.fromkeys(("below", "above"), (served, tracked.closest)),
                      evaluations)  # fmt: skip
    failed: dict[str, tuple[SpacingProblem, np.ndarray]] = {}
    bounds = [limits] if first is None else [(max(first[0], limits[0]), min(first[1], limits[1])), limits]
    for bound in bounds:
        sides = [side for side in ("below", "above") if side not in failed]
        while sides:
            for side in list(sides):
                a, b = (lo - step, hi) if side == "below" else (lo, hi + step)
                if a < bound[0] - 1e-9 or b > bound[1] + 1e-9:
                    sides.remove(side)
                    continue
                problem, tracked = step_of(a, b, feasible, served)
                if len(tracked.archive):
                    lo, hi, served, feasible = a, b, problem, tracked.archive.X
                else:
                    failed[side] = (problem, tracked.closest)
                    sides.remove(side)
    return Growth(lo, hi, served, feasible, failed, evaluations)
