"""``python -m study compare``: every algorithm on an equal budget, several seeds (DATA/compare)."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    at_least_one,
    config,
)
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``compare`` command's parser, its options and the folders it writes."""
    cp = sub.add_parser("compare", help="every algorithm on an equal budget, several seeds (DIR/compare)")
    add_config(cp)
    cp.add_argument("--data", default="data", help="root folder of the results (writes DATA/compare)")
    cp.add_argument("--seeds", type=int, nargs="+", default=None, help="seeds (default: [compare] seeds)")
    cp.add_argument(
        "--budget",
        type=int,
        default=None,
        help="evaluations per run of every study and algorithm (default: [compare] budget;"
        " an algorithm's own budget stays where smaller)",
    )
    cp.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    cp.add_argument("--no-progress", action="store_true", help="no progress bar")
    cp.set_defaults(func=run, writes=lambda a: [(RESULTS, Path(a.data)), (RESULTS, Layout(a.data).compare)])


def run(args) -> int:
    from pathlib import Path

    from study.documents.sections.compare import summary_lines
    from study.experiments.compare import run_compare, settings_from
    from study.inputs.config import check_seeds

    cfg = config(args)
    at_least_one("--workers", args.workers)  # none given: every core
    if args.seeds is not None:
        check_seeds(args.seeds, "--seeds")
    settings = settings_from(cfg, seeds=tuple(args.seeds) if args.seeds else None, budget=args.budget)
    meta = run_compare(
        cfg, Path(args.data), settings, workers=args.workers, progress=not args.no_progress, log=print
    )
    print(f"wrote {Path(args.data) / 'compare'} ({meta['wall_time_s']:.0f} s on {meta['workers']} workers)")
    for line in summary_lines(Path(args.data)):
        print(line)
    return 0
