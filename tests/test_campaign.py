"""The NSGA-II/III study (issue 4): a tiny campaign end to end, reproducibility, resume."""

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from study.errors import InputError
from study.experiments.campaign import run_campaign
from study.inputs.config import validate_config
from study.model.units import DESIGN_COLUMNS
from study.results.layout import Layout
from study.results.store import read_meta
from study.search.hybrid import run
from study.search.problem import random_designs

TINY = Path(__file__).with_name("tiny_study.toml")


@pytest.fixture(scope="module")
def campaign(tmp_path_factory, cfg):
    """A private tiny campaign (this module deletes and re-runs parts of it)."""
    root = tmp_path_factory.mktemp("campaign")
    metas = run_campaign(cfg, root, workers=2, progress=False)
    return root, metas


REQUIRED = [
    "algorithm", "seed", *DESIGN_COLUMNS, "f1", "f2", "f3", "f4", "f5", "height_mm",
    "lower_width_mm", "top_width_mm", "theta10_range_deg", "min_transmission_DEF_deg",
    "min_transmission_GHC_deg", "g1", "g2", "g3", "g4", "dominates_paper", "meets_all_goals",
]  # fmt: skip


@pytest.mark.slow
def test_tiny_campaign_writes_a_loadable_dataset(campaign, cfg):
    root, metas = campaign
    assert len(metas) == 8  # 2 studies x 2 algorithms x 2 seeds
    assert {m["study"] for m in metas} == {"paper", "engineering"}
    df = pd.read_parquet(root / "pareto")
    for col in REQUIRED:
        assert col in df.columns, col
    assert set(df["algorithm"].astype(str)) == {"nsga2", "nsga3"}
    assert set(df["seed"].astype(int)) == {1, 2}
    assert df[["f1", "f2", "f3", "f4", "f5"]].notna().all().all()
    assert (df[["g1", "g2", "g3", "g4"]] <= 0).all().all()  # fronts hold feasible designs only
    meta = read_meta(Layout(root).study("paper").run_file("pareto", "nsga2", 1))
    for key in (
        "config",
        "versions",
        "evaluations",
        "wall_time_s",
        "config_hash",
        "evaluations_to_first_dominating_paper",
        "evaluations_to_first_meeting_all_goals",
    ):
        assert key in meta
    assert meta["versions"]["pymoo"] == "0.6.2"
    assert meta["evaluations"] > 0
    hist = pd.read_parquet(root / "history")
    for col in ("evaluations", "hypervolume", "igd_plus", "n_nondominated"):
        assert col in hist.columns
    assert hist["igd_plus"].notna().any()
    archive = pd.read_parquet(root / "archive")
    assert len(archive) >= 1


@pytest.mark.slow
def test_baseline_and_recommended(campaign):
    root, _ = campaign
    base = pd.read_parquet(root / "baseline" / "goal_attainment.parquet")
    assert list(base["method"]) == ["SLSQP", "COBYLA"]
    rec = pd.read_parquet(root / "recommended.parquet")
    assert len(rec) == 1 and "reason" in rec.columns and rec["reason"].iloc[0]
    front = pd.read_parquet(root / "front")  # chosen from the global Pareto front
    cols = list(DESIGN_COLUMNS)
    if "exact_l1_mm" not in rec:  # no candidate stays accepted as made: the exact design, said
        assert "stays accepted as made" in rec["reason"].iloc[0]
        exact = rec[cols].to_numpy()
    else:
        exact = rec[[f"exact_{c}" for c in cols]].to_numpy()
    assert (np.abs(front[cols].to_numpy() - exact).max(axis=1) < 1e-12).any()


@pytest.mark.slow
def test_the_recommendation_is_chosen_again_when_its_configuration_changes(campaign, cfg):
    """The stored recommendation is kept only while its fronts, its configuration and its code
    are the same (``identity.recommendation_hash``): another sheet step (outside every run's
    hash) runs nothing again but chooses again; the configuration back, it is chosen as before."""
    root, _ = campaign
    path = root / "recommended.parquet"
    before = read_meta(path)
    kept = path.stat().st_mtime_ns
    assert run_campaign(cfg, root, workers=1, progress=False) == []
    assert path.stat().st_mtime_ns == kept  # up to date: not chosen again
    coarse = cfg.replace(sheet={**cfg["sheet"], "step_mm": 1.0})
    assert run_campaign(coarse, root, workers=1, progress=False) == []  # no run is stale
    after = read_meta(path)
    assert after["recommendation_hash"] != before["recommendation_hash"]
    assert after["inputs"] == before["inputs"]  # the same fronts
    if "exact_l1_mm" in pd.read_parquet(path):  # made: on the coarser grid
        assert "rounded to 1 mm" in after["recommended"]
    run_campaign(cfg, root, workers=1, progress=False)
    again = read_meta(path)
    assert (again["recommendation_hash"], again["recommended"]) == (
        before["recommendation_hash"],
        before["recommended"],
    )


