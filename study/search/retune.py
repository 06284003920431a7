"""Re-tuning a design for another plant spacing by the workshop's adjustments (issue 20).

A transplanter changes its spacing by the ratio between its ground wheel and the planting
mechanism; a design then plants well at other spacings only if a cheap adjustment re-tunes it:
the parameters named in ``[spacing] adjustable`` (by default the crank phase gamma and the angle
theta1 of pivot B about A, which keeps the cranks' centre distance, so a gear coupling still
meshes), the rest of the design unchanged, within the search bounds (``[bounds]``, by default
the paper's).

The rule (:func:`rank_key`): a setting accepted at that spacing (every dead-point constraint and
every acceptance criterion, the drive included) beats one that is not; of two accepted settings
the one closer to the goals, by the achievement scalarising function ASF = max_i f_i / s_i (goals
f = 0, scales ``[hybrid] scales``: the hybrid phase's measure of distance to the goals); of two
that are not, the one with the smaller total violation (the sum of the positive graded margins).
The search (:func:`retune`) is DE/rand/1/bin over the adjustable parameters only, its first
population holding the design's own setting, with elitist replacement: it never returns a
setting worse by the rule than the design's own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from study.inputs.config import Config
from study.model.kernel import KERNEL_METRICS, POSITION_METRICS, evaluate_fg
from study.model.units import DESIGN_COLUMNS
from study.search.de import de_trials

GAMMA = DESIGN_COLUMNS.index("gamma_deg")


@dataclass(frozen=True)
class Adjustment:
    """The adjustable design variables (``[spacing] adjustable``) and the coupling's step."""

    names: tuple[str, ...]  #: design columns, e.g. ("gamma_deg", "theta1_deg")
    gamma_step: float = 0.0  #: a coupling re-phasing in steps of this only; 0: any angle [rad]

    @classmethod
    def of(cls, cfg: Config) -> Adjustment:
        """The adjustment of a configuration's ``[spacing]`` section."""
        s = cfg["spacing"]
        return cls(tuple(s["adjustable"]), float(np.radians(s["gamma_step_deg"])))

    @property
    def index(self) -> np.ndarray:
        """Positions of the adjustable variables in the design vector. (k,) int"""
        return np.array([DESIGN_COLUMNS.index(n) for n in self.names], dtype=int)

    def bounds(self, cfg: Config) -> tuple[np.ndarray, np.ndarray]:
        """The search bounds of the adjustable variables (``cfg.bounds``), core units. (k,), (k,)"""
        lb, ub = cfg.bounds_core()
        return lb[self.index], ub[self.index]

    def apply(self, x: np.ndarray, values: np.ndarray, cfg: Config) -> np.ndarray:
        """Designs x (14,) with the adjustable variables set to ``values`` (P, k), the phase
        snapped to the coupling's steps from x's own gamma (within ``cfg``'s bounds). (P, 14)"""
        out = np.repeat(np.asarray(x, dtype=float)[None, :], len(values), axis=0)
        out[:, self.index] = values
        if self.gamma_step > 0 and GAMMA in self.index:
            lb, ub = (b[GAMMA] for b in cfg.bounds_core())
            k = np.round((out[:, GAMMA] - x[GAMMA]) / self.gamma_step)
            g = x[GAMMA] + k * self.gamma_step
            g = np.where(g > ub, g - self.gamma_step, g)
            out[:, GAMMA] = np.where(g < lb, g + self.gamma_step, g)
        return out


#: the constraints of a setting's place on the frame, after the acceptance margins (issue 27)
PLACEMENT = ("receiving_shift", "receiving_turn", "lowest_shift")
#: the columns of ``POSITION_METRICS`` in the kernel's metrics
POSITION = [KERNEL_METRICS.index(k) for k in POSITION_METRICS]


