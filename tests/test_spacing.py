"""The plant spacings a design serves (issue 20): the operating point by its spacing, the
accepted interval of spacings and the zero-speed spacing, against an independent model."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import spacing_reference as ref
from hypothesis import given, settings
from hypothesis import strategies as st

from study.inputs.config import load_config
from study.inputs.designs import named_design_deg
from study.model.kernel import KERNEL_METRICS, evaluate_fg
from study.model.kernel_spacing import SPACING_METRICS, SPACING_SEARCH_MM, spacing_metrics
from study.model.metrics import evaluate
from study.model.records import columns
from study.model.units import DESIGN_COLUMNS, from_core, to_core
from study.results.identity import run_hash
from study.search.problem import MechanismProblem

CFG = load_config()


def near_paper(seed: int, n: int, scale: float = 0.003) -> np.ndarray:
    """Designs near paper-x (most of them accepted at 300 mm), core units (n, 14)."""
    p = MechanismProblem()
    x0 = to_core(named_design_deg("paper-x"))
    rng = np.random.default_rng(seed)
    return np.clip(x0 + rng.normal(0, scale, (n, 14)) * (p.xu - p.xl), p.xl, p.xu)


def accepted_at(x: np.ndarray, spacing: float) -> np.ndarray:
    """Every acceptance criterion of the kernel at this spacing, the rate kept. (N,) bool"""
    cfg = CFG.at_spacing(spacing)
    A = np.empty((len(x), len(KERNEL_METRICS)))
    _, G = evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A)
    return np.all(G <= 0, axis=1)


def metrics_of(x: np.ndarray) -> np.ndarray:
    return spacing_metrics(
        x, CFG.mechanism, CFG.acceptance, CFG.samples, accepted_at(x, CFG.mechanism.spacing)
    )


def test_paper_x_against_the_independent_model():
    """paper-x (issue 20: accepted from 298.1 to 304.9 mm, zero speed at 313.7 mm): both ends and
    the zero-speed spacing within 0.5 mm of ``tests/spacing_reference.py`` (36,000 samples)."""
    x = to_core(named_design_deg("paper-x"))
    lo, hi, zero = metrics_of(x[None, :])[0]
    r_lo, r_hi = ref.accepted_interval(x, 300.0)
    assert abs(lo - r_lo) < 0.5 and abs(hi - r_hi) < 0.5
    assert abs(zero - ref.zero_speed_spacing(x)) < 0.5
    assert 298.0 < lo < 298.3 and 304.8 < hi < 305.0 and 313.6 < zero < 313.9


def test_random_designs_against_the_independent_model():
    """Designs near paper-x (seeded), and random designs within the bounds for the zero-speed
    spacing: the kernel and the independent model agree within 0.5 mm."""
    x = near_paper(20, 12)
    S = metrics_of(x)
    inside = np.flatnonzero(np.isfinite(S[:, 0]))[:3]
    assert inside.size == 3
    for n in inside:
        r_lo, r_hi = ref.accepted_interval(x[n], 300.0)
        assert abs(S[n, 0] - r_lo) < 0.5 and abs(S[n, 1] - r_hi) < 0.5
    wide = near_paper(21, 200, scale=0.05)
    assemblable = evaluate(wide, **CFG.model, samples=CFG.samples).assemblable
    Z = spacing_metrics(wide, CFG.mechanism, CFG.acceptance, CFG.samples)[:, 2]
    checked = 0
    for n in np.flatnonzero(assemblable & np.isfinite(Z))[:5]:
        assert abs(Z[n] - ref.zero_speed_spacing(wide[n])) < 0.5
        checked += 1
    assert checked == 5


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
def test_a_criterion_crosses_its_limit_at_each_end(seed):
    """Accepted 0.1 mm inside each end, not accepted 0.1 mm outside (unless the end is the
    search limit); NaN exactly where the design is not accepted at the configured spacing."""
    x = near_paper(seed, 8)
    ok = accepted_at(x, CFG.mechanism.spacing)
    S = spacing_metrics(x, CFG.mechanism, CFG.acceptance, CFG.samples, ok)
    assert np.array_equal(np.isfinite(S[:, 0]), ok) and np.array_equal(np.isfinite(S[:, 1]), ok)
    for n in np.flatnonzero(ok):
        lo, hi = S[n, :2]
        assert lo <= CFG.mechanism.spacing <= hi
        assert (
            accepted_at(x[n : n + 1], min(lo + 0.1, hi))[0]
            and accepted_at(x[n : n + 1], max(hi - 0.1, lo))[0]
        )
        if lo > SPACING_SEARCH_MM[0]:
            assert not accepted_at(x[n : n + 1], lo - 0.1)[0]
        if hi < SPACING_SEARCH_MM[1]:
            assert not accepted_at(x[n : n + 1], hi + 0.1)[0]


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000))
def test_the_zero_speed_spacing_stops_the_duckbill(seed):
    """At the zero-speed spacing the horizontal speed at the lowest point vanishes (reference path)."""
    x = near_paper(seed, 4, scale=0.02)
    Z = spacing_metrics(x, CFG.mechanism, CFG.acceptance, CFG.samples)[:, 2]
    for n in np.flatnonzero(np.isfinite(Z)):
        ev = evaluate(x[n : n + 1], **CFG.at_spacing(Z[n]).model, samples=CFG.samples)
        if ev.assemblable[0]:
            assert abs(ev.metrics["VX_lowest"][0]) < 1e-6  # [mm/s]


def test_the_rows_carry_the_spacing_columns_and_the_configured_spacing_changes_nothing(tmp_path):
    """Every stored row's columns have the three spacing metrics; a file stating the spacing of
    the default operating point is the same configuration (hash, values bit for bit)."""
    path = tmp_path / "s.toml"
    path.write_text("[mechanism]\nplant_spacing_mm = 300.0\n")
    by_spacing = load_config(path)
    assert run_hash(by_spacing, "nsga3") == run_hash(CFG, "nsga3")
    assert by_spacing.mechanism == CFG.mechanism
    assert CFG.at_spacing(CFG.mechanism.spacing).mechanism == CFG.mechanism
    x = near_paper(3, 6)
    a = columns(evaluate(x, **CFG.model, samples=CFG.samples), CFG.acceptance)
    b = columns(evaluate(x, **by_spacing.model, samples=CFG.samples), by_spacing.acceptance)
    for name in SPACING_METRICS:
        assert name in a
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])


def test_the_rate_keeps_the_spacing_and_the_spacing_keeps_the_rate():
    """One rule for both flags: the path in the field and so the spacing interval do not depend on
    the rate; the dynamics do not depend on the spacing."""
    assert CFG.at_rate(90).mechanism.spacing == pytest.approx(CFG.mechanism.spacing, rel=1e-12)
    at = CFG.at_spacing(250.0)
    assert at.mechanism.omega == CFG.mechanism.omega and at.mechanism.spacing == pytest.approx(250.0)
    x = near_paper(5, 4)
    fast = CFG.at_rate(90)
    np.testing.assert_allclose(
        spacing_metrics(x, fast.mechanism, fast.acceptance, fast.samples, np.ones(4, bool)),
        spacing_metrics(x, CFG.mechanism, CFG.acceptance, CFG.samples, np.ones(4, bool)),
        atol=0.02,
    )
    d300 = columns(evaluate(x, **CFG.model, samples=90), CFG.acceptance)
    d250 = columns(evaluate(x, **at.model, samples=90), at.acceptance)
    np.testing.assert_allclose(d250["drive_torque_peak_N_m"], d300["drive_torque_peak_N_m"], rtol=1e-12)
    for name in (
        "f1",
        "f4",
        "f5",
        "swing_planting_range_deg",
        "min_transmission_GHC_deg",
    ):  # not the spacing's
        np.testing.assert_allclose(d250[name], d300[name], rtol=1e-9, atol=1e-9)
    assert np.all(d250["hole_width_max_mm"] != d300["hole_width_max_mm"]) and np.all(d250["f2"] != d300["f2"])


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[mechanism]\nplant_spacing_mm = 300.0\nforward_speed_m_s = 0.3\n", "give one of the two"),
        ("[mechanism]\nplant_spacing_mm = -1.0\n", "plant_spacing_mm = -1.0"),
        ("[mechanism]\nplant_spacing_mm = nan\n", "plant_spacing_mm = nan"),
        ("[spacing]\nspacings_mm = []\n", "spacings_mm = []"),
        ("[spacing]\nspacings_mm = [200.0, 200.0]\n", "spacings_mm = [200.0, 200.0]"),
        ('[spacing]\nadjustable = ["gamma_deg", "l10_mm"]\n', "l10_mm"),
        ("[spacing]\ngamma_step_deg = -5.0\n", "gamma_step_deg = -5.0"),
    ],
)
def test_bad_spacing_input_gets_one_message_and_exit_2(tmp_path, capsys, text, needle):
    from study.app.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["evaluate", "--design", "paper-x", "--config", str(path)]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("value", ["0", "-250", "nan", "inf", "wide"])
def test_a_bad_spacing_on_the_command_line_exits_2(capsys, value):
    from study.app.cli import main

    assert main(["evaluate", "--design", "paper-x", "--spacing", value]) == 2
    err = capsys.readouterr().err
    assert repr(value) in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------- re-tuning and the multi-spacing study


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([200.0, 250.0, 350.0]), st.sampled_from([0.0, 15.0]))
def test_retuning_never_returns_a_setting_worse_than_the_designs_own(seed, spacing, step_deg):
    """The rule's key of the re-tuned setting is at most the own setting's; only the adjustable
    variables change; with a coupling step the phase moves by whole steps."""
    from study.search.retune import Adjustment, evaluate_at, rank_key, retune

    x = near_paper(seed, 1, scale=0.01)[0]
    adj = Adjustment(("gamma_deg", "theta1_deg"), float(np.radians(step_deg)))
    r = retune(CFG, x, spacing, adj, np.random.default_rng(seed), pop_size=8, n_gen=5)
    assert r.key <= r.own_key
    own = evaluate_at(CFG.at_spacing(spacing), x[None, :])
    assert r.own_key == rank_key(own.F, own.G, np.asarray(CFG["hybrid"]["scales"], dtype=float))[0]
    fixed = np.setdiff1d(np.arange(14), adj.index)
    np.testing.assert_array_equal(r.x[fixed], x[fixed])
    if step_deg:
        k = (r.x[13] - x[13]) / adj.gamma_step
        assert abs(k - round(k)) < 1e-9


def test_paper_x_retuned_for_250_with_its_path_held_in_place_is_not_accepted():
    """Issue 27: re-phasing plus turning pivot B about A serves 250 mm only by moving the path
    on the frame; held within 5 mm / 3 deg at c and 20 mm at the lowest point it is not
    accepted there (the independent search of the issue: every such setting swings the duckbill
    beyond 3 deg), although the path's shape alone would be (issue 20's answer)."""
    from study.search.retune import Adjustment, retune, violation

    x = to_core(named_design_deg("paper-x"))
    r = retune(CFG, x, 250.0, Adjustment.of(CFG), np.random.default_rng(0))
    assert violation(r.g[None, :])[0] > 0 and r.key <= r.own_key
    shifts = ref.on_frame(r.x) - ref.on_frame(x)  # the independent model's shifts of that setting
    assert abs(np.hypot(*shifts[:2]) - r.shifts[0]) < 1e-3 and abs(abs(shifts[3]) - r.shifts[2]) < 1e-3


# ---------------------------------------------------------------- where the path is on the frame


def test_the_path_on_the_frame_against_the_independent_model():
    """P at c, theta10 there and the lowest point's height (``kernel.POSITION_METRICS``) agree with
    the independent model's (its own dyad closure, 36,000 samples) for designs near paper-x."""
    from study.search.retune import position_of

    x = near_paper(7, 6, scale=0.01)
    ours = position_of(CFG, x)
    theirs = np.array([ref.on_frame(d) for d in x])
    np.testing.assert_allclose(ours[:, [0, 1, 3]], theirs[:, [0, 1, 3]], atol=1e-3)
    turn = (ours[:, 2] - theirs[:, 2] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(turn, 0.0, atol=1e-6)


def test_a_setting_that_moves_c_by_6_mm_is_not_accepted_and_the_own_setting_moves_nothing():
    """paper-x with pivot B turned 1 deg about A passes every criterion of the path's shape at 300
    mm but moves the receiving point about 6.5 mm (limit 5): not accepted. The design's own
    setting has shifts 0, judged against itself."""
    from study.search.retune import PLACEMENT, evaluate_at, position_of

    x = to_core(named_design_deg("paper-x"))
    own = position_of(CFG, x[None, :])[0]
    moved = x.copy()
    moved[9] += np.radians(1.0)
    r = evaluate_at(CFG, moved[None, :], own)
    assert np.all(r.G[0, : -len(PLACEMENT)] <= 0)  # every criterion of the shape holds
    assert 6.0 < r.shifts[0, 0] < 7.0 and r.G[0, -len(PLACEMENT)] > 0 and not np.all(r.G <= 0)
    expected = np.hypot(*(ref.on_frame(moved) - ref.on_frame(x))[:2])
    assert abs(r.shifts[0, 0] - expected) < 1e-3
    for same in (evaluate_at(CFG, x[None, :]), evaluate_at(CFG, x[None, :], own)):
        np.testing.assert_array_equal(same.shifts, 0.0)
        assert np.all(same.G[0, -len(PLACEMENT) :] == -1.0)


@pytest.mark.parametrize("design", ["paper-x", "recommended-like"])
def test_every_accepted_retuned_setting_keeps_the_path_in_place(design):
    """Whatever retune calls accepted keeps c within 5 mm / 3 deg and the lowest point within
    20 mm of the design's own setting, by the independent model."""
    from study.search.retune import Adjustment, retune

    x = to_core(named_design_deg("paper-x")) if design == "paper-x" else near_paper(3, 1, 0.005)[0]
    accepted = 0
    for spacing in (280.0, 300.0, 310.0):
        r = retune(CFG, x, spacing, Adjustment.of(CFG), np.random.default_rng(1), pop_size=12, n_gen=15)
        if np.all(r.g <= 0):
            accepted += 1
            d = ref.on_frame(r.x) - ref.on_frame(x)
            turn = abs((d[2] + np.pi) % (2 * np.pi) - np.pi)
            assert np.hypot(d[0], d[1]) <= 5.0 + 1e-3 and np.degrees(turn) <= 3.0 + 1e-4
            assert abs(d[3]) <= 20.0 + 1e-3
    assert accepted  # at 300 mm at least (the own setting is accepted there)


@pytest.mark.parametrize("key", ["receiving_shift_max_mm", "receiving_turn_max_deg", "lowest_shift_max_mm"])
@pytest.mark.parametrize("value", ["0", "-1.0", '"5"'])
def test_a_bad_placement_limit_gets_one_message(tmp_path, key, value):
    from study.errors import InputError

    f = tmp_path / "bad.toml"
    f.write_text(f"[spacing]\n{key} = {value}\n")
    with pytest.raises(InputError, match=key):
        load_config(f)


def test_retune_command_prints_the_table_and_writes_parquet(tmp_path, capsys):
    import pandas as pd

    from study.app.cli import main
    from study.results.layout import Layout

    assert main(["retune", "--design", "paper-x", "--spacing", "250", "300", "--data", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "retuned" in out and "own" in out
    df = pd.read_parquet(Layout(tmp_path).retune("paper-x"))
    assert list(df["spacing_mm"]) == [250.0, 250.0, 300.0, 300.0]
    assert {"setting", "accepted", "f1", "rank_key", *SPACING_METRICS} <= set(df.columns)
    assert (df.groupby("spacing_mm")["rank_key"].apply(lambda k: k.iloc[1] <= k.iloc[0])).all()


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["retune", "--design", "paper-x", "--spacing", "250", "250"], "given twice"),
        (["retune", "--design", "paper-x", "--spacing", "-1"], "'-1'"),
        (["retune", "--design", "nope"], "nope"),
        (["retune"], "give a design"),
        (["spacing", "--n-gen", "0"], "--n-gen 0"),
    ],
)
def test_bad_retune_and_spacing_input_exits_2(argv, needle, tmp_path, capsys):
    from study.app.cli import main

    assert main([*argv, "--data", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1
    assert not any(tmp_path.iterdir())


def test_the_multi_spacing_study_writes_its_layout(tmp_path, cfg):
    """A tiny multi-spacing run: each row carries per spacing its setting and verdict; the front
    is non-dominated; the closest design names what stops it."""
    import pandas as pd

    from study.experiments.spacing import ReachSettings, SpacingSettings, write_spacing_study
    from study.results.layout import Layout

    tiny = SpacingSettings(seeds=(1,), pop_size=6, n_gen=4, reach=ReachSettings(pop_size=4, n_gen=3))
    counts = write_spacing_study(cfg, tmp_path, tiny)
    folder = Layout(tmp_path).study("spacing")
    closest = pd.read_parquet(folder.closest)
    for s in ("200", "250", "300"):
        assert {f"gamma_at_{s}_deg", f"theta1_at_{s}_deg", f"accepted_at_{s}", f"worst_at_{s}",
                f"receiving_shift_at_{s}_mm", f"receiving_turn_at_{s}_deg", f"lowest_shift_at_{s}_mm"} <= set(
            closest
        )  # fmt: skip
    # the configured spacing's own setting has moved nothing
    assert (
        closest[["receiving_shift_at_300_mm", "receiving_turn_at_300_deg", "lowest_shift_at_300_mm"]] == 0
    ).all(axis=None)
    runs = pd.read_parquet(folder.run_file("pareto", "de", 1))
    for s in ("200", "250"):  # accepted there: the path in place
        ok = runs[runs[f"accepted_at_{s}"]]
        assert (ok[f"receiving_shift_at_{s}_mm"] <= 5.0).all() and (
            ok[f"lowest_shift_at_{s}_mm"] <= 20.0
        ).all()
    assert closest["violation"].iloc[0] >= 0 and counts["runs"] == 1
    assert folder.front.exists() and folder.run_file("pareto", "de", 1).exists()
    reach = pd.read_parquet(folder.reach)  # one row per adjustment set, each interval or none
    assert list(reach["adjustment"]) == ["+".join(a) for a in cfg["spacing"]["adjustment_sets"]]
    assert set(counts["reach"]) == set(reach["adjustment"])
    for _, r in reach.iterrows():
        assert (r["served_min_mm"] <= 300 <= r["served_max_mm"]) or (
            r["stopped_below"] and r["stopped_above"]
        )
    # the report's answer (issue 27: which adjustment buys the range) is this file's, row by row
    from study.documents.sections.spacing import _reach
    from study.results.store import read_meta, write_parquet

    text = "\n".join(_reach(folder, cfg))
    assert "within 200..300 mm (where growers plant rapeseed) first" in text and "(seed 1;" in text
    for _, r in reach.iterrows():
        served = "none" if pd.isna(r["served_min_mm"]) else f"{r['served_min_mm']:g}..{r['served_max_mm']:g}"
        assert f"| {r['adjustment'].replace('+', ', ')} | {served} |" in text
    serving = reach.loc[reach["serves_200_to_300"], "adjustment"]
    assert (f"**Answer: {', '.join(serving)} serves 200..300 mm.**" if len(serving) else
            "**Answer: no adjustment set serves 200..300 mm.**") in text  # fmt: skip
    assert "Each interval is a lower bound" in text
    # and where a set serves 200..300 mm, the answer names it (the tiny budget serves none)
    served = reach.copy()
    served.loc[0, ["served_min_mm", "served_max_mm", "serves_200_to_300"]] = [200.0, 300.0, True]
    own = {"f1": 1.0, "f2": 2.0, "f3": 3.0, "f4": 4.0, "f5": 5.0, "drive_torque_peak_N_m": 9.0}
    for col, v in own.items():
        served.loc[0, col] = v  # a serving design's own columns (the tiny budget's sets have none)
    write_parquet(served, tmp_path / "served.parquet", read_meta(folder.reach))
    text = "\n".join(_reach(SimpleNamespace(reach=tmp_path / "served.parquet"), cfg))
    assert f"**Answer: {served.loc[0, 'adjustment']} serves 200..300 mm.**" in text
    assert f"| {served.loc[0, 'adjustment'].replace('+', ', ')} | 200..300 |" in text


# ---------------------------------------------------------------- results independent of compile order


def test_no_compiled_function_has_fastmath_flags():
    """numba applies fastmath flags per compiled context (a callee inherits its first caller's, and
    a helper inlined in one caller and loaded from the cache in another rounds differently): with
    ``{"arcp", "contract"}`` the path's results, and a paper run's archive (9,490 or 10,248 or
    11,210 designs for the same seed), changed with the order of first compilation and with
    NUMBA_CPU_NAME. The rule now: no flags anywhere (``kernel.FASTMATH`` is False), every
    dispatcher of every module of the package that compiles with numba."""
    import importlib
    from pathlib import Path

    import numba

    import study
    from study.model import kernel

    assert kernel.FASTMATH is False
    root = Path(study.__file__).parent
    modules = sorted(
        ".".join(("study", *p.relative_to(root).with_suffix("").parts))
        for p in root.rglob("*.py")
        if "njit" in p.read_text()
    )
    assert {"study.model.kernel", "study.model.kernel_spacing", "study.model.kernel_dynamics"} <= set(modules)
    seen = 0
    for name in modules:
        for attr, obj in vars(importlib.import_module(name)).items():
            if isinstance(obj, numba.core.registry.CPUDispatcher):
                assert not obj.targetoptions.get("fastmath", False), f"{name}.{attr}"
                seen += 1
    assert seen > 40


ORDER_SCRIPT = """
import sys, hashlib, numpy as np
from study.inputs.config import load_config
from study.model.kernel import KERNEL_METRICS, evaluate_fg
from study.model.kernel_spacing import spacing_metrics
from study.search.problem import random_designs
cfg = load_config()
x = random_designs(300, np.random.default_rng(7))
def path():
    A = np.empty((len(x), len(KERNEL_METRICS)))
    F, G = evaluate_fg(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A)
    return np.concatenate([F.ravel(), G.ravel(), A[:, :6].ravel()])
def spacing():
    return spacing_metrics(x, cfg.mechanism, cfg.acceptance, cfg.samples, np.ones(len(x), bool)).ravel()
parts = [spacing(), path()] if sys.argv[1] == "spacing" else [path(), spacing()]
if sys.argv[1] == "spacing":
    parts = parts[::-1]
print(hashlib.sha256(np.ascontiguousarray(np.concatenate(parts)).tobytes()).hexdigest())
"""


@pytest.mark.slow
def test_the_kernels_results_do_not_depend_on_which_compiles_first(tmp_path):
    """Two fresh interpreters with empty numba caches, one compiling the spacing kernel first, the
    other the path kernel: the same bits."""
    import os
    import subprocess
    import sys

    digests = []
    for order in ("spacing", "path"):
        env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / order), "NUMBA_NUM_THREADS": "1"}
        p = subprocess.run([sys.executable, "-c", ORDER_SCRIPT, order], env=env, capture_output=True,
                           text=True, timeout=900, check=True)  # fmt: skip
        digests.append(p.stdout.strip())
    assert digests[0] == digests[1]