def test_the_recommendation_is_the_design_as_made(tmp_path):
    """Issue 27 item 4: the recommended row is the exact candidate rounded to the sheet's steps with
    the largest margin, its verdicts and tolerance share computed from the rounded values; a
    candidate whose nearest rounding breaks a limit is made otherwise or passed over."""
    from study.experiments.manufacture import made_recommendation, round_design
    from study.experiments.sensitivity import tolerance_share
    from study.inputs.config import load_config
    from study.inputs.designs import named_design_deg
    from study.inputs.sheet_settings import SheetSettings
    from study.model.units import to_core
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives

    cfg = load_config()
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)

    # paper-x's nearest rounding keeps 59 % of its copies accepted (< 95 %): made otherwise
    x = named_design_deg("paper-x")
    front = design_frame(to_core(x)[None, :], cfg, f_paper)
    front["tolerance_share"] = tolerance_share(x[None, :], cfg)
    rec = made_recommendation({"paper": front}, cfg)
    row = rec["row"]
    made = row[list(DESIGN_COLUMNS)].to_numpy(dtype=float)[0]
    exact = front[list(DESIGN_COLUMNS)].to_numpy(dtype=float)[0]
    np.testing.assert_array_equal(made, round_design(exact, cfg, SheetSettings.from_config(cfg)).made)
    np.testing.assert_array_equal(row[[f"exact_{c}" for c in DESIGN_COLUMNS]].to_numpy(dtype=float)[0], exact)
    steps = SheetSettings.from_config(cfg).steps
    assert np.allclose(made / steps, np.round(made / steps))  # on the sheet's grid
    again = design_frame(to_core(made)[None, :], cfg, f_paper)
    assert bool(row["accepted"].iloc[0]) == bool(again["accepted"].iloc[0]) is True
    np.testing.assert_array_equal(row[["f1", "f2", "f3", "f4", "f5"]], again[["f1", "f2", "f3", "f4", "f5"]])
    assert row["tolerance_share"].iloc[0] == tolerance_share(made[None, :], cfg)[0] >= 0.95
    assert rec["made"] and "as made" in rec["reason"]


@pytest.mark.slow
def test_resume_runs_only_what_is_missing(campaign, cfg):
    root, _ = campaign
    missing = Layout(root).study("paper").run_file("pareto", "nsga3", 2)
    kept = Layout(root).study("paper").run_file("pareto", "nsga2", 1)
    before = kept.stat().st_mtime_ns
    missing.unlink()  # as if the campaign had been killed before this run finished
    metas = run_campaign(cfg, root, workers=1, progress=False)
    assert [(m["algorithm"], m["seed"]) for m in metas] == [("nsga3", 2)]
    assert missing.exists() and kept.stat().st_mtime_ns == before


@pytest.mark.slow
def test_changed_configuration_is_noticed(campaign, cfg):
    root, _ = campaign
    other = copy.deepcopy(cfg)
    other["nsga2"]["n_gen"] += 1
    with pytest.raises(InputError, match="another configuration or model code"):
        run_campaign(other, root, workers=1, progress=False)


@pytest.mark.parametrize("algorithm", ["nsga2", "nsga3"])
def test_same_seed_same_result(cfg, algorithm):
    """Reproducible from the seed alone, whatever numpy's global random state: the graded
    constraints never tie, so pymoo 0.6.2's NSGA-III tournament (upstream issue 794) never
    falls back to the global generator."""
    np.random.seed(1)  # noqa: NPY002 -- the global state is perturbed on purpose
    a = run(cfg, algorithm, 7)
    np.random.seed(999)  # noqa: NPY002
    np.random.random(1234)  # noqa: NPY002
    b = run(cfg, algorithm, 7)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.archive_X, b.archive_X)
    assert a.n_evals == b.n_evals
    c = run(cfg, algorithm, 8)
    assert not np.array_equal(a.archive_X, c.archive_X)


