"""Command line: ``python -m study COMMAND``. A thin shell over the package.

Bad input (a malformed design, an unknown name, a bad option) prints one line naming the bad
value to stderr and exits with status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

from study.errors import InputError
from study.inputs.designs import design_deg_from_row, named_design_deg, parse_design_deg
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.layout import Layout, check_output_dir


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line and exits 2."""

    def error(self, message: str):  # noqa: D102
        raise InputError(f"{self.prog}: {message}")


def _designs_from_args(args) -> tuple[list[str], np.ndarray]:
    labels, rows = [], []
    for name in args.design or []:
        rows.append(named_design_deg(name))
        labels.append(name)
    for k, text in enumerate(args.x or []):
        rows.append(parse_design_deg(text))
        labels.append(f"x[{k}]")
    if not rows:
        raise InputError("give at least one design: --design NAME or --x VALUES")
    return labels, np.stack(rows)


def _samples(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--samples {text!r} is not an integer") from None
    if n < 8:
        raise argparse.ArgumentTypeError(f"--samples {n} must be at least 8")
    return n


def _config(args):
    """The study configuration of ``--config`` (default: study.toml in the data folder)."""
    from study.inputs.config import load_config

    return load_config(args.config)


def cmd_evaluate(args) -> int:
    from study.model.metrics import evaluate
    from study.model.records import records

    cfg = _config(args).at_rate(args.rate).at_spacing(args.spacing)
    labels, x_deg = _designs_from_args(args)
    samples = args.samples or cfg.samples
    recs = records(evaluate(to_core(x_deg), **cfg.model, samples=samples), cfg.acceptance)
    for label, rec in zip(labels, recs):
        rec["name"] = label
    if args.json:
        from study.results.store import strict_json

        print(json.dumps(strict_json(recs[0] if len(recs) == 1 else recs), indent=2, allow_nan=False))
        return 0
    print(format_table(labels, recs))
    return 0


def _positive(text: str) -> float:
    """A positive finite number from the command line; one message naming it otherwise."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive finite number")
    return value


def format_table(labels: list[str], recs: list[dict]) -> str:
    """A plain-text table: one row per quantity, one column per design."""
    rows: list[tuple[str, list[str]]] = []
    for col in DESIGN_COLUMNS:
        rows.append((col, [f"{r['design'][col]:.4g}" for r in recs]))
    rows.append(("assemblable", [str(r["assemblable"]) for r in recs]))
    rows.append(("failure", [_failure_text(r["failure"]) for r in recs]))
    for k in range(5):
        rows.append((f"f{k + 1}", [f"{r['f'][k]:.3f}" for r in recs]))
    for k in range(len(recs[0]["g"])):
        rows.append((f"g{k + 1}", [f"{r['g'][k]:.4f}" for r in recs]))
    skip = {"design", "assemblable", "failure", "f", "g", "name", "min_transmission_angle_deg"}
    for key in recs[0]:
        if key not in skip:
            rows.append((key, [f"{r[key]:.4g}" for r in recs]))
    head = ("quantity", labels)
    width0 = max(len(r[0]) for r in rows + [head])
    widths = [max(len(labels[j]), *(len(r[1][j]) for r in rows)) for j in range(len(labels))]
    lines = []
    for name, vals in [head] + rows:
        cells = "  ".join(v.rjust(w) for v, w in zip(vals, widths))
        lines.append(f"{name.ljust(width0)}  {cells}")
    return "\n".join(lines)


def _failure_text(f: dict | None) -> str:
    if f is None:
        return "-"
    at = f"@{f['crank_deg']:.0f}deg" if f["crank_deg"] is not None else "between samples"
    return f"{f['dyad']} {at}"


def cmd_reproduce(args) -> int:
    from study.documents.reproduce import write_reproduction

    path = write_reproduction(args.out)
    print(f"wrote {path}")
    return 0


def cmd_pareto(args) -> int:
    from pathlib import Path

    from study.experiments.campaign import run_campaign
    from study.results.store import read_meta

    cfg = _config(args)
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers {args.workers} must be at least 1")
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
            f" {m['meeting_all_goals']} meet all five goals"
        )
    print(f"recommended: {rec['recommended']}")
    if cfg.runs_spacing_study:
        from study.experiments.spacing import summary_line

        print(summary_line(read_meta(Layout(args.data).study("spacing").front)["counts"], args.data))
    return 0


def cmd_compare(args) -> int:
    from pathlib import Path

    from study.documents.sections.compare import summary_lines
    from study.experiments.compare import run_compare, settings_from
    from study.inputs.config import check_seeds

    cfg = _config(args)
    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers {args.workers} must be at least 1")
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


def cmd_bench(args) -> int:
    from study.experiments.bench import as_json, write_bench

    summary = write_bench(args.out, quick=args.quick)
    if args.json:
        print(as_json(summary))
    else:
        print(f"wrote {args.out}/bench.md and {args.out}/bench.parquet")
        print(
            f"kernel {summary['kernel_designs_per_s']:,.0f} designs/s, reference"
            f" {summary['reference_designs_per_s']:,.0f} designs/s"
            f" ({summary['kernel_over_reference']:.1f}x); evaluation is"
            f" {summary['evaluation_share']:.0%} of an NSGA-III generation"
        )
    return 0


def cmd_report(args) -> int:
    from pathlib import Path

    cfg = _config(args)  # validated before anything is read or written
    if args.design or args.x or args.row:
        from study.documents.report import single_design_report

        if args.out is None:
            raise InputError("give --out DIR for a single design's figures")
        labels, x_deg = _row_design(args.row) if args.row else _designs_from_args(args)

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


def _row_design(spec: str):
    """FILE.parquet:INDEX -> the design of that row (angles in degrees)."""
    import pandas as pd

    path, _, index = spec.rpartition(":")
    if not path or not index.isdigit():
        raise InputError(f"--row {spec!r}: expected FILE.parquet:INDEX")
    try:
        df = pd.read_parquet(path)
    except Exception:
        raise InputError(f"--row: cannot read {path!r} as Parquet") from None
    k = int(index)
    if k >= len(df):
        raise InputError(f"--row: {path} has {len(df)} rows, no row {k}")
    return [f"{path}:{k}"], design_deg_from_row(df.iloc[k], f"--row: {path}")[None, :]


def cmd_sensitivity(args) -> int:
    from pathlib import Path

    from study.experiments.sensitivity import SensitivitySettings, run_sensitivity

    cfg = _config(args)  # validated before any work
    params = tuple(p.strip() for p in args.parameters.split(",")) if args.parameters else None
    s = SensitivitySettings(
        span=args.span, points=args.points, tol_mm=args.tol_mm, tol_deg=args.tol_deg,
        distribution=args.distribution, mc_samples=args.mc_samples, sobol_n=args.sobol_n,
        seed=args.seed, samples=args.samples, **({"parameters": params} if params else {}),
    )  # fmt: skip
    s.validate()  # every option is checked before any work
    targets = []
    for name in args.design or []:
        if name.startswith("recommended"):
            targets.append((name, _recommended_deg(Path(args.data), name, cfg)))
        else:
            targets.append((name, named_design_deg(name)))
    for k, text in enumerate(args.x or []):
        targets.append((f"x{k}", parse_design_deg(text)))
    if not targets:
        raise InputError("give at least one design: --design NAME (or recommended) or --x VALUES")
    for name, x in targets:
        out = run_sensitivity(x, name, s, Path(args.data), progress=not args.no_progress, cfg=cfg)
        print(f"{name}: wrote " + ", ".join(str(p) for p in out.values()))
    return 0


def _recommended_deg(root, name: str = "recommended", cfg=None) -> np.ndarray:
    """``recommended`` (chosen from every study, data/recommended.parquet) or
    ``recommended-STUDY`` (the default rule on that study's global front). [mm, deg]"""
    import pandas as pd

    from study.inputs.config import STUDIES, load_config
    from study.results.decide import default_recommendation
    from study.results.layout import Layout

    cfg = cfg or load_config()
    if name == "recommended":
        path = Layout(root).recommended
        if not path.exists():
            raise InputError(f"{path} does not exist: run `make pareto` first")
        return design_deg_from_row(pd.read_parquet(path).iloc[0], str(path))
    study = name.removeprefix("recommended-")
    if study not in STUDIES:
        raise InputError(
            f"--design {name!r}: expected recommended or recommended-STUDY ({', '.join(STUDIES)})"
        )
    folder = Layout(root).study(study)
    row = default_recommendation(folder.load_front(), cfg)["row"].iloc[0]
    return design_deg_from_row(row, f"{name} of {folder.front}")


def cmd_choose(args) -> int:
    """Choose from stored global fronts without optimising again: with no options the
    recommendation itself, else from one study's front by a rule."""
    from pathlib import Path

    from study.results.decide import default_recommendation, make_rule, select
    from study.results.layout import Layout

    cfg = _config(args)
    if all(getattr(args, key) is None for key in CHOOSE_OPTIONS):
        return _print_recommendation(Layout(Path(args.data)), cfg)
    study, rule, top = args.study or "paper", args.rule or "recommended", 5 if args.top is None else args.top
    folder = Layout(Path(args.data)).study(study)
    if top < 1:
        raise InputError(f"--top {top} must be at least 1")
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
        ranking = make_rule(rule, weights).do(pool[["f1", "f2", "f3", "f4", "f5"]].to_numpy(dtype=float))
        rows = pool.iloc[ranking.order[:top]].assign(score=ranking.score[:top])
        reason = ranking.reason
    print(f"{len(pool)} of {len(front)} designs of {folder.front.parent} (the global Pareto front); {reason}")
    print(_choose_table(rows))
    return 0


def _print_recommendation(layout, cfg) -> int:
    """The recommendation (``study.results.decide.recommend_over_studies``, as the campaign
    writes ``ROOT/recommended.parquet``) over the global fronts of ``[campaign] studies``."""
    from study.results.decide import recommend_over_studies

    studies = cfg.campaign_studies
    fronts = layout.study_fronts(studies)
    rec = recommend_over_studies(fronts, cfg)
    n = sum(len(f) for f in fronts.values())
    print(f"the recommendation, from the global Pareto fronts of the {' and '.join(studies)} studies"
          f" ({n} designs); {rec['reason']}")  # fmt: skip
    print(_choose_table(rec["row"]))
    return 0


def _choose_table(rows) -> str:
    shown = [c for c in ("study", *CHOOSE_COLUMNS) if c in rows.columns]
    return rows[shown].to_string(index=False, float_format=lambda v: f"{v:.4g}")


def cmd_questions(args) -> int:
    """Search on purpose for an accepted design meeting all goals, and for one beating paper-x
    everywhere and meeting all goals (issue 11 item 6)."""
    from pathlib import Path

    from study.experiments.questions import QuestionsSettings, write_questions
    from study.inputs.config import check_seeds

    cfg = _config(args)
    if args.n_gen < 1:
        raise InputError(f"--n-gen {args.n_gen} must be at least 1")
    seeds = check_seeds(args.seed, "--seed") if args.seed else QuestionsSettings().seeds
    path = write_questions(cfg, Path(args.data), QuestionsSettings(seeds=seeds, n_gen=args.n_gen))
    print(f"wrote {path}")
    return 0


def cmd_retune(args) -> int:
    """Re-tune one design for other plant spacings by the adjustment of ``[spacing]``: a table of
    the design's own setting and the best one per spacing (verdicts, f1..f5), and Parquet."""
    from study.experiments.spacing import write_retune
    from study.inputs.config import check_seeds

    cfg = _config(args)
    check_seeds([args.seed], "--seed")
    spacings = args.spacing or list(cfg["spacing"]["spacings_mm"])
    if len(set(spacings)) != len(spacings):
        raise InputError(f"--spacing {spacings!r}: a spacing is given twice")
    if args.design and args.design.startswith("recommended"):
        x_deg = _recommended_deg(Path(args.data), args.design, cfg)
    elif args.design:
        x_deg = named_design_deg(args.design)
    elif args.x:
        x_deg = parse_design_deg(args.x)
    else:
        raise InputError("give a design: --design NAME (or recommended) or --x VALUES")
    label = args.design or "x"
    path, df = write_retune(cfg, Path(args.data), label, to_core(x_deg), spacings, args.seed)
    adjustable = list(cfg["spacing"]["adjustable"])
    cols = ["spacing_mm", "setting", *adjustable, "accepted", "accept_swing", "accept_hole", "accept_vx",
            "accept_drive", "accept_placement", "receiving_shift_mm", "receiving_turn_deg", "lowest_shift_mm",
            "hole_width_max_mm", "f1", "f2", "f3", "f4", "f5"]  # fmt: skip
    print(f"{label} re-tuned by {', '.join(adjustable)} (seed {args.seed}; the rate kept):")
    print(df[cols].to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    print(f"wrote {path}")
    return 0


def cmd_spacing(args) -> int:
    """The multi-spacing study: one mechanism, one setting of the adjustable variables per
    spacing of ``[spacing] spacings_mm``, accepted at every spacing (``make spacing``)."""
    from study.experiments.spacing import SpacingSettings, summary_line, write_spacing_study
    from study.inputs.config import check_seeds

    cfg = _config(args)
    seeds = check_seeds(args.seed, "--seed") if args.seed else SpacingSettings().seeds
    if args.n_gen < 1:
        raise InputError(f"--n-gen {args.n_gen} must be at least 1")
    from study.results.store import results_lock

    with results_lock(Layout(args.data).study("spacing").root):  # a campaign may write it too
        counts = write_spacing_study(cfg, Path(args.data), SpacingSettings(seeds=seeds, n_gen=args.n_gen))
    print(summary_line(counts, args.data))
    return 0


def cmd_sheet(args) -> int:
    """The workshop sheet of one design: drawing (DXF, SVG), dimensions as made, tolerances."""
    from study.documents.sheet import Source, check_sheet_dir, row_source, write_sheet
    from study.inputs.sheet_settings import SheetSettings

    cfg = _config(args)
    s = SheetSettings.from_config(
        cfg, step_mm=args.step_mm, step_deg=args.step_deg, tolerance_samples=args.tolerance_samples,
        seed=args.seed,
    )  # fmt: skip
    given = [(k, v) for k in ("design", "row", "x") for v in (getattr(args, k) or [])]
    if len(given) != 1:
        raise InputError(
            f"give exactly one design: --design NAME, --row FILE:INDEX or --x VALUES (got {len(given)})"
        )
    out = check_sheet_dir(Path(args.out), args.overwrite)  # before any work
    kind, value = given[0]
    if kind == "row":
        _, x_deg = _row_design(value)
        source = row_source(value)
    elif kind == "x":
        x_deg, source = parse_design_deg(value)[None, :], Source("--x", [("given", f"--x {value}")])
    elif value.startswith("recommended"):
        from study.documents.sheet import recommended_source

        x_deg = _recommended_deg(Path(args.data), value, cfg)[None, :]
        source = recommended_source(Path(args.data), value)
    else:
        from study.inputs.designs import design_source

        x_deg = named_design_deg(value)[None, :]
        source = Source(value, [("named design", f"{value} (data/designs.toml): {design_source(value)}")])
    write_sheet(x_deg[0], source, cfg, s, out, overwrite=args.overwrite)
    print(f"wrote the sheet of {source.label} into {out}")
    return 0


CHOOSE_COLUMNS = (
    "score", *DESIGN_COLUMNS, "f1", "f2", "f3", "f4", "f5", "height_mm", "lower_width_mm", "top_width_mm",
    "swing_planting_range_deg", "hole_width_max_mm", "vx_at_lowest_m_s", "min_transmission_DEF_deg",
    "min_transmission_GHC_deg", "accepted", "meets_all_goals", "dominates_paper", "found_by",
)  # fmt: skip
#: the options of ``choose`` that choose from one study's front; with none, the recommendation
CHOOSE_OPTIONS = ("study", "rule", "where", "top", "weights")

CONFIG_HELP = "study configuration (default: study.toml in the data folder, see README)"


def cmd_explore(args) -> int:
    try:
        import dash  # noqa: F401
    except ImportError:
        raise InputError(
            "the explorer needs its optional dependencies: pip install -e '.[explore]'"
        ) from None
    from study.app.explorer.design import load_settings

    if args.screenshot is None:
        if args.view is not None or args.size is not None:
            raise InputError("--view and --size describe a picture: give --screenshot FILE too")
        if not 0 <= args.port <= 65535:
            raise InputError(f"--port {args.port} must be within 0..65535 (0: any free port)")
        from study.app.explorer.server import serve

        serve(load_settings(args.config, args.data), args.port)
        return 0
    from study.app.explorer.screenshot import WINDOW, ScreenshotError, save_screenshot

    try:
        path = save_screenshot(
            load_settings(args.config, args.data), args.screenshot, args.view or "design", args.size or WINDOW
        )
    except ScreenshotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0


def _window_size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT in pixels, e.g. 1400x1000."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give WIDTHxHEIGHT in px, e.g. 1400x1000") from None
    return w, h


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: one block per command, in the order of ``--help``.

    Long because it is declarative: each block names a command, its options and the folders it
    writes (checked before any work, :func:`_check_folders`); one place lists them all.
    """
    p = _Parser(prog="python -m study", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    e = sub.add_parser("evaluate", help="metrics, f1..f5 and g of one or more designs")
    e.add_argument("--design", action="append", help="a named design from data/designs.toml")
    e.add_argument("--x", action="append", help="l1,...,l9,theta1,theta2,alpha,beta,gamma (mm, deg)")
    e.add_argument("--config", default=None, help=CONFIG_HELP)
    e.add_argument(
        "--samples",
        type=_samples,
        default=None,
        help="crank samples per revolution (default: the configuration's)",
    )
    e.add_argument(
        "--rate", type=_positive, default=None,
        help="planting rate [plants/min] = crank speed [r/min]; the plant spacing is kept",
    )  # fmt: skip
    e.add_argument(
        "--spacing", type=_positive, default=None,
        help="plant spacing [mm]; the planting rate is kept (the forward speed follows)",
    )  # fmt: skip
    e.add_argument("--json", action="store_true", help="print JSON (a value a design does not have: null)")
    e.set_defaults(func=cmd_evaluate)

    r = sub.add_parser("reproduce", help="write the reproduction table of the paper")
    r.add_argument("--out", default="reports/reproduction.md", help="output Markdown file")
    r.set_defaults(func=cmd_reproduce, writes=lambda a: [("output file", Path(a.out))])

    c = sub.add_parser("pareto", help="run the NSGA-II/III campaign (Dask) into DIR/pareto ...")
    c.add_argument("--config", default=None, help=CONFIG_HELP)
    c.add_argument("--data", "--out", dest="data", default="data", help="root folder of the results")
    c.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    c.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    c.set_defaults(func=cmd_pareto, writes=lambda a: _study_folders(a.data))

    cp = sub.add_parser("compare", help="every algorithm on an equal budget, several seeds (DIR/compare)")
    cp.add_argument("--config", default=None, help=CONFIG_HELP)
    cp.add_argument("--data", default="data", help="root folder of the results (writes DATA/compare)")
    cp.add_argument("--seeds", type=int, nargs="+", default=None, help="seeds (default: [compare] seeds)")
    cp.add_argument(
        "--budget", type=int, default=None, help="evaluations per run (default: [compare] budget)"
    )
    cp.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    cp.add_argument("--no-progress", action="store_true", help="no progress bar")
    cp.set_defaults(
        func=cmd_compare, writes=lambda a: [(_RESULTS, Path(a.data)), (_RESULTS, Layout(a.data).compare)]
    )

    b = sub.add_parser("bench", help="benchmark kernel, reference and loop; NSGA-III split")
    b.add_argument("--quick", action="store_true", help="smaller grid, under a minute")
    b.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    b.add_argument("--out", default="data/bench", help="output folder")
    b.set_defaults(func=cmd_bench, writes=lambda a: [("output folder", Path(a.out))])

    rp = sub.add_parser("report", help="build reports/report.md, or one design's figures")
    rp.add_argument("--config", default=None, help=CONFIG_HELP)
    rp.add_argument("--data", default="data", help="root folder of the stored results")
    rp.add_argument("--out", default=None, help="output folder (default reports)")
    rp.add_argument("--design", action="append", help="a named design: its figure set only")
    rp.add_argument("--x", action="append", help="a design l1,...,gamma (mm, deg): its figures")
    rp.add_argument("--row", default=None, help="FILE.parquet:INDEX, a row of a front")
    rp.set_defaults(
        func=cmd_report,
        writes=lambda a: [(_RESULTS, Path(a.data))] + ([("output folder", Path(a.out or "reports"))]),
    )

    se = sub.add_parser("sensitivity", help="sweeps, tolerances and Sobol indices of a design")
    se.add_argument("--design", action="append", help="a named design, or 'recommended'")
    se.add_argument("--x", action="append", help="a design l1,...,gamma (mm, deg)")
    se.add_argument("--config", default=None, help=CONFIG_HELP)
    se.add_argument("--data", default="data", help="root folder (writes DATA/sensitivity)")
    se.add_argument("--span", type=float, default=0.10, help="sweep half-width, share of bounds")
    se.add_argument("--points", type=int, default=41, help="points per sweep (odd)")
    se.add_argument("--tol-mm", type=float, default=0.1, help="length tolerance [mm]")
    se.add_argument("--tol-deg", type=float, default=0.1, help="angle tolerance [deg]")
    se.add_argument("--distribution", default="uniform", help="uniform or normal (tol = 3 sigma)")
    se.add_argument("--mc-samples", type=int, default=2000, help="Monte Carlo samples")
    se.add_argument("--sobol-n", type=int, default=256, help="Sobol base sample size (power of 2)")
    se.add_argument("--seed", type=int, default=0, help="seed of every random draw")
    se.add_argument("--samples", type=_samples, default=360, help="crank samples per revolution")
    se.add_argument("--parameters", default=None, help="comma-separated subset, e.g. l1_mm,gamma_deg")
    se.add_argument("--no-progress", action="store_true", help="no progress bar")
    se.set_defaults(
        func=cmd_sensitivity,
        writes=lambda a: [(_RESULTS, Path(a.data)), (_RESULTS, Layout(a.data).sensitivity)],
    )

    ex = sub.add_parser("explore", help="the interactive design explorer in the browser (127.0.0.1)")
    ex.add_argument("--config", default=None, help=CONFIG_HELP)
    ex.add_argument("--data", default="data", help="root folder of the stored results (fronts)")
    ex.add_argument("--port", type=int, default=8050, help="port on 127.0.0.1 (0: any free port)")
    ex.add_argument(
        "--screenshot", default=None, metavar="FILE",
        help="save a PNG of the page to FILE (headless Chromium on a free port) instead of serving",
    )  # fmt: skip
    ex.add_argument("--view", default=None, choices=("design", "front"), help="the view of --screenshot")
    ex.add_argument(
        "--size",
        type=_window_size,
        default=None,
        metavar="WxH",
        help="picture WIDTHxHEIGHT [px], default 1400x1140",
    )
    ex.set_defaults(func=cmd_explore)

    ch = sub.add_parser(
        "choose",
        help="choose designs from the stored global fronts (no optimisation); with no options, the"
        " recommendation itself (DIR/recommended.parquet's rule over every study's front)",
        description="With no options: the recommendation itself, the design of DIR/recommended.parquet"
        " (the same rule, study.results.decide.recommend_over_studies, over the global fronts of every"
        " study of [campaign] studies). With --study, --rule, --where, --top or --weights: designs"
        " of one study's global front (default the paper study's, by the recommended rule).",
    )
    ch.add_argument("--config", default=None, help=CONFIG_HELP)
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
    ch.set_defaults(func=cmd_choose, writes=lambda a: [(_RESULTS, Path(a.data))])

    q = sub.add_parser("questions", help="search on purpose for accepted designs meeting all goals")
    q.add_argument("--config", default=None, help=CONFIG_HELP)
    q.add_argument("--data", default="data", help="root folder (writes DATA/questions)")
    q.add_argument("--seed", type=int, action="append", help="a seed (repeat; default 1, 2, 3)")
    q.add_argument("--n-gen", type=int, default=300, help="DE generations per seed")
    q.set_defaults(
        func=cmd_questions,
        writes=lambda a: [(_RESULTS, Path(a.data)), (_RESULTS, Layout(a.data).questions.parent)],
    )

    rt = sub.add_parser("retune", help="re-tune one design for other plant spacings ([spacing] adjustable)")
    rt.add_argument("--design", default=None, help="a named design, recommended or recommended-STUDY")
    rt.add_argument("--x", default=None, help="l1,...,l9,theta1,theta2,alpha,beta,gamma (mm, deg)")
    rt.add_argument("--spacing", type=_positive, nargs="+", default=None,
                    help="plant spacings [mm] (default [spacing] spacings_mm)")  # fmt: skip
    rt.add_argument("--seed", type=int, default=0, help="seed of the search (default 0)")
    rt.add_argument("--config", default=None, help=CONFIG_HELP)
    rt.add_argument("--data", default="data", help="root folder (writes DATA/retune/NAME.parquet)")
    rt.set_defaults(func=cmd_retune, writes=lambda a: [(_RESULTS, Layout(a.data).retune("x").parent)])

    sp = sub.add_parser("spacing", help="the multi-spacing study: one mechanism accepted at every spacing")
    sp.add_argument("--config", default=None, help=CONFIG_HELP)
    sp.add_argument("--data", default="data", help="root folder (writes DATA/spacing)")
    sp.add_argument("--seed", type=int, action="append", help="a seed (repeat; default 1, 2, 3)")
    sp.add_argument("--n-gen", type=int, default=150, help="DE generations per seed")
    sp.set_defaults(func=cmd_spacing, writes=lambda a: [(_RESULTS, Layout(a.data).study("spacing").root)])

    sh = sub.add_parser(
        "sheet", help="the workshop sheet of one design: DXF/SVG drawing, dimensions, tolerances"
    )
    sh.add_argument("--design", action="append", help="a named design, recommended or recommended-STUDY")
    sh.add_argument("--row", action="append", help="FILE.parquet:INDEX, a row of a front")
    sh.add_argument("--x", action="append", help="a design l1,...,gamma (mm, deg)")
    sh.add_argument("--config", default=None, help=CONFIG_HELP)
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
    sh.set_defaults(func=cmd_sheet, writes=lambda a: [("output folder", Path(a.out))])

    return p


_RESULTS = "results folder"


def _study_folders(data: str) -> list[tuple[str, Path]]:
    """The results folder and every study folder and per-run dataset a campaign writes into."""
    from study.inputs.config import STUDIES
    from study.results.layout import RUN_FILES

    layout = Layout(data)
    folders = [(_RESULTS, layout.root)]
    for study in STUDIES:
        folder = layout.study(study)
        folders += [(_RESULTS, folder.root)] + [(_RESULTS, folder.dataset(kind)) for kind in RUN_FILES]
        folders += [(_RESULTS, folder.front.parent), (_RESULTS, folder.baseline.parent)]
    return folders + [(_RESULTS, layout.study("spacing").root)]  # when [campaign] studies lists it


def _check_folders(args) -> None:
    """Before any work: every folder the command writes into is, or can become, a writable
    folder (``study.results.layout.check_output_dir``); an output file's folder likewise, and
    the file itself is not a folder. InputError names the first that is not."""
    for what, path in getattr(args, "writes", lambda a: [])(args):
        if what == "output file":
            if path.is_dir():
                raise InputError(f"output file {str(path)!r} is a folder")
            check_output_dir(path.parent, f"output file {str(path)!r}: folder")
        else:
            check_output_dir(path, what)


#: exit status after the reader closed the pipe (as a Unix tool killed by SIGPIPE: 128 + 13)
EXIT_BROKEN_PIPE = 141


def main(argv: list[str] | None = None) -> int:
    """Run one command; return the exit status (0 done, 2 bad input, 141 closed pipe)."""
    import matplotlib

    matplotlib.use("Agg")  # the command line draws into files only
    try:
        args = build_parser().parse_args(argv)
        _check_folders(args)
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return status
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader (`| head`) has gone: stop quietly, and keep the interpreter's own final
        # flush of stdout from raising again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_BROKEN_PIPE
