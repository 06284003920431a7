"""The algorithm comparison (study.experiments.compare, `study compare`): budgets, statistics, a run."""

import re

import numpy as np
import pandas as pd
import pytest
from checkout_tools import tool
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import mannwhitneyu

from study.app.cli import main
from study.errors import InputError
from study.experiments.compare import (
    CompareSettings,
    default_settings,
    run_compare,
    run_one,
    settings_from,
)
from study.experiments.compare_stats import a12, statistics
from study.experiments.compare_time import OWN_COST_S, expected_seconds
from study.inputs.config import COMPARE_ALGORITHMS, COMPARE_ENGINEERING_ONLY, load_config, validate_compare


def spent(cfg, algorithm, h, a):
    from study.search.hybrid import extra_evaluations
    from study.search.phases import hybrid_directions

    extra = extra_evaluations(cfg, h)
    return len(hybrid_directions(cfg)) * h["pop_size"] * h["n_gen"] + a["pop_size"] * a["n_gen"] + extra


def test_the_study_budget_leaves_the_default_method_as_it_is():
    # data/study.toml: 15 directions x 40 x 150 + 100 x 250 = 115,000 (NSGA-II) and
    # + 145 x 250 = 126,250 (NSGA-III), the budgets issue 12 quotes
    cfg = load_config()
    for algorithm, budget in (("nsga2", 115_000), ("nsga3", 126_250)):
        h, a = default_settings(cfg, algorithm, budget)
        assert h["n_gen"] == cfg["hybrid"]["n_gen"] and a["n_gen"] == cfg[algorithm]["n_gen"]
        assert spent(cfg, algorithm, h, a) == budget


def test_the_engineering_study_budget_keeps_its_extra_de_phases():
    # data/study.toml: + 5 x 40 x 600 (everywhere) + 3 x 40 x 600 (attainment) = 192,000
    eng = load_config().for_study("engineering")
    for algorithm, budget in (("nsga2", 307_000), ("nsga3", 318_250)):
        h, a = default_settings(eng, algorithm, budget)
        for key in ("n_gen", "everywhere_n_gen", "attainment_n_gen"):
            assert h[key] == eng["hybrid"][key]
        assert a["n_gen"] == eng[algorithm]["n_gen"] and spent(eng, algorithm, h, a) == budget
        h, a = default_settings(eng, algorithm, 60_000)  # each phase keeps its share
        assert 60_000 <= spent(eng, algorithm, h, a) < 60_000 + a["pop_size"] + 15 * h["pop_size"]
        for key in ("everywhere_n_gen", "attainment_n_gen"):
            assert h[key] / eng["hybrid"][key] == pytest.approx(60_000 / budget, rel=0.05)


@pytest.mark.parametrize("budget", [20_000, 30_001, 57_777])
def test_a_smaller_budget_keeps_the_split_and_is_spent_within_one_generation(budget):
    cfg = load_config()
    for algorithm in ("nsga2", "nsga3"):
        h, a = default_settings(cfg, algorithm, budget)
        assert budget <= spent(cfg, algorithm, h, a) < budget + a["pop_size"]
        share = h["n_gen"] / cfg["hybrid"]["n_gen"]
        assert share == pytest.approx(budget / spent(cfg, algorithm, cfg["hybrid"], cfg[algorithm]), rel=0.05)


def test_a12_reference_values():
    # counted by hand: 6 of 8 pairs greater, one tie -> 6.5 / 8
    assert a12([1, 2, 3, 4], [0, 2]) == pytest.approx(0.8125)
    assert a12([1, 2, 3], [2, 2, 2]) == pytest.approx(0.5)
    assert a12([5, 6], [1, 2]) == 1.0
    assert a12([1, 2], [5, 6]) == 0.0
    # x = 1: nothing; x = 2 (twice): two ties each; x = 3: above 2, 2 -> (2 + 4 / 2) / 12
    assert a12([1, 2, 2, 3], [2, 2, 4]) == pytest.approx(4 / 12)
    assert np.isnan(a12([], [1.0]))


samples = st.lists(st.integers(0, 6).map(float), min_size=1, max_size=8)


@settings(max_examples=50, deadline=None)
@given(samples, samples)
def test_a12_is_mann_whitney_u_over_mn(x, y):
    u = mannwhitneyu(x, y, alternative="two-sided").statistic
    assert a12(x, y) == pytest.approx(u / (len(x) * len(y)))
    assert a12(x, y) + a12(y, x) == pytest.approx(1.0)


def test_statistics_medians_quartiles_and_effects():
    runs = pd.DataFrame(
        {
            "study": "paper",
            "algorithm": ["default-nsga2"] * 5 + ["default-nsga3"] * 5 + ["lib-nsga2"] * 5,
            "seed": list(range(5)) * 3,
            "hv_beyond_paper": [5, 6, 7, 8, 9] + [1, 2, 3, 4, 50] + [0, 0, 0, 1, 2],
            "hv_beyond_goals": 0.0,
            "igd_plus": 1.0,
        }
    )
    s = statistics(runs).set_index(["algorithm", "indicator"])
    d2 = s.loc[("default-nsga2", "hv_beyond_paper")]
    assert (d2["median"], d2["q25"], d2["q75"], d2["iqr"]) == (7, 6, 8, 2)
    lib = s.loc[("lib-nsga2", "hv_beyond_paper")]
    assert lib["a_vs_default_nsga2"] == 0.0  # every default run above every library run
    assert lib["p_vs_default_nsga2"] < 0.05
    assert np.isnan(d2["p_vs_default_nsga2"])  # not against itself
    assert s.loc[("lib-nsga2", "igd_plus"), "p_vs_default_nsga3"] == 1.0  # all equal


