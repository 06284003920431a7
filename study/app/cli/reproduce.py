"""``python -m study reproduce``: the reproduction table of the paper."""

from __future__ import annotations

from pathlib import Path


def add_arguments(sub) -> None:
    """The ``reproduce`` command's parser, its options and the folders it writes."""
    r = sub.add_parser("reproduce", help="write the reproduction table of the paper")
    r.add_argument("--out", default="reports/reproduction.md", help="output Markdown file")
    r.set_defaults(func=run, writes=lambda a: [("output file", Path(a.out))])


def run(args) -> int:
    from study.documents.reproduce import write_reproduction

    path = write_reproduction(args.out)
    print(f"wrote {path}")
    return 0
