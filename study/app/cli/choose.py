"""``python -m study choose``: designs chosen from the stored global fronts, no optimisation."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    at_least_one,
    config,
)
from study.errors import InputError
from study.model.columns import F_COLUMNS, HOLE_WIDTH
from study.model.units import DESIGN_COLUMNS
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``choose`` command's parser, its options and the folders it writes."""
    ch = sub.add_parser(
        "choose",
        help="choose designs from the stored global fronts (no optimisation); with no options, the"
        " recommendation itself (DIR/recommended.parquet's rule over every study's front)",
        description="With no options: the recommendation itself, the design of DIR/recommended.parquet"
        " (the same rule, study.experiments.manufacture.made_recommendation: the design as made, over"
        " the global fronts of every study of [campaign] studies). With --study, --rule, --where,"
        " --top or --weights: designs of one study's global front (default the paper study's, by the"
        " recommended rule).",
    )
    add_config(ch)
    ch.add_argument("--data", default="data", help="root folder of the stored results")
    ch.add_argument(
        "--study", default=None, choices=("paper", "engineering"), help="which study's front (default paper)"
    )
    ch.add_argument(
        "--rule", default=None, help="recommended (default), asf, pseudo-weights or high-tradeoff"
    )
    ch.add_argument("--where", default=None, help="a pandas query on the front, e.g. 'height_mm < 350'")
    ch.add_argument(
        "--top", type=int, default=None, help="how many designs to show (ranked rules, default 5)"
    )
    ch.add_argument("--weights", default=None, help="pseudo-weights w1,...,w5")
    ch.set_defaults(func=run, writes=lambda a: [(RESULTS, Path(a.data))])


def run(args) -> int:
    """Choose from stored global fronts without optimising again: with no options the
    recommendation itself, else from one study's front by a rule."""
    from pathlib import Path

    from study.results.decide import default_recommendation, make_rule, select

    cfg = config(args)
    if all(getattr(args, key) is None for key in CHOOSE_OPTIONS):
        return print_recommendation(Layout(Path(args.data)), cfg)
    study, rule, top = args.study or "paper", args.rule or "recommended", 5 if args.top is None else args.top
    folder = Layout(Path(args.data)).study(study)
    at_least_one("--top", top)
    weights = None
    if args.weights:
        try:
            weights = tuple(float(w) for w in args.weights.split(","))
        except ValueError:
            raise InputError(f"--weights {args.weights!r}: expected 5 comma-separated numbers") from None
        if len(weights) != 5:
            raise InputError(f"--weights {args.weights!r}: expected 5 comma-separated numbers")
    front = folder.load_front()
    pool = select(front, args.where)
    if pool.empty:
        raise InputError(
            f"--where {args.where!r} leaves no design of the {len(front)} in {folder.front.parent}"
        )
    if rule == "recommended":
        rec = default_recommendation(pool, cfg)
        rows, reason = rec["row"], rec["reason"]
    else:
        ranking = make_rule(rule, weights).do(pool[F_COLUMNS].to_numpy(dtype=float))
        rows = pool.iloc[ranking.order[:top]].assign(score=ranking.score[:top])
        reason = ranking.reason
    print(f"{len(pool)} of {len(front)} designs of {folder.front.parent} (the global Pareto front); {reason}")
    print(choose_table(rows))
    return 0


def print_recommendation(layout, cfg) -> int:
    """The recommendation as made (``study.experiments.manufacture.made_recommendation``, as the campaign
    writes ``ROOT/recommended.parquet``) over the global fronts of ``[campaign] studies``."""
    from study.experiments.manufacture import made_recommendation

    studies = cfg.campaign_studies
    fronts = layout.study_fronts(studies)
    rec = made_recommendation(fronts, cfg)
    n = sum(len(f) for f in fronts.values())
    print(f"the recommendation, from the global Pareto fronts of the {' and '.join(studies)} studies"
          f" ({n} designs); {rec['reason']}")  # fmt: skip
    print(choose_table(rec["row"]))
    return 0


def choose_table(rows) -> str:
    shown = [c for c in ("study", *CHOOSE_COLUMNS) if c in rows.columns]
    return rows[shown].to_string(index=False, float_format=lambda v: f"{v:.4g}")


#: the columns ``choose`` prints, where the rows have them: the score, then stored columns
#: (``study.model.columns.COLUMNS``)
CHOOSE_COLUMNS = (
    "score", *DESIGN_COLUMNS, *F_COLUMNS, "height_mm", "lower_width_mm", "top_width_mm",
    "swing_planting_range_deg", HOLE_WIDTH, "vx_at_lowest_m_s", "min_transmission_DEF_deg",
    "min_transmission_GHC_deg", "accepted", "meets_all_goals", "dominates_paper", "found_by",
)  # fmt: skip


#: the options of ``choose`` that choose from one study's front; with none, the recommendation
CHOOSE_OPTIONS = ("study", "rule", "where", "top", "weights")
