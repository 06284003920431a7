"""Sensitivity sweeps, tolerances, Sobol indices (issue 6)."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from study.errors import InputError
from study.experiments.sensitivity import (
    SensitivitySettings,
    intervals,
    local_table,
    monte_carlo,
    sobol,
    sweeps,
)
from study.inputs.designs import named_design_deg
from study.model.metrics import evaluate
from study.model.units import DESIGN_COLUMNS, to_core

S = SensitivitySettings(points=9, mc_samples=50, sobol_n=8, samples=360)
F = ["f1", "f2", "f3", "f4", "f5"]


@pytest.fixture(scope="module")
def sw():
    return sweeps(named_design_deg("paper"), "paper", S)


def test_sweep_centre_is_the_baseline_exactly(sw):
    base = evaluate(to_core(named_design_deg("paper")), samples=S.samples)
    centre = sw[sw["span"] == "local"].groupby("parameter").nth(S.points // 2)
    assert len(centre) == 14
    for _, row in centre.iterrows():
        np.testing.assert_array_equal(row[list(DESIGN_COLUMNS)].to_numpy(float), named_design_deg("paper"))
        np.testing.assert_array_equal(row[F].to_numpy(float), base.f[0])


def test_the_sweeps_are_scaled_by_the_configurations_search_box(sw, tmp_path):
    """With ``[bounds] theta1_deg = [0, 135]`` the sweeps of theta1 cover 0..135 deg (the whole
    box) and +-span of its 135 deg; the ranking's linearised change is the derivative times 135;
    every other parameter is swept as in the paper's box."""
    from study.inputs.config import load_config

    path = tmp_path / "study.toml"
    path.write_text("[bounds]\ntheta1_deg = [0.0, 135.0]\n")
    box = load_config(str(path)).bounds
    wide = sweeps(named_design_deg("paper"), "paper", S, bounds=box)

    def values(frame, span, p):
        return frame[(frame["span"] == span) & (frame["parameter"] == p)]["value"].to_numpy()

    assert (values(wide, "bounds", "theta1_deg").min(), values(wide, "bounds", "theta1_deg").max()) == (
        0.0,
        135.0,
    )
    np.testing.assert_allclose(np.ptp(values(wide, "local", "theta1_deg")), 2 * S.span * 135.0)
    np.testing.assert_allclose(np.ptp(values(sw, "local", "theta1_deg")), 2 * S.span * 90.0)
    np.testing.assert_array_equal(values(wide, "bounds", "l1_mm"), values(sw, "bounds", "l1_mm"))
    loc = local_table(wide, S.points, box).set_index("parameter")
    assert loc.loc["theta1_deg", "range_f1"] == pytest.approx(135.0 * loc.loc["theta1_deg", "d_f1"])
    assert not loc.equals(local_table(wide, S.points).set_index("parameter"))  # the paper's 90 deg


def test_local_sensitivity_is_a_finite_difference_of_the_model(sw):
    loc = local_table(sw, S.points).set_index("parameter")
    x0 = named_design_deg("paper")
    for p in ("l1_mm", "gamma_deg"):
        j = DESIGN_COLUMNS.index(p)
        g = sw[(sw["span"] == "local") & (sw["parameter"] == p)].reset_index(drop=True)
        c = S.points // 2
        lo, hi = x0.copy(), x0.copy()
        lo[j], hi[j] = g.loc[c - 1, "value"], g.loc[c + 1, "value"]
        Flo, Fhi = (evaluate(to_core(v), samples=S.samples).f[0] for v in (lo, hi))
        np.testing.assert_allclose(loc.loc[p, [f"d_{f}" for f in F]].to_numpy(float),
                                   (Fhi - Flo) / (hi[j] - lo[j]), rtol=1e-12)  # fmt: skip