def test_the_spacing_study_hash_follows_what_the_study_uses(cfg):
    """The multi-spacing study is run again by a campaign when what it uses changes ([spacing],
    the DE phase's directions and scales, its budgets), not for the NSGA studies' own settings."""
    from dataclasses import asdict

    from study.experiments.spacing import SpacingSettings
    from study.inputs.config import build_config
    from study.results.identity import spacing_study_hash

    raw, s = cfg.as_dict(), asdict(SpacingSettings())
    h = spacing_study_hash(cfg, s)

    def changed(section, **kv):
        return spacing_study_hash(build_config({**raw, section: {**raw[section], **kv}}), s)

    assert changed("hybrid", n_gen=7) == h and changed("nsga2", n_gen=9) == h
    assert changed("campaign", seeds=[1, 2, 3]) == h
    assert changed("hybrid", scales=[1.0] * 5) != h and changed("hybrid", direction_floor=0.3) != h
    assert changed("spacing", spacings_mm=[250.0, 300.0]) != h
    assert changed("acceptance", hole_width_max_mm=2.0) != h
    assert spacing_study_hash(cfg, {**s, "n_gen": 3}) != h


# ---------------------------------------------------------------- which adjustment buys the range


def test_the_widest_interval_is_served_at_every_checked_spacing_with_its_settings():
    """Issue 27 item 2: the design a reach search returns is accepted at every spacing of its
    interval (every check_step_mm) with the setting it stores, its path in place there; checked
    again from the stored columns, the positions by the independent model."""
    from study.experiments.spacing import ReachSettings, setting_column, widest_interval
    from study.model.units import DESIGN_COLUMNS
    from study.search.retune import Adjustment, check_grid, evaluate_at, position_of

    adj = Adjustment(("gamma_deg", "theta1_deg", "l1_mm"))
    x0 = to_core(named_design_deg("paper-x"))
    r = widest_interval(CFG, adj, ReachSettings(pop_size=8, n_gen=25), start=x0[None, :])
    assert r["rows"] is not None, "the search found no design even at the configured spacing"
    lo, hi = r["served_min_mm"], r["served_max_mm"]
    assert lo <= 300.0 <= hi and r["served_width_mm"] == hi - lo and r["evaluations"] > 0
    row = r["rows"].iloc[0]
    x = to_core(row[list(DESIGN_COLUMNS)].to_numpy(dtype=float))
    own = position_of(CFG, x[None, :])[0]
    for s in check_grid(lo, hi, CFG["spacing"]["check_step_mm"]):
        set_deg = row[list(DESIGN_COLUMNS)].to_numpy(dtype=float)
        for name in adj.names:
            set_deg[DESIGN_COLUMNS.index(name)] = row[setting_column(name, s)]
        xs = to_core(set_deg)
        at = evaluate_at(CFG.at_spacing(s), xs[None, :], own)
        assert np.all(at.G <= 0), s
        d = ref.on_frame(xs) - ref.on_frame(x)
        assert np.hypot(d[0], d[1]) <= 5.0 + 1e-3 and abs(d[3]) <= 20.0 + 1e-3, s
    for side in ("below", "above"):  # each closed side says what stopped it, or the search range
        assert r[f"stopped_{side}"] or (side == "below" and lo <= 100.0) or (side == "above" and hi >= 600.0)