@dataclass(frozen=True)
class Placement:
    """How far a setting may move the path on the frame from the design's own setting
    (``[spacing] receiving_shift_max_mm``, ``receiving_turn_max_deg``, ``lowest_shift_max_mm``).

    The frame carries the feeder, which hands the seedling to the duckbill at the receiving point
    c, and rides at a set height above the soil: a setting that serves another spacing must keep
    P at c (frame coordinates) within ``receiving_shift`` of where the design's own setting has
    it, theta10 there within ``receiving_turn``, and the lowest point's height within
    ``lowest_shift`` (what the frame's depth setting can take up)."""

    receiving_shift: float = 5.0  #: [mm]
    receiving_turn: float = float(np.radians(3.0))  #: [rad]
    lowest_shift: float = 20.0  #: [mm]

    @classmethod
    def of(cls, cfg: Config) -> Placement:
        """The limits of a configuration's ``[spacing]`` section."""
        s = cfg["spacing"]
        return cls(float(s["receiving_shift_max_mm"]), float(np.radians(s["receiving_turn_max_deg"])),
                   float(s["lowest_shift_max_mm"]))  # fmt: skip

    def shifts(self, position: np.ndarray, own: np.ndarray) -> np.ndarray:
        """|P(c) - P(c) own| [mm], |theta10(c) - own| [rad] (wrapped) and |Y_lowest - own| [mm] of
        settings whose ``POSITION_METRICS`` are ``position`` (N, 4) against ``own`` (N, 4) or (4,).
        (N, 3)"""
        d = position - own
        turn = (d[:, 2] + np.pi) % (2 * np.pi) - np.pi
        return np.stack([np.hypot(d[:, 0], d[:, 1]), np.abs(turn), np.abs(d[:, 3])], axis=1)

    def margins(self, shifts: np.ndarray) -> np.ndarray:
        """Graded constraints (<= 0 kept) of ``shifts`` (N, 3): (shift - limit) / limit. (N, 3)"""
        return shifts / np.array([self.receiving_shift, self.receiving_turn, self.lowest_shift]) - 1.0


@dataclass(frozen=True)
class AtSpacing:
    """Settings evaluated at one spacing: f1..f5, every constraint (g1..g4, the acceptance
    margins with the drive's, then the ``PLACEMENT`` margins) and the shifts behind the last."""

    F: np.ndarray  #: (N, 5)
    G: np.ndarray  #: (N, 14) [-]
    shifts: np.ndarray  #: (N, 3) [mm, rad, mm]
    position: np.ndarray  #: (N, 4) ``POSITION_METRICS`` [mm, mm, rad, mm]
    metrics: np.ndarray  #: (N, 13) ``KERNEL_METRICS``


def evaluate_at(cfg: Config, x: np.ndarray, own: np.ndarray | None = None) -> AtSpacing:
    """Designs x (N, 14) at the operating point of ``cfg`` (the kernel), judged where the frame
    holds things too: the shifts of their path against ``own`` (N, 4) or (4,), the
    ``POSITION_METRICS`` of the design's own setting (:func:`position_of`); None: x are the
    designs' own settings (shifts 0)."""
    A = np.empty((len(x), len(KERNEL_METRICS)))
    F, G = evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A)
    position = A[:, POSITION]
    shifts = Placement.of(cfg).shifts(position, position if own is None else own)
    G = np.concatenate([G, Placement.of(cfg).margins(shifts)], axis=1)
    return AtSpacing(F, G, shifts, position, A)


def position_of(cfg: Config, x: np.ndarray) -> np.ndarray:
    """Where the path of designs x (N, 14) is on the frame (``POSITION_METRICS``; the geometry
    alone: the same at every spacing). (N, 4) [mm, mm, rad, mm]"""
    return evaluate_at(cfg, x).position


