"""How little crank adjustment one mechanism needs to serve 200..300 mm: a continuation from the
adjustable crank toward a cheaper adjustment (issue 27's open question, decision "From the
adjustable crank toward the cheap adjustments").

    python tools/crank_span.py OUT.json SET [SEED] [--n-gen N] [--start EARLIER.npy] [--config F]
                               [--margin M] [--made K]

It writes OUT.json (every level, the smallest travel served, the design and its settings)
and OUT.npy (the designs serving at that travel, A + l3's layout, the smallest travel
first; where A alone serves, its designs in A's layout, the closest to the goals first),
from which ``--start`` goes on, e.g. with more generations per level. ``--config`` (default
``data/study.toml``): a study configuration, e.g. one whose ``[bounds]`` widens a bound the
designs press, to ask whether that bound is what stops the cheaper adjustment. ``--margin M``
(a share, 0 <= M < 0.5, default 0): the search's limits tightened by M (:func:`tightened`), so that
its designs keep a margin for the workshop's rounding and tolerances; they are judged as made at
the configuration's own limits.

Where A alone serves, the designs as made (``--made K``, default 20; 0: not judged): the K serving
designs whose copies stay accepted at 300 mm most often (``sensitivity.tolerance_share``), each
rounded to the sheet's steps (``manufacture.round_design``), set at every 10 mm with made settings
(``spacing.serves_range``, the design's own settings as the hint) and its copies judged at every
spacing (``spacing.range_tolerance_share``), at the configuration's limits; OUT.json's ``made``
holds the one that keeps the most copies accepted at every spacing, with its settings.

SET names the cheaper adjustment A: ``gamma`` (re-phasing), ``gamma_theta1`` (and pivot B
turned about A), ``gamma_theta1_l1`` (B anywhere). The search:

1. the reach study's growth (``study.search.reach.grow``, 200..300 mm first, one retry, seeded)
   with the adjustable crank (``gamma_deg``, ``l3_mm``), which serves 200..300 mm;
2. its serving designs in the layout of A + ``l3_mm`` (A's other settings at the design's own
   values), then, for a shrinking bound delta [mm], a least-violation DE (the growth's
   directions and budget per step, tried again twice with 2 and 4 times the generations) on the
   multi-spacing problem of 200..300 mm every 10 mm with one graded constraint more per spacing,
   ``|l3_S - l3| - delta <= 0``, and the travel max_S |l3_S - l3| as its objective; each level
   starts from what the level before served (its archive of non-dominated designs: with the
   travel as the one objective, the design of the smallest travel, and copies of it perturbed by
   1 % of each variable's range, ``reach.warm``); a level no design serves is bisected with the
   last served one down to 0.125 mm;
3. once every listed delta below is served, A alone (``l3`` fixed: delta = 0 exactly).

An interval served at a delta is proven by its design (every setting evaluated: every criterion,
the path in place); a delta not served is not disproven (a heuristic search), as for the reach
study. The runs are made in this process in the workers' environment
(``study.experiments.tasks.worker_environ``: the tool starts itself again with it), numpy's and
OpenBLAS's baseline code as the task loop's workers compute.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.experiments.manufacture import judge_made
from study.experiments.sensitivity import tolerance_share
from study.experiments.spacing import _stop, setting_column
from study.inputs.config import Config, build_config, load_config
from study.inputs.sheet_settings import SheetSettings
from study.model.units import DESIGN_COLUMNS, from_core
from study.results.store import atomic_path, write_text_atomic
from study.search.phases import de_phase
from study.search.reach import ReachSettings, Tracked, directions, grow, warm
from study.search.retune import Adjustment, SpacingProblem, asf, check_grid, range_grid, violation

SETS = {
    "gamma": ("gamma_deg",),
    "gamma_theta1": ("gamma_deg", "theta1_deg"),
    "gamma_theta1_l1": ("gamma_deg", "theta1_deg", "l1_mm"),
}
#: the limits ``--margin`` tightens: maxima lowered, the minimum raised, by the margin's share;
#: the height limit (a share of the goal) and the drive's (paper-x's peak, what a motor gives)
#: are left as they are
TIGHTENED = {
    "acceptance": {"swing_abs_max_deg": -1, "swing_range_max_deg": -1, "hole_width_max_mm": -1,
                   "vx_max_share_of_forward_speed": -1, "min_transmission_deg": +1},
    "spacing": {"receiving_shift_max_mm": -1, "receiving_turn_max_deg": -1, "lowest_shift_max_mm": -1},
}  # fmt: skip
MADE_CANDIDATES = 20  #: the serving designs judged as made by default (``--made``)
DELTAS_MM = (4.0, 3.0, 2.5, 2.0, 1.5, 1.0, 0.75, 0.5, 0.25, 0.1)  #: the bounds tried, then bisected
RESOLUTION_MM = 0.125  #: the bisection stops when the gap to the last served bound is this
L3 = DESIGN_COLUMNS.index("l3_mm")


def _in_worker_env() -> None:
    """Start this process again in the workers' environment unless it already runs in it."""
    from study.experiments.tasks import worker_environ

    wanted = worker_environ()
    if any(os.environ.get(k) != v for k, v in wanted.items()):
        env = {k: v for k, v in {**os.environ, **wanted}.items() if v is not None}
        os.execve(sys.executable, [sys.executable, *sys.argv], env)