@pytest.mark.parametrize(
    "edit, needle",
    [
        (lambda c: c["campaign"].update(algorithms=["moead"]), "unknown algorithm 'moead'"),
        (lambda c: c["nsga3"].update(variant="plain", pop_size=2), "reference directions"),
        (lambda c: c["nsga2"].update(n_gen=-1), "n_gen = -1"),
        (lambda c: c["campaign"].update(seeds=[-3]), "seeds"),
        (lambda c: c["nsga2"].update(variant="fancy"), "variant"),
        (lambda c: c["history"].update(nadir=[-200.0] * 5), "nadir"),
        (lambda c: c["problem"].update(compress=[5.0, 0.0, 5.0, 5.0, 5.0]), "compress"),
    ],
)
def test_bad_configuration_stops_before_any_run(cfg, edit, needle):
    bad = copy.deepcopy(cfg)
    edit(bad)
    with pytest.raises(InputError, match=needle):
        validate_config(bad)


def test_bounds_lb_above_ub_is_refused(tmp_path, monkeypatch, cfg):

    import study.inputs.designs as designs

    text = (designs.data_dir() / "designs.toml").read_text()
    text = text.replace("[lb]\n", "[lb]\n").replace("l1_mm = 150.0", "l1_mm = 260.0", 1)
    (tmp_path / "designs.toml").write_text(text)
    monkeypatch.setenv("STUDY_DATA", str(tmp_path))
    designs._designs.cache_clear()
    try:
        with pytest.raises(InputError, match=r"designs.toml.*l1_mm = \[260.0, 250.0\] must be \[lower, upp"):
            validate_config(cfg)
    finally:
        monkeypatch.undo()
        designs._designs.cache_clear()


def test_cli_bad_config_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.read_text().replace('algorithms = ["nsga2", "nsga3"]', 'algorithms = ["nsga9"]'))
    p = subprocess.run(
        [sys.executable, "-m", "study", "pareto", "--config", str(bad), "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert p.returncode == 2
    assert "nsga9" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "pareto").exists()


# ---------------------------------------------------------------- the hybrid phase's DE (issue 10)


def _de_problem():
    from study.search.problem import MechanismProblem

    return MechanismProblem(samples=90)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12), st.integers(1, 4))
def test_de_trials_stay_within_bounds_and_take_a_donor_component(seed, pop, dirs):
    from study.search.de import de_trials

    p = _de_problem()
    rng = np.random.default_rng(seed)
    X = random_designs(dirs * pop, rng).reshape(dirs, pop, 14)
    X[:, :, :3] = p.xu[:3]  # on the bounds: donors leave them and are repaired
    T = de_trials(X, p.xl, p.xu, rng)
    assert T.shape == X.shape
    assert np.all(T >= p.xl) and np.all(T <= p.xu)
    if pop >= 4:  # distinct parents: every trial differs from its target somewhere
        assert np.all(np.any(T != X, axis=2))


def test_de_phase_same_seed_same_result_and_never_worse(cfg):
    from study.search.phases import de_phase, hybrid_directions

    w = hybrid_directions(cfg) * np.asarray(cfg["hybrid"]["scales"])
    D, P, n_gen = len(w), 12, 8
    start = random_designs(D * P, np.random.default_rng(3)).reshape(D, P, 14)
    runs = []
    for perturb in (1, 999):
        np.random.seed(perturb)  # noqa: NPY002 -- the global state is perturbed on purpose
        np.random.random(perturb)  # noqa: NPY002
        p = _de_problem()
        runs.append((de_phase(p, start, w, n_gen, np.random.default_rng(11)), p))
    (a, pa), (b, pb) = runs
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(pa.archive.X, pb.archive.X)
    assert pa.n_evals == D * P * n_gen  # the start population counts as the first generation
    assert len(a) <= D
    # elitist replacement: each winner is feasible and no worse than its direction's best start
    from study.model.kernel import evaluate_fg

    F0, G0 = evaluate_fg(start.reshape(-1, 14), samples=90)
    asf0 = np.max(F0.reshape(D, P, 5) / w[:, None, :], axis=2)
    feasible0 = np.all(G0 <= 0, axis=1).reshape(D, P)
    Fw, Gw = evaluate_fg(a, samples=90)
    assert np.all(Gw <= 0)
    with_winner = [d for d in range(D) if feasible0[d].any()]
    assert len(a) >= len(with_winner)  # a feasible start never leaves its population
    if len(a) == D:
        best0 = np.where(feasible0, asf0, np.inf).min(axis=1)
        assert np.all(np.max(Fw / w, axis=1) <= best0 + 1e-12)
    c = de_phase(_de_problem(), start, w, n_gen, np.random.default_rng(12))
    assert not np.array_equal(a, c)


