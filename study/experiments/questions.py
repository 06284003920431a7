"""The open questions of issues 11 and 20, searched for on purpose (``make questions``).

1. Within the paper's bounds, is there an **accepted** design that **meets all five goals**?
2. Is there one that **beats paper-x everywhere** (better in f1..f5, no worse in any acceptance
   metric) and meets all five goals?
3. Is there one that **beats paper-x everywhere, the drive included** (issue 19: better in f1..f5,
   no worse in any acceptance metric, nor in peak drive torque, peak shaking force and largest pin
   force, ties 1 %), whether or not it meets the goals?
4. What is the **widest interval of plant spacings** around the configured one (the rate kept,
   the forward speed following, issue 20) over which **one design** is accepted, fixed, and at
   which of the spacings ``[spacing] spacings_mm`` is it accepted **with its adjustment**
   (``[spacing] adjustable`` re-tuned, ``study.search.retune``)?

Questions 1..3 are goal-attainment problems under constraints: minimise the achievement-scalarising
function ASF(x) = max_i (f_i(x) - t_i) / (w_i s_i) (the targets t: f = 0 for question 1,
min(f_paper-x, 0) for question 2, f_paper-x for question 3; s the hybrid phase's scales, w the
Das-Dennis directions of the study's hybrid phase), subject to the dead-point constraints, the
acceptance criteria (graded, as in the engineering study, the drive's limit included) and, for
questions 2 and 3, "no worse than paper-x" in each acceptance metric and the drive's three as
graded constraints too. ASF <= 0 answers yes (question 3: < 0). The search is the study's vectorised
DE/rand/1/bin (``study.search.phases.de_phase``) from random starts, several seeds; no paper design
is used as a start. Then the bounds the best design presses against are widened (by
``widen`` of their range, on the pressed side) and the search is run again: how the answer
changes when those bounds are relaxed.

Question 4 is a constrained maximisation (:class:`SpacingWidthProblem`): the width
``spacing_accepted_max_mm - spacing_accepted_min_mm`` of the accepted interval around the
configured spacing (``study.model.kernel_spacing.spacing_metrics``, the verdict ``accepted`` being
every engineering constraint <= 0, the drive included), the infeasible ranked by their violation;
the same DE (``spacing_populations`` random populations per seed, within the paper's bounds, no
widening). Each seed's best design is then evaluated at each spacing of ``[spacing]
spacings_mm``, as it is and re-tuned by :func:`study.search.retune.retune` (its generator seeded
by the seed). Its budget is small (``QuestionsSettings.spacing_*``, ``retune_*``: about 40 s on
two cores with the defaults).

Writes ``data/questions/questions.parquet``: one row per (question, bounds, seed) with the best
design found, its stored columns, the targets, the miss per objective (f_i - t_i), the ASF and
the bounds it presses against, and the width of its accepted interval of spacings
``spacing_width_mm`` [mm] (from the stored columns ``spacing_accepted_min_mm``,
``spacing_accepted_max_mm``); every seed in the rows. Question 4's rows (``question`` = 4,
bounds ``paper``; no targets, ASF nan) add, per spacing s of ``[spacing]
spacings_mm``, ``accepted_at_<s>`` (the design as it is), ``accepted_retuned_at_<s>``, the
re-tuned settings ``retuned_gamma_at_<s>_deg`` (each adjustable variable) and ``retuned_asf_at_<s>`` [-], and
``retune_evaluations``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from study.experiments.spacing import setting_column, shift_columns, spacing_label
from study.inputs.designs import pressed_bounds
from study.model.columns import DRIVE_LOADS
from study.model.kernel_spacing import spacing_metrics
from study.model.metrics import constraint_names
from study.model.units import DESIGN_COLUMNS, from_core
from study.search.pareto import EVERYWHERE, no_worse_margins
from study.search.problem import make_problem
from study.search.retune import violation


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
    #: question 4: DE populations per seed, their designs and generations (evaluations = populations
    #: x spacing_pop_size x spacing_n_gen per seed)
    spacing_populations: int = 2
    spacing_pop_size: int = 40
    spacing_n_gen: int = 400
    #: question 4 re-tuned: ``study.search.retune.retune``'s budget at each spacing of ``[spacing]
    #: spacings_mm`` (evaluations = retune_pop_size x (retune_n_gen + 1) per spacing and seed)
    retune_pop_size: int = 24
    retune_n_gen: int = 40


class TargetProblem:
    """The engineering problem seen from a target: f - t, and the constraints of the question.

    Duck-types what ``study.search.phases.de_phase`` reads (``xl``, ``xu``, ``n_var``, ``evaluate_fg``).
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


