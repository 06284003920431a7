"""The paper's own method as a baseline: goal attainment from x0 (paper section 3.4), with scipy.

fgoalattain solves   min gamma  s.t.  f_i(x) - w_i gamma <= goal_i,  g(x) <= 0,  lb <= x <= ub
with goal = 0 and w = 0.2 for all five objectives. This is the same minimax problem, solved
with scipy's SLSQP (finite-difference gradients) and, because the sampled band widths make f2
and f3 piecewise in x, also with the derivative-free COBYLA. Variables are scaled to [0, 1]
between the bounds. x0 itself cannot be assembled over the whole cycle (g4 > 0 near crank
340 deg), so both start from an infeasible point, as fgoalattain did.

Every distinct design is evaluated once (the solvers ask for f and g of the same point separately:
a cache answers the second request), so ``evaluations`` counts designs, not calls. fgoalattain saw
f4 and f5 with theta10 in rad: ``objective_scale = (1, 1, 1, pi/180, pi/180)`` gives the problem it
solved (f in mm, mm, mm, deg, deg times the scale), with goal 0 and weights 0.2.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from study.inputs.designs import bounds_deg, named_design_deg
from study.model.kernel import evaluate_fg
from study.model.kinematics import Mechanism
from study.model.metrics import Goals
from study.model.units import to_core


def goal_attainment(
    weights=(0.2,) * 5,
    goal=(0.0,) * 5,
    maxiter: int = 400,
    samples: int = 360,
    mechanism: Mechanism = Mechanism(),
    goals: Goals = Goals(),
    objective_scale=None,
    x0: np.ndarray | None = None,
    evaluate=None,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> list[dict]:
    """Solve the paper's goal-attainment problem from x0; one result per method.

    Parameters
    ----------
    objective_scale : array (5,), optional
        Factors on f1..f5 before the attainment constraints (default 1: f in mm, mm, mm, deg, deg;
        ``(1, 1, 1, pi/180, pi/180)``: f4, f5 in rad as fgoalattain saw them). [-, -, -, rad/deg, rad/deg]
    x0 : array (14,), optional
        The start, core units (default: the paper's x0). [mm, rad]
    evaluate : callable, optional
        ``evaluate(x) -> (F, G)`` for a (1, 14) batch (default: the compiled kernel at the given
        operating point); a ``MechanismProblem.evaluate_fg`` keeps an archive of every design.
    bounds : (array (14,), array (14,)), optional
        lb, ub, core units (a configuration's ``Config.bounds_core()``; default the paper's). [mm, rad]

    Returns
    -------
    list of dict
        ``method``, ``x`` (core units, (14,)), ``attain_factor`` gamma [-], ``message``,
        ``evaluations``.

    Notes
    -----
    One function for the paper's whole set-up (section 3.4): the attainment reformulation, its
    constraints and both solvers share the closure over the evaluation and its counter; split,
    each piece would take the same six arguments.
    """
    lb, ub = (to_core(b) for b in bounds_deg()) if bounds is None else (np.asarray(b, float) for b in bounds)
    span = ub - lb
    w, goal = np.asarray(weights, float), np.asarray(goal, float)
    scale = np.ones(5) if objective_scale is None else np.asarray(objective_scale, float)
    if evaluate is None:

        def evaluate(x):
            return evaluate_fg(x, mechanism, goals, samples)

    count = {"n": 0}
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def fg(z):
        """(scaled F, G) of the design at z, each distinct design evaluated once."""
        x = lb + np.clip(z[:14], 0.0, 1.0) * span
        key = x.tobytes()
        if key not in cache:
            if len(cache) > 4096:
                cache.clear()
            count["n"] += 1
            F, G = evaluate(x[None, :])
            cache[key] = (F[0] * scale, G[0])
        return cache[key]

    start_x = to_core(named_design_deg("x0")) if x0 is None else np.asarray(x0, float)
    z0 = (start_x - lb) / span
    start = np.append(z0, np.max((fg(z0)[0] - goal) / w))
    attain = {"type": "ineq", "fun": lambda z: goal + z[14] * w - fg(z)[0]}
    dead = {"type": "ineq", "fun": lambda z: -fg(z)[1]}
    out = []
    # SLSQP's QP steps call LAPACK through OpenBLAS, whose results differ in the last bits with its
    # thread count, and SLSQP's path from the unassemblable x0 turns them into another end point:
    # one BLAS thread while the solvers run gives the same end point in every process
    # (docs/decisions.md, "The baseline")
    with threadpool_limits(limits=1, user_api="blas"):
        for method in ("SLSQP", "COBYLA"):
            before = 0 if method == "SLSQP" else count["n"]  # SLSQP also counts the start
            if method == "SLSQP":
                res = minimize(
                    lambda z: z[14], start, method="SLSQP", constraints=[attain, dead],
                    bounds=[(0.0, 1.0)] * 14 + [(None, None)], options={"maxiter": maxiter, "eps": 1e-3},
                )  # fmt: skip
            else:
                box = [
                    {"type": "ineq", "fun": lambda z: z[:14]},
                    {"type": "ineq", "fun": lambda z: 1.0 - z[:14]},
                ]
                res = minimize(
                    lambda z: z[14], start, method="COBYLA", constraints=[attain, dead, *box],
                    options={"maxiter": 20 * maxiter, "rhobeg": 0.05},
                )  # fmt: skip
            z = np.clip(res.x[:14], 0.0, 1.0)
            F, _ = fg(z)
            out.append(
                {
                    "method": method,
                    "x": lb + z * span,
                    "attain_factor": float(np.max((F - goal) / w)),
                    "message": str(res.message),
                    "evaluations": int(count["n"] - before),
                }
            )
    return out
