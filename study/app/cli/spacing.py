"""``python -m study spacing``: the multi-spacing study (DATA/spacing)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from study.app.cli.options import RESULTS, add_config, add_seeded_search, config, seeded_settings
from study.errors import InputError
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``spacing`` command's parser, its options and the folders it writes."""
    sp = sub.add_parser("spacing", help="the multi-spacing study: one mechanism accepted at every spacing")
    add_config(sp)
    add_seeded_search(sp, "spacing")
    sp.add_argument("--reach-retries", type=int, default=None,
                    help="the reach search tries a failed step this many times more, each longer"
                         " (default 0)")  # fmt: skip
    sp.set_defaults(func=run, writes=lambda a: [(RESULTS, Layout(a.data).study("spacing").root)])


def run(args) -> int:
    """The multi-spacing study: one mechanism, one setting of the adjustable variables per
    spacing of ``[spacing] spacings_mm``, accepted at every spacing (``make spacing``)."""
    from study.experiments.spacing import SpacingSettings, summary_line, write_spacing_study
    from study.results.store import results_lock

    cfg = config(args)
    settings = seeded_settings(args, SpacingSettings())
    if args.reach_retries is not None:
        if args.reach_retries < 0:
            raise InputError(f"--reach-retries {args.reach_retries} must be at least 0")
        settings = replace(settings, reach=replace(settings.reach, retries=args.reach_retries))
    with results_lock(Layout(args.data).study("spacing").root):  # a campaign may write it too
        counts = write_spacing_study(cfg, Path(args.data), settings)
    print(summary_line(counts, args.data))
    return 0