class SpacingWidthProblem(TargetProblem):
    """The engineering problem seen from the plant spacing (question 4): f = -(the width of the
    accepted interval of spacings around the configured one), the engineering constraints (a
    :class:`TargetProblem` without targets or "no worse than paper-x").

    The width is ``spacing_accepted_max_mm - spacing_accepted_min_mm``
    (``study.model.kernel_spacing.spacing_metrics``, the verdict ``accepted`` being every
    constraint <= 0); 0 where the design is not accepted at the configured spacing, where the
    constraints already rank it by its violation.
    """

    def __init__(self, cfg, xl=None, xu=None):
        super().__init__(cfg, np.zeros(1), everywhere=False, xl=xl, xu=xu)

    def widths(self, x: np.ndarray, G: np.ndarray) -> np.ndarray:
        """The width of each design's accepted interval of spacings, 0 where it has none. (N,) [mm]"""
        p = self.inner
        S = spacing_metrics(x, p.mechanism, p.acceptance, p.samples, np.all(G <= 0, axis=1))
        return np.nan_to_num(S[:, 1] - S[:, 0], nan=0.0)

    def evaluate_fg(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _F, G, _A = self.inner._kernel(x)  # every design's dynamics: the drive's verdict too
        self.n_evals += len(x)
        return -self.widths(x, G)[:, None], G


def search(cfg, question: int, s: QuestionsSettings, xl=None, xu=None) -> list[dict]:
    """The best design of each seed for one question, within bounds (xl, xu) [core units]."""
    from study.search.phases import de_phase, hybrid_directions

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


def search_spacing(cfg, s: QuestionsSettings) -> list[dict]:
    """Question 4: the design of each seed with the widest accepted interval of spacings.

    DE/rand/1/bin (``study.search.phases.de_phase``) minimising -width (:class:`SpacingWidthProblem`)
    from ``spacing_populations`` random populations per seed, within the paper's bounds; the
    widest accepted design of the last populations, without one the least violating."""
    from study.search.phases import de_phase

    out = []
    for seed in s.seeds:
        p = SpacingWidthProblem(cfg)
        rng = np.random.default_rng(seed)
        D = s.spacing_populations
        start = p.xl + rng.random((D, s.spacing_pop_size, p.n_var)) * (p.xu - p.xl)
        winners = de_phase(p, start, np.ones((D, 1)), s.spacing_n_gen, rng, least_violating=True)
        searched = p.n_evals
        if len(winners) == 0:
            out.append({"seed": seed, "x": None, "evaluations": searched})
            continue
        F, G = p.evaluate_fg(np.asarray(winners))
        feasible = np.all(G <= 0, axis=1)
        cv = violation(G)
        k = int(np.argmin(np.where(feasible, F[:, 0], np.inf))) if feasible.any() else int(np.argmin(cv))
        violated = " ".join(f"{n}={v:+.3f}" for n, v in zip(p.constraint_names, G[k]) if v > 0)
        out.append({"seed": seed, "x": np.asarray(winners)[k], "evaluations": searched,
                    "feasible": bool(feasible[k]), "violation": float(cv[k]),
                    "violated": violated})  # fmt: skip
    return out


def spacings_served(cfg, x: np.ndarray, s: QuestionsSettings, seed: int) -> dict:
    """Whether design x (14,) [mm, rad] is accepted at each spacing of ``[spacing] spacings_mm``,
    as it is (``accepted_at_<s>``) and re-tuned by the adjustment of ``[spacing]``
    (``study.search.retune.retune``, its generator seeded by ``seed``: ``accepted_retuned_at_<s>``,
    the adjustable variables' settings ``retuned_gamma_at_<s>_deg``, ... [mm, deg], the path's
    shifts on the frame ``receiving_shift_at_<s>_mm``, ... (part of the verdict,
    ``retune.Placement``) and its ASF to the goals ``retuned_asf_at_<s>``, NaN where not
    accepted). The rate kept."""
    from study.search.retune import Adjustment, asf, evaluate_at, retune

    adjustment = Adjustment.of(cfg)
    rng = np.random.default_rng(seed)
    x = np.asarray(x, dtype=float)
    out = {}
    evaluations = 0
    for spacing in cfg["spacing"]["spacings_mm"]:
        at = spacing_label(spacing)
        out[f"accepted_at_{at}"] = bool(np.all(evaluate_at(cfg.at_spacing(spacing), x[None, :]).G <= 0))
        r = retune(cfg, x, spacing, adjustment, rng, pop_size=s.retune_pop_size, n_gen=s.retune_n_gen)
        evaluations += r.evaluations
        ok = bool(np.all(r.g <= 0))
        out[f"accepted_retuned_at_{at}"] = ok
        tuned = from_core(r.x)
        for name in adjustment.names:
            out[setting_column(name, spacing, "retuned_")] = float(tuned[DESIGN_COLUMNS.index(name)])
        out.update({k: float(v[0]) for k, v in shift_columns(r.shifts[None, :], spacing).items()})
        scales = np.asarray(cfg["hybrid"]["scales"], dtype=float)
        out[f"retuned_asf_at_{at}"] = float(asf(r.f, scales)) if ok else float("nan")
    out["retune_evaluations"] = evaluations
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
    for question in TARGETED:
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
    for r in search_spacing(cfg, s):  # question 4: the paper's bounds only
        if r["x"] is None:
            continue
        row = {"question": SPACING_QUESTION, "bounds": "paper", "widened_bounds": "", "seed": r["seed"],
               "evaluations": r["evaluations"], "asf": np.nan, "feasible": r["feasible"],
               "violation": r["violation"], "violated": r["violated"],
               "pressed_bounds": " ".join(pressed_bounds(from_core(r["x"]), from_core(lb), from_core(ub),
                                                         s.pressed))}  # fmt: skip
        row.update({f"target_f{i}": np.nan for i in range(1, 6)})
        row.update(spacings_served(cfg, r["x"], s, r["seed"]))
        rows.append(row)
        designs.append(r["x"])
    if not rows:
        return pd.DataFrame()
    cols = design_frame(np.array(designs), cfg, base.f_paper)
    df = pd.concat([pd.DataFrame(rows), cols], axis=1)
    for i in range(1, 6):
        df[f"miss_f{i}"] = df[f"f{i}"] - df[f"target_f{i}"]
    df["spacing_width_mm"] = df["spacing_accepted_max_mm"] - df["spacing_accepted_min_mm"]
    for c in df.columns:  # question 4's verdicts per spacing: missing (NA) in the other rows
        if c.startswith(("accepted_at_", "accepted_retuned_at_")):
            df[c] = df[c].astype("boolean")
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
            "evaluations": _evaluations(df),
            "paper_x": {k: float(paper[k]) for k in DRIVE}}  # fmt: skip
    return write_parquet(df, Layout(root).questions, meta)


