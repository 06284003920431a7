"""Figures and the report (issue 5), on small data."""

import re

import numpy as np
import pandas as pd
import pytest

from study.documents.report import build_report, cycle_curves, single_design_report, stage_points
from study.figures import plots
from study.inputs.designs import named_design_deg
from study.model.metrics import evaluate
from study.model.units import to_core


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
    curves = cycle_curves(ev)
    _nonempty(plots.swing_angle(curves), tmp_path / "swing.png")
    for d in ("horizontal", "vertical"):
        _nonempty(plots.velocity_acceleration(curves, d), tmp_path / f"{d}.png")
    plots.animation(ev, tmp_path / "anim.gif", frames=4)
    assert (tmp_path / "anim.gif").stat().st_size > 1_000


def test_one_cycle_table(ev):
    """The report's cycle frame and the web figures draw the values of the one cycle table,
    ``study.model.records.cycle_columns`` (issue 18)."""
    from study.figures import web
    from study.model.records import cycle_columns

    cycle = cycle_columns(ev)
    assert list(cycle) == ["crank_deg", "X_P_mm", "Y_P_mm", "theta10_deg", "psi_deg", "vx_m_s", "vy_m_s",
                           "ax_m_s2", "ay_m_s2"]  # fmt: skip
    curves = cycle_curves(ev)
    assert list(curves.columns) == [*cycle, "assemblable"]
    for name, values in cycle.items():
        np.testing.assert_array_equal(curves[name].to_numpy(), values)
    assert web.swing_figure(ev)["data"][0]["y"] == web._list(cycle["psi_deg"], 3)
    drawn = [trace["y"] for trace in web.velocity_figure(ev)["data"]]
    assert drawn == [web._list(cycle[c], 4) for c in ("vx_m_s", "vy_m_s", "ax_m_s2", "ay_m_s2")]


def test_figures_accept_an_axes(ev):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    assert plots.swing_angle(cycle_curves(ev), ax=ax) is fig


def test_unassemblable_design_says_so(tmp_path):
    x0 = evaluate(to_core(named_design_deg("x0")), samples=90)
    fig = plots.absolute_path(x0)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any("cannot be assembled" in t for t in texts)
    names = single_design_report(to_core(named_design_deg("x0")), tmp_path, "x0")
    assert all((tmp_path / n).stat().st_size > 1_000 for n in names.values())


@pytest.mark.slow
def test_report_builds_and_its_numbers_match_the_parquet(tiny_results, tmp_path, cfg):
    root = tiny_results
    path = build_report(root, tmp_path, cfg)
    text = path.read_text()
    # it names the folder it read and the configuration, not a fixed `data/` (a user's DATA=results/)
    assert f"from the stored results in `{root.as_posix()}/` (configuration `{cfg.source}`)" in text
    front = pd.read_parquet(root / "front")  # the counts are the global front's, recomputed here
    union = pd.read_parquet(root / "archive")
    assert len(front) <= len(union)

    def count(label):
        row = next(line for line in text.splitlines() if line.startswith(f"| {label} |"))
        return int(row.strip("|").split("|")[1])

    assert count("designs") == len(front)
    assert count("better than paper-x in all five objectives") == int(front["dominates_paper"].sum())
    assert count("meeting all five goals") == int(front["meets_all_goals"].sum())
    # beating paper-x everywhere: counted in the everywhere front, each figure beside its spread
    every_front = pd.read_parquet(root / "everywhere_front")
    assert count("beating paper-x everywhere") == int(every_front["beats_paper_everywhere"].sum())
    assert "| paper study, 4 runs: median [min, max] |" in text
    rec = pd.read_parquet(root / "recommended.parquet")
    assert rec["reason"].iloc[0] in text
    for name in re.findall(r"\(figures/([^)]+)\)", text):
        assert (tmp_path / "figures" / name).stat().st_size > 1_000, name
    assert "Sensitivity and tolerances" in text and "Reproduction of the paper" in text
    # the kinetostatics section: paper-x's peak drive torque is the model's, the counts the front's
    assert "What it takes to drive it" in text
    row = next(line for line in text.splitlines() if line.startswith("| drive_torque_peak_N_m |"))
    assert float(row.strip("|").split("|")[1]) == pytest.approx(13.35, abs=0.01)
    row = next(line for line in text.splitlines() if line.startswith("| paper |"))
    assert int(row.strip("|").split("|")[4]) == int(front["beats_paper_everywhere"].sum())
    # the spacing section: the widest accepted interval is the stored fronts' own; no multi-spacing
    # study in this folder, so the report says how to run it and what the re-tuned designs serve
    assert (
        "## Spacing: the plant spacings a design serves" in text
        and "has not been run: `make spacing`" in text
    )
    grid = {
        r.split("|")[1].strip(): r.split("|")[3].strip() for r in text.splitlines() if "| re-tuned |" in r
    }
    assert set(grid) == {"paper-x", "recommended"}
    assert f"re-tuned for each spacing of the grid above, paper-x at {grid['paper-x']} mm;" in text
    fronts = [pd.read_parquet(root / "front"), pd.read_parquet(root / "engineering" / "front")]
    acc = pd.concat([f[f["accepted"]] for f in fronts])
    if len(acc):
        widest = (acc["spacing_accepted_max_mm"] - acc["spacing_accepted_min_mm"]).max()
        assert f"**Fixed**: {widest:.1f} mm" in text
    # the comparison table's recommended f1 is the stored one
    f1 = float(rec["f1"].iloc[0])
    row = next(line for line in text.splitlines() if line.startswith("| f1 |"))
    assert np.isclose(float(row.strip("|").split("|")[-1]), f1, rtol=1e-3, atol=1e-3)