def test_the_growth_fills_the_growers_range_first_and_tries_a_failed_step_again(monkeypatch):
    """``reach.grow``'s order and retries, with the DE replaced by a stand-in that serves exactly
    the grids within ``served`` (250..320 mm): within ``first`` (200..300) it grows below until
    240 fails (the side closed by a failure stays closed), then above 300 within the limits until
    330 fails; each failed step is tried ``retries`` times more, the k-th with (k + 1) x n_gen
    generations and the last attempt's least violating design in its start. Served 180..320, the
    side closed at ``first``'s end goes on below 200, in turn with the other."""
    from study.search import reach
    from study.search.retune import Adjustment

    calls, served = [], [250.0, 320.0]

    def stand_in(tracked, z0, scales, n_gen, rng, least_violating=False):
        grid = (tracked.problem.cfg.mechanism.spacing, *tracked.problem.others)
        z = z0.reshape(-1, z0.shape[-1])
        calls.append(
            (min(grid), max(grid), n_gen, np.all(z == (tracked.xl + tracked.xu) / 2.0, axis=1).any())
        )
        if served[0] <= min(grid) and max(grid) <= served[1]:
            tracked.archive.add(z[:1], np.zeros((1, 5)), np.zeros((1, 1)))
        else:
            tracked.closest = (tracked.xl + tracked.xu) / 2.0  # its own design, to find in the next start
        return z[:0]

    monkeypatch.setattr(reach, "de_phase", stand_in)
    s = reach.ReachSettings(pop_size=4, n_gen=3, retries=2)
    adj = Adjustment(("gamma_deg",))
    g = reach.grow(CFG, adj, (100.0, 600.0), s, np.random.default_rng(1), first=(200.0, 300.0))
    assert (g.lo, g.hi) == (250.0, 320.0) and set(g.failed) == {"below", "above"}
    tried = [(a, b) for a, b, _, _ in calls]
    below = [(lo, 300.0) for lo in (290.0, 280.0, 270.0, 260.0, 250.0)]
    assert tried == [(300.0, 300.0), *below, *[(240.0, 300.0)] * 3, (250.0, 310.0), (250.0, 320.0),
                     *[(250.0, 330.0)] * 3]  # fmt: skip
    assert [n for a, b, n, _ in calls if (a, b) == (240.0, 300.0)] == [3, 6, 9]
    for k, (a, b, _, from_closest) in enumerate(calls):  # a retry starts from the design before's
        assert from_closest == (k > 0 and calls[k - 1][:2] == (a, b)), (k, a, b)
    # a side closed by ``first``'s end (not by a failure) goes on beyond it, in turn with the other
    served[:] = [180.0, 320.0]
    calls.clear()
    plain = reach.ReachSettings(pop_size=4, n_gen=3)
    g = reach.grow(CFG, adj, (100.0, 600.0), plain, np.random.default_rng(1), first=(200.0, 300.0))
    assert (g.lo, g.hi) == (180.0, 320.0)
    within = [(300.0, 300.0), *[(float(lo), 300.0) for lo in range(290, 190, -10)]]
    beyond = [(190.0, 300.0), (190.0, 310.0), (180.0, 310.0), (180.0, 320.0), (170.0, 320.0), (180.0, 330.0)]
    assert [(a, b) for a, b, _, _ in calls] == within + beyond
    # without ``first`` the sides alternate from the start: 290..310 before 280..310
    calls.clear()
    reach.grow(CFG, adj, (100.0, 600.0), reach.ReachSettings(pop_size=4, n_gen=3), np.random.default_rng(1))
    assert [(a, b) for a, b, _, _ in calls][:4] == [
        (300.0, 300.0),
        (290.0, 300.0),
        (290.0, 310.0),
        (280.0, 310.0),
    ]