@pytest.mark.parametrize(
    "table, bad",
    [
        ({"budget": 0}, "budget"),
        ({"seeds": [1, 1]}, "seeds"),
        ({"algorithms": ["lib-nothing"]}, "lib-nothing"),
        ({"budgets": {"lib-smsemoa": -5}}, "lib-smsemoa"),
        ({"studies": ["other"]}, "studies"),
        ({"colour": 3}, "colour"),
    ],
)
def test_bad_compare_settings_are_named(table, bad):
    with pytest.raises(InputError, match=bad):
        validate_compare(table)


def test_bad_compare_settings_in_a_file_stop_the_cli(tmp_path, capsys):
    from tests.conftest import TINY

    path = tmp_path / "study.toml"
    path.write_text(TINY.read_text() + "\n[compare]\nbudget = -3\n")
    assert main(["compare", "--config", str(path), "--data", str(tmp_path)]) == 2
    assert "[compare] budget = -3" in capsys.readouterr().err
    assert main(["compare", "--config", str(TINY), "--data", str(tmp_path), "--budget", "0"]) == 2
    assert not (tmp_path / "compare" / "runs.parquet").exists()


def test_settings_come_from_the_configuration(cfg):
    c = cfg.replace(compare={"seeds": [3, 4], "budget": 500, "budgets": {"lib-smsemoa": 200}})
    s = settings_from(c, budget=600)
    assert s.seeds == (3, 4) and s.budget == 600 and s.budget_of("lib-smsemoa") == 200
    assert s.studies == ("paper",) or "engineering" in s.studies


@pytest.mark.parametrize("algorithm", ["lib-nsga2", "default-nsga3", "goal-attainment"])
def test_same_seed_same_run(cfg, algorithm):
    s = CompareSettings(seeds=(1,), budget=200, every=1, goal_attainment_maxiter=2)
    a, b = (run_one(cfg, "paper", algorithm, 3, s) for _ in range(2))
    np.random.seed(99)  # noqa: NPY002  (the global state must not matter)
    c = run_one(cfg, "paper", algorithm, 3, s)
    for r in (b, c):
        assert r.evaluations == a.evaluations
        np.testing.assert_array_equal(r.archive_F, a.archive_F)


def test_goal_attainment_counts_each_design_once(cfg):
    from study.model.kernel import evaluate_fg
    from study.search.baseline import goal_attainment

    seen = []

    def evaluate(x):
        seen.append(x.tobytes())
        return evaluate_fg(x, cfg.mechanism, cfg.goals, cfg.samples)

    res = goal_attainment(maxiter=3, samples=cfg.samples, evaluate=evaluate)
    assert len(seen) == len(set(seen)) == sum(r["evaluations"] for r in res)


@pytest.mark.slow
def test_a_small_comparison(cfg, tmp_path):
    s = CompareSettings(
        seeds=(1, 2), budget=300, every=1, goal_attainment_maxiter=2,
        budgets={"lib-smsemoa": 150, "opt-tpe": 60},
    )  # fmt: skip
    meta = run_compare(cfg, tmp_path, s, workers=2, progress=False)
    runs = pd.read_parquet(tmp_path / "compare" / "runs.parquet")
    assert set(runs["algorithm"]) == set(COMPARE_ALGORITHMS) - set(COMPARE_ENGINEERING_ONLY)
    expected = ["study", "algorithm", "seed", "evaluations", "hv_beyond_paper", "hv_beyond_goals", "igd_plus"]
    expected += ["n_dominating_paper", "n_meeting_all_goals", "n_accepted", "n_beats_paper_everywhere"]
    assert set(expected) <= set(runs)
    assert runs.groupby("algorithm").size().drop("goal-attainment").eq(2).all()
    assert runs.loc[runs["algorithm"] == "goal-attainment", "seed"].tolist() == [0, 1, 2]  # x0, 2 random
    budgeted = runs[runs["algorithm"] != "goal-attainment"]
    assert (budgeted["evaluations"] >= budgeted["budget"]).all()
    assert runs[["hv_beyond_paper", "hv_beyond_goals"]].stack().between(0, 1).all()
    hist = pd.read_parquet(tmp_path / "compare" / "history.parquet")
    for _, g in hist.groupby(["algorithm", "seed"]):
        assert (np.diff(g.sort_values("evaluations")["hv_beyond_paper"]) >= -1e-12).all()
    archive = pd.read_parquet(tmp_path / "compare" / "archive")
    assert len(archive) == runs["archive_size"].sum()
    summary = pd.read_parquet(tmp_path / "compare" / "summary.parquet")
    assert {"median", "iqr", "a_vs_default_nsga2", "p_vs_default_nsga3"} <= set(summary)
    assert meta["settings"]["budget"] == 300
    # an independent recomputation of the p-values, Holm's adjustment and A12 (tools/) agrees
    assert tool("recheck_compare").main(tmp_path / "compare") == 0

    from study.documents.sections.compare import section

    lines = section(None, tmp_path / "figures", tmp_path)
    text = "\n".join(lines)
    assert "| lib-agemoea2 |" in text and "(tmp_path / 'figures')" not in text
    assert (tmp_path / "figures" / "compare_hv_paper.png").stat().st_size > 0
    for name in ("compare_anytime_paper.png", "compare_eaf_paper.png", "compare_eafdiff_paper.png"):
        assert (tmp_path / "figures" / name).stat().st_size > 0 and f"({name})" not in text
        assert f"figures/{name}" in text
    assert "p_Holm" in text and "| abl-no-de |" in text


