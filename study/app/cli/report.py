"""``python -m study report``: reports/report.md from the stored results, or one design's figures."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    config,
    designs_from_args,
    row_design,
)
from study.errors import InputError
from study.model.units import to_core
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``report`` command's parser, its options and the folders it writes."""
    rp = sub.add_parser("report", help="build reports/report.md, or one design's figures")
    add_config(rp)
    rp.add_argument("--data", default="data", help="root folder of the stored results")
    rp.add_argument("--out", default=None, help="output folder (default reports)")
    rp.add_argument(
        "--design", action="append",
        help="a named design (or recommended, recommended-STUDY): its figure set only",
    )  # fmt: skip
    rp.add_argument("--x", action="append", help="a design l1,...,gamma (mm, deg): its figures")
    rp.add_argument("--row", default=None, help="FILE.parquet:INDEX, a row of a front")
    rp.set_defaults(
        func=run,
        writes=lambda a: [(RESULTS, Path(a.data))] + ([("output folder", Path(a.out or "reports"))]),
    )


def run(args) -> int:
    from pathlib import Path

    cfg = config(args)  # validated before anything is read or written
    if args.design or args.x or args.row:
        from study.documents.report import single_design_report

        if args.out is None:
            raise InputError("give --out DIR for a single design's figures")
        labels, x_deg = row_design(args.row) if args.row else designs_from_args(args, cfg)

        names = single_design_report(to_core(x_deg[0]), Path(args.out), labels[0], cfg)
        print(f"wrote {len(names)} figures of {labels[0]} into {args.out}")
        return 0
    from study.documents.report import build_report

    root = Path(args.data)
    if not Layout(root).recommended.exists():
        raise InputError(f"no study results under {root}: run `make pareto` first")
    path = build_report(root, Path(args.out or "reports"), cfg)
    print(f"wrote {path}")
    return 0