def test_report_refuses_results_of_another_configuration(tiny_results, tmp_path, cfg):
    from study.errors import InputError
    from study.inputs.config import build_config

    other = build_config({**cfg.as_dict(), "mechanism": {"forward_speed_m_s": 0.4},
                          "spacing": {**cfg["spacing"], "range_mm": [300.0, 400.0]}})  # fmt: skip
    with pytest.raises(InputError, match="another configuration"):
        build_report(tiny_results, tmp_path, other)


def test_line_drawings_get_identical_vector_copies(tmp_path):
    """The path and the cycle diagram are also written as SVG, byte for byte the same when built
    twice (no dates, fixed ids): the output depends on the data, not on when it was made."""
    x = to_core(named_design_deg("paper-x"))
    a, b = tmp_path / "a", tmp_path / "b"
    single_design_report(x, a, "paper-x")
    single_design_report(x, b, "paper-x")
    for name in ("design_path.svg", "design_cycle.svg", "design_path.png", "design_swing.png"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_cycle_data_of_the_figures_agrees_with_the_metrics(ev):
    """The report layer hands the figures their data: the stage points are paper section 4's
    (c at 9 deg, a at 111 deg, b at 267 deg for paper-x at 90 samples: 4 deg steps), psi(c) = 0 by
    definition, and the velocity at a is the summary column's."""
    from study.model.records import columns

    where = stage_points(ev)
    crank = np.degrees(ev.kinematics.theta3[0])
    assert abs(crank[where["c, receiving"]] - 9) <= 2
    assert abs(crank[where["a, lowest"]] - 111) <= 2 and abs(crank[where["b, highest"]] - 267) <= 2
    assert abs(crank[where["planting starts"]] - 99) <= 2 and abs(crank[where["planting ends"]] - 117) <= 2
    curves = cycle_curves(ev)
    cols = columns(ev)
    i_a = where["a, lowest"]
    kin = ev.kinematics  # the curves are the model's samples, in the edge's units
    np.testing.assert_allclose(curves["vx_m_s"], kin.VX_P[0] / 1000, rtol=1e-12)
    np.testing.assert_allclose(curves["ay_m_s2"], kin.aP.imag[0] / 1000, rtol=1e-12)
    # the lowest point itself lies between samples (issue 9): its values are bracketed by the
    # samples on either side of the nearest one
    for curve, col in (("vx_m_s", "vx_at_lowest_m_s"), ("ay_m_s2", "ay_at_lowest_m_s2"),
                       ("psi_deg", "swing_at_lowest_deg")):  # fmt: skip
        near = curves[curve].iloc[[i_a - 1, i_a, i_a + 1]]
        assert near.min() - 1e-9 <= cols[col][0] <= near.max() + 1e-9, col
    assert list(ev.metrics["H"]) == [cols["height_mm"][0]]


def test_cycle_diagram_draws_one_panel_per_position(ev):
    where = stage_points(ev)
    fig = plots.cycle_diagram(ev, positions=where)
    drawn = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_title() for ax in drawn] == list(where)