class Bounded(SpacingProblem):
    """The multi-spacing problem with ``|l3_S - l3| - delta <= 0`` at every other spacing S, and
    the span max_S |l3_S - l3| [mm] as its objective (in each of the five columns the DE's
    directions read), so that a level's designs move toward the next bound."""

    def __init__(self, cfg, adjustment: Adjustment, spacings, delta: float):
        super().__init__(cfg, adjustment, spacings)
        self.delta = delta

    def evaluate_fg(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, G = super().evaluate_fg(z)
        spans = l3_travels(z, self.adjustment)
        F = np.repeat(spans.max(axis=1)[:, None], 5, axis=1)
        return F, np.concatenate([G, spans - self.delta], axis=1)


def l3_travels(z: np.ndarray, adjustment: Adjustment) -> np.ndarray:
    """|l3_S - l3| of designs z (an adjustment with ``l3_mm``'s layout) at each other spacing S:
    its setting columns against the design's own. (N, n_s) [mm]"""
    k = len(adjustment.names)
    return np.abs(z[:, 14 + adjustment.names.index("l3_mm") :: k] - z[:, [L3]])


def relaid(problem: SpacingProblem, z: np.ndarray, source: Adjustment) -> np.ndarray:
    """Designs z in ``source``'s layout (same spacings) in ``problem``'s: a setting ``source``
    has is copied, any other is the design's own value."""
    k0, k = len(source.names), len(problem.adjustment.names)
    out = np.empty((len(z), problem.n_var))
    out[:, :14] = z[:, :14]
    for j in range(len(problem.others)):
        for i, n in enumerate(problem.adjustment.names):
            col = 14 + j * k0 + source.names.index(n) if n in source.names else DESIGN_COLUMNS.index(n)
            out[:, 14 + j * k + i] = z[:, col]
    return out


def tightened(cfg: Config, margin: float) -> Config:
    """``cfg`` with the limits of :data:`TIGHTENED` tightened by the share ``margin`` (a maximum
    times 1 - margin, a minimum times 1 + margin); every other key as it is."""
    raw = cfg.as_dict()
    for section, keys in TIGHTENED.items():
        for key, sign in keys.items():
            raw[section][key] = float(raw[section][key]) * (1.0 + sign * margin)
    return build_config(raw, f"{cfg.source} tightened by {margin:g}")


def as_made(cfg: Config, name: str, served: np.ndarray, k: int) -> dict | None:
    """Of the designs ``served`` (A alone's layout over 200..300 mm every ``check_step_mm``, core
    units), the one as made that keeps the most copies accepted at every spacing, judged at
    ``cfg``'s limits: the ``k`` whose exact copies stay accepted at the configured spacing most
    often, each judged as the recommendation judges a candidate (``manufacture.judge_made``, its
    own settings as the hint). None when none of them serves as made."""
    raw = cfg.as_dict()
    spacing = {**raw["spacing"], "range_mm": [200.0, 300.0], "adjustable": list(SETS[name])}
    made_cfg = build_config({**raw, "spacing": spacing}, cfg.source)
    sheet = SheetSettings.from_config(made_cfg)
    adjustment = Adjustment(SETS[name])
    alone = SpacingProblem(made_cfg, adjustment, range_grid(made_cfg))
    exact = from_core(served[:, :14])
    share = tolerance_share(exact, made_cfg)
    best, judged = None, []
    for i in np.argsort(-share, kind="stable")[:k]:
        set_at = zip(alone.others, alone.designs(served[i : i + 1])[1:])  # its own settings: the hint
        hint = pd.Series({setting_column(n, sp): v for sp, x in set_at
                          for n, v in zip(adjustment.names, from_core(x[0])[adjustment.index])})  # fmt: skip
        m = judge_made(exact[i], made_cfg, sheet, hint)
        kept = m.share if m.serves else None
        judged.append({"exact_share_at_configured": float(share[i]), "serves_as_made": m.serves,
                       "share_every_spacing": kept})  # fmt: skip
        if m.serves and (best is None or kept > best["share_every_spacing"]):
            settings = {f"{q['spacing_mm']:g}": dict(zip(DESIGN_COLUMNS, np.asarray(q["x_deg"]).tolist()))
                        for q in m.settings if q["spacing_mm"] != cfg.mechanism.spacing}  # fmt: skip
            best = {"share_every_spacing": kept, "exact_share_at_configured": float(share[i]),
                    "design_deg": dict(zip(DESIGN_COLUMNS, m.rounding.made.tolist())),
                    "settings_deg": settings}  # fmt: skip
    return None if best is None else {**best, "judged": judged, "samples": int(cfg["robustness"]["samples"])}


def main(out: str, name: str, seed: int = 1, n_gen: int | None = None, start: str | None = None,
         cfg: Config | None = None, margin: float = 0.0, made: int = MADE_CANDIDATES) -> dict:  # fmt: skip
    """The continuation for the adjustment ``SETS[name]`` with ``seed``, each level's DE of
    ``n_gen`` generations (default the growth's, ``ReachSettings.n_gen``), from the designs
    serving 200..300 mm stored by an earlier call in ``start`` (``OUT.npy``: A + l3's layout)
    or else from the crank's growth, with the configuration ``cfg`` (default ``data/study.toml``;
    its ``[bounds]`` the search box), its limits tightened by ``margin`` for the search; where A
    alone serves, ``made`` of its designs judged as made at ``cfg``'s limits (:func:`as_made`);
    written to ``out`` and its serving designs beside it."""
    own = load_config("data/study.toml") if cfg is None else cfg
    cfg = tightened(own, margin) if margin else own
    rng = np.random.default_rng(seed)
    s = ReachSettings(seed=seed, retries=1)
    grid = check_grid(200.0, 300.0, float(cfg["spacing"]["check_step_mm"]))
    W = directions(cfg, s)
    scales = W * np.asarray(cfg["hybrid"]["scales"], dtype=float)
    t0 = time.perf_counter()

    n_gen = n_gen or s.n_gen
    crank, target = Adjustment(("gamma_deg", "l3_mm")), Adjustment((*SETS[name], "l3_mm"))
    plain = SpacingProblem(cfg, target, grid)  # A + l3, without the bound on l3's travel
    alone = SpacingProblem(cfg, Adjustment(SETS[name]), grid)
    found = {"set": list(SETS[name]), "seed": seed, "n_gen": n_gen, "start": start, "config": own.source,
             "margin": margin, "bounds_deg": [list(b) for b in cfg.bounds], "levels": []}  # fmt: skip
    if start is None:
        g = grow(cfg, crank, (200.0, 300.0), s, rng, first=(200.0, 300.0))
        found |= {"crank_interval_mm": [g.lo, g.hi], "crank_evaluations": g.evaluations}
        print(f"crank: {g.lo:.0f}..{g.hi:.0f} mm, {len(g.feasible)} designs", flush=True)
        ok = g.lo <= 200.0 and g.hi >= 300.0
        served = relaid(plain, g.feasible, crank) if ok else None
    else:
        served = _designs_from(start, plain.n_var, name)
    if served is None:
        found["note"] = "the crank's growth did not serve 200..300 mm with this seed"
    else:

        def spans(z):  # the largest |l3_S - l3| of designs z [mm]
            return l3_travels(z, target).max(axis=1)

        found["crank_l3_span_min_mm"] = float(spans(served).min())
        last, failed = found["crank_l3_span_min_mm"], None
        d = next((d for d in DELTAS_MM if d < last), 0.0)
        while d is not None:
            problem = Bounded(cfg, target, grid, d) if d > 0 else alone
            start = served[np.argsort(spans(served), kind="stable")]  # the smallest spans first
            start = start if d > 0 else relaid(problem, start, target)
            z0 = warm(problem, start, None, (len(W), s.pop_size), rng, extra=start)
            weights = np.ones_like(scales) if d > 0 else scales
            for attempt, gens in enumerate((n_gen, 2 * n_gen, 4 * n_gen), start=1):  # noqa: B007
                tracked = Tracked(problem)
                de_phase(tracked, z0, weights, gens, rng, least_violating=True)
                if len(tracked.archive):
                    break
                z0 = z0.copy()
                z0[0, 0] = tracked.closest  # the next attempt starts from the least violating too
            ok = bool(len(tracked.archive))
            level = {"delta_mm": d, "served": ok, "attempts": attempt, "evaluations": problem.n_evals,
                     "closest_violation": tracked.closest_violation}  # fmt: skip
            if ok and d > 0:
                served = tracked.archive.X
                last = float(spans(served).min())  # a design serving with span s proves s
                level["smallest_span_mm"] = last
                failed = None if failed is not None and last <= failed else failed
            elif ok:  # A alone serves: its designs, in A's layout
                last, served = 0.0, tracked.archive.X
                level["serving_designs"] = len(served)
            else:
                z = tracked.closest  # judged without the bound on l3: what else it misses
                level["closest_l3_span_mm"] = float(spans(z[None, :])[0]) if d else 0.0
                judged = alone if d == 0 else plain
                other = float(violation(judged.evaluate_fg(z[None, :])[1])[0])
                level["closest_other_violation"] = other
                level["closest_stop"] = _stop(judged, z) if other > 0 else "the bound on l3's travel alone"
                failed = d
            level["time_s"] = time.perf_counter() - t0
            found["levels"].append(level)
            print(json.dumps(level), flush=True)
            if last == 0.0:
                d = None
            elif failed is None:  # the next bound below what is served
                d = next((d for d in DELTAS_MM if d < last), 0.0)
            else:  # bisect between the last served and the last failed bound
                d = round((last + failed) / 2, 4) if last - failed > RESOLUTION_MM else None
        found["smallest_l3_span_served_mm"] = last
        found["largest_l3_span_not_served_mm"] = failed
        # the design reported: of the smallest travel; with A alone, the closest to the goals
        judged = plain if last > 0 else alone
        goals = np.asarray(cfg["hybrid"]["attainment_scales"], dtype=float)
        key = spans(served) if last > 0 else asf(alone.evaluate_fg(served)[0], goals)
        served = served[np.argsort(key, kind="stable")]
        found["design_deg"] = dict(zip(DESIGN_COLUMNS, from_core(served[0, :14]).tolist()))
        found["settings_deg"] = {  # the design as set at each other spacing [mm, deg]
            f"{sp:g}": dict(zip(DESIGN_COLUMNS, from_core(x[0]).tolist()))
            for sp, x in zip(judged.others, judged.designs(served[:1])[1:])
        }  # fmt: skip
        with atomic_path(Path(out).with_suffix(".npy")) as tmp:
            np.save(tmp, served)
        if last == 0.0 and made > 0:
            found["made"] = as_made(own, name, served, made)
            print(
                json.dumps(
                    {
                        "made": None
                        if found["made"] is None
                        else {
                            k: found["made"][k] for k in ("share_every_spacing", "exact_share_at_configured")
                        }
                    }
                ),
                flush=True,
            )
    found["time_s"] = time.perf_counter() - t0
    write_text_atomic(Path(out), json.dumps(found, indent=1))
    return found


def _designs_from(start: str, n_var: int, name: str) -> np.ndarray:
    """The designs an earlier call stored (``OUT.npy``), checked against ``name``'s layout."""
    try:
        z = np.load(start)
    except (OSError, ValueError) as e:
        _fail(f"cannot read the start designs {start!r}: {e}")
    if z.ndim != 2 or z.shape[1] != n_var or not len(z):
        _fail(f"{start!r} holds designs of shape {z.shape}, not (N, {n_var}) of {name} + l3_mm")
    return z


def _fail(message: str) -> None:
    """Bad input: one line on stderr, exit 2 (as the study's command line)."""
    print(f"crank_span: {message}", file=sys.stderr)
    sys.exit(2)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="the result, JSON (its serving designs beside it, .npy)")
    parser.add_argument("set", choices=SETS, help="the cheaper adjustment")
    parser.add_argument("seed", nargs="?", type=int, default=1)
    parser.add_argument("--n-gen", type=int, default=None, help="DE generations of each level")
    parser.add_argument("--start", default=None, help="an earlier call's serving designs (.npy)")
    parser.add_argument("--config", default="data/study.toml", help="the study configuration")
    parser.add_argument(
        "--margin", type=float, default=0.0, help="the search's limits tightened by this share"
    )
    parser.add_argument("--made", type=int, default=MADE_CANDIDATES, help="serving designs judged as made")
    a = parser.parse_args()
    _in_worker_env()
    if not 0.0 <= a.margin < 0.5:  # bad input: one line, before any work
        _fail(f"--margin {a.margin:g} must be a share in [0, 0.5)")
    if a.made < 0:
        _fail(f"--made {a.made} must be a count >= 0")
    try:
        config = load_config(a.config)
        tightened(config, a.margin)
    except InputError as e:
        _fail(str(e))
    main(a.out, a.set, a.seed, a.n_gen, a.start, config, a.margin, a.made)