# ---------------------------------------------------------------- stored rows (issue 10)


def test_design_frame_in_chunks_equals_the_reference_at_once(cfg):
    from study.model.metrics import evaluate
    from study.model.records import columns
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives

    x = random_designs(53, np.random.default_rng(4))
    f_paper = paper_objectives(90)
    assert cfg.samples == 90
    chunked = design_frame(x, cfg, f_paper, chunk=7)
    whole = design_frame(x, cfg, f_paper, chunk=10_000)
    pd.testing.assert_frame_equal(chunked, whole)
    ev = evaluate(x, **cfg.model, samples=90)  # the reference dynamics with the configured masses
    ref = pd.DataFrame(columns(ev, cfg.acceptance))
    pd.testing.assert_frame_equal(chunked[ref.columns], ref)
    assert {"drive_torque_peak_N_m", "shaking_force_peak_N", "accept_drive", "a_drive"} <= set(ref.columns)
    verdicts = ["dominates_paper", "meets_all_goals", "beats_paper_everywhere"]
    assert list(chunked.columns) == [*ref.columns, *verdicts]
    empty = design_frame(x[:0], cfg, f_paper, chunk=7)
    assert len(empty) == 0 and list(empty.columns) == list(whole.columns)


def test_stored_hole_width_is_the_reference_one_over_the_configured_depths(cfg):
    """The stored rows take the hole width from the kernel (``evaluate_rows``): for designs that
    can be assembled it equals the reference path's, also over depths other than the paper's."""
    from study.model.metrics import Acceptance, evaluate
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives

    x = random_designs(400, np.random.default_rng(8))
    deeper = cfg.replace(acceptance={**cfg.as_dict()["acceptance"], "hole_depths_mm": [40.0, 120.0]})
    sampled = deeper.replace(goals={**cfg.as_dict()["goals"], "bands": "sampled"})  # no kernel there
    widths = []
    for c, depths in ((cfg, (60.0, 100.0)), (deeper, (40.0, 120.0)), (sampled, (40.0, 120.0))):
        assert c.acceptance.hole_depths == depths
        df = design_frame(x, c, paper_objectives(c.samples))
        widths.append(df["hole_width_max_mm"].to_numpy())
        ref = evaluate(x, **c.model, samples=c.samples, acceptance=Acceptance(hole_depths=depths))
        ok = ref.assemblable
        assert ok.sum() > 50
        np.testing.assert_allclose(df["hole_width_max_mm"][ok], ref.metrics["hole_width_max"][ok], atol=1e-8)
    paper, wide = widths[0][ok], widths[1][ok]  # a wider depth interval: never a smaller hole
    assert np.all(wide >= paper - 1e-9) and np.any(wide > paper + 0.01)


