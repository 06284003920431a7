"""Compare the products of two `make all` folders file by file (issue 29: "no result may move").

    python tools/compare_products.py BEFORE/data AFTER/data [--added COLUMN,...]

Every Parquet file under BEFORE is read with pandas and compared with its namesake under AFTER,
exactly (``assert_frame_equal(check_exact=True)``, no column left out: the stored rows hold no
timing column). Prints one line per file that differs or is missing, then the count; exits 1 when
any differs or is missing. The report and the drawing hold wall times and creation stamps: compare
them by eye (``diff``) or entity by entity (ezdxf). ``--added``: the columns the change between
BEFORE and AFTER adds (a new stored column, docs/architecture.md); they are dropped from AFTER's
files before the comparison, so every other column must still be the same, and the count of files
that hold them is printed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd


def main(before: Path, after: Path, added: tuple[str, ...] = ()) -> int:
    files = sorted(p.relative_to(before) for p in before.rglob("*.parquet"))
    bad = holding = 0
    for rel in files:
        if not (after / rel).exists():
            print(f"missing in {after}: {rel}")
            bad += 1
            continue
        try:
            b, a = pd.read_parquet(before / rel), pd.read_parquet(after / rel)
            new = [c for c in added if c in a.columns and c not in b.columns]
            holding += bool(new)
            a = a.drop(columns=new)
            pd.testing.assert_frame_equal(b, a, check_exact=True)
        except AssertionError as e:
            print(f"differs: {rel}: {str(e).splitlines()[0]}")
            bad += 1
    extra = sorted({p.relative_to(after) for p in after.rglob("*.parquet")} - set(files))
    for rel in extra:
        print(f"only in {after}: {rel}")
    print(
        f"{len(files)} Parquet files of {before}: {len(files) - bad} identical, {bad} differ or are"
        f" missing; {len(extra)} only in {after}"
        + (f"; {holding} hold the added columns {', '.join(added)}" if added else "")
    )
    return 1 if bad else 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="compare two make-all folders' Parquet files exactly")
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--added", default="", help="COLUMN,...: columns the change adds, set aside")
    a = parser.parse_args()
    sys.exit(main(a.before, a.after, tuple(c for c in a.added.split(",") if c)))
