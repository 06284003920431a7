"""Re-tuning a design for another plant spacing by the workshop's adjustments (issue 20).

A transplanter changes its spacing by the ratio between its ground wheel and the planting
mechanism; a design then plants well at other spacings only if a cheap adjustment re-tunes it:
the parameters named in ``[spacing] adjustable`` (by default the crank phase gamma and the angle
theta1 of pivot B about A, which keeps the cranks' centre distance, so a gear coupling still
meshes), the rest of the design unchanged, within the paper's bounds.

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
from study.inputs.designs import bounds_deg
from study.model.kernel import KERNEL_METRICS, evaluate_fg
from study.model.units import DESIGN_COLUMNS, to_core
from study.search.hybrid import de_trials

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

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The paper's bounds of the adjustable variables, core units. (k,), (k,)"""
        lb, ub = (to_core(b) for b in bounds_deg())
        return lb[self.index], ub[self.index]

    def apply(self, x: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Designs x (14,) with the adjustable variables set to ``values`` (P, k), the phase
        snapped to the coupling's steps from x's own gamma (within the bounds). (P, 14)"""
        out = np.repeat(np.asarray(x, dtype=float)[None, :], len(values), axis=0)
        out[:, self.index] = values
        if self.gamma_step > 0 and GAMMA in self.index:
            lb, ub = (to_core(b)[GAMMA] for b in bounds_deg())
            k = np.round((out[:, GAMMA] - x[GAMMA]) / self.gamma_step)
            g = x[GAMMA] + k * self.gamma_step
            g = np.where(g > ub, g - self.gamma_step, g)
            out[:, GAMMA] = np.where(g < lb, g + self.gamma_step, g)
        return out


def evaluate_at(cfg: Config, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f1..f5 and every constraint (g1..g4 and the acceptance margins, the drive's included) of
    designs x (N, 14) at the operating point of ``cfg`` (the kernel). (N, 5), (N, 11)"""
    A = np.empty((len(x), len(KERNEL_METRICS)))
    return evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A)


def violation(G: np.ndarray) -> np.ndarray:
    """The total violation: the sum of the positive margins (0: accepted). (N,) [-]"""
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
    g: np.ndarray  #: its constraints there (11,)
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

    DE/rand/1/bin (``hybrid.de_trials``) over the adjustable variables, ``pop_size`` settings
    (the design's own first, the others uniform within the bounds from ``rng``), ``n_gen``
    generations; a trial replaces its target when its rank key is no larger."""
    at = cfg.at_spacing(spacing_mm)
    scales = np.asarray(cfg["hybrid"]["scales"], dtype=float)
    lb, ub = adjustment.bounds()
    own = np.asarray(x, dtype=float)[adjustment.index]
    P = np.concatenate([own[None, :], lb + rng.random((pop_size - 1, lb.size)) * (ub - lb)])
    X = adjustment.apply(x, P)
    P = X[:, adjustment.index]
    F, G = evaluate_at(at, X)
    key = rank_key(F, G, scales)
    own_key = float(key[0])
    for _ in range(n_gen):
        T = adjustment.apply(x, de_trials(P[None], lb, ub, rng)[0])
        Ft, Gt = evaluate_at(at, T)
        kt = rank_key(Ft, Gt, scales)
        better = kt <= key
        X[better], F[better], G[better], key[better] = T[better], Ft[better], Gt[better], kt[better]
        P = X[:, adjustment.index]
    b = int(np.argmin(key))
    return Retuned(float(spacing_mm), X[b].copy(), F[b].copy(), G[b].copy(), float(key[b]), own_key,
                   pop_size * (n_gen + 1))  # fmt: skip


class SpacingProblem:
    """The multi-spacing problem (issue 20): one mechanism, one setting of the adjustable
    variables per other spacing of ``[spacing] spacings_mm``.

    Variables: the 14 design variables (used as they are at the configured spacing), then, for
    each other spacing in the list's order, one value per adjustable variable (within its
    bounds). Objectives: f1..f5 at the configured spacing. Constraints (<= 0): the dead points
    and the acceptance margins at the configured spacing, then the same of the adjusted design
    at each other spacing (graded, so pymoo sees no ties). Duck-types what
    ``study.search.hybrid.de_phase`` reads (``xl``, ``xu``, ``n_var``, ``evaluate_fg``).
    """

    def __init__(self, cfg: Config):
        self.cfg, self.adjustment = cfg, Adjustment.of(cfg)
        s0 = cfg.mechanism.spacing
        self.others = tuple(float(s) for s in cfg["spacing"]["spacings_mm"] if abs(s - s0) > 1e-9)
        self.at = [cfg.at_spacing(s) for s in self.others]
        lb, ub = (to_core(b) for b in bounds_deg())
        alb, aub = self.adjustment.bounds()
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
                x = np.concatenate([self.adjustment.apply(b, v[None, :]) for b, v in
                                    zip(base, x[:, self.adjustment.index])])  # fmt: skip
            out.append(x)
        return out

    def evaluate_fg(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f1..f5 at the configured spacing and every spacing's constraints. (N, 5), (N, 11 n_s)"""
        xs = self.designs(z)
        F, G = evaluate_at(self.cfg, xs[0])
        parts = [G]
        for cfg, x in zip(self.at, xs[1:]):
            parts.append(evaluate_at(cfg, x)[1])
        self.n_evals += len(z)
        return F, np.nan_to_num(np.concatenate(parts, axis=1), nan=1.0)