@pytest.mark.slow
def test_stored_rows_are_the_reference_evaluation_of_their_designs(campaign, cfg):
    """The workers build the stored rows; they are the reference path's values of each design."""
    from study.model.metrics import evaluate
    from study.model.units import to_core

    root, _ = campaign
    for kind in ("archive", "pareto"):
        df = pd.read_parquet(root / kind)
        x = to_core(df[list(DESIGN_COLUMNS)].to_numpy())
        ev = evaluate(x, samples=cfg["problem"]["samples"])
        np.testing.assert_allclose(df[["f1", "f2", "f3", "f4", "f5"]].to_numpy(), ev.f, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(df[["g1", "g2", "g3", "g4"]].to_numpy(), ev.g, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(
            df["hole_width_max_mm"], ev.metrics["hole_width_max"], rtol=1e-9, atol=1e-9
        )


@pytest.mark.slow
def test_engineering_study_searches_under_the_acceptance_criteria(campaign):
    """Its archives hold only designs that pass every acceptance limit (checked on the stored
    reference columns), its layout is the paper study's, and every row says whether it beats
    paper-x everywhere."""
    root, _ = campaign
    eng = root / "engineering"
    for kind in ("pareto", "archive", "history", "front", "everywhere"):
        assert (eng / kind).is_dir(), kind
    archive = pd.read_parquet(eng / "archive")
    if len(archive):
        assert archive["accepted"].all()
        a_cols = [c for c in archive.columns if c.startswith("a_")]
        assert len(a_cols) == 6 and (archive[a_cols] <= 1e-9).all().all()
    for study_root in (root, eng):
        front = pd.read_parquet(study_root / "front")
        assert "beats_paper_everywhere" in front and "found_by" in front
        every = pd.read_parquet(study_root / "everywhere")
        assert every["beats_paper_everywhere"].all() if len(every) else True


def test_engineering_runs_aim_at_designs_beating_paper_x_everywhere(cfg):
    """The engineering study's second DE phase (f - f_paper-x under the acceptance constraints and
    "no worse than paper-x"): its evaluations count toward the run, and every design the run keeps
    as beating paper-x everywhere is one by the stored rows' own verdict (from the kernels)."""
    from study.results.rows import design_frame
    from study.search.problem import paper_objectives

    raw = cfg.as_dict()
    eng = cfg.replace(hybrid={**raw["hybrid"], "everywhere_n_gen": 4, "everywhere_partitions": 1})
    eng = eng.for_study("engineering")
    r = run(eng, "nsga2", 3)
    h, a = eng["hybrid"], eng["nsga2"]
    n_dirs = 5  # Das-Dennis, 5 objectives, 1 partition
    hybrid = h["n_gen"] * h["pop_size"] * 5 + h["everywhere_n_gen"] * h["pop_size"] * n_dirs
    assert r.hybrid_evals == hybrid and r.n_evals == hybrid + a["pop_size"] * a["n_gen"]
    if len(r.everywhere_X):
        rows = design_frame(r.everywhere_X, eng, paper_objectives(eng.samples, eng.mechanism, eng.goals))
        assert rows["beats_paper_everywhere"].all()


def test_engineering_runs_aim_at_the_goals_along_the_attainment_direction(cfg):
    """The third DE phase (``[hybrid] attainment_*``): its evaluations count toward the run, the
    archive is recorded at the end of all DE phases, and the paper study has no such phase."""
    raw = cfg.as_dict()
    hybrid = {**raw["hybrid"], "attainment_n_gen": 4, "attainment_populations": 2,
              "attainment_scales": [10.0, 1.0, 10.0, 1.0, 1.0]}  # fmt: skip
    with_it = cfg.replace(hybrid=hybrid)
    r = run(with_it.for_study("engineering"), "nsga2", 3)
    h, a = with_it["hybrid"], with_it["nsga2"]
    first = h["n_gen"] * h["pop_size"] * 5
    assert r.hybrid_evals == first + 4 * h["pop_size"] * 2
    assert r.n_evals == r.hybrid_evals + a["pop_size"] * a["n_gen"]
    de = [e for p, e in zip(r.archive_history["phase"], r.archive_history["evaluations"]) if p == "de"]
    assert de[-1] == r.hybrid_evals
    assert run(with_it, "nsga2", 3).hybrid_evals == first  # the paper study: the first phase only
    bad = {**hybrid, "attainment_scales": [10.0, 0.0, 10.0, 1.0, 1.0]}
    with pytest.raises(InputError, match="attainment_scales"):
        cfg.replace(hybrid=bad)


def test_archive_starts_take_only_the_runs_designs_beyond_paper_x():
    from types import SimpleNamespace

    from study.search.hybrid import archive_starts

    f_paper = np.array([0.0, -7.0, -18.0, -7.0, 15.0])
    F = np.array([f_paper - 1.0, f_paper + 1.0, f_paper - [0, 1, 0, 0, 0], f_paper])  # rows 0, 2 beyond
    X = np.arange(4 * 14, dtype=float).reshape(4, 14)
    archive = SimpleNamespace(F=F, X=X, flush=lambda: None)
    problem = SimpleNamespace(archive=archive, f_paper=f_paper)
    initial = np.full((6, 14), -1.0)
    out = archive_starts(initial, 3, problem, np.random.default_rng(1))
    assert np.all(out[:3] == -1.0) and np.all(out[5] == -1.0)  # winners and the random rest kept
    assert {tuple(r) for r in out[3:5]} == {tuple(X[0]), tuple(X[2])}
    assert np.all(initial == -1.0)  # a new array
    again = archive_starts(initial, 3, problem, np.random.default_rng(1))
    assert np.array_equal(out, again)
    none = SimpleNamespace(
        archive=SimpleNamespace(F=F[[1, 3]], X=X[[1, 3]], flush=lambda: None), f_paper=f_paper
    )
    assert archive_starts(initial, 3, none, np.random.default_rng(1)) is initial