def test_a_default_run_records_its_archive_over_both_phases(cfg):
    from study.experiments.compare import de_phase_end

    s = CompareSettings(seeds=(1,), budget=400, every=1)
    r = run_one(cfg, "paper", "default-nsga2", 2, s)
    h = r.history
    phases = h["phase"].tolist()
    assert phases[0] == "de" and phases[-1] == "nsga" and phases == sorted(phases)  # "de" < "nsga"
    assert h.loc[h["phase"] == "de", "evaluations"].iloc[-1] == r.de_evaluations
    assert (np.diff(h["evaluations"]) >= 0).all()
    for col in ("hv_beyond_paper", "hv_beyond_goals", "n_dominating_paper", "n_meeting_all_goals"):
        assert (np.diff(h[col].to_numpy(dtype=float)) >= -1e-12).all(), col  # the archive never loses
    assert de_phase_end(h, r.de_evaluations) == h.loc[h["phase"] == "de", "hv_beyond_paper"].iloc[-1]


def test_a_study_table_replaces_the_budget_and_the_split():
    """data/study.toml: the paper study at 60,000 with the DE phase at 0.6, the engineering study
    at its own run budget and split; an algorithm's own cap wins; --budget is one for all."""
    cfg = load_config()
    s = settings_from(cfg)
    assert (s.budget_of("lib-nsga2", "paper"), s.de_share_of("paper")) == (60_000, 0.6)
    assert (s.budget_of("lib-nsga2", "engineering"), s.de_share_of("engineering")) == (318_250, None)
    assert s.budget_of("lib-smsemoa", "engineering") == 6_000
    h, a = default_settings(
        cfg.for_study("engineering"), "nsga3", s.budget_of("default-nsga3", "engineering")
    )
    assert (h["n_gen"], a["n_gen"]) == (cfg["hybrid"]["n_gen"], cfg["nsga3"]["n_gen"])  # as in the campaign
    one = settings_from(cfg, budget=3_000)
    assert one.budget_of("lib-nsga2", "engineering") == one.budget_of("lib-nsga2", "paper") == 3_000
    for bad, needle in (({"engineering": {"budget": 0}}, "[compare.engineering] budget = 0"),
                        ({"engineering": {"seeds": [1, 1]}}, "[compare.engineering] seeds = [1, 1]"),
                        ({"engineering": {"colour": 1}}, "unknown key [compare.engineering] colour"),
                        ({"paper": {"de_share": 1.5}}, "[compare.paper] de_share = 1.5")):  # fmt: skip
        with pytest.raises(InputError, match=re.escape(needle)):
            validate_compare(bad)


# ---------------------------------------------------------------- issue 30: statistics


def test_holm_against_a_hand_computed_example():
    from study.experiments.compare_stats import holm

    # sorted 0.005, 0.01, 0.03, 0.04 (m = 4): 4 x 0.005 = 0.02, 3 x 0.01 = 0.03, 2 x 0.03 = 0.06,
    # 1 x 0.04 = 0.04 -> running maximum 0.02, 0.03, 0.06, 0.06; back in the given order
    np.testing.assert_allclose(holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02])
    # NaN is not counted in m and stays NaN; the cap at 1
    out = holm([0.2, np.nan, 0.5])
    np.testing.assert_allclose(out[[0, 2]], [0.4, 0.5])
    assert np.isnan(out[1])
    np.testing.assert_allclose(holm([0.6, 0.7]), [1.0, 1.0])
    with pytest.raises(InputError, match="1.5"):
        holm([0.1, 1.5])


def test_holm_agrees_with_statsmodels_where_installed():
    multipletests = pytest.importorskip("statsmodels.stats.multitest").multipletests
    p = np.random.default_rng(4).random(12) ** 3
    from study.experiments.compare_stats import holm

    np.testing.assert_allclose(holm(p), multipletests(p, method="holm")[1])


def _runs(values: dict, indicator="hv_beyond_paper", study="paper"):
    rows = [
        {"study": study, "algorithm": a, "seed": k, indicator: v}
        for a, vs in values.items()
        for k, v in enumerate(vs)
    ]
    return pd.DataFrame(rows)


