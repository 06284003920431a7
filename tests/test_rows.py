"""The stored rows from the compiled kernels (issue 27 item 6): ``results.rows.kernel_evaluation``
gives every column of ``design_frame`` the reference path (``reference_evaluation``, the readable
``metrics.evaluate``) gives, and a design's row does not depend on the others evaluated with it."""

import numpy as np
import pandas as pd
import pytest

import study.results.rows as rows
from study.inputs.designs import design_names, named_design_deg
from study.model.units import to_core
from study.search.problem import paper_objectives, random_designs


def _designs(n: int, seed: int) -> np.ndarray:
    """The named designs, then n random ones within the paper's bounds (``bounds_deg``). [mm, rad]"""
    named = np.array([to_core(named_design_deg(name)) for name in design_names()])
    return np.vstack([named, random_designs(n, np.random.default_rng(seed))])


def _variant(cfg, name):
    """The tiny configuration, or one with the paper's fixed stage windows, a wide receiving stage,
    the transmission goal g5 and the paper's 360 crank samples."""
    if name == "tiny":
        return cfg
    raw = cfg.as_dict()
    return cfg.replace(
        stages={**raw["stages"], "anchor": 111.0, "receiving_deg": [-40.0, 30.0]},
        goals={**raw["goals"], "min_transmission_deg": 25.0},
        problem={**raw["problem"], "samples": 360},
    )


def _reference_frame(x, cfg, f_paper, monkeypatch):
    """``design_frame`` with every evaluation (paper-x's reference row too) by the reference path."""
    with monkeypatch.context() as m:
        m.setattr(rows, "evaluate_rows", rows.reference_evaluation)
        return rows.design_frame(x, cfg, f_paper)


def assert_same_columns(kernel: pd.DataFrame, reference: pd.DataFrame) -> None:
    """Every column equal: verdicts exactly, numbers to 1e-9 relative and absolute, NaN where the
    other has NaN."""
    assert list(kernel.columns) == list(reference.columns)
    for name in reference.columns:
        a, b = kernel[name].to_numpy(), reference[name].to_numpy()
        if b.dtype == bool:
            assert a.dtype == bool, name
            np.testing.assert_array_equal(a, b, err_msg=name)
        else:
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9, equal_nan=True, err_msg=name)


@pytest.mark.parametrize("variant", ["tiny", "fixed stages, g5, 360 samples"])
def test_kernel_rows_equal_the_reference_rows(cfg, variant, monkeypatch):
    c = _variant(cfg, variant)
    assert c.goals.bands == "continuous"
    n = 1500 if variant == "tiny" else 300
    x = _designs(n, seed=27)
    f_paper = paper_objectives(c.samples, c.mechanism, c.goals)
    kernel = rows.design_frame(x, c, f_paper)
    ev = rows.evaluate_rows(x[:3], c)
    assert ev.kinematics is None  # the kernels' evaluation: no cycle
    reference = _reference_frame(x, c, f_paper, monkeypatch)
    ok = reference["assemblable"].to_numpy()
    named = dict(zip(design_names(), ok))
    assert named["paper"] and named["paper-x"] and 0.1 < ok.mean() < 0.9  # both kinds
    assert reference["accepted"].any() and not reference["accepted"].all()
    # the stage windows wrap past 2 pi for some designs, and the unassemblable ones have no rates
    ends = reference[["crank_planting_end_deg", "crank_receiving_end_deg"]].to_numpy()
    assert (ends > 360.0).any()
    assert reference["vy_at_lowest_m_s"][~ok].isna().any() and reference["vy_at_lowest_m_s"][ok].notna().all()
    assert_same_columns(kernel, reference)


def test_kernel_rows_fail_the_comparison_where_a_metric_is_off(cfg, monkeypatch):
    """The comparison above can fail: one metric off by 1e-7 rad in the kernel's rows is caught."""
    x = _designs(40, seed=3)
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    reference = _reference_frame(x, cfg, f_paper, monkeypatch)
    kernel_evaluation = rows.kernel_evaluation

    def off(x, c):
        ev = kernel_evaluation(x, c)
        ev.metrics["psi_receiving_max"] = ev.metrics["psi_receiving_max"] + 1e-7
        return ev

    with monkeypatch.context() as m:
        m.setattr(rows, "kernel_evaluation", off)
        kernel = rows.design_frame(x, cfg, f_paper)
    with pytest.raises(AssertionError, match="swing_receiving_max"):
        assert_same_columns(kernel, reference)


def test_a_design_row_alone_equals_its_row_in_a_batch(cfg):
    """The kernels' rows do not depend on the batch: a design's row alone is its row among 50
    designs, bit for bit, and in chunks of 7."""
    x = _designs(50 - len(design_names()), seed=11)
    f_paper = paper_objectives(cfg.samples, cfg.mechanism, cfg.goals)
    batch = rows.design_frame(x, cfg, f_paper)
    assert batch["assemblable"].any() and not batch["assemblable"].all()
    pd.testing.assert_frame_equal(rows.design_frame(x, cfg, f_paper, chunk=7), batch, check_exact=True)
    picks = [0, *np.flatnonzero(batch["assemblable"])[:3], *np.flatnonzero(~batch["assemblable"])[:3], 49]
    for n in picks:
        alone = rows.design_frame(x[n : n + 1], cfg, f_paper)
        pd.testing.assert_frame_equal(alone, batch.iloc[[n]].reset_index(drop=True), check_exact=True)


def test_the_sampled_bands_take_the_reference_path(cfg):
    """``[goals] bands = "sampled"``, which the kernel does not compute: the reference evaluation,
    with its kinematics."""
    sampled = cfg.replace(goals={**cfg.as_dict()["goals"], "bands": "sampled"})
    ev = rows.evaluate_rows(_designs(5, seed=1), sampled)
    assert ev.kinematics is not None
    assert rows.evaluate_rows(_designs(5, seed=1), cfg).kinematics is None


def test_records_of_the_kernels_evaluation_name_the_failing_dyad_as_the_reference(cfg):
    """An evaluation without kinematics (the kernels') gives the CLI's records, the failing dyad
    included, with its mechanism and samples; without them, and for a cycle, it says what it lacks."""
    from study.model.records import columns, cycle_columns, records

    x = _designs(30, seed=5)
    kernel, reference = rows.kernel_evaluation(x, cfg), rows.reference_evaluation(x, cfg)
    assert not reference.assemblable.all()
    got = records(kernel, cfg.acceptance, cfg.mechanism, cfg.samples)
    want = records(reference, cfg.acceptance)
    assert [r["failure"] for r in got] == [r["failure"] for r in want]
    assert [r["accepted"] for r in got] == [r["accepted"] for r in want]
    with pytest.raises(ValueError, match="mechanism and samples"):
        columns(kernel, cfg.acceptance)
    with pytest.raises(ValueError, match="mechanism and samples"):
        records(kernel, cfg.acceptance, cfg.mechanism)
    with pytest.raises(ValueError, match="no cycle"):
        cycle_columns(kernel)
