"""``python -m study spacing``: the multi-spacing study (DATA/spacing)."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    config,
)
from study.errors import InputError
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``spacing`` command's parser, its options and the folders it writes."""
    sp = sub.add_parser("spacing", help="the multi-spacing study: one mechanism accepted at every spacing")
    add_config(sp)
    sp.add_argument("--data", default="data", help="root folder (writes DATA/spacing)")
    sp.add_argument("--seed", type=int, action="append", help="a seed (repeat; default 1, 2, 3)")
    sp.add_argument("--n-gen", type=int, default=150, help="DE generations per seed")
    sp.set_defaults(func=run, writes=lambda a: [(RESULTS, Layout(a.data).study("spacing").root)])


def run(args) -> int:
    """The multi-spacing study: one mechanism, one setting of the adjustable variables per
    spacing of ``[spacing] spacings_mm``, accepted at every spacing (``make spacing``)."""
    from study.experiments.spacing import SpacingSettings, summary_line, write_spacing_study
    from study.inputs.config import check_seeds

    cfg = config(args)
    seeds = check_seeds(args.seed, "--seed") if args.seed else SpacingSettings().seeds
    if args.n_gen < 1:
        raise InputError(f"--n-gen {args.n_gen} must be at least 1")
    from study.results.store import results_lock

    with results_lock(Layout(args.data).study("spacing").root):  # a campaign may write it too
        counts = write_spacing_study(cfg, Path(args.data), SpacingSettings(seeds=seeds, n_gen=args.n_gen))
    print(summary_line(counts, args.data))
    return 0