def test_pairwise_raw_p_is_scipys_and_holm_runs_over_the_pairs_of_a_study():
    from study.experiments.compare_stats import holm, pairwise

    rng = np.random.default_rng(7)
    values = {
        "default-nsga2": rng.random(9) + 0.5,
        "default-nsga3": rng.random(9) + 0.4,
        "lib-nsga2": 0.4 * rng.random(9),  # every value below every default-nsga2 one
        "opt-tpe": rng.random(9) + 0.45,
    }
    runs = pd.concat([_runs(values), _runs(values, study="engineering")], ignore_index=True)
    pairs = pairwise(runs, ("default-nsga2", "default-nsga3"), ["hv_beyond_paper"])
    paper = pairs[pairs["study"] == "paper"]
    assert len(paper) == 6  # 2 defaults x 3 others
    for _, r in paper.iterrows():
        expected = mannwhitneyu(values[r["default"]], values[r["other"]], alternative="two-sided").pvalue
        assert r["p"] == pytest.approx(expected)
    np.testing.assert_allclose(paper["p_holm"], holm(paper["p"]))  # one family per study
    assert (paper["p_holm"] >= paper["p"]).all()
    strong = paper[(paper["default"] == "default-nsga2") & (paper["other"] == "lib-nsga2")].iloc[0]
    assert strong["verdict"] == "better" and strong["a12"] == 1.0


def test_verdicts_follow_the_direction_of_better():
    from study.experiments.compare_stats import BETTER, pairwise

    assert BETTER["igd_plus"] == "smaller" and BETTER["hv_beyond_paper"] == "larger"
    low, high = list(np.linspace(0.0, 0.1, 8)), list(np.linspace(0.5, 0.6, 8))
    runs = _runs({"default-nsga2": low, "lib-nsga2": high, "lib-nsga3": low}, indicator="igd_plus")
    p = pairwise(runs, ("default-nsga2",), ["igd_plus"]).set_index("other")
    assert p.loc["lib-nsga2", "verdict"] == "better"  # the default's IGD+ is smaller
    assert p.loc["lib-nsga2", "a12_better"] == 1.0 and p.loc["lib-nsga2", "a12"] == 0.0
    assert p.loc["lib-nsga3", "verdict"] == "no significant difference"
    runs = _runs({"default-nsga2": low, "lib-nsga2": high})
    assert pairwise(runs, ("default-nsga2",), ["hv_beyond_paper"])["verdict"].iloc[0] == "worse"


def test_a_run_without_a_value_counts_as_the_worst():
    from study.experiments.compare_stats import pairwise

    runs = _runs({"default-nsga2": [0.1] * 8, "lib-nsga2": [np.nan] * 8}, indicator="closest_to_goals")
    r = pairwise(runs, ("default-nsga2",), ["closest_to_goals"]).iloc[0]
    assert r["verdict"] == "better" and r["n_other"] == 8


def test_the_union_nadir_is_the_worst_of_the_union_front_moved_out_and_capped():
    from study.experiments.compare_stats import hv_beyond_reference, union_nadir

    a = np.array([[0.0, 1, 1, 1, 1], [1, 0, 1, 1, 1]])
    b = np.array([[2.0, 2, 2, 2, 2], [1, 1, 0, 1, 500]])  # the first is dominated
    ideal = np.full(5, -1.0)
    # nadir of the front 1, 1, 1, 1, 500; 10 % of nadir - ideal further out; capped at 60
    ref = union_nadir([a, b], ideal, cap=[9, 9, 9, 9, 60])
    np.testing.assert_allclose(ref, [1.2, 1.2, 1.2, 1.2, 60])
    # every design of the union's front within the cap has volume, the nadir's makers too
    for design in a:
        assert hv_beyond_reference(design[None, :], ref, ideal) > 0
    assert hv_beyond_reference(b[1:], ref, ideal) == 0  # f5 = 500 beyond the cap
    assert hv_beyond_reference(np.empty((0, 5)), ref, ideal) == 0
    assert hv_beyond_reference(a, ref, ideal) > hv_beyond_reference(a[:1], ref, ideal)


# ---------------------------------------------------------------- issue 30: attainment functions


def _moocore_eafdiff_example():
    # moocore.eafdiff's documented example (its docstring): A1 and A2, three sets each
    A1 = np.array([[3, 2, 1], [2, 3, 1], [2.5, 1, 2], [1, 2, 2], [1, 2, 3]], dtype=float)
    A2 = np.array([[4, 2.5, 1], [3, 3, 1], [2.5, 3.5, 1], [3, 3, 2], [2.5, 3.5, 2], [2, 1, 3]], dtype=float)
    expected = np.array([
        [2.0, 1.0, 2.5, 2.0, -1.0], [1.0, 2.0, 2.0, np.inf, 2.0], [2.5, 1.0, np.inf, 2.0, 0.0],
        [2.0, 2.0, 3.0, 3.0, 1.0], [2.0, 3.5, 2.5, np.inf, 2.0], [2.0, 3.0, 3.0, 3.5, 2.0],
        [3.0, 2.5, 4.0, 3.0, 2.0], [3.0, 2.0, np.inf, 2.5, 2.0], [4.0, 2.5, np.inf, 3.0, 1.0],
    ])  # fmt: skip
    return A1, A2, expected


def test_eaf_difference_of_two_known_point_sets_is_moocores_documented_example():
    from study.experiments.compare_stats import eaf_difference

    A1, A2, expected = _moocore_eafdiff_example()
    raw = eaf_difference(A1[:, :2], A1[:, 2], A2[:, :2], A2[:, 2], n_runs=1)
    np.testing.assert_array_equal(raw, expected)
    shared = eaf_difference(A1[:, :2], A1[:, 2] + 10, A2[:, :2], A2[:, 2], n_runs=3)  # renumbered
    np.testing.assert_allclose(shared[:, -1], expected[:, -1] / 3)