def test_closest_to_goals_is_the_smallest_goal_attainment_of_the_accepted_designs():
    from types import SimpleNamespace

    from study.documents.sections.summary import closest_to_goals_lines

    front = pd.DataFrame(
        {
            "f1": [-50.0, -80.0, -10.0],
            "f2": [2.0, 0.5, -1.0],
            "f3": [5.0, 8.0, -5.0],
            "f4": [0.1, 0.2, -1.0],
            "f5": [0.3, 0.7, -1.0],
            "height_mm": [350.0, 380.0, 310.0],
            "accepted": [True, True, False],
        }  # fmt: skip
    )  # measures: max(-5, 2, 0.5, 0.1, 0.3) = 2.0; max(-8, 0.5, 0.8, 0.2, 0.7) = 0.8; not accepted
    res = SimpleNamespace(cfg={"hybrid": {"attainment_scales": [10.0, 1.0, 10.0, 1.0, 1.0]}},
                          studies={"engineering": SimpleNamespace(front=front)})  # fmt: skip
    line = closest_to_goals_lines(res)[0]
    assert ": 0.800, f = (-80.00, 0.50, 8.00, 0.20, 0.70), path height 380 mm." in line
    assert closest_to_goals_lines(SimpleNamespace(cfg={"hybrid": {}}, studies={})) == []


def _spread(values) -> str:
    """A median and range as the report prints them: ``median [min, max]``."""
    v = np.asarray(values, dtype=float)
    return f"{np.median(v):.4g} [{v.min():.4g}, {v.max():.4g}]"


@pytest.mark.slow
def test_the_study_in_numbers_gives_the_spread_over_the_runs_from_the_run_files(tiny_results, cfg):
    """Each figure of the opening table: the study's global set beside the median and range over
    its runs, each run's figure recomputed here from its own archive and everywhere/ files; the
    designs beating paper-x everywhere counted in the everywhere front, the others (and the
    hypervolume) in the global front."""
    from study.documents.report_data import load_results
    from study.documents.sections.summary import study_figures
    from study.search.indicators import hv_beyond_paper

    res = load_results(tiny_results, cfg)
    ideal = np.asarray(cfg["history"]["ideal"], dtype=float)
    for name, folder in (("paper", tiny_results), ("engineering", tiny_results / "engineering")):
        fig = study_figures(res.studies[name], res.f_paper, ideal).set_index("figure")
        archives = [pd.read_parquet(p) for p in sorted(folder.glob("archive/algorithm=*/seed=*/*.parquet"))]
        every = [pd.read_parquet(p) for p in sorted(folder.glob("everywhere/algorithm=*/seed=*/*.parquet"))]
        assert len(archives) == len(every) == 4  # nsga2, nsga3 x seeds 1, 2
        front = pd.read_parquet(folder / "front")
        every_front = pd.read_parquet(folder / "everywhere_front")

        n_every = lambda df: int(df["beats_paper_everywhere"].sum())  # noqa: E731
        want = {  # figure: the global set's value, each run's, the set it is counted in
            "designs": (len(front), [len(a) for a in archives], "global Pareto front"),
            "beating paper-x everywhere": (
                n_every(every_front), list(map(n_every, every)), "everywhere front"),
            "beating paper-x everywhere, among the global front's designs": (
                n_every(front), list(map(n_every, archives)), "global Pareto front"),
        }  # fmt: skip
        verdicts = {"better than paper-x in all five objectives": "dominates_paper",
                    "meeting all five goals": "meets_all_goals", "accepted": "accepted"}  # fmt: skip
        for label, col in verdicts.items():
            want[label] = (
                int(front[col].sum()),
                [int(a[col].sum()) for a in archives],
                "global Pareto front",
            )
        for label, (whole, runs, kind) in want.items():
            assert fig.loc[label, "global"] == str(whole), (name, label)
            assert fig.loc[label, "per run"] == _spread(runs), (name, label)
            assert fig.loc[label, "counted in"].startswith(kind), (name, label)
        hv = lambda df: hv_beyond_paper(df[["f1", "f2", "f3", "f4", "f5"]].to_numpy(), res.f_paper, ideal)  # noqa: E731
        assert float(fig.loc["hypervolume beyond paper-x [-]", "global"]) == pytest.approx(
            hv(front), abs=5e-5
        )
        assert fig.loc["hypervolume beyond paper-x [-]", "per run"] == " ".join(
            [f"{np.median([hv(a) for a in archives]):.4f}", f"[{min(map(hv, archives)):.4f},",
             f"{max(map(hv, archives)):.4f}]"]
        )  # fmt: skip


