"""Figures and the report (issue 5), on small data."""

import re

import matplotlib
import numpy as np
import pandas as pd
import pytest

from study import plots
from study.designs import named_design_deg, to_core
from study.metrics import evaluate
from study.report import build_report, single_design_report

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def ev():
    return evaluate(to_core(named_design_deg("paper-x")), samples=90)


def _nonempty(fig, path):
    fig.savefig(path)
    assert path.stat().st_size > 5_000


def test_design_figures_write_images(ev, tmp_path):
    plots.use_style()
    _nonempty(plots.locus(ev), tmp_path / "locus.png")
    _nonempty(plots.absolute_path(ev), tmp_path / "path.png")
    _nonempty(plots.cycle_diagram(ev), tmp_path / "cycle.png")
    _nonempty(plots.swing_angle(ev), tmp_path / "swing.png")
    for d in ("horizontal", "vertical"):
        _nonempty(plots.velocity_acceleration(ev, d), tmp_path / f"{d}.png")
    plots.animation(ev, tmp_path / "anim.gif", frames=4)
    assert (tmp_path / "anim.gif").stat().st_size > 1_000


def test_figures_accept_an_axes(ev):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    assert plots.swing_angle(ev, ax=ax) is fig


def test_unassemblable_design_says_so(tmp_path):
    x0 = evaluate(to_core(named_design_deg("x0")), samples=90)
    fig = plots.absolute_path(x0)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any("cannot be assembled" in t for t in texts)
    names = single_design_report(to_core(named_design_deg("x0")), tmp_path, "x0")
    assert all((tmp_path / n).stat().st_size > 1_000 for n in names.values())


@pytest.mark.slow
def test_report_builds_and_its_numbers_match_the_parquet(tiny_results, tmp_path):
    root = tiny_results
    path = build_report(root, tmp_path)
    text = path.read_text()
    fronts = pd.read_parquet(root / "pareto")
    m = re.search(r"Combined final fronts: (\d+) designs; (\d+) are better .*?; (\d+) meet", text)
    assert m, "summary line missing"
    assert int(m.group(1)) == len(fronts)
    assert int(m.group(2)) == int(fronts["dominates_paper"].sum())
    assert int(m.group(3)) == int(fronts["meets_all_goals"].sum())
    no_goal = "No design of the combined front meets all five goals" in text
    assert no_goal == (not fronts["meets_all_goals"].any())
    rec = pd.read_parquet(root / "recommended.parquet")
    assert rec["reason"].iloc[0] in text
    for name in re.findall(r"\(figures/([^)]+)\)", text):
        assert (tmp_path / "figures" / name).stat().st_size > 1_000, name
    assert "Sensitivity and tolerances" in text and "Reproduction of the paper" in text
    # the comparison table's recommended f1 is the stored one
    f1 = float(rec["f1"].iloc[0])
    row = next(line for line in text.splitlines() if line.startswith("| f1 |"))
    assert np.isclose(float(row.strip("|").split("|")[-1]), f1, rtol=1e-3, atol=1e-3)


def test_line_drawings_get_identical_vector_copies(tmp_path):
    """The path and the cycle diagram are also written as SVG, byte for byte the same when built
    twice (no dates, fixed ids): the output depends on the data, not on when it was made."""
    x = to_core(named_design_deg("paper-x"))
    a, b = tmp_path / "a", tmp_path / "b"
    single_design_report(x, a, "paper-x")
    single_design_report(x, b, "paper-x")
    for name in ("design_path.svg", "design_cycle.svg", "design_path.png", "design_swing.png"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
