"""Every plant spacing the machine is set to (issue 20): re-tuning one design, and the
multi-spacing study.

- :func:`retune_frame` (``python -m study retune``): for each spacing of a list, the design's own
  setting and the best setting of the adjustable variables there (``study.search.retune``), each
  with its stored columns at that spacing (the rate kept).
- :func:`run_spacing_study` (``python -m study spacing``, ``make spacing``): one mechanism with one
  setting of the adjustable variables per other spacing of ``[spacing] spacings_mm``, under the
  acceptance constraints at every spacing, the five objectives at the configured spacing
  (``study.search.retune.SpacingProblem``). The search is the study's vectorised DE/rand/1/bin
  along the hybrid phase's directions (``phases.de_phase``), from random starts, one run per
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

from study.inputs.config import Config
from study.model.metrics import constraint_names
from study.model.records import F_COLS
from study.model.units import DESIGN_COLUMNS, from_core, to_core
from study.results.identity import spacing_study_hash
from study.results.layout import Layout
from study.results.rows import design_frame
from study.results.store import UnreadableResult, read_meta, versions, write_parquet
from study.search.phases import de_phase, hybrid_directions
from study.search.problem import nondominated, paper_objectives
from study.search.reach import ReachSettings, Tracked, grow
from study.search.retune import (
    PLACEMENT,
    Adjustment,
    SpacingProblem,
    range_grid,
    retune,
    violation,
)

#: the spacings growers plant rapeseed at (Trans. CSAM 2019): the reach study's question, and the
#: interval its growth fills first [mm]
GROWERS_RANGE_MM = (200.0, 300.0)


@dataclass(frozen=True)
class SpacingSettings:
    """Budgets of re-tuning and of the multi-spacing study (every search seeded)."""

    seeds: tuple[int, ...] = (1, 2, 3)  #: one multi-spacing run per seed
    pop_size: int = 16  #: DE population per direction of the multi-spacing study
    n_gen: int = 150  #: its generations (evaluations = directions x pop_size x n_gen)
    retune_pop_size: int = 24  #: DE population of one re-tuning
    retune_n_gen: int = 40  #: its generations
    pressed: float = 0.01  #: within this share of a bound's range, a design presses it [-]
    #: the search for the widest interval each adjustment set serves, a failed step not tried again
    #: (``python -m study spacing --reach-retries N``: N times more, each longer; decisions, "The
    #: reach search fills 200..300 mm first": one retry nearly doubles its time and took make all
    #: past 10 minutes); None: not run
    reach: ReachSettings | None = ReachSettings(retries=0)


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
    cols: dict[str, object] = {}  # gathered, then joined once (a wide grid has hundreds)
    for spacing, x, r in zip(spacings, xs, problem.evaluate(z)):
        lab = spacing_label(round(spacing, 6))
        G = np.nan_to_num(r.G, nan=1.0)
        x_deg = from_core(x)
        for name in problem.adjustment.names:
            cols[setting_column(name, round(spacing, 6))] = x_deg[:, DESIGN_COLUMNS.index(name)]
        cols.update(shift_columns(r.shifts, spacing))
        cols[f"accepted_at_{lab}"] = np.all(G <= 0, axis=1)
        cols[f"violation_at_{lab}"] = violation(G)
        # text even with no designs: a run's empty archive is read beside the others' (issue 27)
        cols[f"worst_at_{lab}"] = pd.array([names[k] for k in np.argmax(G, axis=1)], dtype="str")
    cols["accepted_at_every_spacing"] = np.all([cols[f"accepted_at_{spacing_label(round(s, 6))}"]
                                                for s in spacings], axis=0)  # fmt: skip
    return pd.concat([df, pd.DataFrame(cols, index=df.index)], axis=1)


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
        tracked = Tracked(problem)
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
    F = runs[F_COLS].to_numpy()
    keep = nondominated(F) if len(runs) else np.zeros(0, dtype=bool)
    front = runs[keep].drop_duplicates(subset=F_COLS).reset_index(drop=True)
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
    if s.reach is not None:  # before the front: a front written means the study is whole
        reach = run_reach_study(cfg, s.reach)
        sets = [list(a) for a in cfg["spacing"]["adjustment_sets"]]
        write_parquet(reach, folder.reach, {**meta, "check_step_mm": float(cfg["spacing"]["check_step_mm"]),
                                            "adjustment_sets": sets,
                                            "first_mm": list(GROWERS_RANGE_MM)})  # fmt: skip
        counts["reach"] = {r["adjustment"]: [r["served_min_mm"], r["served_max_mm"]]
                           for _, r in reach.iterrows()}  # fmt: skip
    write_parquet(front, folder.front, {**meta, "counts": counts})
    return counts


def spacing_study_done(cfg: Config, root, s: SpacingSettings = SpacingSettings()) -> bool:
    """True when the stored multi-spacing study was made with this model, ``[spacing]``,
    ``[hybrid]`` and budgets (``study.results.identity.spacing_study_hash``), and is whole (its
    front written)."""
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
    reach = "".join(f"; {name} serves {lo:g}..{hi:g} mm" if lo == lo else f"; {name} serves none"
                    for name, (lo, hi) in counts.get("reach", {}).items())  # fmt: skip
    return (f"spacing study: {counts['runs']} runs, {counts['archive']} archived designs, global front"
            f" {counts['front']}, accepted at every spacing {counts['accepted_everywhere']}{reach};"
            f" in {Layout(root).study('spacing').root}")  # fmt: skip


# ---------------------------------------------------------------- which adjustment buys the range


def set_label(names) -> str:
    """An adjustment set as results name it: ("gamma_deg", "theta1_deg") -> "gamma_deg+theta1_deg"."""
    return "+".join(names)


def _from_rows(problem: SpacingProblem, rows: pd.DataFrame) -> np.ndarray:
    """Stored multi-spacing rows (another adjustment set's, ``spacing_rows``) as variables of
    ``problem``: the mechanism, and at each spacing the setting the rows store for a variable
    (``gamma_at_280_deg``), the mechanism's own value where they store none. (N, n_var)"""
    base = rows[list(DESIGN_COLUMNS)].to_numpy(dtype=float)
    z = np.empty((len(rows), problem.n_var))
    z[:, :14] = to_core(base)
    k = len(problem.adjustment.names)
    for j, spacing in enumerate(problem.others):
        x = base.copy()
        for name in problem.adjustment.names:
            col = setting_column(name, round(spacing, 6))
            if col in rows:
                x[:, DESIGN_COLUMNS.index(name)] = rows[col].to_numpy(dtype=float)
        z[:, 14 + j * k : 14 + (j + 1) * k] = to_core(x)[:, problem.adjustment.index]
    return z


def _stop(problem: SpacingProblem, z: np.ndarray) -> str:
    """What stops a multi-spacing search: its least violating design's worst criterion at the
    first spacing it is not accepted at, the violation there and the bounds it presses."""
    row = spacing_rows(problem, z[None, :]).iloc[0]
    labs = [spacing_label(round(sp, 6)) for sp in (problem.cfg.mechanism.spacing, *problem.others)]
    lab = next((b for b in labs if not row[f"accepted_at_{b}"]), labs[0])
    pressed = _pressed(z, problem, SpacingSettings().pressed) or "no bound"
    return f"{row[f'worst_at_{lab}']} at {lab} mm (violation {row[f'violation_at_{lab}']:.3f}; presses {pressed})"  # noqa: E501


def widest_interval(
    cfg: Config, adjustment: Adjustment, s: ReachSettings = ReachSettings(), start: np.ndarray | None = None,
    seeds: pd.DataFrame | None = None,
) -> dict:  # fmt: skip
    """The widest connected interval of spacings around the configured one that one mechanism
    serves with ``adjustment`` (one setting per spacing, the path kept in place, every criterion),
    checked every ``[spacing] check_step_mm`` within ``kernel_spacing.SPACING_SEARCH_MM``.

    The search is :func:`study.search.reach.grow` (one step at a time, below first, within
    :data:`GROWERS_RANGE_MM` first, then beyond; a failed step tried ``s.retries`` times more). An interval
    is served when the search finds a design accepted at every spacing of its grid. Returns the
    interval, the design that serves it with the smallest ASF to the goals at the configured
    spacing (``rows``: its stored columns, ``spacing_rows``), what stops each side
    (:func:`_stop`) and the evaluations. ``start`` (N, 14) [mm, rad], optional: designs the
    first step starts from instead of random ones; ``seeds``, optional: another adjustment set's
    stored rows (``rows``), in every step's start population (a set that holds a smaller one
    then serves at least what the smaller one does)."""
    from study.model.kernel_spacing import SPACING_SEARCH_MM
    from study.search.retune import asf

    h = cfg["hybrid"]
    held = None if seeds is None or not len(seeds) else (lambda problem: _from_rows(problem, seeds))
    g = grow(
        cfg, adjustment, SPACING_SEARCH_MM, s, np.random.default_rng(s.seed), start, held, GROWERS_RANGE_MM
    )
    stops = {side: _stop(problem, closest) for side, (problem, closest) in g.failed.items()}
    out = {"adjustment": set_label(adjustment.names), "served_min_mm": np.nan, "served_max_mm": np.nan,
           "served_width_mm": np.nan, "stopped_below": stops.get("below", ""),
           "stopped_above": stops.get("above", ""), "evaluations": g.evaluations, "seed": s.seed,
           "check_step_mm": float(cfg["spacing"]["check_step_mm"])}  # fmt: skip
    if not len(g.feasible):
        return {**out, "rows": None}
    rows = spacing_rows(g.served, g.feasible)
    k = int(np.argmin(asf(rows[F_COLS].to_numpy(), np.asarray(h["scales"], dtype=float))))
    out.update(served_min_mm=g.lo, served_max_mm=g.hi, served_width_mm=g.hi - g.lo)
    return {**out, "rows": rows.iloc[[k]].reset_index(drop=True)}


def run_reach_study(cfg: Config, s: ReachSettings = ReachSettings(), log=None) -> pd.DataFrame:
    """:func:`widest_interval` for every adjustment set of ``[spacing] adjustment_sets``, in order,
    each seeded with the serving designs of the earlier sets it holds: one row each, the interval,
    whether it serves 200..300 mm, what stops it, and the serving design's f1..f5 at the
    configured spacing, its drive torque and per spacing its setting and shifts."""
    parts, found = [], {}
    for names in cfg["spacing"]["adjustment_sets"]:
        adjustment = Adjustment(tuple(names), Adjustment.of(cfg).gamma_step)
        # the serving designs of the sets it holds start its search too
        held = [rows for sub, rows in found.items() if set(sub) < set(names) and rows is not None]
        r = widest_interval(cfg, adjustment, s, seeds=pd.concat(held, ignore_index=True) if held else None)
        rows = found[tuple(names)] = r.pop("rows")
        head = pd.DataFrame([r])
        lo, hi = r["served_min_mm"], r["served_max_mm"]
        head["serves_200_to_300"] = bool(
            lo <= GROWERS_RANGE_MM[0] + 1e-9 and hi >= GROWERS_RANGE_MM[1] - 1e-9
        )
        if rows is not None:
            head = pd.concat([head, rows], axis=1)
        parts.append(head)
        if log:
            log(f"adjustment {r['adjustment']}: served {r['served_min_mm']:g}..{r['served_max_mm']:g} mm"
                f" ({r['evaluations']:,} evaluations); below: {r['stopped_below'] or '-'}; above:"
                f" {r['stopped_above'] or '-'}")  # fmt: skip
    return pd.concat(parts, ignore_index=True)


# ---------------------------------------------------------------- a made design's settings


#: a made setting is sought this many steps beyond the floor and the ceiling of the re-tuned one,
#: in each adjusted variable (:func:`made_setting`): there the copies kept, not the distance to
#: the re-tuned value, choose (a re-phased coupling at 0.5 deg per step: 1 deg either side; where
#: it was measured, the choice lay within one step of the floor or the ceiling: decision
#: "Re-phasing alone, as made, within a workshop's tolerances") [-]
SETTING_STEPS_AROUND = 2
#: the copies a made setting is chosen with are drawn with ``[robustness] seed`` plus this: not
#: the copies the recommendation is then judged by (``range_tolerance_share``), so that its share
#: is not measured on the copies it was chosen for [-]
SETTING_COPIES_SEED_OFFSET = 1


def made_setting(
    cfg: Config, x_made: np.ndarray, spacing: float, steps: np.ndarray, rng, own=None, found=None
) -> dict:
    """The setting of ``[spacing] adjustable`` a workshop makes for design x_made (14,) [mm, rad]
    at ``spacing`` [mm]: the setting as drawn, or one on the grid of ``steps`` (14,) [mm, deg]
    near the model's re-tuned setting (``retune.retune`` with ``rng``) or near ``found`` (the
    adjustable values [mm, deg] the search found with the exact design, where it stored them: the
    engineering study with a grower's range): its floor and ceiling and :data:`SETTING_STEPS_AROUND`
    steps beyond each, in every adjusted variable, within ``[bounds]``. Of the accepted ones, the
    one that keeps the most of the design's manufactured copies accepted at this spacing (copies
    as :func:`range_tolerance_share` makes them, each with its own error in the setting and judged
    against its own place on the frame, but drawn with the seed
    :data:`SETTING_COPIES_SEED_OFFSET` further: the recommendation is then judged on other copies,
    at every spacing at once), then the one with the largest margin to the limits
    (``sensitivity.margin``, the path's place included); where none is accepted, the one
    ``retune.rank_key`` prefers (never worse than as drawn). Each is judged where its path is on
    the frame too (against ``own``, the drawn setting's ``POSITION_METRICS``; computed when None).
    Returns ``x_deg`` (14,) [mm, deg],
    ``as_drawn``, ``accepted`` (the kernel's verdict, every criterion), ``placed`` (the path in
    place) and ``shifts`` (3,) [mm, rad, mm]."""
    import itertools

    from study.experiments.sensitivity import accepted_of, margin, tolerance_errors
    from study.search.retune import PLACEMENT, evaluate_at, position_of, rank_key

    adj = Adjustment.of(cfg)
    at = cfg.at_spacing(spacing)
    own = position_of(cfg, x_made[None, :])[0] if own is None else own
    candidates = [from_core(x_made)]
    if abs(at.mechanism.spacing - cfg.mechanism.spacing) > 1e-9:
        tuned = from_core(retune(cfg, x_made, spacing, adj, rng).x)
        lb, ub = (b[adj.index] for b in cfg.bounds_deg())
        k = SETTING_STEPS_AROUND
        for values in [tuned[adj.index]] + ([] if found is None else [np.asarray(found, dtype=float)]):
            grids = []
            for v, j, lo, hi in zip(values, adj.index, lb, ub):
                g = np.arange(np.floor(v / steps[j]) - k, np.ceil(v / steps[j]) + k + 1) * steps[j]
                grids.append(g[(g >= lo) & (g <= hi)])
            for rounded in itertools.product(*grids):
                c = candidates[0].copy()
                c[adj.index] = rounded
                candidates.append(c)
        _, first = np.unique(np.array(candidates), axis=0, return_index=True)
        candidates = [candidates[i] for i in sorted(first)]  # once each, as drawn first
    r = evaluate_at(at, to_core(np.array(candidates)), own)
    G_all = np.nan_to_num(r.G, nan=1.0)
    ok = accepted_of(G_all)
    if ok.any():
        share = np.full(len(candidates), -1.0)
        if len(candidates) > 1:
            seed = int(cfg["robustness"]["seed"]) + SETTING_COPIES_SEED_OFFSET
            copies = copies_of(cfg, candidates[0], tolerance_errors(cfg, seed=seed))
            for k in np.flatnonzero(ok):
                share[k] = copies_accepted_at(cfg, spacing, copies, candidates[k]).mean()
        best = int(np.lexsort((-margin(G_all), -share))[0])
    else:
        best = int(np.argmin(rank_key(r.F, r.G, np.asarray(cfg["hybrid"]["scales"], dtype=float))))
    G = G_all[best : best + 1]
    return {"x_deg": candidates[best], "as_drawn": best == 0, "accepted": bool(accepted_of(G)[0]),
            "placed": bool(np.all(G[0, -len(PLACEMENT) :] <= 0)), "shifts": r.shifts[best]}  # fmt: skip


def range_tolerance_share(cfg: Config, x_made_deg: np.ndarray, settings: list[dict]) -> float:
    """The share of manufactured copies of the made design x_made_deg (14,) [mm, deg] accepted at
    every spacing of ``settings`` (:func:`serves_range`'s: ``spacing_mm`` and the made setting
    ``x_deg``): the copies of ``sensitivity.tolerance_share`` (``tolerance_errors``), judged by
    :func:`accepted_where_served` (issue 27: the design as made, at every spacing it is sold
    for). [-]"""
    from study.experiments.sensitivity import tolerance_errors

    return float(accepted_where_served(cfg, x_made_deg, tolerance_errors(cfg), settings).mean())


def accepted_where_served(
    cfg: Config, x_made_deg: np.ndarray, d: np.ndarray, settings: list[dict] = ()
) -> np.ndarray:
    """Which copies x_made_deg + d (d: (n, 14) their deviations [mm, deg]) of the made design
    x_made_deg (14,) [mm, deg] are accepted at the configured spacing (every criterion) and at each
    other spacing of ``settings`` (``spacing_mm`` and the made setting ``x_deg`` (14,) [mm, deg])
    with that setting of ``[spacing] adjustable`` plus the copy's own deviation in it (a coupling
    re-phased by whole steps keeps its error), where its path is on the frame against the copy's
    own place. Without other spacings: ``sensitivity.accepted_kernel`` of the copies. (n,) bool"""
    from study.experiments.sensitivity import accepted_kernel

    X = np.asarray(x_made_deg, dtype=float)[None, :] + d
    ok = accepted_kernel(X, cfg)
    others = other_spacings(cfg, settings)
    rows = np.flatnonzero(ok)  # a copy rejected at one spacing is not judged at the others
    if others and len(rows):
        copies = copies_of(cfg, x_made_deg, d[rows])
        for m in others:
            ok[rows] &= copies_accepted_at(cfg, m["spacing_mm"], copies, m["x_deg"])
    return ok


def other_spacings(cfg: Config, settings: list[dict]) -> list[dict]:
    """The made settings (``spacing_mm``, ``x_deg``) of ``settings`` at a spacing other than the
    configured one: where a copy is judged with its setting, not as drawn."""
    return [m for m in settings if abs(m["spacing_mm"] - cfg.mechanism.spacing) > 1e-9]


def copies_of(
    cfg: Config, x_made_deg: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The manufactured copies x_made_deg + d of the made design x_made_deg (14,) [mm, deg], d
    (n, 14) their deviations [mm, deg]: the copies (n, 14) [mm, deg], d, and the copies' own
    places on the frame (n, 4) (``retune.position_of``)."""
    from study.search.retune import position_of

    X = np.asarray(x_made_deg, dtype=float)[None, :] + d
    return X, d, position_of(cfg, to_core(X))


def copies_accepted_at(cfg: Config, spacing: float, copies, setting_deg: np.ndarray) -> np.ndarray:
    """Which of ``copies`` (:func:`copies_of`) are accepted at ``spacing`` [mm] with the made setting
    ``setting_deg`` (14,) [mm, deg] of ``[spacing] adjustable`` plus each copy's own error in it,
    judged where its path is on the frame against the copy's own place. (n,) bool"""
    from study.experiments.sensitivity import accepted_of

    return accepted_of(copies_constraints_at(cfg, spacing, copies, setting_deg))


def copies_constraints_at(cfg: Config, spacing: float, copies, setting_deg: np.ndarray) -> np.ndarray:
    """The constraints of ``copies`` (:func:`copies_of`: the copies, their deviations, their own
    places) at ``spacing`` [mm] with the made setting ``setting_deg`` (14,) [mm, deg] of
    ``[spacing] adjustable`` plus each copy's own deviation in it: the kernel's, then the
    ``retune.PLACEMENT`` margins against each copy's own place (NaN, a copy that does not close:
    1). (n, K + 3) [-]"""
    from study.search.retune import evaluate_at

    X, e, own = copies
    idx = Adjustment.of(cfg).index
    Xs = X.copy()
    Xs[:, idx] = np.asarray(setting_deg, dtype=float)[idx][None, :] + e[:, idx]
    return np.nan_to_num(evaluate_at(cfg.at_spacing(spacing), to_core(Xs), own).G, nan=1.0)


def found_setting(cfg: Config, row, spacing: float) -> np.ndarray | None:
    """The setting of ``[spacing] adjustable`` at ``spacing`` that a stored row holds (its
    ``gamma_at_S_deg``, ... columns: the engineering study's rows with a grower's range, and the
    recommendation made to serve it), or None. (k,) [mm, deg]"""
    names = [setting_column(n, round(float(spacing), 6)) for n in Adjustment.of(cfg).names]
    values = None if row is None or not set(names) <= set(row.index) else row[names].to_numpy(dtype=float)
    return None if values is None or np.isnan(values).any() else values


def serves_range(
    cfg: Config, x_made_deg: np.ndarray, steps: np.ndarray, seed: int, found=None
) -> tuple[bool, list[dict]]:
    """Whether the made design x_made_deg (14,) [mm, deg] serves every spacing of the grower's
    range (:func:`range_grid`) with a made setting (:func:`made_setting`, one generator seeded by
    ``seed``; ``found``: the stored row of the exact design, whose settings the search found, if
    it holds them); and the settings, stopping at the first spacing it does not serve."""
    from study.search.retune import position_of

    x = to_core(np.asarray(x_made_deg, dtype=float))
    own = position_of(cfg, x[None, :])[0]
    rng = np.random.default_rng(seed)
    out = []
    for spacing in range_grid(cfg):
        hint = found_setting(cfg, found, float(spacing))
        out.append(
            {"spacing_mm": float(spacing), **made_setting(cfg, x, float(spacing), steps, rng, own, hint)}
        )
        if not out[-1]["accepted"]:
            return False, out
    return True, out
