"""``python -m study evaluate``: the metrics, f1..f5 and g of one or more designs, as a table or JSON."""

from __future__ import annotations

import json

from study.app.cli.options import (
    add_config,
    config,
    designs_from_args,
    positive,
    sample_count,
)
from study.model.units import DESIGN_COLUMNS, to_core


def add_arguments(sub) -> None:
    """The ``evaluate`` command's parser, its options and the folders it writes."""
    e = sub.add_parser("evaluate", help="metrics, f1..f5 and g of one or more designs")
    e.add_argument(
        "--design", action="append",
        help="a named design from data/designs.toml, recommended or recommended-STUDY",
    )  # fmt: skip
    e.add_argument("--x", action="append", help="l1,...,l9,theta1,theta2,alpha,beta,gamma (mm, deg)")
    add_config(e)
    e.add_argument("--data", default="data", help="root folder of the stored results (for recommended)")
    e.add_argument(
        "--samples",
        type=sample_count,
        default=None,
        help="crank samples per revolution (default: the configuration's)",
    )
    e.add_argument(
        "--rate", type=positive, default=None,
        help="planting rate [plants/min] = crank speed [r/min]; the plant spacing is kept",
    )  # fmt: skip
    e.add_argument(
        "--spacing", type=positive, default=None,
        help="plant spacing [mm]; the planting rate is kept (the forward speed follows)",
    )  # fmt: skip
    e.add_argument("--json", action="store_true", help="print JSON (a value a design does not have: null)")
    e.set_defaults(func=run)


def run(args) -> int:
    from study.model.metrics import evaluate
    from study.model.records import records

    cfg = config(args).at_rate(args.rate).at_spacing(args.spacing)
    labels, x_deg = designs_from_args(args, cfg)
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