def test_eaf_difference_where_every_run_attains_one_point():
    """Where every run of both algorithms attains only the box's ideal corner on a pair of
    objectives (the 21-seed comparison's f1-f3 face: its report stopped there, moocore failing to
    shape its answer), the difference is one rectangle from the corner, its runs of a minus runs
    of b over n_runs, as moocore gives it for two sets that differ (its documented example)."""
    from study.experiments.compare_stats import eaf_difference

    corner, sets = np.full((21, 2), -100.0), np.arange(21)
    same = eaf_difference(corner, sets, corner.copy(), sets, n_runs=21)
    np.testing.assert_array_equal(same, [[-100.0, -100.0, np.inf, np.inf, 0.0]])
    fewer = eaf_difference(corner, sets, corner[:20], sets[:20], n_runs=21)
    np.testing.assert_allclose(fewer, [[-100.0, -100.0, np.inf, np.inf, 1 / 21]])
    A1, _, _ = _moocore_eafdiff_example()  # two sets that differ nowhere: zero everywhere
    assert not eaf_difference(A1[:, :2], A1[:, 2], A1[:, :2], A1[:, 2], n_runs=3)[:, -1].any()


def test_median_attainment_surface_is_moocores_documented_example():
    import moocore

    from study.experiments.compare_stats import attainment_surface

    x = moocore.get_dataset("input1.dat")  # 10 sets; moocore.eaf's documented 50 % rows
    med = attainment_surface(x[:, :-1], x[:, -1], n_runs=10, percentile=50)
    np.testing.assert_allclose(med[:3], [[0.53173087, 9.73244829], [0.62230271, 9.02211752],
                                         [0.79293574, 8.89066343]], rtol=1e-7)  # fmt: skip
    assert len(med) == 15
    # runs without a point in the box count: 10 sets of 20 runs, the median needs 10 of them
    np.testing.assert_allclose(
        attainment_surface(x[:, :-1], x[:, -1], n_runs=20),
        moocore.eaf(x[:, :-1], x[:, -1], percentiles=[100])[:, :-1],
    )


def test_pair_sets_keep_each_runs_front_in_the_box_face():
    from study.experiments.compare_stats import pair_sets

    F = np.array([[-1.0, 0, -2, 0, 0], [-2.0, 0, -1, 0, 0], [-0.5, 0, -0.5, 0, 0], [5.0, 0, -3, 0, 0]])
    pts, sets = pair_sets([F, F[:1]], (0, 2), reference=np.zeros(5), ideal=np.full(5, -1.5))
    # the third is dominated, the fourth outside the box; f1 = -2 clipped at the ideal -1.5
    np.testing.assert_array_equal(pts, [[-1.0, -2.0 + 0.5], [-1.5, -1.0], [-1.0, -1.5]])
    np.testing.assert_array_equal(sets, [1, 1, 2])


def test_anytime_curves_median_and_quartiles_over_seeds():
    from study.experiments.compare_stats import anytime

    hv = [0.1, 0.2, 0.3, 0.4, 0.5, 0.9]
    h = pd.DataFrame({"study": "paper", "algorithm": "a", "seed": [1, 1, 2, 2, 3, 3],
                      "evaluations": [10, 100] * 3, "hv_beyond_paper": hv})  # fmt: skip
    c = anytime(h, n_points=11)
    last = c.iloc[-1]
    assert (last["evaluations"], last["median"], last["runs"]) == (100, 0.4, 3)
    assert last["q25"] == pytest.approx(0.3) and last["q75"] == pytest.approx(0.65)
    assert c.iloc[0]["median"] == 0.0  # before the first record


# ---------------------------------------------------------------- issue 30: peers and ablation

#: one generation (or trial) of each new algorithm on the tiny configuration: what a run may
#: spend beyond its budget (pymoo and jMetalPy stop after the generation that reaches it)
ONE_GENERATION = {"opt-nsga2": 0, "opt-tpe": 0, "jmetal-nsga2": 100, "lib-moead": 5, "lib-rvea": 5,
                  "lib-spea2": 100, "abl-no-de": 12, "abl-no-refpoints": 12, "abl-no-compress": 12,
                  "default-nsga2-tpe-budget": 10 + 12 + 12}  # fmt: skip


@pytest.mark.parametrize(
    "study, algorithm",
    [("paper", a) for a in ONE_GENERATION]
    + [("engineering", a) for a in ("abl-no-everywhere", "abl-no-attainment", "abl-random-start")],
)
def test_each_new_algorithm_spends_its_budget_and_keeps_its_archive(cfg, study, algorithm):
    from study.search.problem import make_problem, nondominated

    s = CompareSettings(seeds=(1,), budget=150, every=1, budgets={"opt-tpe": 30})
    r = run_one(cfg, study, algorithm, 2, s)
    budget = s.budget_of(algorithm, study)
    assert r.budget == budget
    assert budget <= r.evaluations <= budget + ONE_GENERATION.get(algorithm, 12)
    # recorded to the end (the default method every [history] every = 2 generations of 12)
    assert r.evaluations - 24 <= r.history["evaluations"].iloc[-1] <= r.evaluations
    if study == "paper":  # the tiny engineering study finds no feasible design in 150 evaluations
        assert len(r.archive_F) > 0
        F, G = make_problem(study_config_of(cfg, study)).evaluate_fg(r.archive_X)
        np.testing.assert_allclose(F, r.archive_F)  # the archive's designs, evaluated again
        assert (G <= 0).all() and nondominated(F).all()