def test_intervals_contain_the_baseline(sw):
    base = sw[sw["span"] == "local"].groupby("parameter").nth(S.points // 2).iloc[0].copy()
    for p in DESIGN_COLUMNS:
        base[p] = named_design_deg("paper")[DESIGN_COLUMNS.index(p)]
    itv = intervals(sw, base)
    ok = itv["assemblable_from"].notna()
    assert ok.all()  # the paper's design is assemblable, so every interval exists
    assert (itv["assemblable_from"] <= itv["baseline_value"] + 1e-9).all()
    assert (itv["assemblable_to"] >= itv["baseline_value"] - 1e-9).all()


def test_monte_carlo_is_reproducible_from_its_seed():
    x = named_design_deg("paper")
    a, b = monte_carlo(x, "p", S), monte_carlo(x, "p", S)
    pd.testing.assert_frame_equal(a, b)
    c = monte_carlo(x, "p", SensitivitySettings(**{**S.__dict__, "seed": 1}))
    assert not np.array_equal(a["height_mm"], c["height_mm"])
    lengths = a[[c for c in DESIGN_COLUMNS if c.endswith("_mm")]].to_numpy() - x[:9]
    assert np.abs(lengths).max() <= S.tol_mm + 1e-12


def test_sobol_over_an_assemblable_box():
    """Saltelli's estimator needs a mechanism at every sample: the box shrinks until every sample
    of the recorded size can be assembled (checked independently with the reference model)."""
    from study.inputs.designs import bounds_deg
    from study.model.metrics import evaluate
    from study.model.units import to_core

    s = SensitivitySettings(**{**S.__dict__, "span": 0.10})
    sb = sobol(named_design_deg("paper"), "paper", s)
    assert set(sb["output"]) == set(F)
    # Saltelli sampling without second-order indices takes N (D + 2) samples (SALib docs)
    assert (sb["n_samples"] == s.sobol_n * (14 + 2)).all()
    assert sb[["S1", "ST", "S1_conf", "ST_conf"]].notna().all().all()
    span = sb["box_span"].iloc[0]
    assert 0 < span <= s.span
    from SALib.sample import sobol as sobol_sample

    lb, ub = bounds_deg()
    x0 = named_design_deg("paper")
    half = span * (ub - lb)
    problem = {"num_vars": 14, "names": [str(k) for k in range(14)],
               "bounds": [[x0[j] - half[j], x0[j] + half[j]] for j in range(14)]}  # fmt: skip
    X = sobol_sample.sample(problem, s.sobol_n, calc_second_order=False, seed=s.seed)
    assert evaluate(to_core(X), samples=s.samples).assemblable.all()


def test_no_sobol_box_around_an_unassemblable_design():
    """x0 (fgoalattain's start, section 3.4) cannot be assembled (dyad GHC fails): no box."""
    assert sobol(named_design_deg("x0"), "x0", S).empty


@pytest.mark.parametrize(
    "kw, needle",
    [({"span": -0.1}, "--span"), ({"points": 0}, "--points"), ({"points": 4}, "odd"),
     ({"parameters": ("l11_mm",)}, "unknown parameter 'l11_mm'"), ({"tol_mm": -1.0}, "--tol-mm"),
     ({"sobol_n": 10}, "power of 2"), ({"distribution": "cauchy"}, "cauchy")],
)  # fmt: skip
def test_bad_options(kw, needle):
    with pytest.raises(InputError, match=needle):
        SensitivitySettings(**kw).validate()


def test_cli_bad_option_fails_before_work(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "study", "sensitivity", "--design", "paper", "--points", "0",
         "--data", str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert p.returncode == 2 and "--points" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "sensitivity").exists()


def test_tolerance_share_of_known_designs():
    """paper-x passes every limit, its transmission angle at E only by 0.03 deg (30.03 against
    30): many manufactured copies fall below it. x0 cannot be assembled: none is accepted. The
    share is that of an independent count with the reference model on the same copies."""
    from study.experiments.sensitivity import tolerance_share
    from study.inputs.config import load_config
    from study.model.metrics import evaluate

    cfg = load_config()
    share = tolerance_share(np.vstack([named_design_deg("paper-x"), named_design_deg("x0")]), cfg, n=32)
    assert 0.0 < share[0] < 1.0 and share[1] == 0.0
    assert cfg["robustness"]["length_tolerance_mm"] == 0.1 and cfg["robustness"]["angle_tolerance_deg"] == 0.1
    rng = np.random.default_rng(cfg["robustness"]["seed"])
    tol = np.array([0.1] * 9 + [0.1] * 5)
    copies = named_design_deg("paper-x")[None, :] + rng.uniform(-1.0, 1.0, (32, 14)) * tol
    ev = evaluate(to_core(copies), **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance)
    ok = np.all(ev.g <= 0, axis=1) & ev.assemblable
    assert share[0] == pytest.approx(ok.mean())
    tight = cfg.replace(robustness={**cfg.as_dict()["robustness"], "length_tolerance_mm": 0.0,
                                    "angle_tolerance_deg": 0.0})  # fmt: skip
    assert tolerance_share(named_design_deg("paper-x")[None, :], tight, n=8)[0] == 1.0  # exact copies


def test_sobol_confidence_intervals_are_seeded():
    """The same seed gives the same S1_conf and ST_conf, whatever numpy's global state (SALib
    leaves its bootstrap unseeded for a falsy seed, and the default seed is 0)."""
    from study.experiments.sensitivity import sobol
    from study.inputs.designs import named_design_deg

    s = SensitivitySettings(sobol_n=8, samples=90, seed=0)
    x = named_design_deg("paper")
    a = sobol(x, "paper", s)
    np.random.seed(123)  # noqa: NPY002 (the global state the test perturbs on purpose)
    np.random.rand(17)  # noqa: NPY002
    b = sobol(x, "paper", s)
    pd.testing.assert_frame_equal(a, b)
