"""``python -m study pareto``: the NSGA-II/III campaign (Dask) into DATA/pareto, the global
fronts and the recommendation."""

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
    """The ``pareto`` command's parser, its options and the folders it writes."""
    c = sub.add_parser("pareto", help="run the NSGA-II/III campaign (Dask) into DIR/pareto ...")
    add_config(c)
    c.add_argument("--data", "--out", dest="data", default="data", help="root folder of the results")
    c.add_argument(
        "--scheduler", default=None,
        help="address of an existing Dask scheduler; start its workers in the environment that "
             "study.results.identity.worker_env() gives (else a warning: their runs may differ "
             "on another CPU)",
    )  # fmt: skip
    c.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    c.set_defaults(func=run, writes=lambda a: study_folders(a.data))


def run(args) -> int:
    from pathlib import Path

    from study.experiments.campaign import run_campaign
    from study.results.store import read_meta

    cfg = config(args)
    at_least_one("--workers", args.workers)  # none given: every core
    metas = run_campaign(
        cfg, Path(args.data), scheduler=args.scheduler, workers=args.workers,
        progress=not args.no_progress,
    )  # fmt: skip

    rec = read_meta(Layout(args.data).recommended)
    print(f"{len(metas)} new runs")
    for study, m in rec["studies"].items():
        print(
            f"{study} study: global Pareto front (non-dominated union of {len(m['runs'])} runs' archives):"
            f" {m['front_designs']} designs, {m['dominating_paper']} dominate paper-x,"
            f" {m['meeting_all_goals']} meet all five goals; everywhere front (non-dominated union of"
            f" the runs' designs beating paper-x everywhere): {m['everywhere_designs']} designs"
        )
    print(f"recommended: {rec['recommended']}")
    if cfg.runs_spacing_study:
        from study.experiments.spacing import summary_line

        print(summary_line(read_meta(Layout(args.data).study("spacing").front)["counts"], args.data))
    return 0


def study_folders(data: str) -> list[tuple[str, Path]]:
    """The results folder and every study folder and per-run dataset a campaign writes into."""
    from study.inputs.config import STUDIES
    from study.results.layout import RUN_FILES

    layout = Layout(data)
    folders = [(RESULTS, layout.root)]
    for study in STUDIES:
        folder = layout.study(study)
        folders += [(RESULTS, folder.root)] + [(RESULTS, folder.dataset(kind)) for kind in RUN_FILES]
        folders += [(RESULTS, folder.front.parent), (RESULTS, folder.baseline.parent)]
    return folders + [(RESULTS, layout.study("spacing").root)]  # when [campaign] studies lists it
