"""The algorithm comparison (study.experiments.compare, `study compare`): budgets, statistics, a run."""

import re

import numpy as np
import pandas as pd
import pytest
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
    statistics,
    vargha_delaney_a,
)
from study.inputs.config import COMPARE_ALGORITHMS, load_config, validate_compare


def spent(cfg, algorithm, h, a):
    from study.search.hybrid import extra_evaluations, hybrid_directions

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


def test_vargha_delaney_a_reference_values():
    # counted by hand: 6 of 8 pairs greater, one tie -> 6.5 / 8
    assert vargha_delaney_a([1, 2, 3, 4], [0, 2]) == pytest.approx(0.8125)
    assert vargha_delaney_a([1, 2, 3], [2, 2, 2]) == pytest.approx(0.5)
    assert vargha_delaney_a([5, 6], [1, 2]) == 1.0
    assert vargha_delaney_a([1, 2], [5, 6]) == 0.0
    assert np.isnan(vargha_delaney_a([], [1.0]))


samples = st.lists(st.integers(0, 6).map(float), min_size=1, max_size=8)


@settings(max_examples=50, deadline=None)
@given(samples, samples)
def test_vargha_delaney_a_is_mann_whitney_u_over_mn(x, y):
    u = mannwhitneyu(x, y, alternative="two-sided").statistic
    assert vargha_delaney_a(x, y) == pytest.approx(u / (len(x) * len(y)))
    assert vargha_delaney_a(x, y) + vargha_delaney_a(y, x) == pytest.approx(1.0)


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
        ({"algorithms": ["lib-moead"]}, "lib-moead"),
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
        seeds=(1, 2), budget=300, every=1, goal_attainment_maxiter=2, budgets={"lib-smsemoa": 150}
    )
    meta = run_compare(cfg, tmp_path, s, workers=2, progress=False)
    runs = pd.read_parquet(tmp_path / "compare" / "runs.parquet")
    assert set(runs["algorithm"]) == set(COMPARE_ALGORITHMS)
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

    from study.documents.compare_section import compare_section

    lines = compare_section(tmp_path, tmp_path / "figures")
    text = "\n".join(lines)
    assert "| lib-agemoea2 |" in text and "(tmp_path / 'figures')" not in text
    assert (tmp_path / "figures" / "compare_hv_paper.png").stat().st_size > 0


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
                        ({"engineering": {"seeds": [1]}}, "unknown key [compare.engineering] seeds"),
                        ({"paper": {"de_share": 1.5}}, "[compare.paper] de_share = 1.5")):  # fmt: skip
        with pytest.raises(InputError, match=re.escape(needle)):
            validate_compare(bad)
