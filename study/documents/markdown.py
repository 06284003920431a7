"""The report's Markdown pieces, shared by the report and its sections: a table from a frame, an
image link, and a figure saved atomically beside the report (``reports/figures``)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from study.results.store import atomic_path

#: line drawings that also get a vector copy (same name, .svg) for print
VECTOR_COPIES = ("_path", "_cycle", "loci")


def save_figure(fig, path: Path) -> str:
    """Save a figure atomically (PNG, and SVG for the line drawings); return the PNG's name.

    No software or date stamps and a fixed SVG id salt, so the files depend on the data only."""
    targets = [(path, {"Software": None})]
    if path.stem.endswith(VECTOR_COPIES):
        targets.append((path.with_suffix(".svg"), {"Date": None, "Creator": None}))
    with plt.rc_context({"svg.hashsalt": "study"}):
        for target, meta in targets:
            with atomic_path(target) as tmp:
                fig.savefig(tmp, metadata=meta)
    plt.close(fig)
    return path.name


def table(df: pd.DataFrame, floatfmt: str = "{:.4g}") -> str:
    """A Markdown table of a frame, floats formatted by ``floatfmt``."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for _, r in df.iterrows():
        cells = [floatfmt.format(v) if isinstance(v, (float, np.floating)) else str(v) for v in r]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def img(name: str, alt: str) -> str:
    """A Markdown image link to ``figures/NAME``."""
    return f"![{alt}](figures/{name})"
