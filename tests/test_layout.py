"""The results layout (study.results.layout): one owner of every path, and every command checks its
output folders before any work (issue 18 item 3)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from study.app.cli import main
from study.errors import InputError
from study.results.layout import RUN_FILES, Layout, check_output_dir

#: each command with an output (or results) folder given as FILE: the argument list
COMMANDS = {
    "pareto": ["pareto", "--data", "{file}"],
    "report": ["report", "--data", "{file}"],
    "report --out": ["report", "--out", "{file}"],
    "compare": ["compare", "--data", "{file}"],
    "reproduce": ["reproduce", "--out", "{file}/reproduction.md"],
    "bench": ["bench", "--quick", "--out", "{file}"],
    "questions": ["questions", "--data", "{file}"],
    "sensitivity": ["sensitivity", "--design", "paper", "--data", "{file}"],
    "choose": ["choose", "--data", "{file}"],
    "retune": ["retune", "--design", "paper-x", "--data", "{file}"],
    "spacing": ["spacing", "--data", "{file}"],
}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_an_output_folder_that_is_a_file_is_refused_before_any_work(name, tmp_path, capsys):
    file = tmp_path / "results"
    file.write_text("not a folder")
    argv = [a.format(file=file) for a in COMMANDS[name]]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and str(file) in err and "not a folder" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # nothing written


def test_a_file_in_a_study_folder_is_named(tmp_path, capsys):
    """A campaign writes into every per-run dataset folder: a file in the way of one is named."""
    (tmp_path / "engineering").mkdir()
    (tmp_path / "engineering" / "archive").write_text("")
    assert main(["pareto", "--data", str(tmp_path)]) == 2
    assert str(tmp_path / "engineering" / "archive") in capsys.readouterr().err


def test_the_command_line_answers_at_once_from_a_fresh_interpreter(tmp_path):
    """The check runs before any computation: the command ends with exit 2 and one line."""
    file = tmp_path / "f"
    file.write_text("")
    p = subprocess.run([sys.executable, "-m", "study", "questions", "--data", str(file)],
                       capture_output=True, text=True, timeout=600)  # fmt: skip
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "Traceback" not in p.stderr


def test_check_output_dir(tmp_path):
    assert check_output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # creates nothing
    (tmp_path / "f").write_text("")
    with pytest.raises(InputError, match="is a file"):
        check_output_dir(tmp_path / "f" / "below")
    if os.geteuid() != 0:  # root may write anywhere
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        with pytest.raises(InputError, match="cannot be written"):
            check_output_dir(ro / "x")


def test_layout_paths():
    layout = Layout(Path("data"))
    assert layout.study("paper").root == Path("data")
    assert layout.study("engineering").root == Path("data/engineering")
    f = layout.study("engineering").run_file("archive", "nsga3", 4)
    assert f == Path("data/engineering/archive/algorithm=nsga3/seed=4/archive.parquet")
    assert set(RUN_FILES) == {"pareto", "archive", "history", "snapshots", "everywhere"}
    assert layout.recommended == Path("data/recommended.parquet")


def test_no_module_spells_a_results_path_of_its_own():
    """Only study.results.layout names the files of a study folder."""
    package = Path(__file__).parents[1] / "study"
    names = ['"front.parquet"', '"archive.parquet"', '"recommended.parquet"', '"goal_attainment.parquet"',
             '"everywhere_front.parquet"', '"snapshots.parquet"']  # fmt: skip
    offenders = [
        f"{p.relative_to(package)}: {n}"
        for p in package.rglob("*.py")
        if p.name != "layout.py"
        for n in names
        if n in p.read_text()
    ]
    assert offenders == []
