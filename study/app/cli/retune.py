"""``python -m study retune``: one design re-tuned for other plant spacings."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    config,
    design_deg,
    design_wanted,
    positive,
)
from study.errors import InputError
from study.inputs.designs import parse_design_deg
from study.model.columns import F_COLUMNS, HOLE_WIDTH
from study.model.units import to_core
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``retune`` command's parser, its options and the folders it writes."""
    rt = sub.add_parser("retune", help="re-tune one design for other plant spacings ([spacing] adjustable)")
    rt.add_argument("--design", default=None, help="a named design, recommended or recommended-STUDY")
    rt.add_argument("--x", default=None, help="l1,...,l9,theta1,theta2,alpha,beta,gamma (mm, deg)")
    rt.add_argument("--spacing", type=positive, nargs="+", default=None,
                    help="plant spacings [mm] (default [spacing] spacings_mm)")  # fmt: skip
    rt.add_argument("--seed", type=int, default=0, help="seed of the search (default 0)")
    add_config(rt)
    rt.add_argument("--data", default="data", help="root folder (writes DATA/retune/NAME.parquet)")
    rt.set_defaults(func=run, writes=lambda a: [(RESULTS, Layout(a.data).retune("x").parent)])


def run(args) -> int:
    """Re-tune one design for other plant spacings by the adjustment of ``[spacing]``: a table of
    the design's own setting and the best one per spacing (verdicts, f1..f5), and Parquet."""
    from study.experiments.spacing import write_retune
    from study.inputs.config import check_seeds

    cfg = config(args)
    check_seeds([args.seed], "--seed")
    spacings = args.spacing or list(cfg["spacing"]["spacings_mm"])
    if len(set(spacings)) != len(spacings):
        raise InputError(f"--spacing {spacings!r}: a spacing is given twice")
    if args.design:
        x_deg = design_deg(args.design, args.data, cfg)
    elif args.x:
        x_deg = parse_design_deg(args.x)
    else:
        raise design_wanted("a", ("design", "x"))
    label = args.design or "x"
    path, df = write_retune(cfg, Path(args.data), label, to_core(x_deg), spacings, args.seed)
    adjustable = list(cfg["spacing"]["adjustable"])
    cols = ["spacing_mm", "setting", *adjustable, "accepted", "accept_swing", "accept_hole", "accept_vx",
            "accept_drive", "accept_placement", "receiving_shift_mm", "receiving_turn_deg", "lowest_shift_mm",
            HOLE_WIDTH, *F_COLUMNS]  # fmt: skip
    print(f"{label} re-tuned by {', '.join(adjustable)} (seed {args.seed}; the rate kept):")
    print(df[cols].to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    print(f"wrote {path}")
    return 0