def test_a_run_that_pymoos_age_moea_ii_stops_keeps_its_archive_and_says_why(cfg, monkeypatch):
    """pymoo 0.6.2's AGE-MOEA-II survival can divide by zero on a degenerate front (upstream
    issue 751; it stopped an engineering comparison at seed 6): the run ends there with its
    archive so far and a note that names the cause and the evaluations spent; any other
    algorithm's ZeroDivisionError is not taken for it."""
    import pymoo.optimize

    from study.search.problem import nondominated

    real = pymoo.optimize.minimize

    def stopped(problem, algorithm, termination, **kwargs):  # AGE-MOEA-II's crash after 2 generations
        real(problem, algorithm, ("n_gen", 2), **kwargs)
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(pymoo.optimize, "minimize", stopped)
    s = CompareSettings(seeds=(1,), budget=1000, every=1)
    r = run_one(cfg, "paper", "lib-agemoea2", 2, s)
    assert 0 < r.evaluations < 1000 and len(r.archive_F) > 0 and nondominated(r.archive_F).all()
    assert r.note == (f"stopped by pymoo's AGE-MOEA-II survival (ZeroDivisionError, pymoo issue 751)"
                      f" after {r.evaluations} of 1000 evaluations")  # fmt: skip
    with pytest.raises(ZeroDivisionError):
        run_one(cfg, "paper", "lib-nsga2", 2, s)


def study_config_of(cfg, study):
    from study.experiments.compare import study_config

    return study_config(cfg, study)


def test_ablation_variants_are_configurations_of_the_default(cfg):
    from study.experiments.compare import ablation_config

    eng = cfg.for_study("engineering").replace(
        hybrid={**cfg["hybrid"], "everywhere_n_gen": 3, "attainment_n_gen": 3, "attainment_populations": 1,
                "attainment_scales": [10.0, 1.0, 10.0, 1.0, 1.0], "start_from_archive": True}
    ).for_study("engineering")  # fmt: skip
    assert ablation_config(eng, "default-nsga2") is eng
    changed = {
        "abl-no-refpoints": ("nsga2", "variant", "plain"),
        "abl-no-everywhere": ("hybrid", "everywhere_n_gen", 0),
        "abl-no-attainment": ("hybrid", "attainment_n_gen", 0),
        "abl-random-start": ("hybrid", "start_from_archive", False),
    }
    for algorithm, (section, key, value) in changed.items():
        a = ablation_config(eng, algorithm)
        assert a.study == "engineering" and a[section][key] == value
        others = {s: dict(a[s]) for s in a if s != section}
        assert others == {s: dict(eng[s]) for s in eng if s != section}, algorithm
    assert ablation_config(eng, "abl-no-compress").compress is None and eng.compress is not None
    no_de = ablation_config(eng, "abl-no-de")["hybrid"]
    assert no_de["everywhere_n_gen"] == no_de["attainment_n_gen"] == 0
    r = run_one(eng, "engineering", "abl-no-de", 1, CompareSettings(seeds=(1,), budget=60, every=1))
    assert r.de_evaluations == 0 and 60 <= r.evaluations < 72  # R-NSGA-II alone on the budget


def test_an_optuna_trial_with_a_failed_constraint_is_an_infeasible_evaluation(cfg):
    pytest.importorskip("optuna")
    from study.experiments.compare_peers import run_peer

    ideal = np.asarray(cfg["history"]["ideal"], dtype=float)
    problem, rows, note, study = run_peer(cfg, "opt-tpe", 5, 40, 1, ideal)
    trials = study.trials
    assert len(trials) == problem.n_evals == 40 and {t.state.name for t in trials} == {"COMPLETE"}
    infeasible = [t for t in trials if any(v > 0 for v in t.constraints.values())]
    assert 0 < len(infeasible) < len(trials) and f"{len(infeasible)} infeasible" in note
    archived = {tuple(x) for x in problem.archive.X}
    for t in infeasible:  # told with its values, never in the archive
        assert len(t.values) == 5 and tuple(t.params[f"x{k}"] for k in range(14)) not in archived


def test_optuna_nsga2_with_its_parents_kept_asks_what_optunas_own_asks(cfg):
    """The kept parents (``compare_peers._parents_kept``) only save Optuna's lookups: over twenty
    generations of 50 the sampler asks for the same designs in the same order as Optuna's own,
    and Optuna's lookup runs once per generation instead of once per trial."""
    optuna = pytest.importorskip("optuna")
    from study.experiments.compare_peers import _parents_kept, _Recorder, _run_optuna
    from study.search.problem import make_problem

    asked, lookups = [], []
    for keep in (False, True):
        problem = make_problem(cfg)
        sampler = optuna.samplers.NSGAIISampler(population_size=50, seed=3)
        own = sampler.get_parent_population
        calls = []
        sampler.get_parent_population = lambda study, generation, calls=calls, own=own: (
            calls.append(generation) or own(study, generation)
        )
        recorder = _Recorder(problem, np.asarray(cfg["history"]["ideal"], dtype=float), 10**9)
        study = _run_optuna(problem, _parents_kept(sampler) if keep else sampler, 1000, 50, recorder)
        asked.append(np.array([[t.params[f"x{k}"] for k in range(14)] for t in study.trials]))
        lookups.append(calls)
    assert asked[0].shape == (1000, 14)
    np.testing.assert_array_equal(asked[0], asked[1])
    assert len(lookups[0]) >= 1000 - 50  # Optuna's own: once per trial after the first generation
    assert sorted(lookups[1]) == sorted(set(lookups[0]))  # kept: once per generation


