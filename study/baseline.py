"""The paper's own method as a baseline: goal attainment from x0 (paper section 3.4), with scipy.

fgoalattain solves   min gamma  s.t.  f_i(x) - w_i gamma <= goal_i,  g(x) <= 0,  lb <= x <= ub
with goal = 0 and w = 0.2 for all five objectives. This is the same minimax problem, solved
with scipy's SLSQP (finite-difference gradients) and, because the sampled band widths make f2
and f3 piecewise in x, also with the derivative-free COBYLA. Variables are scaled to [0, 1]
between the bounds. x0 itself cannot be assembled over the whole cycle (g4 > 0 near crank
340 deg), so both start from an infeasible point, as fgoalattain did.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from .designs import bounds_deg, named_design_deg, to_core
from .kernel import evaluate_fg
from .kinematics import Mechanism
from .metrics import Goals


def goal_attainment(
    weights=(0.2,) * 5,
    goal=(0.0,) * 5,
    maxiter: int = 400,
    samples: int = 360,
    mechanism: Mechanism = Mechanism(),
    goals: Goals = Goals(),
) -> list[dict]:
    """Solve the paper's goal-attainment problem from x0; one result per method.

    Returns
    -------
    list of dict
        ``method``, ``x`` (core units, (14,)), ``attain_factor`` gamma [-], ``message``,
        ``evaluations``.
    """
    lb, ub = (to_core(b) for b in bounds_deg())
    span = ub - lb
    w, goal = np.asarray(weights, float), np.asarray(goal, float)
    count = {"n": 0}

    def fg(z):
        count["n"] += 1
        F, G = evaluate_fg((lb + np.clip(z[:14], 0.0, 1.0) * span)[None, :], mechanism, goals, samples)
        return F[0], G[0]

    z0 = (to_core(named_design_deg("x0")) - lb) / span
    start = np.append(z0, np.max((fg(z0)[0] - goal) / w))
    attain = {"type": "ineq", "fun": lambda z: goal + z[14] * w - fg(z)[0]}
    dead = {"type": "ineq", "fun": lambda z: -fg(z)[1]}
    out = []
    for method in ("SLSQP", "COBYLA"):
        count["n"] = 0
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
                "evaluations": int(count["n"]),
            }
        )
    return out
