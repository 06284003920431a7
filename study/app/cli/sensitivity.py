"""``python -m study sensitivity``: sweeps, tolerances and Sobol indices of a design (DATA/sensitivity)."""

from __future__ import annotations

from pathlib import Path

from study.app.cli.options import (
    RESULTS,
    add_config,
    config,
    designs_from_args,
    sample_count,
)
from study.results.layout import Layout


def add_arguments(sub) -> None:
    """The ``sensitivity`` command's parser, its options and the folders it writes."""
    se = sub.add_parser("sensitivity", help="sweeps, tolerances and Sobol indices of a design")
    se.add_argument("--design", action="append", help="a named design, or 'recommended'")
    se.add_argument("--x", action="append", help="a design l1,...,gamma (mm, deg)")
    add_config(se)
    se.add_argument("--data", default="data", help="root folder (writes DATA/sensitivity)")
    # defaults None: an option not given keeps SensitivitySettings' default (declared once, on its
    # field), --samples the configuration's [problem] samples
    se.add_argument("--span", type=float, default=None, help="sweep half-width, share of bounds")
    se.add_argument("--points", type=int, default=None, help="points per sweep (odd)")
    se.add_argument("--tol-mm", type=float, default=None, help="length tolerance [mm]")
    se.add_argument("--tol-deg", type=float, default=None, help="angle tolerance [deg]")
    se.add_argument("--distribution", default=None, help="uniform or normal (tol = 3 sigma)")
    se.add_argument("--mc-samples", type=int, default=None, help="Monte Carlo samples")
    se.add_argument("--sobol-n", type=int, default=None, help="Sobol base sample size (power of 2)")
    se.add_argument("--seed", type=int, default=None, help="seed of every random draw")
    se.add_argument("--samples", type=sample_count, default=None,
                    help="crank samples per revolution (default: [problem] samples)")  # fmt: skip
    se.add_argument("--parameters", default=None, help="comma-separated subset, e.g. l1_mm,gamma_deg")
    se.add_argument("--no-progress", action="store_true", help="no progress bar")
    se.set_defaults(
        func=run,
        writes=lambda a: [(RESULTS, Path(a.data)), (RESULTS, Layout(a.data).sensitivity)],
    )


def run(args) -> int:
    from pathlib import Path

    from study.experiments.sensitivity import SensitivitySettings, run_sensitivity

    cfg = config(args)  # validated before any work
    params = tuple(p.strip() for p in args.parameters.split(",")) if args.parameters else None
    s = SensitivitySettings.from_options(
        span=args.span,
        points=args.points,
        tol_mm=args.tol_mm,
        tol_deg=args.tol_deg,
        distribution=args.distribution,
        mc_samples=args.mc_samples,
        sobol_n=args.sobol_n,
        seed=args.seed,
        samples=cfg.samples if args.samples is None else args.samples,
        parameters=params,
    )  # every option is checked before any work
    labels, x_deg = designs_from_args(args, cfg, x_label="x{k}")
    for name, x in zip(labels, x_deg):
        out = run_sensitivity(x, name, s, Path(args.data), progress=not args.no_progress, cfg=cfg)
        print(f"{name}: wrote " + ", ".join(str(p) for p in out.values()))
    return 0
