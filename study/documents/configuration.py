"""docs/configuration.md's key tables, generated from the schema (issue 29 item 1): one row per key
of a section, its meaning, unit and source from its declaration (``study.inputs.schema.MODEL_KEYS``,
``DECLARED``, the ``[sheet]`` keys on ``SheetSettings``' fields) and its default from the shipped
``data/study.toml``, so that a key's comment is written once, beside its unit and rule.

Each table stands between ``<!-- keys: SECTION -->`` and ``<!-- /keys -->`` in the page; the prose
around it is the page's own. ``python -m study.documents.configuration`` writes the tables again
after a declaration changes, ``--check`` only says whether the page is up to date (exit 1 if
not; ``tests/test_schema.py`` checks it). ``[bounds]`` has no table here: its fourteen keys share
one row and one rule, written on the page.
"""

from __future__ import annotations

import argparse
import re
import sys
import tomllib
from pathlib import Path
from typing import Any

from study.inputs.designs import data_dir
from study.inputs.schema import BOUNDS_SECTION, KEY_UNITS, KEYS, SECTIONS, declaration
from study.results.store import atomic_path

__all__ = ["PAGE", "GENERATED", "value_text", "key_table", "render", "main"]

#: the page, in a checkout (the tables' one reader)
PAGE = Path(__file__).parents[2] / "docs" / "configuration.md"
#: the sections whose table is generated (every one but ``[bounds]``)
GENERATED = tuple(s for s in SECTIONS if s != BOUNDS_SECTION)
_BLOCK = re.compile(r"(<!-- keys: (?P<section>[a-z0-9_]+) -->\n)(?P<table>.*?)(<!-- /keys -->)", re.S)


def value_text(v: Any) -> str:
    """A value as the file writes it (``60.0`` as ``60``; four or more consecutive integers as
    ``1..21``; a sub-table ``key = value, ...``)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    if isinstance(v, dict):
        return ", ".join(f"{k} = {value_text(x)}" for k, x in v.items())
    if isinstance(v, list):
        if len(v) >= 4 and all(type(x) is int for x in v) and v == list(range(v[0], v[0] + len(v))):
            return f"{v[0]}..{v[-1]}"
        return "[" + ", ".join(value_text(x) for x in v) + "]"
    return repr(v)


def _default_cell(value: Any, note: str) -> str:
    if value is None:
        return note or "-"
    text = f"`{value_text(value)}`"
    return f"{text} ({note})" if note else text


def key_table(section: str, shipped: dict[str, Any]) -> str:
    """The Markdown table of ``[section]``'s keys, in the schema's order, each default the
    ``shipped`` file's value (or the code's, for a key the file leaves out)."""
    lines = ["| key | meaning | unit | default | source |", "|---|---|---|---|---|"]
    for key in KEYS[section]:
        k = declaration(section, key)
        name = f"`[{section}.{key}]`" if k.table else f"`{key}`"
        value = shipped.get(section, {}).get(key, k.default)
        lines.append(f"| {name} | {k.comment} | {KEY_UNITS[section][key]} | {_default_cell(value, k.note)} | "
                     f"{k.source} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def render(page: str, shipped: dict[str, Any]) -> str:
    """``page`` with each generated table written again from the schema; ValueError if a
    generated section has no block or a block names a section that is not generated."""
    found = [m["section"] for m in _BLOCK.finditer(page)]
    if sorted(found) != sorted(GENERATED):
        raise ValueError(f"the page's key tables {found} are not the sections {list(GENERATED)}")
    return _BLOCK.sub(lambda m: m[1] + key_table(m["section"], shipped) + m[4], page)


def main(argv: list[str] | None = None) -> int:
    """Write the page's tables again (``--check``: only say whether they are up to date)."""
    parser = argparse.ArgumentParser(prog="python -m study.documents.configuration", description=main.__doc__)
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is not up to date")
    parser.add_argument("--page", type=Path, default=PAGE, help="the page (default: docs/configuration.md)")
    args = parser.parse_args(argv)
    shipped = tomllib.loads((data_dir() / "study.toml").read_text())
    page = args.page.read_text()
    try:
        new = render(page, shipped)
    except ValueError as e:
        print(f"{args.page}: {e}", file=sys.stderr)
        return 2
    if new == page:
        print(f"{args.page}: the key tables are up to date")
        return 0
    if args.check:
        print(f"{args.page}: the key tables differ from the schema: python -m study.documents.configuration",
              file=sys.stderr)  # fmt: skip
        return 1
    with atomic_path(args.page) as tmp:
        tmp.write_text(new)
    print(f"{args.page}: key tables written from the schema")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
