"""The manual and the documentation site (issue 18 items 4 and 6): the site builds with
``mkdocs build --strict``, every public module has an API page, and what the README and the docs
show works: every ``python`` block runs, every command of a ``sh`` block runs with exit 0 (the
long ones on the tiny fixture configuration). docs/index.md, "How the examples are checked",
says which example is run how; ``REWRITES`` below is the same list in code.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from checkout_tools import tool

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TINY = Path(__file__).with_name("tiny_study.toml")
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]


# --- the site --------------------------------------------------------------------------------


def _mkdocs() -> str:
    exe = Path(sys.executable).with_name("mkdocs")
    if not exe.exists():
        pytest.fail("mkdocs is not installed: the `docs` extra (pip install -e '.[docs]')")
    return str(exe)


def test_the_site_builds_with_strict(tmp_path):
    """A broken link, a missing page in the nav or a docstring warning fails the build. Built from
    a copy of docs/ and mkdocs.yml (the explorer's picture is committed: no placeholder)."""
    work = tmp_path / "work"
    shutil.copytree(DOCS, work / "docs")
    shutil.copy(ROOT / "mkdocs.yml", work / "mkdocs.yml")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1", "PYTHONPATH": str(ROOT)}
    site = tmp_path / "site"
    p = subprocess.run(
        [_mkdocs(), "build", "--strict", "--site-dir", str(site)],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stdout + p.stderr
    assert (site / "index.html").exists() and (site / "api" / "study.model.metrics" / "index.html").exists()


def test_every_public_module_has_an_api_page_and_every_page_a_module():
    pages = {p.stem: p for p in (DOCS / "api").glob("*.md") if p.stem != "index"}
    modules = set(tool("api_pages").modules())
    assert sorted(modules - set(pages)) == [], "modules without docs/api/<module>.md"
    assert sorted(set(pages) - modules) == [], "API pages of no module"
    for name, page in pages.items():
        assert f"::: {name}\n" in page.read_text(), f"{page} does not render {name}"
    nav = (ROOT / "mkdocs.yml").read_text()
    missing = [name for name in pages if f"api/{name}.md" not in nav]
    assert missing == [], "API pages left out of the nav of mkdocs.yml"


# --- pictures and links ----------------------------------------------------------------------

#: Markdown images and links ``[text](target "title")`` (the text may span lines and hold one
#: level of brackets), HTML ``src=`` / ``href=``, and reference definitions ``[label]: target``
MD_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^\s()<>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HTML_LINK = re.compile(r"""<(?:img|a|source)\b[^>]*?\b(?:src|href)\s*=\s*["']([^"']+)["']""", re.I)
REF_LINK = re.compile(r"^ {0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s|$)", re.M)


def prose(text: str) -> str:
    """A Markdown page without its code: fenced blocks and inline code spans (which may span
    lines), where a bracket is code, not a link."""
    text = re.sub(r"^ {0,3}(```|~~~).*?^ {0,3}\1[ \t]*$", "", text, flags=re.M | re.S)
    return re.sub(r"(`+).+?\1", "", text, flags=re.S)


def local_targets(page: Path) -> list[str]:
    """The targets of a page's images and links that should be files of the repository: not
    http(s), mail or other schemes, not a bare #anchor; the #fragment and ?query dropped."""
    text = prose(page.read_text())
    found = [m for pattern in (MD_LINK, HTML_LINK, REF_LINK) for m in pattern.findall(text)]
    out = []
    for target in found:
        if target.startswith("#") or re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):
            continue
        path = re.split(r"[#?]", target, maxsplit=1)[0]
        if path:
            out.append(path)
    return out


def test_prose_and_targets_find_what_a_page_links(tmp_path):
    """The parser itself: a picture whose text spans lines, links with a title, an anchor or a
    scheme, HTML, a reference definition; code is not a link."""
    page = tmp_path / "page.md"
    page.write_text(
        '![a picture\nover two lines](images/a.png) and [b](b.md#part "title") [c](#only) '
        '[d](https://example.org/x.md) <img src="c.svg"> [e [f]](sub/e.md)\n'
        "`[not](code.md)` and\n```sh\necho [no](fence.md)\n```\n[ref]: ref.md\n"
    )
    assert local_targets(page) == ["images/a.png", "b.md", "sub/e.md", "c.svg", "ref.md"]


def _ignored(paths: list[Path]) -> set[Path]:
    """Those of ``paths`` that git ignores (a generated file: not on a fresh clone)."""
    git = shutil.which("git")
    assert git, "git is needed to tell committed files from generated ones"
    p = subprocess.run(
        [git, "check-ignore", "--no-index", "--stdin"],
        cwd=ROOT,
        input="\n".join(str(x.relative_to(ROOT)) for x in paths),
        capture_output=True,
        text=True,
    )
    assert p.returncode in (0, 1), p.stderr  # 1: none ignored
    return {ROOT / line for line in p.stdout.splitlines()}


def test_every_picture_and_link_of_the_pages_is_a_file_of_the_repository():
    """Every image and relative link of README.md and docs/ (resolved from the page's folder, as
    GitHub and MkDocs do) names a file or folder inside the repository that git does not ignore,
    so it is there on a fresh clone; a generated output (reports/, data/pareto ...) is named as
    code, never linked."""
    pages = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
    links = {(page, (page.parent / t).resolve()) for page in pages for t in local_targets(page)}
    assert (ROOT / "README.md", DOCS / "images" / "explorer.png") in links  # the parser finds them
    outside = sorted(f"{p.relative_to(ROOT)} -> {t}" for p, t in links if not t.is_relative_to(ROOT))
    assert outside == [], "links out of the repository"
    missing = sorted(f"{p.relative_to(ROOT)} -> {t.relative_to(ROOT)}" for p, t in links if not t.exists())
    assert missing == [], "links to no file"
    ignored = _ignored(sorted({t for _, t in links}))
    generated = sorted(f"{p.relative_to(ROOT)} -> {t.relative_to(ROOT)}" for p, t in links if t in ignored)
    assert generated == [], "links to generated (git-ignored) files: not on a fresh clone"


def nav_pages(text: str) -> set[str]:
    """The pages named in the nav of mkdocs.yml (``- Title: page.md`` entries)."""
    import yaml

    def walk(node):
        if isinstance(node, str):
            yield node
        elif isinstance(node, list):
            for item in node:
                yield from walk(item)
        elif isinstance(node, dict):
            for value in node.values():
                yield from walk(value)

    config = yaml.load(text, Loader=yaml.BaseLoader)  # mkdocs.yml's tags need no constructor here
    return set(walk(config["nav"]))


def test_every_page_of_the_docs_is_in_the_nav():
    """Every Markdown page under docs/ is reached from the site's nav (mkdocs.yml), and the nav
    names no page that does not exist; a page left out is found."""
    text = (ROOT / "mkdocs.yml").read_text()
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    nav = nav_pages(text)
    assert sorted(pages - nav) == [], "pages of docs/ not in the nav of mkdocs.yml"
    assert sorted(nav - pages) == [], "the nav of mkdocs.yml names pages that do not exist"
    cut = "\n".join(line for line in text.splitlines() if "glossary.md" not in line)
    assert "glossary.md" in pages - nav_pages(cut)


def test_every_section_and_key_of_the_configuration_is_documented():
    """docs/configuration.md has a section for each table of data/study.toml (its heading names
    it) and names each key in it, sub-tables such as [compare.engineering] too."""
    import tomllib

    parts = re.split(r"^## ", (DOCS / "configuration.md").read_text(), flags=re.M)[1:]
    packaged = tomllib.loads((ROOT / "data" / "study.toml").read_text())
    missing = []
    for section, table in packaged.items():
        part = next((p for p in parts if f"`[{section}]`" in p.splitlines()[0]), None)
        if part is None:
            missing.append(f"[{section}]")
            continue
        for key, value in table.items():
            if isinstance(value, dict):
                missing += [f"[{section}.{key}]"] if f"[{section}.{key}]" not in part else []
                missing += [f"[{section}.{key}] {k}" for k in value if k not in part]
            elif f"`{key}`" not in part:
                missing.append(f"[{section}] {key}")
    assert missing == [], "sections and keys of data/study.toml not in docs/configuration.md"


# --- the examples ----------------------------------------------------------------------------


def fenced_blocks(path: Path, lang: str) -> list[tuple[int, str]]:
    """The fenced blocks ```lang of a Markdown file: (line of the fence, text)."""
    out, block, start = [], None, 0
    for i, line in enumerate(path.read_text().splitlines(), 1):
        stripped = line.strip()
        if block is None:
            if stripped == f"```{lang}":
                block, start = [], i
        elif stripped == "```":
            out.append((start, "\n".join(block) + "\n"))
            block = None
        else:
            block.append(line)
    return out


def example_files() -> dict[str, str]:
    """Files the pages show as ```toml blocks whose first line is ``# NAME.toml``: the commands
    beside them use them, so the test writes them into the working folder."""
    files = {}
    for page in PAGES:
        for _, text in fenced_blocks(page, "toml"):
            first = text.splitlines()[0].strip()
            if re.fullmatch(r"# [\w.-]+\.toml", first):
                files[first[2:]] = text
    return files


def python_examples():
    for page in PAGES:
        for line, text in fenced_blocks(page, "python"):
            yield pytest.param(text, id=f"{page.relative_to(ROOT)}:{line}")


def shell_commands():
    """Every command line of the ```sh blocks, but `make` (the Makefile's own recipes)."""
    for page in PAGES:
        for line, text in fenced_blocks(page, "sh"):
            for k, command in enumerate(text.splitlines()):
                words = shlex.split(command, comments=True)
                if not words or words[0] == "make":
                    continue
                yield f"{page.relative_to(ROOT)}:{line + 1 + k}", words


#: How each command of the docs is run (docs/index.md says the same for the reader): the options
#: given here replace the page's (the tiny configuration, folders in the test's tmp folder,
#: smaller sizes); "slow" ones need the tiny results or take more than a few seconds.
REWRITES: dict[str, tuple[bool, dict[str, str | list[str] | None]]] = {
    "evaluate": (False, {}),
    "sheet": (True, {"--out": "{tmp}/sheet", "--tolerance-samples": "100", "--overwrite": None}),
    "reproduce": (False, {"--out": "{tmp}/reproduction.md"}),
    "choose": (True, {"--data": "{data}"}),
    "report": (True, {"--config": str(TINY), "--data": "{data}", "--out": "{tmp}/out"}),
    "pareto": (
        True,
        {"--config": str(TINY), "--data": "{tmp}/results", "--workers": "1", "--no-progress": None},
    ),
    "compare": (
        True,
        {
            "--config": str(TINY),
            "--data": "{tmp}/results",
            "--seeds": ["1"],
            "--budget": "300",
            "--workers": "1",
            "--no-progress": None,
        },
    ),
    "questions": (True, {"--config": str(TINY), "--data": "{tmp}/results", "--seed": "1", "--n-gen": "3"}),
    "sensitivity": (
        True,
        {
            "--data": "{data}",  # --design recommended reads DATA/recommended.parquet
            "--points": "5",
            "--mc-samples": "20",
            "--sobol-n": "8",
            "--samples": "90",
            "--no-progress": None,
        },
    ),
    "bench": (True, {"--out": "{tmp}/bench", "--quick": None}),
}
NOT_RUN = {"explore": "a server: tests/test_explore.py drives it in a browser"}
#: the commands that fail today only because another change is not in yet
PENDING: dict[tuple[str, str], str] = {}
#: programs other than the package's that the pages show, and why they are not run here
OTHER_PROGRAMS = {
    "pip": "installs: tests/test_package.py builds and installs the wheel",
    ".venv/bin/pip": "installs: tests/test_package.py builds and installs the wheel",
    ".venv/bin/lint-imports": "tests/test_layers.py checks the contracts",
    ".venv/bin/pytest": "the test suite itself",
    ".venv/bin/mkdocs": "test_the_site_builds_with_strict above",
    "/usr/bin/time": "a measurement (docs/decisions.md)",
}


def rewrite(words: list[str], replace: dict, tmp: Path, data: Path) -> list[str]:
    """``words`` with the options of ``replace`` set: the page's values dropped, these added."""
    aliases = {"--out": "--data"} if words[0] == "pareto" else {}  # pareto takes either spelling
    out, i = [], 0
    while i < len(words):
        key = words[i].split("=", 1)[0]
        i += 1
        if aliases.get(key, key) in replace:
            if "=" not in words[i - 1]:
                while i < len(words) and not words[i].startswith("--"):
                    i += 1  # the page's values of that option
            continue
        out.append(words[i - 1])
    for key, value in replace.items():
        out.append(key)
        if value is not None:
            out.extend(v.format(tmp=tmp, data=data) for v in (value if isinstance(value, list) else [value]))
    return out


def commands():
    for where, words in shell_commands():
        if words[0] in ("python", ".venv/bin/python", "python3") and words[1:3] == ["-m", "study"]:
            args = words[3:]
        else:
            continue  # another program: test_every_command_is_run_or_covered_elsewhere
        sub = args[0]
        if sub in NOT_RUN:
            continue
        assert sub in REWRITES, f"{where}: no rule for `study {sub}` in tests/test_docs.py"
        slow, replace = REWRITES[sub]
        if sub == "report" and any(a in args for a in ("--design", "--x", "--row")):
            replace = {"--out": "{tmp}/figures"}  # one design's figures
        marks = [pytest.mark.slow] if slow else []
        for (option, value), reason in PENDING.items():
            if option in args and args[args.index(option) + 1] == value and option not in replace:
                marks.append(pytest.mark.xfail(strict=True, reason=reason))
        yield pytest.param(args, replace, slow, id=where, marks=marks)


@pytest.fixture(scope="module")
def results_copy(tiny_results, tmp_path_factory):
    """A private copy of the tiny results, as the examples' ``data/`` (commands may write)."""
    copy = tmp_path_factory.mktemp("docs") / "data"
    shutil.copytree(tiny_results, copy)
    return copy


def workdir(tmp: Path, data: Path | None) -> Path:
    """The examples' working folder: ``data/`` the results, the pages' example files."""
    cwd = tmp / "cwd"
    cwd.mkdir()
    if data is not None:
        (cwd / "data").symlink_to(data, target_is_directory=True)
    for name, text in example_files().items():
        (cwd / name).write_text(text)
    return cwd


def run(argv: list[str], cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("STUDY_DATA", "STUDY_RESULTS")}
    env.update(MPLBACKEND="Agg", PYTHONPATH=str(ROOT))
    return subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
@pytest.mark.parametrize("code", list(python_examples()))
def test_python_example_runs(code, results_copy, tmp_path):
    cwd = workdir(tmp_path, results_copy)
    p = run([sys.executable, "-c", code], cwd)
    assert p.returncode == 0, p.stderr


@pytest.mark.parametrize("args, replace, slow", list(commands()))
def test_shell_command_runs(args, replace, slow, request, tmp_path):
    data = request.getfixturevalue("results_copy") if slow else None
    cwd = workdir(tmp_path, data)
    argv = rewrite(args, replace, tmp_path, data or tmp_path) if replace else args
    p = run([sys.executable, "-m", "study", *argv], cwd)
    assert p.returncode == 0, f"study {' '.join(argv)}\n{p.stdout[-2000:]}\n{p.stderr[-4000:]}"


def test_every_command_is_run_or_covered_elsewhere():
    """A command of the pages that test_shell_command_runs does not run is another program or a
    server, each with the test that covers it (OTHER_PROGRAMS, NOT_RUN)."""
    for where, words in shell_commands():
        if words[0] in ("python", ".venv/bin/python", "python3") and words[1:3] == ["-m", "study"]:
            sub = words[3]
            assert sub in REWRITES or sub in NOT_RUN, f"{where}: no rule for `study {sub}`"
        else:
            assert words[0] in OTHER_PROGRAMS, f"{where}: `{words[0]}` is neither study nor listed"


def test_the_configurations_decisions_are_on_the_decisions_page():
    """data/study.toml names its decisions by the headings of docs/decisions.md; no key is left
    without its comment line above it."""
    headings = set(re.findall(r"^## (.+)$", (DOCS / "decisions.md").read_text(), flags=re.M))
    text = (ROOT / "data" / "study.toml").read_text()
    named = set(re.findall(r'decision "([^"]+)"', text.replace("\n# ", " ")))
    assert named and sorted(named - headings) == []
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if re.match(r"^[\w-]+ = ", line):
            assert lines[k - 1].startswith("#"), f"data/study.toml: no comment above {line}"


def configuration_readers(page: str) -> tuple[set[str], set[str]]:
    """The commands the configuration page says read the file, and those it says do not (its
    first paragraph: "Every command but `a` (...) and `b` (...) reads it once: `c`, `d`.")."""
    head = page.split("reads it once:", 1)
    but = set(re.findall(r"`([a-z-]+)`", head[0].split("Every command but", 1)[1]))
    return set(re.findall(r"`([a-z-]+)`", head[1].split(". It is validated", 1)[0])), but


def test_the_configuration_page_names_the_commands_that_read_the_file():
    """Which commands read the configuration is the parser's (a ``--config`` option), so a new
    command left off the page's list, or one listed that reads none, fails here."""
    import argparse

    from study.app.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    reads = {name for name, p in sub.choices.items() if "--config" in p._option_string_actions}
    readers, others = configuration_readers((DOCS / "configuration.md").read_text())
    assert "pareto" in reads and "reproduce" not in reads
    assert (readers, others) == (reads, set(sub.choices) - reads)


# --- the architecture page -------------------------------------------------------------------


def package_modules(root: Path = ROOT / "study") -> set[str]:
    """Every module of the package, read from its files (``__main__`` and packages included)."""
    names = set()
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        names.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def missing_from_architecture(text: str, modules: set[str]) -> list[str]:
    """The modules the architecture page does not name (each must appear as `study.x.y`)."""
    named = set(re.findall(r"`(study(?:\.\w+)*)`", text))
    return sorted(modules - named)


def test_every_module_is_on_the_architecture_page():
    text = (DOCS / "architecture.md").read_text()
    modules = package_modules()
    assert {"study.app.cli", "study.documents.sections", "study.__main__"} <= modules
    assert missing_from_architecture(text, modules) == [], "modules missing from docs/architecture.md"
    listed = set(re.findall(r"^\| `(study(?:\.\w+)*)` \|", text, flags=re.M))
    assert sorted(listed - modules) == [], "docs/architecture.md lists modules that do not exist"


def test_a_module_left_off_the_architecture_page_is_found():
    text = (DOCS / "architecture.md").read_text()
    cut = "\n".join(line for line in text.splitlines() if "`study.results.fronts`" not in line)
    assert missing_from_architecture(cut, package_modules()) == ["study.results.fronts"]


# --- the generated API reference --------------------------------------------------------------


def test_the_api_pages_index_and_nav_are_the_ones_the_package_writes():
    """docs/api/, the index's table and mkdocs.yml's API nav as committed are what
    ``python tools/api_pages.py`` writes (issue 29 item 5): a new module's page, row and
    nav entry come from the package, not from a hand-kept list."""
    api_pages = tool("api_pages")
    stale = [str(p) for p, text in api_pages.expected().items() if not p.exists() or p.read_text() != text]
    assert stale == [], "stale: python tools/api_pages.py"


def test_a_module_without_its_page_is_found_and_written_and_a_page_of_no_module_named(tmp_path, capsys):
    api_pages = tool("api_pages")
    shutil.copytree(DOCS / "api", tmp_path / "docs" / "api")
    for name in ("mkdocs.yml", "pyproject.toml"):
        shutil.copy(ROOT / name, tmp_path / name)
    (tmp_path / "docs" / "api" / "study.search.reach.md").unlink()
    index = tmp_path / "docs" / "api" / "index.md"
    index.write_text(index.read_text().replace("| [`study.search.reach`]", "| [`study.search.reach_old`]"))
    assert api_pages.main(["--check", "--root", str(tmp_path)]) == 1
    assert not (tmp_path / "docs" / "api" / "study.search.reach.md").exists()  # --check writes nothing
    assert api_pages.main(["--root", str(tmp_path)]) == 0
    assert (tmp_path / "docs" / "api" / "study.search.reach.md").read_text() == (
        DOCS / "api" / "study.search.reach.md").read_text()  # fmt: skip
    assert index.read_text() == (DOCS / "api" / "index.md").read_text()
    (tmp_path / "docs" / "api" / "study.nothing.md").write_text("# `study.nothing`\n")
    capsys.readouterr()
    assert api_pages.main(["--check", "--root", str(tmp_path)]) == 1
    assert "study.nothing.md: a page of no module" in capsys.readouterr().err
    mk = tmp_path / "mkdocs.yml"
    mk.write_text(mk.read_text().replace("# /api pages", ""))
    assert api_pages.main(["--root", str(tmp_path)]) == 2
