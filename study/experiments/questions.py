"""The open questions of issue 11, searched for on purpose (``make questions``).

1. Within the paper's bounds, is there an **accepted** design that **meets all five goals**?
2. Is there one that **beats paper-x everywhere** (better in f1..f5, no worse in any acceptance
   metric) and meets all five goals?
3. Is there one that **beats paper-x everywhere, the drive included** (issue 19: better in f1..f5,
   no worse in any acceptance metric, nor in peak drive torque, peak shaking force and largest pin
   force, ties 1 %), whether or not it meets the goals?

All three are goal-attainment problems under constraints: minimise the achievement-scalarising
function ASF(x) = max_i (f_i(x) - t_i) / (w_i s_i) (the targets t: f = 0 for question 1,
min(f_paper-x, 0) for question 2, f_paper-x for question 3; s the hybrid phase's scales, w the
Das-Dennis directions of the study's hybrid phase), subject to the dead-point constraints, the
acceptance criteria (graded, as in the engineering study, the drive's limit included) and, for
questions 2 and 3, "no worse than paper-x" in each acceptance metric and the drive's three as
graded constraints too. ASF <= 0 answers yes (question 3: < 0). The search is the study's vectorised
DE/rand/1/bin (``study.search.hybrid.de_phase``) from random starts, several seeds; no paper design
is used as a start. Then the bounds the best design presses against are widened (by
``widen`` of their range, on the pressed side) and the search is run again: how the answer
changes when those bounds are relaxed.

Writes ``data/questions/questions.parquet``: one row per (question, bounds, seed) with the best
design found, its stored columns, the targets, the miss per objective (f_i - t_i), the ASF and
the bounds it presses against; every seed in the rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from study.model.metrics import constraint_names
from study.model.units import DESIGN_COLUMNS, from_core
from study.search.pareto import EVERYWHERE, no_worse_margins
from study.search.problem import make_problem


@dataclass(frozen=True)
class QuestionsSettings:
    """Budget of the search (per question, bounds and seed) and what is widened."""

    seeds: tuple[int, ...] = (1, 2, 3)
    n_gen: int = 300  #: DE generations: evaluations = directions x pop_size x (n_gen + 1)
    pop_size: int = 40
    #: populations along the goal-attainment direction ``[hybrid] attainment_scales`` (the
    #: engineering study's third DE phase), and their generations
    attainment_populations: int = 3
    attainment_n_gen: int = 1000
    widen: float = 0.25  #: share of a pressed bound's range added on its side [-]
    pressed: float = 0.01  #: within this share of the range of a bound, the design presses it [-]


class TargetProblem:
    """The engineering problem seen from a target: f - t, and the constraints of the question.

    Duck-types what ``study.search.hybrid.de_phase`` reads (``xl``, ``xu``, ``n_var``, ``evaluate_fg``).
    """

    def __init__(self, cfg, target: np.ndarray, everywhere: bool, xl=None, xu=None):
        self.inner = make_problem(cfg.for_study("engineering"))
        self.target, self.everywhere = np.asarray(target, dtype=float), everywhere
        self.xl = self.inner.xl if xl is None else xl
        self.xu = self.inner.xu if xu is None else xu
        self.n_var = self.inner.n_var
        self.n_evals = 0

    @property
    def constraint_names(self) -> tuple[str, ...]:
        """Names of the columns of G: the engineering problem's, then "no worse than paper-x"
        (``worse_than_paper_<metric>``) for the everywhere questions."""
        names = constraint_names(self.inner.goals, self.inner.acceptance)
        return names + tuple(f"worse_than_paper_{m}" for m in EVERYWHERE) if self.everywhere else names

    def no_worse_margins(self, A: np.ndarray) -> np.ndarray:
        """Graded "no worse than paper-x" margins (``study.search.pareto.no_worse_margins``). [-] (N, 9)"""
        return no_worse_margins(A, self.inner.a_paper)

    def evaluate_fg(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        F, G, A = self.inner._kernel(x)
        if self.everywhere:
            G = np.hstack([G, self.no_worse_margins(A)])
        self.n_evals += len(x)
        return F - self.target, G


def pressed_bounds(x_deg: np.ndarray, lb: np.ndarray, ub: np.ndarray, share: float) -> list[str]:
    """Names of the bounds a design presses against: ``l4_mm<=`` (its upper bound), ``>=`` its
    lower, within ``share`` of the range. [-]"""
    span = ub - lb
    out = []
    for j, name in enumerate(DESIGN_COLUMNS):
        if x_deg[j] - lb[j] <= share * span[j]:
            out.append(f"{name}>=")
        if ub[j] - x_deg[j] <= share * span[j]:
            out.append(f"{name}<=")
    return out


def search(cfg, question: int, s: QuestionsSettings, xl=None, xu=None) -> list[dict]:
    """The best design of each seed for one question, within bounds (xl, xu) [core units]."""
    from study.search.hybrid import de_phase, hybrid_directions

    f_paper = make_problem(cfg).f_paper
    target = {1: np.zeros(5), 2: np.minimum(f_paper, 0.0), 3: f_paper}[question]
    scales = hybrid_directions(cfg) * np.asarray(cfg["hybrid"]["scales"], dtype=float)
    out = []
    for seed in s.seeds:
        p = TargetProblem(cfg, target, everywhere=question in (2, 3), xl=xl, xu=xu)
        rng = np.random.default_rng(seed)
        D = len(scales)
        start = p.xl + rng.random((D, s.pop_size, p.n_var)) * (p.xu - p.xl)
        winners = list(de_phase(p, start, scales, s.n_gen, rng, least_violating=True))
        n = s.attainment_populations if "attainment_scales" in cfg["hybrid"] else 0
        if n and s.attainment_n_gen:  # the goal-attainment direction, as the engineering study's
            start = p.xl + rng.random((n, s.pop_size, p.n_var)) * (p.xu - p.xl)
            att = np.tile(np.asarray(cfg["hybrid"]["attainment_scales"], dtype=float), (n, 1))
            winners += list(de_phase(p, start, att, s.attainment_n_gen, rng, least_violating=True))
        searched = p.n_evals  # the search's evaluations (the winners' look below is not one)
        if len(winners) == 0:
            out.append({"seed": seed, "x": None, "evaluations": searched, "target": target})
            continue
        F, G = p.evaluate_fg(np.asarray(winners))
        feasible = np.all(G <= 0, axis=1)
        cv = np.sum(np.maximum(G, 0.0), axis=1)
        asf = np.max(F / np.asarray(cfg["hybrid"]["scales"]), axis=1)  # equal weights: the answer
        # the best feasible design; without one, the least violating (how close the search came)
        k = int(np.argmin(np.where(feasible, asf, np.inf))) if feasible.any() else int(np.argmin(cv))
        violated = " ".join(f"{n}={v:+.3f}" for n, v in zip(p.constraint_names, G[k]) if v > 0)
        out.append({"seed": seed, "x": np.asarray(winners)[k], "evaluations": searched, "target": target,
                    "asf": float(asf[k]), "feasible": bool(feasible[k]), "violation": float(cv[k]),
                    "violated": violated})  # fmt: skip
    return out


def _closest(row: dict) -> tuple:
    """Order of the best rows: feasible first, by their ASF; then by the smallest violation."""
    return (not row["feasible"], row["asf"] if row["feasible"] else row["violation"])


def run_questions(cfg, s: QuestionsSettings = QuestionsSettings()) -> pd.DataFrame:
    """Every question within the paper's bounds, then with the bounds the best design of the
    first pass presses against widened; the best design of every seed, with its stored columns."""
    from study.results.rows import design_frame

    base = make_problem(cfg)
    lb, ub = base.xl, base.xu
    rows, designs = [], []
    for question in QUESTIONS:
        widened = ""
        for bounds in ("paper", "widened"):
            xl, xu = lb.copy(), ub.copy()
            if bounds == "widened":
                done = [r for r in rows if r["question"] == question]
                best = min(done, key=_closest, default=None)
                if best is None or not (widened := best["pressed_bounds"]):
                    continue
                span = ub - lb
                for name in widened.split():
                    j = DESIGN_COLUMNS.index(name[:-2])
                    if name.endswith("<="):
                        xu[j] += s.widen * span[j]
                    else:
                        xl[j] -= s.widen * span[j]
                xl[:9] = np.maximum(xl[:9], 1.0)  # lengths stay positive
            for r in search(cfg, question, s, xl, xu):
                if r["x"] is None:
                    continue
                x_deg = from_core(r["x"])
                row = {"question": question, "bounds": bounds, "widened_bounds": widened,
                       "seed": r["seed"], "evaluations": r["evaluations"], "asf": r["asf"],
                       "feasible": r["feasible"], "violation": r["violation"], "violated": r["violated"],
                       "pressed_bounds": " ".join(pressed_bounds(x_deg, from_core(xl), from_core(xu),
                                                                 s.pressed))}  # fmt: skip
                row.update({f"target_f{i + 1}": t for i, t in enumerate(r["target"])})
                rows.append(row)
                designs.append(r["x"])
    if not rows:
        return pd.DataFrame()
    cols = design_frame(np.array(designs), cfg, base.f_paper)
    df = pd.concat([pd.DataFrame(rows), cols], axis=1)
    for i in range(1, 6):
        df[f"miss_f{i}"] = df[f"f{i}"] - df[f"target_f{i}"]
    return df


def write_questions(cfg, root, s: QuestionsSettings = QuestionsSettings()):
    """Run every question and write ``root/questions/questions.parquet`` (settings, seeds and
    paper-x's drive in its metadata)."""
    from dataclasses import asdict

    from study.results.layout import Layout
    from study.results.rows import reference_row
    from study.results.store import versions, write_parquet

    df = run_questions(cfg, s)
    paper = reference_row(cfg)
    meta = {"settings": asdict(s), "config": cfg.as_dict(), "versions": versions(),
            "evaluations": int(df["evaluations"].sum()) if len(df) else 0,
            "paper_x": {k: float(paper[k]) for k in DRIVE}}  # fmt: skip
    return write_parquet(df, Layout(root).questions, meta)


QUESTIONS = {
    1: "an accepted design that meets all five goals (targets f = 0)",
    2: "a design that beats paper-x everywhere and meets all five goals (targets min(f_paper-x, 0))",
    3: "a design that beats paper-x everywhere, the drive included (targets f_paper-x)",
}
#: the drive's criteria of question 3, compared with paper-x's in the answer
DRIVE = ("drive_torque_peak_N_m", "shaking_force_peak_N", "pin_force_peak_N")


def summary_lines(df: pd.DataFrame, meta: dict) -> list[str]:
    """The answer to each question in words, from the stored rows."""
    lines = []
    s = meta["settings"]
    for q, what in QUESTIONS.items():
        d = df[df["question"] == q]
        if d.empty:
            lines.append(f"- Question {q} ({what}): no feasible design found in the search.")
            continue
        for bounds, g in d.groupby("bounds", sort=False):
            ok = g[g["feasible"]] if "feasible" in g else g
            if ok.empty:  # no feasible design: the least violating, and what it violates
                best = g.loc[g["violation"].idxmin()]
                lines.append(
                    f"- Question {q} ({what}), {'the paper' if bounds == 'paper' else 'widened'} bounds:"
                    f" **no feasible design** in {len(g)} seeds x {int(g['evaluations'].iloc[0]):,}"
                    f" evaluations. The least violating (violation {best['violation']:.3f}) misses:"
                    f" {best['violated']}; its f - target: "
                    + ", ".join(f"f{i} {best[f'miss_f{i}']:+.2f}" for i in range(1, 6))
                    + f"; presses against: {best['pressed_bounds'] or 'no bound'}."
                )
                continue
            best = ok.loc[ok["asf"].idxmin()]
            yes = bool(best["asf"] <= 0)
            miss = ", ".join(f"f{i} {best[f'miss_f{i}']:+.2f}" for i in range(1, 6))
            where = (
                "the paper's bounds" if bounds == "paper" else f"bounds widened at {best['widened_bounds']}"
            )
            lines.append(
                f"- Question {q} ({what}), {where}: **{'yes' if yes else 'not found'}**. Best of"
                f" {len(g)} seeds x {int(g['evaluations'].iloc[0]):,} evaluations: ASF {best['asf']:.3f}"
                f" (<= 0 meets every target); miss per objective (f - target, mm or deg): {miss};"
                f" height {best['height_mm']:.0f} mm, accepted {bool(best['accepted'])}; presses"
                f" against: {best['pressed_bounds'] or 'no bound'}."
            )
            if q == 3 and "paper_x" in meta:
                drive = ", ".join(f"{k} {best[k]:.2f} (paper-x {meta['paper_x'][k]:.2f})" for k in DRIVE)
                lines.append(f"  Its drive: {drive}.")
    lines.append(
        f"(DE/rand/1/bin from random starts along the hybrid phase's directions, {s['pop_size']} designs"
        f" each, {s['n_gen']} generations, and {s.get('attainment_populations', 0)} populations along the"
        f" goal-attainment direction ([hybrid] attainment_scales), {s.get('attainment_n_gen', 0)}"
        f" generations; seeds {s['seeds']}; pressed: within {s['pressed']:.0%} of a"
        f" bound's range; widened by {s['widen']:.0%} of the range on the pressed side.)"
    )
    return lines
