"""The command line: good and bad inputs (issue: evaluate, --json, exit codes)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from study.app.cli import main

PAPER_X = "198.2,50.7,29.5,196.2,106.5,52,391.1,410,97,45.206,241.1,3.38,8.308,172.575"


def run(*args):
    p = subprocess.run([sys.executable, "-m", "study", *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def test_evaluate_json_paper_x():
    code, out, err = run("evaluate", "--design", "paper-x", "--json")
    assert code == 0, err
    rec = json.loads(out)
    for key in (
        "assemblable", "failure", "height_mm", "lower_width_mm", "top_width_mm",
        "theta10_min_deg", "theta10_max_deg", "crank_at_lowest_deg", "crank_at_highest_deg",
        "f", "g", "min_transmission_angle_deg",
    ):  # fmt: skip
        assert key in rec
    assert rec["assemblable"] is True and rec["failure"] is None
    # section 4: height 300, d1 12.8, lowest at 111 deg, highest at 267 deg; d2 217 is the
    # paper's one-degree sampling (216.5 here), the continuous path's d2 is 218.0 (issue 9)
    assert abs(rec["height_mm"] - 300) < 0.5
    assert abs(rec["lower_width_mm"] - 12.8) < 0.1
    assert abs(rec["top_width_mm"] - 218.0) < 0.05
    assert abs(rec["crank_at_lowest_deg"] - 111) < 0.5 and abs(rec["crank_at_highest_deg"] - 267) < 0.5
    assert len(rec["f"]) == 5 and len(rec["g"]) == 4
    assert len(rec["min_transmission_angle_deg"]) == 2


def test_several_designs_give_a_list(capsys):
    assert main(["evaluate", "--design", "paper", "--x", PAPER_X, "--json"]) == 0
    recs = json.loads(capsys.readouterr().out)
    assert isinstance(recs, list) and len(recs) == 2
    assert abs(recs[1]["lower_width_mm"] - 12.8) < 0.2


def test_unassemblable_design_is_answered(capsys):
    assert main(["evaluate", "--design", "x0", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["assemblable"] is False
    assert rec["failure"]["dyad"] == "GHC"
    assert 0 <= rec["failure"]["crank_deg"] < 360


def test_table_output(capsys):
    assert main(["evaluate", "--design", "paper-x", "--samples", "720"]) == 0
    out = capsys.readouterr().out
    assert "lower_width_mm" in out and "paper-x" in out


@pytest.mark.parametrize(
    "args, needle",
    [
        (["evaluate", "--x", "1,2,3"], "expected 14"),
        (["evaluate", "--x", PAPER_X.replace("198.2", "abc")], "'abc'"),
        (["evaluate", "--x", PAPER_X.replace("198.2", "nan")], "l1_mm"),
        (["evaluate", "--x", PAPER_X.replace("50.7", "inf")], "l2_mm"),
        (["evaluate", "--x", PAPER_X.replace("29.5", "-29.5")], "l3_mm"),
        (["evaluate", "--x", PAPER_X.replace("29.5", "0")], "positive"),
        (["evaluate", "--design", "nope"], "'nope'"),
        (["evaluate"], "--design"),
        (["evaluate", "--design", "paper", "--samples", "3"], "--samples"),
        (["frobnicate"], "frobnicate"),
        (["compare", "--seeds", "1", "1"], "--seeds [1, 1] must be distinct non-negative integers"),
        (["questions", "--seed", "-1"], "--seed [-1] must be distinct non-negative integers"),
    ],
)
def test_bad_input_one_line_exit_2(args, needle):
    code, out, err = run(*args)
    assert code == 2
    assert needle in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def _front(tmp_path, drop=None):
    """A two-row Parquet file with the design columns of `paper` and `paper-x`."""
    import pandas as pd

    from study.inputs.designs import named_design_deg
    from study.model.units import DESIGN_COLUMNS

    df = pd.DataFrame([named_design_deg("paper"), named_design_deg("paper-x")], columns=list(DESIGN_COLUMNS))
    df["f1"] = [1.0, 2.0]
    path = tmp_path / "front.parquet"
    df.drop(columns=drop or []).to_parquet(path)
    return path


def test_row_of_a_parquet_file_is_its_design(tmp_path):
    from study.app.cli import _recommended_deg, _row_design
    from study.inputs.designs import named_design_deg

    path = _front(tmp_path)
    labels, x = _row_design(f"{path}:1")
    assert labels == [f"{path}:1"] and x.shape == (1, 14)
    np.testing.assert_array_equal(x[0], named_design_deg("paper-x"))
    (tmp_path / "recommended.parquet").write_bytes(path.read_bytes())
    np.testing.assert_array_equal(_recommended_deg(tmp_path), named_design_deg("paper"))


@pytest.mark.parametrize(
    "suffix, drop, needle",
    [(":2", None, "no row 2"), (":x", None, "FILE.parquet:INDEX"), (":0", ["gamma_deg"], "gamma_deg")],
)
def test_bad_row_one_line_exit_2(tmp_path, suffix, drop, needle):
    path = _front(tmp_path, drop)
    code, _, err = run("report", "--row", f"{path}{suffix}", "--out", str(tmp_path / "figs"))
    assert code == 2 and needle in err and "Traceback" not in err
    assert not (tmp_path / "figs").exists()


def test_evaluate_json_is_strict_json_with_null_for_a_missing_value(capsys, tmp_path):
    """paper is not accepted under a 13 N m drive limit (its peak 13.39), so it has no spacing
    interval (NaN in the stored rows): `evaluate --json` prints null there, never NaN, which
    strict JSON parsers refuse."""
    f = tmp_path / "motor.toml"
    f.write_text("[acceptance]\ndrive_torque_peak_max_N_m = 13.0\n")
    assert main(["evaluate", "--design", "paper", "--json", "--config", str(f)]) == 0
    out = capsys.readouterr().out
    rec = json.loads(out, parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    assert rec["accepted"] is False
    assert rec["spacing_accepted_min_mm"] is None and rec["spacing_accepted_max_mm"] is None
    assert isinstance(rec["spacing_zero_speed_mm"], float)


def test_a_command_is_its_module_alone(tmp_path):
    """Every module of ``study.app.cli`` with ``add_arguments`` is a command (issue 29: a new
    command is one module): a module dropped into a copy of the package appears in ``--help``
    and runs, with no list to extend."""
    import shutil

    import study
    import study.app.cli as cli

    names = {m.__name__.rsplit(".", 1)[1] for m in cli.COMMANDS}
    assert "options" not in names and {"evaluate", "pareto", "spacing", "sheet"} <= names
    pkg = tmp_path / "study"
    shutil.copytree(Path(study.__file__).parent, pkg,
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    (pkg / "app" / "cli" / "hello.py").write_text(
        '"""``python -m study hello``."""\n\n\n'
        "def add_arguments(sub):\n"
        '    sub.add_parser("hello", help="say hello").set_defaults(func=run)\n\n\n'
        "def run(args):\n"
        '    print("hello from a new module")\n'
        "    return 0\n"
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    help_ = subprocess.run([sys.executable, "-m", "study", "--help"], capture_output=True, text=True, env=env,
                           cwd=tmp_path, timeout=300)  # fmt: skip
    assert help_.returncode == 0 and "say hello" in help_.stdout, help_.stderr
    ran = subprocess.run([sys.executable, "-m", "study", "hello"], capture_output=True, text=True, env=env,
                         cwd=tmp_path, timeout=300)  # fmt: skip
    assert ran.returncode == 0 and ran.stdout == "hello from a new module\n", ran.stderr