def test_check_grid_includes_both_ends():
    from study.search.retune import check_grid

    np.testing.assert_array_equal(check_grid(200.0, 300.0, 10.0), np.arange(200.0, 300.1, 10.0))
    np.testing.assert_array_equal(check_grid(300.0, 300.0, 10.0), [300.0])


@pytest.mark.parametrize(
    "text, needle",
    [
        ("adjustment_sets = []", "adjustment_sets"),
        ('adjustment_sets = [["nope"]]', "adjustment_sets"),
        ('adjustment_sets = [["gamma_deg", "gamma_deg"]]', "adjustment_sets"),
        ("adjustment_sets = [[]]", "adjustment_sets"),
        ("check_step_mm = 0", "check_step_mm"),
        ("check_step_mm = -10.0", "check_step_mm"),
    ],
)
def test_bad_adjustment_input_gets_one_message(tmp_path, text, needle):
    from study.errors import InputError

    f = tmp_path / "bad.toml"
    f.write_text(f"[spacing]\n{text}\n")
    with pytest.raises(InputError, match=needle) as e:
        load_config(f)
    assert len(str(e.value).splitlines()) == 1


@pytest.mark.parametrize(
    "text, needle",
    [
        ("range_mm = [320.0, 280.0]", "range_mm"),  # reversed
        ("range_mm = [50.0, 300.0]", "range_mm"),  # outside 100..600
        ("range_mm = [300.0, 700.0]", "range_mm"),
        ("range_mm = [200.0, 250.0]", "configured spacing 300"),  # the configured spacing outside it
        ("range_mm = 300.0", "range_mm"),
    ],
)
def test_a_bad_range_gets_one_message_and_exit_2(tmp_path, capsys, text, needle):
    from study.app.cli import main

    f = tmp_path / "bad.toml"
    f.write_text(f"[spacing]\n{text}\n")
    assert main(["retune", "--design", "paper-x", "--config", str(f), "--data", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "d").exists()


@pytest.mark.slow
def test_with_a_range_the_recommendation_serves_every_step_of_it_or_says_none_does(tiny_results, tmp_path):
    """Issue 27 item 3: range_mm = [280, 320]: the recommendation of the tiny campaign's fronts
    serves every 10 mm of it with made settings, or its reason says that none of the candidates
    does."""
    from study.experiments.manufacture import made_recommendation
    from study.experiments.spacing import range_tolerance_share, serves_range
    from study.inputs.sheet_settings import SheetSettings
    from study.model.units import DESIGN_COLUMNS
    from study.results.layout import Layout
    from study.search.retune import range_grid

    f = tmp_path / "range.toml"
    f.write_text("[spacing]\nrange_mm = [280.0, 320.0]\n")
    cfg = load_config(f)
    np.testing.assert_array_equal(range_grid(cfg), [280.0, 290.0, 300.0, 310.0, 320.0])
    rec = made_recommendation(Layout(tiny_results).study_fronts(["paper", "engineering"]), cfg, tries=5)
    if rec["made"]:
        made = rec["row"][list(DESIGN_COLUMNS)].to_numpy(dtype=float)[0]
        ok, settings = serves_range(cfg, made, SheetSettings.from_config(cfg).steps, SheetSettings().seed)
        assert ok and [r["spacing_mm"] for r in settings] == list(range_grid(cfg))
        assert "at every spacing, serving 280..320 mm every 10 mm" in rec["reason"]
        share = rec["row"]["tolerance_share"].iloc[0]  # its copies judged at every spacing
        assert share >= cfg["robustness"]["min_share"]
        assert share == range_tolerance_share(cfg, made, settings)
    else:
        assert "and serves 280..320 mm every 10 mm: the exact design" in rec["reason"]


def test_the_range_tolerance_share_judges_every_copy_at_every_spacing(tmp_path):
    """Issue 27 item 4: the copies of a made design judged at every spacing of the range with
    its settings: with the configured spacing alone the share is ``tolerance_share``'s; more
    spacings can only lose copies; a setting that moves c 6.5 mm (pivot B 1 deg further at
    304.5 mm; limit 5) loses every copy."""
    from study.experiments.sensitivity import tolerance_share
    from study.experiments.spacing import range_tolerance_share

    cfg = _with_range(tmp_path).for_study("engineering")
    x = named_design_deg("paper-x")
    at = [{"spacing_mm": s, "x_deg": x} for s in (298.5, 301.5, 304.5)]
    alone = range_tolerance_share(cfg, x, [{"spacing_mm": 300.0, "x_deg": x}])
    assert alone == pytest.approx(float(tolerance_share(x[None, :], cfg)[0]), abs=0)
    assert 0.0 < range_tolerance_share(cfg, x, at) <= alone
    turned = x.copy()
    turned[9] += 1.0
    assert range_tolerance_share(cfg, x, [*at[:2], {"spacing_mm": 304.5, "x_deg": turned}]) == 0.0


def test_a_made_setting_keeps_the_most_copies_accepted_then_the_largest_margin(tmp_path):
    """Issue 27 item 4, for the settings as for the design's rounding: paper-x at 304.5 mm
    (re-phasing and pivot B, 0.5 deg steps). Of the settings on the grid around the re-tuned one
    (floor and ceiling, ``SETTING_STEPS_AROUND`` steps beyond, within the bounds), enumerated
    here, the made setting is accepted and keeps the largest share of the copies accepted there
    (each copy with its own error in the setting, judged against its own place; copies of the
    seed after the recommendation's), then the largest margin; the one closest to the goals (the
    rule that chose before) keeps no more copies and less margin."""
    import itertools

    from study.experiments.sensitivity import accepted_of, margin, tolerance_errors
    from study.experiments.spacing import SETTING_COPIES_SEED_OFFSET, SETTING_STEPS_AROUND, made_setting
    from study.inputs.sheet_settings import SheetSettings
    from study.search.retune import Adjustment, evaluate_at, position_of, rank_key, retune

    cfg = _with_range(tmp_path)
    x = to_core(named_design_deg("paper-x"))
    steps, adj = SheetSettings.from_config(cfg).steps, Adjustment.of(cfg)
    made = made_setting(cfg, x, 304.5, steps, np.random.default_rng(0))
    tuned = from_core(retune(cfg, x, 304.5, adj, np.random.default_rng(0)).x)[adj.index]
    k = SETTING_STEPS_AROUND
    axes = [
        np.arange(np.floor(v / steps[j]) - k, np.ceil(v / steps[j]) + k + 1) * steps[j]
        for v, j in zip(tuned, adj.index)
    ]
    assert all(len(a) in (2 * k + 1, 2 * k + 2) for a in axes)  # inside the bounds here
    grid = []
    for values in itertools.product(*axes):
        c = from_core(x)
        c[adj.index] = values
        grid.append(c)
    grid = np.array(grid)
    at = cfg.at_spacing(304.5)
    r = evaluate_at(at, to_core(grid), position_of(cfg, x[None, :])[0])
    G = np.nan_to_num(r.G, nan=1.0)
    ok, m = accepted_of(G), margin(G)
    e = tolerance_errors(cfg, seed=cfg["robustness"]["seed"] + SETTING_COPIES_SEED_OFFSET)
    copies = from_core(x)[None, :] + e
    own = position_of(cfg, to_core(copies))

    def share(setting):
        c = copies.copy()
        c[:, adj.index] = setting[adj.index] + e[:, adj.index]
        return accepted_of(np.nan_to_num(evaluate_at(at, to_core(c), own).G, nan=1.0)).mean()

    shares = np.array([share(c) if ok[k] else -1.0 for k, c in enumerate(grid)])
    chosen = int(np.flatnonzero(np.all(grid == made["x_deg"], axis=1))[0])
    assert made["accepted"] and ok[chosen] and shares[chosen] == shares.max()
    assert m[chosen] == m[shares == shares.max()].max()
    closest = int(np.argmin(rank_key(r.F, r.G, np.asarray(cfg["hybrid"]["scales"], dtype=float))))
    assert ok[closest] and (shares[closest], m[closest]) < (shares[chosen], m[chosen])


def test_a_made_setting_stays_within_the_bounds(tmp_path):
    # theta1 in 44..45.3 deg (paper-x's 45.2 inside): the setting chosen at 304.5 mm with the
    # paper's bounds (theta1 45.5) is not on offer, and the one chosen keeps the bound
    from study.experiments.spacing import made_setting
    from study.inputs.sheet_settings import SheetSettings

    steps = SheetSettings.from_config(_with_range(tmp_path)).steps
    x = to_core(named_design_deg("paper-x"))
    t1 = DESIGN_COLUMNS.index("theta1_deg")
    free = made_setting(_with_range(tmp_path), x, 304.5, steps, np.random.default_rng(0))
    assert free["x_deg"][t1] > 45.3
    narrow = _with_range(tmp_path, NEAR_RANGE + "[bounds]\ntheta1_deg = [44.0, 45.3]\n")
    made = made_setting(narrow, x, 304.5, steps, np.random.default_rng(0))
    assert 44.0 <= made["x_deg"][t1] <= 45.3


#: a grower's range paper-x's own setting serves (accepted 298.1..304.9 mm, the path where it is)
NEAR_RANGE = "[spacing]\nrange_mm = [298.5, 304.5]\ncheck_step_mm = 3.0\n"


def _with_range(tmp_path, text: str = NEAR_RANGE):
    return load_config(_config_with(tmp_path, text))


def test_the_engineering_search_asks_every_step_of_a_growers_range(tmp_path):
    """Issue 27 item 3: with ``range_mm`` wider than the configured spacing, the engineering
    study's problem holds one setting of ``adjustable`` per other spacing of the range as extra
    variables (298.5, 301.5 and 304.5 mm: the configured 300 mm is not on this grid) and one
    constraint more, last: 0 where the settings serve every spacing (paper-x with its own setting
    at each); the settings' total violation where one does not
    (pivot B turned 1 deg at 304.5 mm moves c about 6.5 mm, limit 5); 0 for a design that fails
    at the configured spacing (charged last, as the drive is). The paper study is unchanged."""
    from study.search.problem import make_problem
    from study.search.retune import evaluate_at, position_of, violation

    cfg = _with_range(tmp_path).for_study("engineering")
    p = make_problem(cfg)
    plain = make_problem(CFG.for_study("engineering"))
    assert (p.n_var, p.n_ieq_constr) == (14 + 3 * 2, plain.n_ieq_constr + 1)
    assert make_problem(_with_range(tmp_path).for_study("paper")).n_var == 14
    x = to_core(named_design_deg("paper-x"))
    own = x[[13, 9]]  # gamma, theta1: [spacing] adjustable's order
    served = np.concatenate([x, own, own, own])
    moved = served.copy()
    moved[-1] += np.radians(1.0)  # theta1 at 304.5 mm
    broken = served.copy()
    broken[2] += 20.0  # l3 20 mm longer: fails at 300 mm already
    _, G = p.evaluate_fg(np.array([served, moved, broken]))
    np.testing.assert_array_equal(G[0], np.minimum(G[0], 0.0))  # every constraint met
    assert G[0, -1] == 0.0 and G[2, -1] == 0.0 and np.any(G[2, :-1] > 0)
    at = cfg.at_spacing(304.5)
    x_moved = x.copy()
    x_moved[9] += np.radians(1.0)
    expected = violation(evaluate_at(at, x_moved[None, :], position_of(cfg, x[None, :])).G)[0]
    assert G[1, -1] == pytest.approx(expected, rel=1e-12) and 0.2 < expected < 0.5
    # a margin of 1e-13 is met as the search sees it (its grid): such a design is charged too
    A = np.empty((1, len(KERNEL_METRICS)))
    _, G300 = evaluate_fg(
        x[None, :], **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance, metrics_out=A
    )
    G300[0, 5] = 1e-13
    assert p.range_margin(moved[None, :], G300, A)[0] == pytest.approx(expected, rel=1e-12)
    G300[0, 5] = 1e-11
    assert p.range_margin(moved[None, :], G300, A)[0] == 0.0


def test_the_goal_attainment_phase_judges_a_growers_range_at_every_design(tmp_path):
    """Where the study asks a range, the goal-attainment phase sees the range's violation of
    every design (``hybrid._AtEverySpacing``), not only of those that meet every constraint at
    the configured spacing: l3 20 mm longer fails at 300 mm, and its own settings at the range's
    spacings are charged as ``SpacingProblem.others_violation`` says; a design that meets every
    constraint at 300 mm keeps the problem's own charge."""
    from study.search.hybrid import _AtEverySpacing
    from study.search.problem import make_problem
    from study.search.retune import position_of

    cfg = _with_range(tmp_path).for_study("engineering")
    p = make_problem(cfg)
    x = to_core(named_design_deg("paper-x"))
    own = x[[13, 9]]
    served = np.concatenate([x, own, own, own])
    broken = served.copy()
    broken[2] += 20.0
    z = np.array([served, broken])
    _, G_problem = p.evaluate_fg(z)
    _, G = _AtEverySpacing(p).evaluate_fg(z)
    assert G_problem[1, -1] == 0.0 and G[0, -1] == G_problem[0, -1] == 0.0
    expected = p.served.others_violation(broken[None, :], position_of(cfg, broken[None, :14]))[0]
    assert G[1, -1] == pytest.approx(expected, rel=1e-12) and expected > 0
    np.testing.assert_array_equal(G[:, :-1], G_problem[:, :-1])


def test_the_goal_attainment_phase_starts_a_growers_range_from_designs_that_serve_it(tmp_path):
    """Issue 27 item 3: where the study asks a range, the aimed phase starts from the growth
    toward it (``study.search.reach.grow``, from the configured spacing a check step at a time,
    ``hybrid.toward_range``), not from random designs. The growth starts half from the run's
    designs accepted at the configured spacing (here paper-x, evaluated once: the problem keeps
    it in ``at_configured``), half from random ones; its first start design, with its setting at
    each spacing of the range, meets every constraint, the range's included, where random
    designs meet none; the growth's evaluations count toward the run's."""
    from study.search.hybrid import _AtEverySpacing, toward_range
    from study.search.problem import make_problem, meets_all, random_designs

    cfg = _with_range(tmp_path, "[spacing]\nrange_mm = [297.0, 303.0]\ncheck_step_mm = 3.0\n")
    p = make_problem(cfg.for_study("engineering"))
    x = to_core(named_design_deg("paper-x"))
    own = x[[13, 9]]  # gamma, theta1 at 297 and 303 mm: paper-x's own
    p.evaluate_fg(np.concatenate([x, own, own])[None, :])
    assert len(p.at_configured) == 1
    rng = np.random.default_rng(1)
    start = np.array([random_designs(8, rng, (p.xl, p.xu)) for _ in range(3)])
    _, G_random = _AtEverySpacing(p).evaluate_fg(start[:, 0])
    before = p.n_evals
    out = toward_range(cfg.for_study("engineering"), p, start, np.random.default_rng(2))
    assert out.shape == start.shape and p.n_evals > before + 3 * 8  # at least one growth step
    assert not meets_all(G_random).any()  # random designs serve nothing
    _, G = _AtEverySpacing(p).evaluate_fg(out[0, :1])
    assert meets_all(G).all()


def test_a_run_with_a_growers_range_stores_each_spacings_setting_and_verdict(tmp_path):
    """The stored rows of a run with a range carry every spacing's setting and verdict
    (``spacing_rows``): paper-x served at each spacing of the range, moved at one not."""
    from study.experiments.campaign import run_task
    from study.experiments.spacing import spacing_rows
    from study.search.problem import range_problem

    cfg = _with_range(tmp_path).for_study("engineering")
    x = to_core(named_design_deg("paper-x"))
    own = x[[13, 9]]
    turned = own + [0.0, np.radians(1.0)]  # pivot B 1 deg further at 304.5 mm
    z = np.array([np.concatenate([x, own, own, own]), np.concatenate([x, own, own, turned])])
    rows = spacing_rows(range_problem(cfg), z)
    assert rows["accepted_at_every_spacing"].tolist() == [True, False]
    assert rows["accepted_at_298.5"].tolist() == [True, True]
    assert rows["accepted_at_304.5"].tolist() == [True, False]
    np.testing.assert_allclose(rows["theta1_at_304.5_deg"], np.degrees(z[:, -1]))
    tiny = (Path(__file__).parent / "tiny_study.toml").read_text()
    cfg = _with_range(tmp_path, tiny + NEAR_RANGE).for_study("engineering")
    task = run_task(cfg, "nsga2", 1)
    for frame in (task.front, task.archive, task.everywhere):
        assert {"gamma_at_298.5_deg", "accepted_at_304.5", "accepted_at_every_spacing"} <= set(frame.columns)


def test_a_run_whose_archive_is_empty_is_read_beside_one_that_serves(tmp_path):
    """A run with a range whose archive holds no design stores the same column types as one
    that does (a criterion's name is text with no rows too), so the study's archives are read
    as one (a run of ``range_mm = [200, 300]`` stored worst_at_200 as double and broke it)."""
    from study.experiments.spacing import spacing_rows
    from study.search.problem import range_problem

    problem = range_problem(_with_range(tmp_path).for_study("engineering"))
    x = to_core(named_design_deg("paper-x"))
    z = np.concatenate([x, *[x[[13, 9]]] * 3])[None, :]
    served = spacing_rows(problem, z)
    for seed, rows in ((1, spacing_rows(problem, z[:0])), (2, served)):
        (tmp_path / "archive" / f"seed={seed}").mkdir(parents=True)
        rows.to_parquet(tmp_path / "archive" / f"seed={seed}" / "archive.parquet")
    both = pd.read_parquet(tmp_path / "archive")
    assert len(both) == 1 and both["worst_at_304.5"].tolist() == served["worst_at_304.5"].tolist()


def test_a_growers_range_is_part_of_the_engineering_runs_identity_only(tmp_path):
    """A wider range changes the engineering study's run hash, not the paper study's; with the
    configured spacing alone, the keys that define the range leave every run hash as it is."""
    wide = _with_range(tmp_path)
    assert run_hash(wide.for_study("engineering"), "nsga2") != run_hash(CFG.for_study("engineering"), "nsga2")
    assert run_hash(wide.for_study("paper"), "nsga2") == run_hash(CFG.for_study("paper"), "nsga2")
    f = tmp_path / "limit.toml"
    f.write_text("[spacing]\nreceiving_shift_max_mm = 6.0\n")
    other = load_config(f)
    assert run_hash(other.for_study("engineering"), "nsga2") == run_hash(
        CFG.for_study("engineering"), "nsga2"
    )


# ---------------------------------------------------------------- tools/crank_span.py


def test_the_crank_span_continuation_bounds_l3_and_ends_at_the_adjustment_alone():
    # tools/crank_span.py: from the adjustable crank's layout (gamma, l3) into gamma, theta1 and
    # l3, theta1 at the design's own value; the bound's columns are |l3_S - l3| - delta, the
    # objective the largest of them; with every l3_S at l3 the problem is the adjustment alone's
    from checkout_tools import tool

    from study.search.retune import Adjustment, SpacingProblem

    span = tool("crank_span")
    grid = [280.0, 290.0, 300.0]
    crank, target = Adjustment(("gamma_deg", "l3_mm")), Adjustment(("gamma_deg", "theta1_deg", "l3_mm"))
    x = near_paper(7, 3)
    l3, g, t1 = span.L3, span.DESIGN_COLUMNS.index("gamma_deg"), span.DESIGN_COLUMNS.index("theta1_deg")
    z = np.column_stack([x, x[:, g] + 0.1, x[:, l3] - 1.0, x[:, g] + 0.2, x[:, l3] + 0.5])  # 280, 290
    bounded = span.Bounded(CFG, target, grid, 0.75)
    zt = span.relaid(bounded, z, crank)
    assert zt.shape == (3, 14 + 2 * 3)
    np.testing.assert_array_equal(zt[:, 14:], np.column_stack(
        [z[:, 14], x[:, t1], z[:, 15], z[:, 16], x[:, t1], z[:, 17]]))  # fmt: skip
    F, G = bounded.evaluate_fg(zt)
    np.testing.assert_allclose(G[:, -2:], [[1.0 - 0.75, 0.5 - 0.75]] * 3, atol=1e-12)
    np.testing.assert_allclose(F, np.ones((3, 5)), atol=1e-12)  # the largest |l3_S - l3|
    plain = SpacingProblem(CFG, target, grid)
    np.testing.assert_array_equal(G[:, :-2], plain.evaluate_fg(zt)[1])
    alone = SpacingProblem(CFG, Adjustment(("gamma_deg", "theta1_deg")), grid)
    flat = zt.copy()
    flat[:, [16, 19]] = x[:, [l3]]  # l3 not adjusted
    G_alone = alone.evaluate_fg(span.relaid(alone, flat, target))[1]
    np.testing.assert_array_equal(plain.evaluate_fg(flat)[1], G_alone)


def test_the_crank_span_margin_tightens_the_search_limits_and_nothing_else():
    # --margin 0.1: each maximum of TIGHTENED times 0.9, the transmission's minimum times 1.1;
    # the height's and the drive's limits, the model and the goals as they were
    from checkout_tools import tool

    span = tool("crank_span")
    t = span.tightened(CFG, 0.1)
    a, b = CFG.acceptance, t.acceptance
    assert b.hole_width_max == pytest.approx(0.9 * a.hole_width_max)
    assert b.swing_abs_max == pytest.approx(0.9 * a.swing_abs_max)
    assert b.swing_range_max == pytest.approx(0.9 * a.swing_range_max)
    assert b.vx_max_share == pytest.approx(0.9 * a.vx_max_share)
    assert b.min_transmission == pytest.approx(1.1 * a.min_transmission)
    assert (b.height_max, b.drive_torque_peak_max) == (a.height_max, a.drive_torque_peak_max)
    for key in span.TIGHTENED["spacing"]:
        assert t["spacing"][key] == pytest.approx(0.9 * CFG["spacing"][key])
    assert t.model == CFG.model and t.bounds == CFG.bounds
    assert span.tightened(CFG, 0.0).acceptance == a


@pytest.mark.parametrize(
    "args, words",
    [
        (["--margin", "0.6"], "--margin 0.6"),
        (["--margin", "-0.1"], "--margin -0.1"),
        (["--made", "-1"], "--made -1"),
    ],
)
def test_the_crank_span_refuses_a_bad_margin_or_count_in_one_line(tmp_path, args, words):
    import subprocess
    import sys

    from checkout_tools import TOOLS

    out = tmp_path / "out.json"
    r = subprocess.run([sys.executable, str(TOOLS / "crank_span.py"), str(out), "gamma", *args],
                       capture_output=True, text=True)  # fmt: skip
    assert (
        r.returncode == 2 and r.stderr.count("\n") == 1 and words in r.stderr and "Traceback" not in r.stderr
    )
    assert not out.exists()


def test_the_multi_spacing_problem_searches_within_the_configured_bounds(tmp_path):
    # [bounds] theta1_deg = [0, 135]: theta1's bounds in the design's column and in each
    # spacing's setting of it (pivot B about A adjustable), in radians; every other bound the
    # paper's; a setting is snapped and judged within the same bounds
    from study.search.retune import Adjustment, SpacingProblem

    wide_cfg = _with_range(tmp_path, "[bounds]\ntheta1_deg = [0.0, 135.0]\n")
    adjustment = Adjustment(("gamma_deg", "theta1_deg"))
    paper = SpacingProblem(CFG, adjustment, [280.0, 290.0, 300.0])
    wide = SpacingProblem(wide_cfg, adjustment, [280.0, 290.0, 300.0])
    t1 = DESIGN_COLUMNS.index("theta1_deg")
    moved = [t1, 14 + 1, 14 + 2 + 1]  # the design's theta1, then theta1 at 280 and 290 mm
    np.testing.assert_allclose(wide.xu[moved], np.radians(135.0), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(wide.xl[moved], 0.0)
    kept = np.setdiff1d(np.arange(paper.n_var), moved)
    np.testing.assert_array_equal(wide.xl[kept], paper.xl[kept])
    np.testing.assert_array_equal(wide.xu[kept], paper.xu[kept])
    assert paper.xu[t1] == pytest.approx(np.radians(90.0))  # the paper's bound, for contrast
    lb, ub = adjustment.bounds(wide_cfg)
    np.testing.assert_allclose(ub, np.radians([360.0, 135.0]))


def _config_with(tmp_path, text: str) -> Path:
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


def test_the_crank_span_refuses_a_bad_configuration_in_one_line(tmp_path):
    import subprocess
    import sys

    from checkout_tools import TOOLS

    bad = _config_with(tmp_path, "[bounds]\ntheta1_deg = [135.0, 0.0]\n")
    out = tmp_path / "out.json"
    cmd = [sys.executable, str(TOOLS / "crank_span.py"), str(out), "gamma", "--config", str(bad)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "theta1_deg" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists() and not out.with_suffix(".npy").exists()


@pytest.mark.parametrize("value", ["-1", "x"])
def test_a_bad_reach_retries_gets_one_message_and_exit_2(tmp_path, capsys, value):
    """``python -m study spacing --reach-retries N``: N a whole number, at least 0; otherwise a
    message naming the option, exit 2, nothing written."""
    from study.app.cli import main

    try:
        code = main(["spacing", "--reach-retries", value, "--data", str(tmp_path / "d")])
    except SystemExit as e:  # argparse's own refusal of a non-integer
        code = e.code
    err = capsys.readouterr().err
    assert code == 2 and "--reach-retries" in err and "Traceback" not in err
    assert not (tmp_path / "d").exists()
