"""``python -m study bench``: the benchmark of the kernel, the reference and the loop; the NSGA-III split."""

from __future__ import annotations

from pathlib import Path


def add_arguments(sub) -> None:
    """The ``bench`` command's parser, its options and the folders it writes."""
    b = sub.add_parser("bench", help="benchmark kernel, reference and loop; NSGA-III split")
    b.add_argument("--quick", action="store_true", help="smaller grid, under a minute")
    b.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    b.add_argument("--out", default="data/bench", help="output folder")
    b.set_defaults(func=run, writes=lambda a: [("output folder", Path(a.out))])


def run(args) -> int:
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