# jmetal-nsga2 over 120 evaluations: two generations of 100, the second drawn by its operators
# (with their own unseeded generators, as jMetalPy makes them, two runs of one seed differed there)
@pytest.mark.parametrize("algorithm", ["opt-nsga2", "opt-tpe", "jmetal-nsga2"])
def test_a_peer_is_deterministic_in_its_seed(cfg, algorithm):
    s = CompareSettings(seeds=(1,), budget=120, every=1)
    a = run_one(cfg, "paper", algorithm, 4, s)
    np.random.seed(3)  # noqa: NPY002  (the global state must not matter)
    import random

    random.seed(3)
    b = run_one(cfg, "paper", algorithm, 4, s)
    assert a.evaluations == b.evaluations
    np.testing.assert_array_equal(a.archive_F, b.archive_F)
    assert not np.array_equal(run_one(cfg, "paper", algorithm, 5, s).archive_F, a.archive_F)


def test_jmetals_nsga2_ranks_by_constrained_dominance(cfg):
    """jMetalPy's NSGAII compares the objectives alone unless told otherwise
    (``DominanceComparator``): its runs ignored every constraint. Ranked by Deb's constrained
    dominance, a feasible design survives an infeasible one that dominates it."""
    pytest.importorskip("jmetal")
    from jmetal.core.solution import FloatSolution

    from study.experiments.compare_peers import run_peer

    ideal = np.asarray(cfg["history"]["ideal"], dtype=float)
    problem, _, _, algorithm = run_peer(cfg, "jmetal-nsga2", 1, 100, 1, ideal)

    def solution(f, g):
        s = FloatSolution([0.0], [1.0], len(f), len(g))
        s.objectives, s.constraints = list(f), [-v for v in g]  # jMetalPy: negative is violated
        return s

    feasible = solution([2.0] * 5, [-1.0] * problem.n_ieq_constr)
    infeasible = solution([1.0] * 5, [0.5] + [-1.0] * (problem.n_ieq_constr - 1))
    # the survivors of one place, as its replacement ranks them (its tournament then compares
    # the ranks this ranking wrote)
    algorithm.population_size = 1
    assert algorithm.replacement([infeasible], [feasible]) == [feasible]
    assert feasible.attributes["dominance_ranking"] == 0 < infeasible.attributes["dominance_ranking"]


def test_study_seeds_and_the_engineering_studys_own_variants():
    from study.experiments.compare import tasks

    s = settings_from(load_config())
    assert s.seeds_of("paper") == tuple(range(1, 22)) and len(s.seeds_of("engineering")) >= 11
    assert s.budget_of("default-nsga2-tpe-budget") == s.budget_of("opt-tpe") < s.budget_of("opt-nsga2")
    assert settings_from(load_config(), seeds=(4, 5)).seeds_of("engineering") == (4, 5)  # --seeds
    t = tasks(CompareSettings(seeds=(1,), studies=("paper", "engineering"),
                              per_study={"engineering": {"seeds": (7, 8)}}))  # fmt: skip
    eng_only = {a for st, a, _ in t if st == "engineering"} - {a for st, a, _ in t if st == "paper"}
    assert eng_only == set(COMPARE_ENGINEERING_ONLY)
    assert {s for st, a, s in t if st == "engineering" and a == "lib-nsga2"} == {7, 8}


def test_a_killed_comparison_continues_with_the_runs_it_lacks(cfg, tmp_path, monkeypatch):
    import study.results.identity as identity
    from study.results.layout import Layout

    s = CompareSettings(
        seeds=(1,), budget=60, every=1, algorithms=("default-nsga2", "lib-nsga2", "lib-spea2")
    )
    said = []
    run_compare(cfg, tmp_path, s, workers=1, progress=False, log=said.append)
    assert re.search(r"3 runs to do, 0 stored; expected about \d+ min on 1 workers", said[0])
    first = pd.read_parquet(tmp_path / "compare" / "runs.parquet")
    # killed after two runs: the third's row and the comparison's files are missing
    Layout(tmp_path).compare_run("paper", "lib-spea2", 1).unlink()
    (tmp_path / "compare" / "runs.parquet").unlink()
    meta = run_compare(cfg, tmp_path, s, workers=1, progress=False, log=said.append)
    assert meta["runs_done_now"] == 1 and "1 runs to do, 2 stored" in said[1]
    again = pd.read_parquet(tmp_path / "compare" / "runs.parquet")
    cols = ["algorithm", "seed", "evaluations", "hv_beyond_paper", "igd_plus", "hv_beyond_union_nadir"]
    pd.testing.assert_frame_equal(again[cols], first[cols])
    summary = pd.read_parquet(tmp_path / "compare" / "summary.parquet")
    assert {"p_holm_vs_default_nsga2", "verdict_vs_default_nsga2"} <= set(summary)
    # another budget is another run: nothing stored is reused
    meta = run_compare(
        cfg, tmp_path, CompareSettings(**{**s.__dict__, "budget": 70}), workers=1, progress=False
    )
    assert meta["runs_done_now"] == 3
    # and so is another code of the comparison (how a peer is made, the workers' numpy loops)
    monkeypatch.setattr(identity, "compare_code_digest", lambda: "other code")
    assert run_compare(cfg, tmp_path, s, workers=1, progress=False)["runs_done_now"] == 3