def violation(G: np.ndarray) -> np.ndarray:
    """The total violation: the sum of the positive margins (0: accepted). (N,) [-]

    An infinite margin (a design that does not close) counts as the largest float; two of them
    sum to inf, which is what it means: numpy's overflow warning is silenced, not the value."""
    with np.errstate(over="ignore"):
        return np.maximum(np.nan_to_num(G, nan=1.0), 0.0).sum(axis=-1)


def asf(F: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """max_i f_i / s_i: the distance to the goals (f = 0) the rule ranks accepted settings by. (N,)"""
    return np.max(F / scales, axis=-1)


def rank_key(F: np.ndarray, G: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """One number per setting that orders them by the rule (smaller is better): the ASF where
    accepted, otherwise a value above every ASF that grows with the violation. (N,)"""
    v, a = violation(G), asf(F, scales)
    return np.where(v <= 0, a, 1e12 + v)


@dataclass(frozen=True)
class Retuned:
    """The best setting found at one spacing."""

    spacing_mm: float
    x: np.ndarray  #: the re-tuned design (14,) [mm, rad]
    f: np.ndarray  #: its f1..f5 at that spacing (5,)
    g: np.ndarray  #: its constraints there, its place on the frame's last (14,)
    shifts: np.ndarray  #: its path's shifts on the frame from the design's own setting (3,) [mm, rad, mm]
    key: float  #: its rank key (``rank_key``)
    own_key: float  #: the design's own setting's rank key there
    evaluations: int


def retune(
    cfg: Config,
    x: np.ndarray,
    spacing_mm: float,
    adjustment: Adjustment,
    rng: np.random.Generator,
    pop_size: int = 24,
    n_gen: int = 40,
) -> Retuned:
    """The best setting of ``adjustment`` for design x (14,) at ``spacing_mm``, the rate kept.

    DE/rand/1/bin (``study.search.de.de_trials``) over the adjustable variables, ``pop_size`` settings
    (the design's own first, the others uniform within the bounds from ``rng``), ``n_gen``
    generations; a trial replaces its target when its rank key is no larger. Every setting is
    judged where its path is on the frame too (:class:`Placement`, against the design's own)."""
    at = cfg.at_spacing(spacing_mm)
    scales = np.asarray(cfg["hybrid"]["scales"], dtype=float)
    lb, ub = adjustment.bounds(cfg)
    x = np.asarray(x, dtype=float)
    own_position = position_of(cfg, x[None, :])[0]
    P = np.concatenate([x[adjustment.index][None, :], lb + rng.random((pop_size - 1, lb.size)) * (ub - lb)])
    X = adjustment.apply(x, P, cfg)
    P = X[:, adjustment.index]
    r = evaluate_at(at, X, own_position)
    F, G, S = r.F, r.G, r.shifts
    key = rank_key(F, G, scales)
    own_key = float(key[0])
    for _ in range(n_gen):
        T = adjustment.apply(x, de_trials(P[None], lb, ub, rng)[0], cfg)
        t = evaluate_at(at, T, own_position)
        kt = rank_key(t.F, t.G, scales)
        better = kt <= key
        X[better], F[better], G[better], S[better], key[better] = T[better], t.F[better], t.G[better], \
            t.shifts[better], kt[better]  # fmt: skip
        P = X[:, adjustment.index]
    b = int(np.argmin(key))
    return Retuned(float(spacing_mm), X[b].copy(), F[b].copy(), G[b].copy(), S[b].copy(), float(key[b]),
                   own_key, pop_size * (n_gen + 1))  # fmt: skip


def check_grid(lo: float, hi: float, step: float) -> np.ndarray:
    """The spacings checked from lo to hi every step, both ends included. [mm]"""
    return lo + step * np.arange(int(round((hi - lo) / step)) + 1)


def range_grid(cfg: Config) -> np.ndarray:
    """The spacings a grower's range asks to be served: ``[spacing] range_mm`` every
    ``check_step_mm``. [mm]"""
    lo, hi = (float(v) for v in cfg["spacing"]["range_mm"])
    return check_grid(lo, hi, float(cfg["spacing"]["check_step_mm"]))


class SpacingProblem:
    """The multi-spacing problem (issue 20): one mechanism, one setting of the adjustable
    variables per other spacing of ``[spacing] spacings_mm``.

    Variables: the 14 design variables (used as they are at the configured spacing), then, for
    each other spacing in the list's order, one value per adjustable variable, all within the
    search bounds (``cfg.bounds``: ``[bounds]`` over the paper's). Objectives: f1..f5 at the
    configured spacing. Constraints (<= 0): the dead points and the acceptance margins at the
    configured spacing, then the same of the adjusted design at each other spacing with its
    place on the frame (:class:`Placement`, against the mechanism's own setting; graded, so
    pymoo sees no ties). Duck-types what
    ``study.search.phases.de_phase`` reads (``xl``, ``xu``, ``n_var``, ``evaluate_fg``).
    """

    def __init__(self, cfg: Config, adjustment: Adjustment | None = None, spacings=None):
        """``adjustment`` (default ``Adjustment.of(cfg)``) and the ``spacings`` [mm] to serve
        (default ``[spacing] spacings_mm``) besides the configured one."""
        self.cfg = cfg
        self.adjustment = Adjustment.of(cfg) if adjustment is None else adjustment
        s0 = cfg.mechanism.spacing
        spacings = cfg["spacing"]["spacings_mm"] if spacings is None else spacings
        self.others = tuple(float(s) for s in spacings if abs(s - s0) > 1e-9)
        self.at = [cfg.at_spacing(s) for s in self.others]
        lb, ub = cfg.bounds_core()
        alb, aub = self.adjustment.bounds(cfg)
        k = len(self.others)
        self.xl = np.concatenate([lb, np.tile(alb, k)])
        self.xu = np.concatenate([ub, np.tile(aub, k)])
        self.n_var = self.xl.size
        self.n_evals = 0

    def designs(self, z: np.ndarray) -> list[np.ndarray]:
        """The designs (N, 14) at each spacing: the configured one's, then each other's."""
        z = np.atleast_2d(z)
        base, k = z[:, :14], len(self.adjustment.names)
        out = [base]
        for j in range(len(self.others)):
            x = base.copy()
            x[:, self.adjustment.index] = z[:, 14 + j * k : 14 + (j + 1) * k]
            if self.adjustment.gamma_step > 0 and GAMMA in self.adjustment.index:
                x = np.concatenate([self.adjustment.apply(b, v[None, :], self.cfg) for b, v in
                                    zip(base, x[:, self.adjustment.index])])  # fmt: skip
            out.append(x)
        return out

    def evaluate(self, z: np.ndarray) -> list[AtSpacing]:
        """Designs z (N, n_var) at every spacing, the configured one's first, each setting judged
        against the mechanism's own place on the frame (its setting at the configured spacing)."""
        xs = self.designs(z)
        own = evaluate_at(self.cfg, xs[0])
        return [own, *(evaluate_at(cfg, x, own.position) for cfg, x in zip(self.at, xs[1:]))]

    def others_violation(self, z: np.ndarray, own_position: np.ndarray) -> np.ndarray:
        """The total violation (:func:`violation`) of designs z (N, n_var) summed over the other
        spacings, each setting judged against ``own_position`` (N, 4), the ``POSITION_METRICS`` of
        the designs at the configured spacing: 0 where every other spacing is served. (N,) [-]"""
        parts = zip(self.at, self.designs(z)[1:])
        return np.sum([violation(evaluate_at(cfg, x, own_position).G) for cfg, x in parts], axis=0)

    def evaluate_fg(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f1..f5 at the configured spacing and every spacing's constraints. (N, 5), (N, 14 n_s)"""
        parts = self.evaluate(z)
        self.n_evals += len(z)
        return parts[0].F, np.nan_to_num(np.concatenate([p.G for p in parts], axis=1), nan=1.0)
