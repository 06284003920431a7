"""The API reference's pages, its index and its place in the site's nav, generated from the package
(issue 29 item 5): one page per public module (``docs/api/<module>.md``, rendered by mkdocstrings;
a package's page links its modules), the index's table of every module with the first paragraph
of its docstring, and the "API reference" part of ``mkdocs.yml``'s nav, in the order of the
layers (``pyproject.toml``'s import-linter contract, bottom up), a package before its modules.

Usage: ``python tools/api_pages.py [--check] [--root CHECKOUT]``. So a new module needs its
docstring and its row on the architecture page, written by hand, and nothing else here: the tool
writes the pages, the index's table (between ``<!-- modules -->`` and ``<!-- /modules -->``) and
the nav (between ``# api pages`` and ``# /api pages``, at the markers' indentation) again
(``make docs`` does it first); ``--check`` only says whether they are up to date (exit 1 if not;
``tests/test_docs.py`` checks it). A page of no module is named, never deleted (exit 1); a
missing marker or file: one message, exit 2. A tool of the checkout, not of the package: it
imports every module of the package to read its docstring, which no layer of the package may.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import pkgutil
import re
import sys
import tomllib
from pathlib import Path

import study
from study.results.store import atomic_path

#: the checkout (the pages, the index, mkdocs.yml and pyproject.toml)
ROOT = Path(__file__).parents[1]
_INDEX = re.compile(r"(<!-- modules -->\n)(.*?)(<!-- /modules -->)", re.S)
_NAV = re.compile(r"(\n(?P<indent> *)# api pages\n)(.*?)( *# /api pages\n)", re.S)


def _layers(root: Path) -> list[str]:
    """The packages of the layers contract, bottom up (``study.errors`` first)."""
    contracts = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    layers = next(c["layers"] for c in contracts if c["type"] == "layers")
    return [name.strip() for layer in reversed(layers) for name in layer.split("|")]


def modules(root: Path = ROOT) -> list[str]:
    """Every public module of the package (no part of its name starting with ``_``), in the
    order of the reference: ``study``, then each layer bottom up, a package before its modules
    and each package's modules by name."""
    names = {"study"} | {
        m.name
        for m in pkgutil.walk_packages(study.__path__, "study.")
        if not any(part.startswith("_") for part in m.name.split("."))
    }
    order = {name: k for k, name in enumerate(_layers(root))}

    def key(name: str):
        parts = name.split(".")
        top = ".".join(parts[:2])
        return (0 if name == "study" else 1 + order.get(top, len(order)), parts)

    return sorted(names, key=key)


def _is_package(name: str) -> bool:
    return hasattr(importlib.import_module(name), "__path__")


def _children(name: str, names: list[str]) -> list[str]:
    return [m for m in names if m.rsplit(".", 1)[0] == name and m != name]


def summary(name: str) -> str:
    """The first paragraph of a module's docstring, on one line."""
    doc = inspect.getdoc(importlib.import_module(name)) or ""
    return " ".join(doc.split("\n\n")[0].split())


def page(name: str, names: list[str]) -> str:
    """The API page of a module: its docstring and members (mkdocstrings); a package's page its
    docstring and links to its modules."""
    if not _is_package(name):
        return f"# `{name}`\n\n::: {name}\n"
    links = ", ".join(f"[`{m}`]({m}.md)" for m in _children(name, names))
    listed = f"Modules: {links}.\n\n" if links else ""
    return (
        f"# `{name}`\n\n{listed}::: {name}\n"
        "    options:\n      show_root_heading: false\n      members: false\n"
    )


def index_table(names: list[str]) -> str:
    """The index's table: every module, linked, with its summary."""
    rows = ["| [`{0}`]({0}.md) | {1} |".format(m, summary(m).replace("|", "\\|")) for m in names]
    return "\n".join(["| module | |", "|---|---|", *rows]) + "\n"


def nav(names: list[str], indent: int) -> str:
    """The nav's entries of the reference: a module a line, a package a group that opens with its
    own page (``study`` itself is a line: every module is below it), ``indent`` spaces in."""
    lines: list[str] = []

    def add(name: str, depth: int) -> None:
        pad = " " * (indent + 4 * depth)
        if name != "study" and _is_package(name):
            lines.append(f"{pad}- {name}:")
            lines.append(f"{pad}    - {name}: api/{name}.md")
            for child in _children(name, names):
                add(child, depth + 1)
        else:
            lines.append(f"{pad}- {name}: api/{name}.md")

    add("study", 0)
    for top in _children("study", names):
        add(top, 0)
    return "\n".join(lines) + "\n"


def expected(root: Path = ROOT) -> dict[Path, str]:
    """Every generated file as it should be: each page, the index and mkdocs.yml (their text
    outside the markers kept); ValueError where a marker is missing."""
    names = modules(root)
    api = root / "docs" / "api"
    out = {api / f"{m}.md": page(m, names) for m in names}
    index, mkdocs = (api / "index.md").read_text(), (root / "mkdocs.yml").read_text()
    for path, text, pattern in ((api / "index.md", index, _INDEX), (root / "mkdocs.yml", mkdocs, _NAV)):
        if len(pattern.findall(text)) != 1:
            raise ValueError(f"{path}: not one generated part between its two markers")
    out[api / "index.md"] = _INDEX.sub(lambda m: m[1] + index_table(names) + m[3], index)
    out[root / "mkdocs.yml"] = _NAV.sub(lambda m: m[1] + nav(names, len(m["indent"])) + m[4], mkdocs)
    return out


def main(argv: list[str] | None = None) -> int:
    """Write the API pages, the index's table and the nav again (``--check``: only say whether
    they are up to date); exit 1 where a page of no module is left (named, never deleted) or,
    with ``--check``, a file differs; 2 where a marker or a file is missing."""
    parser = argparse.ArgumentParser(prog="tools/api_pages.py", description=main.__doc__)
    parser.add_argument("--check", action="store_true", help="exit 1 if a page, the index or the nav differs")
    parser.add_argument(
        "--root",
        type=Path,
        default=ROOT,
        help="the checkout whose docs to write (default: "
        "this one; the modules are always the imported package's)",
    )
    args = parser.parse_args(argv)
    try:
        files = expected(args.root)
    except (OSError, ValueError, KeyError, StopIteration) as e:
        print(e, file=sys.stderr)
        return 2
    stale = [p for p, text in files.items() if not p.exists() or p.read_text() != text]
    orphans = sorted(p.name for p in (args.root / "docs" / "api").glob("study*.md") if p not in files)
    for name in orphans:
        print(f"docs/api/{name}: a page of no module (remove it)", file=sys.stderr)
    if args.check or not stale:
        for p in stale:
            print(
                f"{p.relative_to(args.root)}: differs from the package: python tools/api_pages.py",
                file=sys.stderr,
            )
        if not stale and not orphans:
            print("the API pages, the index and the nav are up to date")
        return 1 if stale or orphans else 0
    for p in stale:
        with atomic_path(p) as tmp:
            tmp.write_text(files[p])
        print(f"wrote {p.relative_to(args.root)}")
    return 1 if orphans else 0


if __name__ == "__main__":
    raise SystemExit(main())
