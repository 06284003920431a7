"""The run hash covers the code of the whole model and search packages (issue 18 item 3): a change
to any of their modules, or to the modules that build the stored rows, makes stored runs stale."""

from pathlib import Path

import pytest

import study.results.identity as identity
from study.inputs.config import load_config
from study.results.identity import run_hash

PACKAGE = Path(identity.__file__).resolve().parents[1]


def covered() -> set[str]:
    files = set()
    for part in identity.RUN_CODE:
        path = PACKAGE / part
        files |= {
            p.relative_to(PACKAGE).as_posix() for p in (path.rglob("*.py") if path.is_dir() else [path])
        }
    return files


def test_every_module_of_the_model_and_search_packages_is_covered():
    files = covered()
    for package in ("model", "search"):
        for p in (PACKAGE / package).rglob("*.py"):
            assert p.relative_to(PACKAGE).as_posix() in files
    # the code that changes stored runs beyond the problem: random starts, "no worse" margins, rows
    assert {"search/problem.py", "search/pareto.py", "results/rows.py"} <= files


@pytest.mark.parametrize("module", ["search/pareto.py", "model/units.py", "results/rows.py"])
def test_a_change_to_a_covered_module_changes_the_run_hash(module, monkeypatch, tmp_path):
    cfg = load_config()
    before = {a: run_hash(cfg, a) for a in ("nsga2", "nsga3")}
    original = Path.read_bytes

    def read_bytes(self):
        data = original(self)
        return data + b"\n# changed\n" if self == PACKAGE / module else data

    monkeypatch.setattr(Path, "read_bytes", read_bytes)
    after = {a: run_hash(cfg, a) for a in ("nsga2", "nsga3")}
    assert all(before[a] != after[a] for a in before)


def test_a_change_outside_the_run_code_keeps_the_run_hash(monkeypatch):
    cfg = load_config()
    before = run_hash(cfg, "nsga2")
    original = Path.read_bytes
    other = PACKAGE / "documents" / "report.py"
    monkeypatch.setattr(Path, "read_bytes", lambda self: original(self) + (b"#" if self == other else b""))
    assert run_hash(cfg, "nsga2") == before
