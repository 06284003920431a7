"""docs/configuration.md's key tables, generated from the schema (issue 29 item 1): one row per key
of a section, its meaning, unit and source from its declaration (``study.inputs.schema.MODEL_KEYS``,
``DECLARED``, the ``[sheet]`` keys on ``SheetSettings``' fields) and its default from the
checkout's ``data/study.toml`` (the shipped file, whatever ``STUDY_DATA`` says), so that a key's
comment is written once, beside its unit and rule.

Usage: ``python tools/configuration_tables.py [--check] [--page PAGE]``. Each table stands between
``<!-- keys: SECTION -->`` and ``<!-- /keys -->`` in the page; the prose around it is the
page's own. Without ``--check`` the tables are written again (``make docs`` does it first);
``--check`` only says whether the page is up to date (exit 1 if not; ``tests/test_schema.py``
checks it); a page without its blocks: one message, exit 2. ``[bounds]`` has no table here: its
fourteen keys share one row and one rule, written on the page. A tool of the checkout, not of
the package: it writes the checkout's documentation.
"""

from __future__ import annotations

import argparse
import re
import sys
import tomllib
from pathlib import Path
from typing import Any

from study.inputs.schema import BOUNDS_SECTION, KEY_UNITS, KEYS, MODEL_DEFAULTS, SECTIONS, declaration
from study.results.store import atomic_path

#: the checkout
ROOT = Path(__file__).parents[1]
#: the page, and the shipped file whose values it shows as the defaults
PAGE, SHIPPED = ROOT / "docs" / "configuration.md", ROOT / "data" / "study.toml"
#: the sections whose table is generated (every one but ``[bounds]``)
GENERATED = tuple(s for s in SECTIONS if s != BOUNDS_SECTION)
_BLOCK = re.compile(r"(<!-- keys: (?P<section>[a-z0-9_]+) -->\n)(?P<table>.*?)(<!-- /keys -->)", re.S)


def value_text(v: Any) -> str:
    """A value as the file writes it, but shorter for a reader: ``60.0`` as ``60``, four or more
    consecutive integers as ``1..21``, a sub-table as ``key = value, ...``."""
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
    ``shipped`` file's value, else the code's (a model key's the default model object's,
    ``MODEL_DEFAULTS``; another's its declaration's), else the declaration's note alone."""
    lines = ["| key | meaning | unit | default | source |", "|---|---|---|---|---|"]
    for key in KEYS[section]:
        k = declaration(section, key)
        name = f"`[{section}.{key}]`" if k.table else f"`{key}`"
        code = MODEL_DEFAULTS.get(section, {}).get(key, k.default)
        value = shipped.get(section, {}).get(key, code)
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
    parser = argparse.ArgumentParser(prog="tools/configuration_tables.py", description=main.__doc__)
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is not up to date")
    parser.add_argument("--page", type=Path, default=PAGE, help="the page (default: docs/configuration.md)")
    args = parser.parse_args(argv)
    try:
        shipped = tomllib.loads(SHIPPED.read_text())
        page = args.page.read_text()
        new = render(page, shipped)
    except (OSError, ValueError) as e:
        print(f"{args.page}: {e}", file=sys.stderr)
        return 2
    if new == page:
        print(f"{args.page}: the key tables are up to date")
        return 0
    if args.check:
        print(f"{args.page}: the key tables differ from the schema: python tools/configuration_tables.py",
              file=sys.stderr)  # fmt: skip
        return 1
    with atomic_path(args.page) as tmp:
        tmp.write_text(new)
    print(f"{args.page}: key tables written from the schema")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
