"""`make test` anywhere (issue 28 item 4): the Makefile's ``chromium`` step (tools/chromium.sh)
installs Chromium only where it can (root, apt-get); elsewhere it says in one line that the
browser tests will be skipped and how to enable them, and exits 0; under CI=true a missing browser
is a failure. The browser tests then skip with one reason line, or fail under CI.

The script runs with a PATH of fakes (``id``, ``apt-get``) and paths to a browser that is not
there: no real apt-get runs, and the machine's Chromium is left alone.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tools" / "chromium.sh"
BASH = shutil.which("bash") or "/bin/bash"
ENABLE = "apt-get install chromium chromium-driver"


#: ``make -n`` as from a shell, also when these tests run under ``make test``: a sub-make prints
#: "make[1]: Entering directory" on stdout and inherits the parent's MAKEFLAGS
SHELL_ENV = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}


def make_n(*args: str) -> subprocess.CompletedProcess:
    """``make -n ARGS`` in the repository, as from a shell."""
    make = shutil.which("make")
    assert make, "make is not installed: the study's commands are its targets"
    argv = [make, "--no-print-directory", "-n", *args]
    return subprocess.run(argv, cwd=ROOT, env=SHELL_ENV, capture_output=True, text=True, timeout=120)


def _fake(folder: Path, name: str, body: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(f"#!{BASH}\n{body}\n")
    (folder / name).chmod(0o755)


def _run(tmp_path: Path, uid: int, apt: str | None = None, ci: str | None = None, present=()):
    """tools/chromium.sh with ``id -u`` giving ``uid``, apt-get a fake (``apt`` its body) or
    absent, CI set or not, and the browser's two paths in tmp_path (those of ``present`` made)."""
    bin_ = tmp_path / "bin"
    _fake(bin_, "id", f"echo {uid}")
    if apt is not None:
        _fake(bin_, "apt-get", apt)
    paths = [tmp_path / "usr" / "chromium", tmp_path / "usr" / "chromedriver"]
    for p in paths:
        if p.name in present:
            _fake(p.parent, p.name, "exit 0")
    env = {"PATH": str(bin_), "HOME": str(tmp_path)}
    if ci is not None:
        env["CI"] = ci
    p = subprocess.run(
        [BASH, str(SCRIPT), *map(str, paths)], env=env, capture_output=True, text=True, timeout=60
    )
    return p, paths


@pytest.mark.parametrize(
    "uid, apt, why", [(1000, "exit 0", "not root"), (0, None, "no apt-get"), (1000, None, "not root")]
)
def test_where_chromium_cannot_be_installed_one_line_and_exit_0(tmp_path, uid, apt, why):
    log = tmp_path / "apt.log"
    p, paths = _run(tmp_path, uid, apt=None if apt is None else f'echo "$@" >> {log}; {apt}')
    assert p.returncode == 0, p.stderr
    assert p.stderr == "" and p.stdout.count("\n") == 1, p.stdout
    line = p.stdout
    assert f"{paths[0]} and {paths[1]} not found" in line and f"({why})" in line
    assert "browser tests will be skipped" in line and ENABLE in line and "`make test` as root" in line
    assert not log.exists()  # apt-get never called


@pytest.mark.parametrize("ci", ["true", "1"])
def test_under_ci_a_browser_that_cannot_be_installed_is_a_failure(tmp_path, ci):
    p, paths = _run(tmp_path, 1000, ci=ci, present=("chromium",))
    assert p.returncode == 1 and p.stdout == ""
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("error: ")
    assert f"{paths[1]} not found" in p.stderr and str(paths[0]) + " " not in p.stderr.split("not found")[0]
    assert f"CI={ci}" in p.stderr and ENABLE in p.stderr


@pytest.mark.parametrize("ci", ["false", "0", ""])
def test_ci_false_is_not_ci(tmp_path, ci):
    p, _ = _run(tmp_path, 1000, ci=ci)
    assert p.returncode == 0 and "will be skipped" in p.stdout


def test_as_root_with_apt_get_it_installs(tmp_path):
    """Root with apt-get: apt-get update, then install chromium chromium-driver; the fake apt-get
    makes the two files as the packages would."""
    log = tmp_path / "apt.log"
    usr = tmp_path / "usr"
    usr.mkdir()
    touch, chmod = shutil.which("touch"), shutil.which("chmod")
    make = f"{touch} {usr}/chromium {usr}/chromedriver; {chmod} +x {usr}/chromium {usr}/chromedriver"
    apt = f'echo "$@" >> {log}; if [ "$1" = install ]; then {make}; fi'
    p, _ = _run(tmp_path, 0, apt=apt, ci="true")
    assert p.returncode == 0, p.stderr
    assert log.read_text().splitlines() == ["update -q", "install -y -q chromium chromium-driver"]


def test_as_root_an_install_that_leaves_it_missing_fails(tmp_path):
    p, paths = _run(tmp_path, 0, apt="exit 0")
    assert p.returncode == 1 and p.stderr.count("\n") == 1
    assert f"{paths[0]} and {paths[1]} is still missing" in p.stderr


def test_both_there_nothing_to_do(tmp_path):
    p, _ = _run(tmp_path, 1000, ci="true", present=("chromium", "chromedriver"))
    assert (p.returncode, p.stdout, p.stderr) == (0, "", "")


def test_make_test_runs_the_script_before_the_tests_and_the_docs_need_no_browser():
    p = make_n("test")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines.index("bash tools/chromium.sh") < next(i for i, x in enumerate(lines) if "-m pytest" in x)
    p = make_n("docs")
    assert p.returncode == 0 and "chromium" not in p.stdout and "--screenshot" not in p.stdout, p.stdout
    assert "mkdocs build --strict" in p.stdout


