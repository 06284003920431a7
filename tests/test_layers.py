"""The layers of the package as a contract (issue 18 item 2): import-linter's contracts in
pyproject.toml hold, and an upward import breaks them."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
LINT = Path(sys.executable).with_name("lint-imports")

pytestmark = pytest.mark.skipif(not LINT.exists(), reason="import-linter is part of the dev extra")


def lint(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(LINT), "--config", str(root / "pyproject.toml"), "--no-cache"],
        cwd=root, capture_output=True, text=True, timeout=300,
        env={"PATH": str(LINT.parent), "PYTHONPATH": str(root)},
    )  # fmt: skip


def copy(tmp_path: Path) -> Path:
    dst = tmp_path / "repo"
    shutil.copytree(ROOT / "study", dst / "study", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", dst)
    return dst


def test_the_layer_contracts_hold():
    p = lint(ROOT)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "broken" not in p.stdout.lower().replace("0 broken", "")


@pytest.mark.parametrize(
    "module, line",
    [
        ("study/model/kinematics.py", "import study.results.store  # noqa"),  # upward
        ("study/search/problem.py", "from study.experiments import campaign  # noqa"),  # upward
        ("study/inputs/config.py", "import study.figures.plots  # noqa"),  # sibling of inputs
        ("study/model/metrics.py", "import pandas  # noqa"),  # the model takes no pandas
        ("study/results/rows.py", "import matplotlib  # noqa"),  # only documents and app draw
    ],
)
def test_a_forbidden_import_breaks_a_contract(tmp_path, module, line):
    root = copy(tmp_path)
    path = root / module
    text = path.read_text()
    head, sep, rest = text.partition("from __future__ import annotations\n")
    path.write_text(head + sep + line + "\n" + rest if sep else line + "\n" + text)
    p = lint(root)
    assert p.returncode != 0, p.stdout
    assert "BROKEN" in p.stdout