def _evaluations(df: pd.DataFrame) -> int:
    """Every evaluation of the rows' searches, question 4's re-tuning included. [-]"""
    if not len(df):
        return 0
    retuned = df["retune_evaluations"].fillna(0).sum() if "retune_evaluations" in df else 0
    return int(df["evaluations"].sum() + retuned)


QUESTIONS = {
    1: "an accepted design that meets all five goals (targets f = 0)",
    2: "a design that beats paper-x everywhere and meets all five goals (targets min(f_paper-x, 0))",
    3: "a design that beats paper-x everywhere, the drive included (targets f_paper-x)",
    4: "the widest interval of spacings around the configured one over which one design is accepted,"
    " fixed and with its adjustment",
}
#: the goal-attainment questions (:func:`search`, then with the pressed bounds widened)
TARGETED = (1, 2, 3)
#: the plant-spacing question (issue 20, :func:`search_spacing`)
SPACING_QUESTION = 4
#: the drive's criteria of question 3, compared with paper-x's in the answer
DRIVE = DRIVE_LOADS


def summary_lines(df: pd.DataFrame, meta: dict) -> list[str]:
    """The answer to each question in words, from the stored rows."""
    lines = []
    s = meta["settings"]
    for q, what in QUESTIONS.items():
        d = df[df["question"] == q] if len(df) else df
        if q == SPACING_QUESTION:
            lines += spacing_lines(d, meta) if len(d) else [f"- Question {q} ({what}): not searched."]
            continue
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
        f"(Questions 1..3: DE/rand/1/bin from random starts along the hybrid phase's directions,"
        f" {s['pop_size']} designs each, {s['n_gen']} generations, and"
        f" {s.get('attainment_populations', 0)} populations along the goal-attainment direction"
        f" ([hybrid] attainment_scales), {s.get('attainment_n_gen', 0)} generations; seeds"
        f" {s['seeds']}; pressed: within {s['pressed']:.0%} of a bound's range; widened by"
        f" {s['widen']:.0%} of the range on the pressed side.)"
    )
    return lines


