"""The open questions of issue 11 item 6: the targeted search and its answers."""

import numpy as np
import pytest

from study.experiments.questions import (
    SPACING_QUESTION,
    QuestionsSettings,
    TargetProblem,
    pressed_bounds,
    run_questions,
    summary_lines,
)
from study.inputs.config import load_config
from study.inputs.designs import bounds_deg
from study.search.pareto import no_worse_everywhere_core
from study.search.problem import random_designs


@pytest.fixture(scope="module")
def cfg():
    return load_config()


def test_no_worse_margins_are_the_everywhere_test(cfg):
    """The graded constraints of questions 2 and 3 hold exactly where the study's verdict does."""
    p = TargetProblem(cfg, np.zeros(5), everywhere=True)
    x = random_designs(400, np.random.default_rng(3))
    _, G, A = p.inner._kernel(x)
    margins = p.no_worse_margins(A)
    assert len(p.constraint_names) == G.shape[1] + margins.shape[1]
    assert np.isfinite(margins).all()  # a design without dynamics (nan) gets a finite violation
    assert np.all(margins[~np.isfinite(A).all(axis=1)].max(axis=1) > 0)
    np.testing.assert_array_equal(np.all(margins <= 0, axis=1), no_worse_everywhere_core(A, p.inner.a_paper))


def test_pressed_bounds():
    lb, ub = bounds_deg()
    x = 0.5 * (lb + ub)
    assert pressed_bounds(x, lb, ub, 0.01) == []
    x[3], x[13] = ub[3], lb[13] + 0.001 * (ub[13] - lb[13])
    assert pressed_bounds(x, lb, ub, 0.01) == ["l4_mm<=", "gamma_deg>="]


@pytest.mark.slow
def test_a_small_search_answers_every_question(cfg):
    df = run_questions(cfg, QuestionsSettings(seeds=(1,), n_gen=30, **SMALL_SPACING))
    # every question has its best design: a feasible one, else the least violating
    assert set(df["question"]) == {1, 2, 3, 4}
    for _, r in df.iterrows():
        assert r["evaluations"] > 0 and (r["question"] == SPACING_QUESTION or np.isfinite(r["asf"]))
        if r["feasible"]:
            assert r["accepted"] and r["violation"] == 0 and r["violated"] == ""
        else:  # what it violates, named, with the margins that add up to its violation
            margins = [float(v.split("=")[1]) for v in r["violated"].split()]
            assert margins and sum(margins) == pytest.approx(r["violation"], rel=1e-2, abs=1e-3)
        for i in range(1, 6):
            assert r[f"miss_f{i}"] == pytest.approx(r[f"f{i}"] - r[f"target_f{i}"], nan_ok=True)
    meta = {"settings": {"pop_size": 40, "n_gen": 30, "seeds": [1], "pressed": 0.01, "widen": 0.25}}
    text = "\n".join(summary_lines(df, meta))
    assert "Question 1" in text and "Question 2" in text and "Question 3" in text and "Question 4" in text


#: a small budget for question 4 that finds an accepted design from seed 1 (a few seconds)
SMALL_SPACING = dict(spacing_populations=1, spacing_pop_size=24, spacing_n_gen=150, retune_pop_size=8,
                     retune_n_gen=5)  # fmt: skip


def test_question_4_reports_an_accepted_design_and_its_interval(cfg):
    """Question 4's row: an accepted design at the configured spacing, its interval around it
    (width = max - min >= 0), its verdict at each spacing of [spacing] spacings_mm as it is and
    re-tuned (re-tuning never loses a spacing: the design's own setting is a candidate), and the
    answer in words."""
    from dataclasses import asdict

    s = QuestionsSettings(seeds=(1,), n_gen=2, pop_size=8, attainment_populations=0, **SMALL_SPACING)
    df = run_questions(cfg, s)
    d = df[df["question"] == SPACING_QUESTION]
    assert len(d) == 1
    r = d.iloc[0]
    assert r["feasible"] and r["violation"] == 0 and r["violated"] == ""
    assert r["accepted"]  # the stored columns' verdict (from the kernels) at the configured spacing
    assert r["spacing_width_mm"] == r["spacing_accepted_max_mm"] - r["spacing_accepted_min_mm"] >= 0
    spacing = cfg.mechanism.spacing
    assert r["spacing_accepted_min_mm"] <= spacing <= r["spacing_accepted_max_mm"]
    assert r["evaluations"] == 24 * 150 and r["retune_evaluations"] == 3 * 8 * 6
    for at in cfg["spacing"]["spacings_mm"]:
        fixed, tuned = bool(r[f"accepted_at_{at:g}"]), bool(r[f"accepted_retuned_at_{at:g}"])
        assert tuned or not fixed
        inside = r["spacing_accepted_min_mm"] <= at <= r["spacing_accepted_max_mm"]
        assert (
            fixed == inside
            or abs(at - r["spacing_accepted_min_mm"]) < 0.1
            or abs(at - r["spacing_accepted_max_mm"]) < 0.1
        )
        assert np.isfinite(r[f"retuned_gamma_at_{at:g}_deg"]) and np.isfinite(
            r[f"retuned_theta1_at_{at:g}_deg"]
        )
    text = "\n".join(summary_lines(df, {"settings": asdict(s)}))
    assert f"**{r['spacing_width_mm']:.1f} mm**, from {r['spacing_accepted_min_mm']:.1f} to" in text
    assert f"height {r['height_mm']:.0f} mm" in text and "re-tuned" in text


def test_the_search_also_follows_the_goal_attainment_direction(cfg):
    """With ``[hybrid] attainment_scales`` the search adds its populations (as the engineering
    study's third DE phase): their evaluations count, with or without a winner."""
    from dataclasses import replace

    from study.experiments.questions import search

    assert cfg["hybrid"]["attainment_scales"] == [10.0, 1.0, 10.0, 1.0, 1.0]
    s = QuestionsSettings(seeds=(1,), n_gen=3, pop_size=8, attainment_populations=0, attainment_n_gen=4)
    plain = search(cfg, 1, s)[0]["evaluations"]
    assert plain == 15 * 8 * 3  # 15 directions x 8 designs x 3 generations
    assert search(cfg, 1, replace(s, attainment_populations=2))[0]["evaluations"] == plain + 2 * 8 * 4