def test_the_expected_time_counts_optunas_own_cost_per_trial(cfg):
    # the model's cost alone put a 60,000-trial Optuna NSGA-II run at seconds; it takes a minute
    s = CompareSettings(seeds=(1,), budget=1000)
    with_own, _ = expected_seconds(cfg, s, [("paper", "opt-nsga2", 1)], 1, [])
    model, _ = expected_seconds(cfg, s, [("paper", "lib-nsga2", 1)], 1, [])
    assert with_own >= 1000 * OWN_COST_S["opt-nsga2"] > 2 * model
    # TPE's own cost per trial is the study's: seconds in the paper study (5-D hypervolume subset
    # selection over its many non-dominated trials), tens of ms in the engineering study
    paper, _ = expected_seconds(cfg, s, [("paper", "opt-tpe", 1)], 1, [])
    engineering, _ = expected_seconds(cfg, s, [("engineering", "opt-tpe", 1)], 1, [])
    budget = s.budget_of("opt-tpe", "paper")
    assert paper >= budget * 1.0 > 10 * engineering and engineering >= budget * 0.05


def test_an_algorithm_without_stored_runs_is_timed_from_its_studys(cfg):
    # the engineering comparison's new algorithms were put at 13 min from the bare model's cost
    # (0.04 ms per design); the stored runs of the study's other algorithms took 0.17..0.43 ms
    s = CompareSettings(seeds=(1,), budget=1000)
    stored = [{"study": "paper", "algorithm": "lib-nsga2", "evaluations": 1000, "wall_time_s": t}
              for t in (40.0, 50.0, 60.0)]  # fmt: skip
    seconds, how = expected_seconds(cfg, s, [("paper", "lib-rvea", 1), ("paper", "lib-rvea", 2)], 2, stored)
    assert seconds == pytest.approx(50.0) and "2 from the stored runs of their study" in how
    own, _ = expected_seconds(cfg, s, [("paper", "opt-nsga2", 1)], 1, stored)
    assert own == pytest.approx(50.0 + 1000 * OWN_COST_S["opt-nsga2"])


def test_a_smaller_budget_caps_an_algorithms_own_budget(cfg):
    # a quick try (--budget 300) must not run SMS-EMOA for its own 6,000 evaluations
    s = settings_from(cfg, budget=300)
    assert s.budget_of("lib-smsemoa") == s.budget_of("lib-nsga2") == 300
    t = settings_from(cfg, budget=10_000_000)
    assert t.budget_of("lib-smsemoa") == settings_from(cfg).budget_of("lib-smsemoa")


def test_the_reports_sentence_of_significance_is_holms_verdict():
    """The report's sentence of which library algorithms the default beats is the Holm-adjusted
    verdict of the table of tests, not the raw p (the 21-seed run: lib-rvea's raw p 0.022 against
    default-nsga3, p_Holm 0.11, no significant difference; the sentence listed it as p < 0.05)."""
    from study.documents.sections.compare import interpretation

    names = ["default-nsga3", "lib-rvea", "lib-nsga2"]
    runs = pd.DataFrame({"study": "paper", "algorithm": np.repeat(names, 3), "seed": [1, 2, 3] * 3,
                         "hv_beyond_paper": [3.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0, 0, 0]})  # fmt: skip
    summary = pd.DataFrame({
        "study": "paper", "indicator": "hv_beyond_paper", "algorithm": names,
        "p_vs_default_nsga3": [np.nan, 0.022, 1e-6], "p_holm_vs_default_nsga3": [np.nan, 0.11, 2e-6],
        "verdict_vs_default_nsga3": ["", "no significant difference", "better"],
    })  # fmt: skip
    said = [line for line in interpretation(runs, "paper", summary) if "Holm" in line]
    assert said == ["default-nsga3 against the library algorithms on hv_beyond_paper (Mann-Whitney U, Holm's"
                    " correction, 0.05): better than lib-nsga2; worse than none; no significant difference:"
                    " lib-rvea."]  # fmt: skip


def test_an_eaf_difference_panel_without_a_difference_says_so():
    """A pair of objectives on which the two algorithms' runs attain the same (the f1-f3 face of
    the 21-seed comparison) gets a panel that says so, not an empty one."""
    import matplotlib.pyplot as plt

    from study.figures.compare_plots import eafdiff_figure

    box = {"reference": [0.0, 0.0, 0.0, 0.0, 0.0], "ideal": [-100.0, -20.0, -100.0, -30.0, -30.0]}
    diffs = {(0, 2): np.array([[-100.0, -100.0, np.inf, np.inf, 0.0]]),
             (1, 2): np.array([[-20.0, -100.0, -10.0, -50.0, 0.5]])}  # fmt: skip
    fig = eafdiff_figure(diffs, [(0, 2), (1, 2)], box, ("a", "b"))
    said = [[t.get_text() for t in ax.texts] for ax in fig.axes[:2]]
    plt.close(fig)
    assert said == [["no difference in this box"], []]