def spacing_lines(d: pd.DataFrame, meta: dict) -> list[str]:
    """The answer to question 4 in words, from its stored rows (one per seed): the widest
    accepted interval of spacings with its ends, the design's height and f1..f5, and the
    spacings of ``[spacing] spacings_mm`` it serves as it is and re-tuned."""
    q, what = SPACING_QUESTION, QUESTIONS[SPACING_QUESTION]
    s = meta["settings"]
    budget = (
        f"{len(d)} seeds x {int(d['evaluations'].iloc[0]):,} evaluations (DE/rand/1/bin from"
        f" {s.get('spacing_populations', '?')} random populations of {s.get('spacing_pop_size', '?')},"
        f" {s.get('spacing_n_gen', '?')} generations)"
    )
    ok = d[d["feasible"] & d["spacing_width_mm"].notna()]
    if ok.empty:
        best = d.loc[d["violation"].idxmin()]
        return [
            f"- Question {q} ({what}): **no accepted design** in {budget}. The least violating"
            f" (violation {best['violation']:.3f}) misses: {best['violated']}."
        ]
    best = ok.loc[ok["spacing_width_mm"].idxmax()]
    m = meta.get("config", {}).get("mechanism", {})
    point = "the rate kept"
    if "forward_speed_m_s" in m and "crank_speed_r_min" in m:  # s = 60,000 v / n [mm]
        s0 = 60000.0 * m["forward_speed_m_s"] / m["crank_speed_r_min"]
        point = f"around the configured {s0:g} mm, at {m['crank_speed_r_min']:g} plants/min"
    f = ", ".join(f"f{i} {best[f'f{i}']:+.2f}" for i in range(1, 6))
    lines = [
        f"- Question {q} ({what}): **{best['spacing_width_mm']:.1f} mm**, from"
        f" {best['spacing_accepted_min_mm']:.1f} to {best['spacing_accepted_max_mm']:.1f} mm ({point};"
        f" best of {budget}); the design: height {best['height_mm']:.0f} mm, {f} (mm or deg);"
        f" presses against: {best['pressed_bounds'] or 'no bound'}."
    ]
    served = [c[len("accepted_at_") :] for c in d.columns if c.startswith("accepted_at_")]
    if served:

        def spacings(prefix: str) -> str:
            hits = [lab.replace("_mm", "") for lab in served if bool(best[f"{prefix}{lab}"])]
            return ", ".join(hits) + " mm" if hits else "none"

        lines.append(
            f"  Of the spacings {', '.join(lab.replace('_mm', '') for lab in served)} mm it is accepted at:"
            f" {spacings('accepted_at_')} as it is; {spacings('accepted_retuned_at_')} re-tuned by its"
            f" adjustment ([spacing] adjustable, study.search.retune: {s.get('retune_pop_size', '?')}"
            f" settings x {s.get('retune_n_gen', '?')} generations per spacing)."
        )
    return lines