def test_beating_paper_x_everywhere_is_counted_in_the_everywhere_front_not_the_global_one():
    """A global front without a design beating paper-x everywhere, an everywhere front with three:
    the opening table says 3 (everywhere front) and 0 among the global front's designs; a run
    whose files are empty counts 0 in the spread."""
    from study.documents.report_data import StudyResults
    from study.documents.sections.summary import study_figures

    def rows(n, every, run=("nsga2", 1)):
        f = np.arange(5 * n, dtype=float).reshape(n, 5) - 50.0
        df = pd.DataFrame(f, columns=["f1", "f2", "f3", "f4", "f5"])
        return df.assign(dominates_paper=True, meets_all_goals=False, accepted=every,
                         beats_paper_everywhere=every, algorithm=run[0], seed=run[1])  # fmt: skip

    archives = pd.concat([rows(4, False), rows(2, False, ("nsga2", 2))], ignore_index=True)
    st = StudyResults(
        name="engineering", front=rows(5, False), summary={},
        runs=pd.DataFrame({"algorithm": ["nsga2", "nsga2", "nsga3"], "seed": [1, 2, 1]}),
        history=pd.DataFrame(), archives=archives,
        everywhere=pd.concat([rows(3, True), rows(1, True, ("nsga2", 2))], ignore_index=True),
        everywhere_front=rows(3, True),
    )  # fmt: skip
    fig = study_figures(st, np.zeros(5), np.full(5, -100.0)).set_index("figure")
    assert fig.loc["beating paper-x everywhere", "global"] == "3"
    assert fig.loc["beating paper-x everywhere", "per run"] == "1 [0, 3]"  # runs: 3, 1, none
    assert fig.loc["beating paper-x everywhere, among the global front's designs", "global"] == "0"
    assert fig.loc["designs", "per run"] == "2 [0, 4]"
    assert fig.loc["beating paper-x everywhere", "counted in"] == (
        "everywhere front; per run: its everywhere/ file"
    )


@pytest.mark.slow
def test_the_pareto_summary_line_names_the_set_of_each_count(tiny_results, monkeypatch, capsys):
    """`python -m study pareto`'s summary: the global front's counts and the everywhere front's
    designs, each with its set, read from the result files (the campaign itself stubbed out)."""
    import argparse

    from conftest import TINY

    from study.app.cli import pareto

    monkeypatch.setattr("study.experiments.campaign.run_campaign", lambda *a, **k: [])
    args = argparse.Namespace(config=str(TINY), data=str(tiny_results), scheduler=None, workers=1,
                              no_progress=True)  # fmt: skip
    assert pareto.run(args) == 0
    out = capsys.readouterr().out
    for folder, name in ((tiny_results, "paper"), (tiny_results / "engineering", "engineering")):
        front, every = pd.read_parquet(folder / "front"), pd.read_parquet(folder / "everywhere_front")
        assert (
            f"{name} study: global Pareto front (non-dominated union of 4 runs' archives):"
            f" {len(front)} designs, {int(front['dominates_paper'].sum())} dominate paper-x,"
            f" {int(front['meets_all_goals'].sum())} meet all five goals; everywhere front"
            f" (non-dominated union of the runs' designs beating paper-x everywhere): {len(every)} designs"
        ) in out
