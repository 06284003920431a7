"""Every plant spacing the machine is set to (issue 20): re-tuning one design, and the
multi-spacing study.

- :func:`retune_frame` (``python -m study retune``): for each spacing of a list, the design's own
  setting and the best setting of the adjustable variables there (``study.search.retune``), each
  with its stored columns at that spacing (the rate kept).
- :func:`run_spacing_study` (``python -m study spacing``, ``make spacing``): one mechanism with one
  setting of the adjustable variables per other spacing of ``[spacing] spacings_mm``, under the
  acceptance constraints at every spacing, the five objectives at the configured spacing
  (``study.search.retune.SpacingProblem``). The search is the study's vectorised DE/rand/1/bin
  along the hybrid phase's directions (``hybrid.de_phase``), from random starts, one run per
  seed; every feasible design it evaluates goes through an archive (non-dominated in f1..f5).
  Each run also keeps its least violating design: how close it came, which criterion at which
  spacing stops it, and the bounds it presses against.

Results in ``DATA/spacing/`` (``Layout.study("spacing")``): ``pareto/algorithm=de/seed=S/front.parquet``
(each run's archive), ``front/front.parquet`` (their non-dominated union) and
``closest/closest.parquet`` (each run's least violating design).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from study.inputs.config import Config, spacing_study_hash
from study.model.metrics import constraint_names
from study.model.units import DESIGN_COLUMNS, from_core
from study.results.layout import Layout
from study.results.rows import design_frame
from study.results.store import UnreadableResult, read_meta, versions, write_parquet
from study.search.hybrid import de_phase, hybrid_directions
from study.search.problem import Archive, nondominated, paper_objectives
from study.search.retune import PLACEMENT, Adjustment, SpacingProblem, retune, violation


@dataclass(frozen=True)
class SpacingSettings:
    """Budgets of re-tuning and of the multi-spacing study (every search seeded)."""

    seeds: tuple[int, ...] = (1, 2, 3)  #: one multi-spacing run per seed
    pop_size: int = 16  #: DE population per direction of the multi-spacing study
    n_gen: int = 150  #: its generations (evaluations = directions x pop_size x n_gen)
    retune_pop_size: int = 24  #: DE population of one re-tuning
    retune_n_gen: int = 40  #: its generations
    pressed: float = 0.01  #: within this share of a bound's range, a design presses it [-]


def spacing_label(s: float) -> str:
    """A spacing as column names write it: 200.0 -> "200", 262.5 -> "262.5". [mm]"""
    return f"{float(s):g}"


def setting_column(name: str, spacing: float, prefix: str = "") -> str:
    """The column of a design variable's setting at a spacing, its unit last:
    ("gamma_deg", 200) -> "gamma_at_200_deg"; with ``prefix`` "retuned_": "retuned_gamma_at_200_deg"."""
    stem = name.removesuffix("_deg").removesuffix("_mm")
    return f"{prefix}{stem}_at_{spacing_label(spacing)}{name[len(stem) :]}"


def shift_columns(shifts: np.ndarray, spacing: float | None = None) -> dict[str, np.ndarray]:
    """The columns of the path's shifts on the frame (``retune.Placement.shifts``, (N, 3) [mm, rad,
    mm]) from the design's own setting: ``receiving_shift_mm``, ``receiving_turn_deg``,
    ``lowest_shift_mm``; at a spacing ``receiving_shift_at_200_mm``, ..."""
    at = "" if spacing is None else f"_at_{spacing_label(round(spacing, 6))}"
    return {f"receiving_shift{at}_mm": shifts[:, 0], f"receiving_turn{at}_deg": np.degrees(shifts[:, 1]),
            f"lowest_shift{at}_mm": shifts[:, 2]}  # fmt: skip


def _rows(x: np.ndarray, cfg: Config) -> pd.DataFrame:
    """The stored columns of designs (N, 14) at the operating point of ``cfg``."""
    return design_frame(x, cfg, paper_objectives(cfg.samples, cfg.mechanism, cfg.goals))


def retune_frame(
    cfg: Config, label: str, x: np.ndarray, spacings: list[float], seed: int = 0,
    s: SpacingSettings = SpacingSettings(),
) -> pd.DataFrame:  # fmt: skip
    """Per spacing, the design's own setting and its re-tuned one (``setting`` "own", "retuned"),
    each with its stored columns at that spacing, its path's shifts on the frame from the own
    setting (:func:`shift_columns`; ``accept_placement``, within ``[spacing]``'s limits, is part
    of ``accepted``), its rank key (``retune.rank_key``) and the search's seed and evaluations.
    x: (14,) core units."""
    adjustment = Adjustment.of(cfg)
    rng = np.random.default_rng(seed)
    parts = []
    for spacing in spacings:
        r = retune(cfg, x, spacing, adjustment, rng, s.retune_pop_size, s.retune_n_gen)
        df = _rows(np.stack([x, r.x]), cfg.at_spacing(spacing))
        for name, v in shift_columns(np.stack([np.zeros(3), r.shifts])).items():
            df[name] = v
        df["accept_placement"] = [True, bool(np.all(r.g[-len(PLACEMENT) :] <= 0))]
        df["accepted"] &= df["accept_placement"]
        df.insert(0, "setting", ["own", "retuned"])
        df.insert(0, "spacing_mm", float(spacing))
        df.insert(0, "design", label)
        df["rank_key"] = [r.own_key, r.key]
        df["evaluations"] = r.evaluations
        df["seed"] = seed
        parts.append(df)
    return pd.concat(parts, ignore_index=True)


def write_retune(cfg: Config, root, label: str, x: np.ndarray, spacings: list[float], seed: int = 0):
    """:func:`retune_frame` written to ``Layout(root).retune(label)``; returns (path, frame)."""
    df = retune_frame(cfg, label, x, spacings, seed)
    meta = {"design": label, "spacings_mm": list(map(float, spacings)), "seed": seed,
            "adjustable": list(cfg["spacing"]["adjustable"]), "config": cfg.as_dict(),
            "versions": versions()}  # fmt: skip
    return write_parquet(df, Layout(root).retune(label), meta), df


# ---------------------------------------------------------------- the multi-spacing study


class _Tracked:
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


def spacing_rows(problem: SpacingProblem, z: np.ndarray) -> pd.DataFrame:
    """Stored rows of multi-spacing designs z (N, n_var): the mechanism's columns at the
    configured spacing, and per spacing of the list its setting (``gamma_at_200_deg``, ...), its
    path's shifts on the frame from the configured spacing's setting (``receiving_shift_at_200_mm``,
    ``receiving_turn_at_200_deg``, ``lowest_shift_at_200_mm``), its verdict (``accepted_at_200``:
    every criterion, the place on the frame included), its total violation (``violation_at_200``)
    and the criterion with the largest margin there (``worst_at_200``)."""
    cfg = problem.cfg
    xs = problem.designs(z)
    df = _rows(xs[0], cfg)
    names = (*constraint_names(cfg.goals, cfg.acceptance), *PLACEMENT)
    spacings = (cfg.mechanism.spacing, *problem.others)
    for spacing, x, r in zip(spacings, xs, problem.evaluate(z)):
        lab = spacing_label(round(spacing, 6))
        G = np.nan_to_num(r.G, nan=1.0)
        x_deg = from_core(x)
        for name in problem.adjustment.names:
            df[setting_column(name, round(spacing, 6))] = x_deg[:, DESIGN_COLUMNS.index(name)]
        for name, v in shift_columns(r.shifts, spacing).items():
            df[name] = v
        df[f"accepted_at_{lab}"] = np.all(G <= 0, axis=1)
        df[f"violation_at_{lab}"] = violation(G)
        df[f"worst_at_{lab}"] = [names[k] for k in np.argmax(G, axis=1)]
    df["accepted_at_every_spacing"] = np.all([df[f"accepted_at_{spacing_label(round(s, 6))}"]
                                              for s in spacings], axis=0)  # fmt: skip
    return df


def _pressed(z: np.ndarray, problem: SpacingProblem, share: float) -> str:
    """The bounds a multi-spacing design presses against (the design's own variables)."""
    from study.inputs.designs import pressed_bounds

    return " ".join(pressed_bounds(from_core(z[:14]), from_core(problem.xl[:14]), from_core(problem.xu[:14]),
                                   share))  # fmt: skip


def run_spacing_study(cfg: Config, s: SpacingSettings = SpacingSettings()) -> tuple[pd.DataFrame, ...]:
    """One multi-spacing run per seed: (each run's archive rows, the global front, the closest)."""
    fronts, closest = [], []
    h = cfg["hybrid"]
    W = hybrid_directions(cfg)
    scales = W * np.asarray(h["scales"], dtype=float)
    for seed in s.seeds:
        problem = SpacingProblem(cfg)
        tracked = _Tracked(problem)
        rng = np.random.default_rng(seed)
        start = problem.xl + rng.random((len(W), s.pop_size, problem.n_var)) * (problem.xu - problem.xl)
        de_phase(tracked, start, scales, s.n_gen, rng, least_violating=True)
        rows = spacing_rows(problem, tracked.archive.X)
        rows["seed"], rows["evaluations"] = seed, problem.n_evals
        fronts.append(rows)
        c = spacing_rows(problem, tracked.closest[None, :])
        c["seed"], c["evaluations"] = seed, problem.n_evals
        c["violation"] = tracked.closest_violation
        c["pressed_bounds"] = _pressed(tracked.closest, problem, s.pressed)
        closest.append(c)
    runs = pd.concat(fronts, ignore_index=True)
    F = runs[[f"f{i}" for i in range(1, 6)]].to_numpy()
    keep = nondominated(F) if len(runs) else np.zeros(0, dtype=bool)
    front = runs[keep].drop_duplicates(subset=[f"f{i}" for i in range(1, 6)]).reset_index(drop=True)
    return runs, front, pd.concat(closest, ignore_index=True)


def write_spacing_study(cfg: Config, root, s: SpacingSettings = SpacingSettings()) -> dict:
    """Run the multi-spacing study and write its files (the global front last, its counts in its
    metadata); returns the counts."""
    runs, front, closest = run_spacing_study(cfg, s)
    folder = Layout(root).study("spacing")
    meta = {"settings": asdict(s), "study_hash": spacing_study_hash(cfg, asdict(s)), "config": cfg.as_dict(),
            "versions": versions(), "spacings_mm": list(map(float, cfg["spacing"]["spacings_mm"])),
            "adjustable": list(cfg["spacing"]["adjustable"])}  # fmt: skip
    for seed in s.seeds:  # every run's file, an empty archive too
        rows = runs[runs["seed"] == seed].reset_index(drop=True)
        write_parquet(rows, folder.run_file("pareto", "de", seed), {**meta, "seed": seed})
    write_parquet(closest, folder.closest, meta)
    every = int(front["accepted_at_every_spacing"].sum()) if len(front) else 0
    counts = {"runs": len(s.seeds), "archive": len(runs), "front": len(front), "accepted_everywhere": every}
    write_parquet(front, folder.front, {**meta, "counts": counts})
    return counts


def spacing_study_done(cfg: Config, root, s: SpacingSettings = SpacingSettings()) -> bool:
    """True when the stored multi-spacing study was made with this model, ``[spacing]``,
    ``[hybrid]`` and budgets (``config.spacing_study_hash``), and is whole (its front written)."""
    path = Layout(root).study("spacing").front
    try:
        return path.exists() and read_meta(path).get("study_hash") == spacing_study_hash(cfg, asdict(s))
    except UnreadableResult:
        return False


def ensure_spacing_study(cfg: Config, root, s: SpacingSettings = SpacingSettings()) -> dict | None:
    """The multi-spacing study of a campaign whose ``[campaign] studies`` lists it: run when
    missing or made otherwise (:func:`spacing_study_done`); its counts, or None when up to date."""
    return None if spacing_study_done(cfg, root, s) else write_spacing_study(cfg, root, s)


def summary_line(counts: dict, root) -> str:
    """One line on the stored multi-spacing study, from the counts of its front's metadata."""
    return (f"spacing study: {counts['runs']} runs, {counts['archive']} archived designs, global front"
            f" {counts['front']}, accepted at every spacing {counts['accepted_everywhere']};"
            f" in {Layout(root).study('spacing').root}")  # fmt: skip
