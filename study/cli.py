"""Command line: ``python -m study COMMAND``. A thin shell over the package.

Bad input (a malformed design, an unknown name, a bad option) prints one line naming the bad
value to stderr and exits with status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .designs import DESIGN_COLUMNS, InputError, named_design_deg, parse_design_deg, to_core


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


def cmd_evaluate(args) -> int:
    from .metrics import evaluate
    from .summary import records

    labels, x_deg = _designs_from_args(args)
    recs = records(evaluate(to_core(x_deg), samples=args.samples))
    for label, rec in zip(labels, recs):
        rec["name"] = label
    if args.json:
        print(json.dumps(recs[0] if len(recs) == 1 else recs, indent=2))
        return 0
    print(format_table(labels, recs))
    return 0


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
    from .reproduce import write_reproduction

    path = write_reproduction(args.out)
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m study", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    e = sub.add_parser("evaluate", help="metrics, f1..f5 and g of one or more designs")
    e.add_argument("--design", action="append", help="a named design from data/designs.toml")
    e.add_argument(
        "--x", action="append", help="l1,...,l9,theta1,theta2,alpha,beta,gamma (mm, deg)"
    )
    e.add_argument("--samples", type=_samples, default=360, help="crank samples per revolution")
    e.add_argument("--json", action="store_true", help="print JSON")
    e.set_defaults(func=cmd_evaluate)

    r = sub.add_parser("reproduce", help="write the reproduction table of the paper")
    r.add_argument("--out", default="reports/reproduction.md", help="output Markdown file")
    r.set_defaults(func=cmd_reproduce)

    return p


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