def _pytest_without_chromium(tmp_path: Path, ci: str | None, *args: str) -> subprocess.CompletedProcess:
    """pytest on tests/test_explore.py in a fresh process, Chromium's path pointing nowhere."""
    code = (
        "import sys, pytest; from pathlib import Path; import study.app.explorer.screenshot as s;"
        f" s.CHROMIUM = Path({str(tmp_path / 'no-chromium')!r});"
        " sys.exit(pytest.main(sys.argv[1:]))"
    )
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env["PYTHONPATH"] = str(ROOT)
    if ci is not None:
        env["CI"] = ci
    argv = [sys.executable, "-c", code, "-q", "-p", "no:cacheprovider", "tests/test_explore.py", *args]
    return subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_browser_tests_without_a_browser_skip_with_one_reason_line(tmp_path):
    """The whole of tests/test_explore.py without Chromium: the other tests pass, every browser
    test is skipped, and pytest -ra says why in one line, with how to enable them."""
    p = _pytest_without_chromium(tmp_path, None)
    assert p.returncode == 0, p.stdout[-3000:]
    reasons = [x for x in p.stdout.splitlines() if x.startswith(("SKIPPED", "FAILED", "ERROR"))]
    assert len(reasons) == 1, p.stdout[-3000:]
    skipped = re.search(r"(\d+) passed, (\d+) skipped in", p.stdout)
    assert skipped and int(skipped[2]) >= 10 and reasons[0].startswith(f"SKIPPED [{skipped[2]}] "), reasons
    assert "no-chromium" in reasons[0] and ENABLE in reasons[0] and "`make test` as root" in reasons[0]


@pytest.mark.slow
def test_browser_tests_without_a_browser_fail_under_ci(tmp_path):
    k = "test_screenshot_default_size_is_the_manuals or test_page_without_results_says_how_to_make_them"
    p = _pytest_without_chromium(tmp_path, "true", "-k", k)
    assert p.returncode == 1 and "2 errors" in p.stdout and "skipped" not in p.stdout, p.stdout[-3000:]
    assert "CI=true: the explorer's browser tests need" in p.stdout and "no-chromium" in p.stdout


# ---------------------------------------------------------------- your own machine (item 6)

#: the targets that run a command of the study, and the commands `make all` runs
STUDY_TARGETS = ("all", "reproduce", "pareto", "sensitivity", "questions", "spacing", "report", "sheet",
                 "bench", "compare", "explore")  # fmt: skip
ALL_COMMANDS = {"pareto", "spacing", "sensitivity", "reproduce", "report", "sheet"}
#: commands without a configuration: the paper's figures at the paper's operating point, and the
#: benchmark (``study bench`` has no --config: a CLI change, see docs/own-machine.md)
NO_CONFIG = {"reproduce", "bench"}


def _dry_run(*args: str) -> list[list[str]]:
    """The study's command lines (``python -m study ...``) ``make -n -B`` prints, split in words:
    every step, whether or not its products are up to date (a checkout after ``make all`` has them)."""
    p = make_n("-B", *args)
    assert p.returncode == 0, p.stderr
    return [line.split() for line in p.stdout.splitlines() if " -m study " in line]


def _after(words: list[str], option: str) -> str:
    assert option in words, f"{option} missing in: {' '.join(words)}"
    return words[words.index(option) + 1]


def test_every_target_honours_config_and_data(tmp_path):
    """``make -n TARGET CONFIG=F DATA=D/``: every command line of the study names F as its
    configuration and writes under D only (the reports in D/reports); `all` runs the six steps."""
    config, data = tmp_path / "mine.toml", tmp_path / "results"
    config.write_text("[goals]\nheight_mm = 250.0\n")
    for target in STUDY_TARGETS:
        lines = _dry_run(target, f"CONFIG={config}", f"DATA={data}/")
        assert lines, target
        for words in lines:
            command = words[words.index("study") + 1]
            if command not in NO_CONFIG:
                assert _after(words, "--config") == str(config), words
                assert _after(words, "--data") == str(data), words
            paths = [w for w in words[words.index("study") + 2 :] if "/" in w and w != str(config)]
            assert paths and all(w.startswith(f"{data}/") or w == str(data) for w in paths), words
        if target == "all":
            assert {w[w.index("study") + 1] for w in lines} == ALL_COMMANDS
            reports = [_after(w, "--out") for w in lines if w[w.index("study") + 1] in ("report", "sheet")]
            assert reports == [f"{data}/reports", f"{data}/reports/sheet"]


def test_the_defaults_are_the_repositorys_own_folders():
    """Without CONFIG and DATA: data/study.toml, data/ and reports/ as before."""
    lines = {w[w.index("study") + 1]: w for w in _dry_run("all")}
    assert _after(lines["pareto"], "--config") == "data/study.toml"
    assert _after(lines["pareto"], "--data") == "data"
    assert _after(lines["report"], "--out") == "reports"
    assert _after(lines["reproduce"], "--out") == "reports/reproduction.md"


def test_clean_removes_under_data_and_reports_only(tmp_path):
    p = make_n("clean", f"DATA={tmp_path}/r/")
    assert p.returncode == 0, p.stderr
    words = p.stdout.split()
    assert words[:2] == ["rm", "-rf"]
    assert f"{tmp_path}/r/pareto" in words and f"{tmp_path}/r/reports/figures" in words
    assert all(w.startswith(f"{tmp_path}/r/") or w == "site" for w in words[2:]), words
    assert str(tmp_path / "r") not in words  # never the folder itself
