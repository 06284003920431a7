"""``python -m study sheet``: the workshop sheet of one design."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    add_config,
    config,
    design_deg,
    design_wanted,
    row_design,
)
from study.inputs.designs import parse_design_deg


def add_arguments(sub) -> None:
    """The ``sheet`` command's parser, its options and the folders it writes."""
    sh = sub.add_parser(
        "sheet", help="the workshop sheet of one design: DXF/SVG drawing, dimensions, tolerances"
    )
    sh.add_argument("--design", action="append", help="a named design, recommended or recommended-STUDY")
    sh.add_argument("--row", action="append", help="FILE.parquet:INDEX, a row of a front")
    sh.add_argument("--x", action="append", help="a design l1,...,gamma (mm, deg)")
    add_config(sh)
    sh.add_argument("--data", default="data", help="root folder of the stored results (for recommended)")
    sh.add_argument("--out", required=True, help="output folder (new or empty)")
    sh.add_argument("--overwrite", action="store_true", help="replace a previous sheet in --out")
    sh.add_argument("--step-mm", type=float, default=None, help="length step [mm] (default: [sheet] step_mm)")
    sh.add_argument(
        "--step-deg", type=float, default=None, help="angle step [deg] (default: [sheet] step_deg)"
    )
    sh.add_argument(
        "--tolerance-samples", type=int, default=None, help="Monte Carlo copies (default: [sheet])"
    )
    sh.add_argument(
        "--seed", type=int, default=None, help="seed of the copies' errors (default: [sheet] seed)"
    )
    sh.set_defaults(func=run, writes=lambda a: [("output folder", Path(a.out))])


def run(args) -> int:
    """The workshop sheet of one design: drawing (DXF, SVG), dimensions as made, tolerances."""
    from study.documents.sheet import Source, check_sheet_dir, row_source, write_sheet
    from study.inputs.sheet_settings import SheetSettings

    cfg = config(args)
    s = SheetSettings.from_config(
        cfg, step_mm=args.step_mm, step_deg=args.step_deg, tolerance_samples=args.tolerance_samples,
        seed=args.seed,
    )  # fmt: skip
    given = [(k, v) for k in ("design", "row", "x") for v in (getattr(args, k) or [])]
    if len(given) != 1:
        raise design_wanted("exactly one", ("design", "row", "x"), got=len(given))
    out = check_sheet_dir(Path(args.out), args.overwrite)  # before any work
    kind, value = given[0]
    if kind == "row":
        _, x_deg = row_design(value)
        source = row_source(value)
    elif kind == "x":
        x_deg, source = parse_design_deg(value)[None, :], Source("--x", [("given", f"--x {value}")])
    elif value.startswith("recommended"):
        from study.documents.sheet import recommended_source

        x_deg = design_deg(value, args.data, cfg)[None, :]
        source = recommended_source(Path(args.data), value)
    else:
        from study.inputs.designs import design_source

        x_deg = design_deg(value, args.data, cfg)[None, :]
        source = Source(value, [("named design", f"{value} (data/designs.toml): {design_source(value)}")])
    write_sheet(x_deg[0], source, cfg, s, out, overwrite=args.overwrite)
    print(f"wrote the sheet of {source.label} into {out}")
    return 0
