"""The global Pareto front and the decision rules (issue 11 items 3 and 5)."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from study.errors import InputError
from study.results.decide import (
    AchievementRule,
    HighTradeoffRule,
    PseudoWeightRule,
    make_rule,
    recommend,
    select,
)
from study.results.fronts import F_COLS, global_front


def brute_force_nondominated(F: np.ndarray) -> set[tuple]:
    """The distinct non-dominated rows of F, by the definition (independent of moocore)."""
    le = np.all(F[None, :, :] <= F[:, None, :], axis=2)
    lt = np.any(F[None, :, :] < F[:, None, :], axis=2)
    return {tuple(r) for r in F[~np.any(le & lt, axis=1)]}


def archives_from(values: np.ndarray, runs: np.ndarray) -> pd.DataFrame:
    df = pd.DataFrame(values, columns=F_COLS)
    df["algorithm"] = np.where(runs % 2 == 0, "nsga2", "nsga3")
    df["seed"] = runs // 2 + 1
    df["row"] = np.arange(len(df))
    return df


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 80).flatmap(
        lambda n: st.tuples(
            st.lists(st.lists(st.integers(0, 4), min_size=5, max_size=5), min_size=n, max_size=n),
            st.lists(st.integers(0, 5), min_size=n, max_size=n),
        )
    )
)
def test_global_front_is_exactly_the_nondominated_union(data):
    """Small integer objectives make ties and exact duplicates (within and across runs) common."""
    values, runs = np.array(data[0], dtype=float), np.array(data[1])
    archives = archives_from(values, runs)
    front = global_front(archives)
    got = [tuple(r) for r in front[F_COLS].to_numpy()]
    assert len(got) == len(set(got))  # each objective vector once
    assert set(got) == brute_force_nondominated(values)
    for _, r in front.iterrows():  # found_by names every run holding that vector, first finder's row kept
        same = archives[(archives[F_COLS] == r[F_COLS].to_numpy(dtype=float)).all(axis=1)]
        labels = sorted({f"{a}/{s}" for a, s in zip(same["algorithm"], same["seed"])})
        assert sorted(r["found_by"].split()) == labels and r["n_runs"] == len(labels)
        first = same.sort_values(["algorithm", "seed"], kind="stable").iloc[0]
        assert r["row"] == first["row"]


def candidates() -> pd.DataFrame:
    F = np.array(
        [
            [-10.0, -1.0, -5.0, -1.0, -1.0],  # 0 meets all goals, not accepted
            [-5.0, -2.0, -2.0, -2.0, -2.0],  # 1 meets all goals, accepted, fragile
            [-3.0, -0.5, -1.0, -0.5, -0.5],  # 2 meets all goals, accepted, robust
            [-1.0, -0.2, -0.1, -0.1, -0.2],  # 3 meets all goals, accepted, robust, smaller margins
            [5.0, 1.0, 1.0, 1.0, 1.0],  # 4 misses, accepted, robust
        ]
    )
    df = pd.DataFrame(F, columns=F_COLS)
    df["meets_all_goals"] = (F <= 0).all(axis=1)
    df["accepted"] = [False, True, True, True, True]
    df["tolerance_share"] = [1.0, 0.5, 0.99, 1.0, 1.0]
    return df


def test_recommend_filters_then_ranks_and_says_why():
    rec = recommend(candidates())
    assert rec["row"]["f1"].iloc[0] == -3.0  # design 2: accepted, robust, meets goals, best ASF among 2, 3
    assert rec["accepted"] and rec["meets_all_goals"] and rec["pool"] == 2
    assert "accepted" in rec["reason"] and "tolerance" in rec["reason"] and "all five goals" in rec["reason"]


def test_recommend_without_accepted_or_goal_meeting_designs_says_so():
    df = candidates()
    df["accepted"] = False
    assert "no accepted design" in recommend(df)["reason"]
    df = candidates().iloc[[4]]
    rec = recommend(df)
    assert not rec["meets_all_goals"] and "none meets all five goals" in rec["reason"]


def test_recommend_prefers_the_designs_that_serve_a_growers_range():
    """Where the front carries ``accepted_at_every_spacing`` (the engineering study with a grower's
    range), the accepted designs that serve it are the pool; where none does, the reason says so
    and the rule goes on as without the column (rows of another study: NaN, not serving)."""
    df = candidates()
    df["accepted_at_every_spacing"] = [True, False, False, True, np.nan]
    rec = recommend(df)
    assert rec["row"]["f1"].iloc[0] == -1.0 and "1 of them serve the grower's range" in rec["reason"]
    df["accepted_at_every_spacing"] = [True, False, False, False, np.nan]  # only a rejected design
    rec = recommend(df)
    assert rec["row"]["f1"].iloc[0] == -3.0 and "none serves the grower's range" in rec["reason"]


def test_rules():
    F = candidates()[F_COLS].to_numpy()
    asf = AchievementRule().do(F)
    s = np.ptp(F, axis=0)
    assert asf.order[0] == int(np.argmin(np.max(F / s, axis=1)))
    assert np.all(np.diff(asf.score) >= 0)
    pw = PseudoWeightRule((1.0, 0.0, 0.0, 0.0, 0.0)).do(F)
    assert pw.order[0] == 0  # the design best in f1 carries the f1 weight
    knees = HighTradeoffRule().do(np.random.default_rng(0).random((40, 5)))
    assert len(knees.order) <= 40
    with pytest.raises(InputError, match="unknown"):
        make_rule("best")
    with pytest.raises(InputError, match="pseudo-weights"):
        PseudoWeightRule((0.0,) * 5).do(F)


@pytest.mark.parametrize("expr", ["f1 <", "nonexistent_column > 3", "f1 + 1", "import os"])
def test_bad_where_expressions(expr):
    with pytest.raises(InputError, match="--where"):
        select(candidates(), expr)


def test_where_selects():
    assert len(select(candidates(), "f1 < 0 and accepted")) == 3


@pytest.mark.slow
def test_choose_cli(tiny_results):
    def run(*args):
        p = subprocess.run(
            [sys.executable, "-m", "study", "choose", "--data", str(tiny_results), *args],
            capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        return p.returncode, p.stdout, p.stderr

    code, out, err = run("--rule", "asf", "--top", "3")
    assert code == 0, err
    assert "global Pareto front" in out and len(out.strip().splitlines()) == 5  # summary, header, 3 rows
    code, out, err = run("--study", "paper")  # an option: from one study's front, as before
    assert code == 0, err
    assert "global Pareto front" in out and len(out.strip().splitlines()) == 3  # summary, header, 1 row
    for bad in (["--where", "height_mm <"], ["--rule", "nope"], ["--top", "0"], ["--study", "x"]):
        code, out, err = run(*bad)
        assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, (bad, err)


@pytest.mark.slow
def test_choose_with_no_options_is_the_recommendation(tiny_results):
    """``study choose`` with no options prints the design of ROOT/recommended.parquet: the same
    rule over the same fronts (every study's), with its reason."""
    from study.app.cli import _choose_table

    p = subprocess.run(
        [sys.executable, "-m", "study", "choose", "--data", str(tiny_results)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    rec = pd.read_parquet(tiny_results / "recommended.parquet")
    first, *table = p.stdout.strip().splitlines()
    assert first.startswith("the recommendation") and first.endswith(rec["reason"].iloc[0])
    assert table == _choose_table(rec).splitlines()
    assert "study" in table[0]


def test_default_rule_weighs_misses_in_engineering_units(cfg):
    """The default rule scales each objective by the study's scales (10 mm, 10 mm, 20 mm, 10 deg,
    10 deg), not by the front's spread: a far-away design in f1 does not change the choice."""
    from study.results.decide import default_rule

    rule = default_rule(cfg)
    assert rule.scales == tuple(cfg["hybrid"]["scales"])
    F = candidates()[F_COLS].to_numpy()
    far = np.vstack([F, [[-5000.0, 50.0, 50.0, 50.0, 50.0]]])
    assert rule.do(F).order[0] == rule.do(far).order[0]


def test_choose_on_a_folder_without_results_is_one_line(tmp_path, capsys):
    """A folder with no stored front: one line naming the missing file and exit 2, not pyarrow's
    FileNotFoundError from reading its metadata (found writing architecture.md's worked example
    of a new command)."""
    from study.app.cli import main

    assert main(["choose", "--data", str(tmp_path), "--rule", "asf"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "does not exist" in err and "front" in err
