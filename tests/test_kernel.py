"""The compiled kernel agrees with the readable reference (issue 3)."""

import numpy as np
import pytest
from conftest import random_designs

from study.model.dynamics import MassModel
from study.model.kernel import evaluate_fg
from study.model.metrics import DEG, Acceptance, Goals, Stages, evaluate

RTOL = 1e-9


def _agree(x, samples, goals=Goals()):
    ev = evaluate(x, samples=samples, goals=goals, stages=None)
    F, G = evaluate_fg(x, goals=goals, samples=samples)
    np.testing.assert_allclose(F, ev.f, rtol=RTOL, atol=RTOL)
    np.testing.assert_allclose(G, ev.g, rtol=RTOL, atol=RTOL)
    return ev


@pytest.mark.parametrize("samples", [90, 360, 1000])
def test_kernel_matches_reference_on_random_designs(samples):
    x = random_designs(1500, seed=samples)
    ev = _agree(x, samples)
    assert 0.1 < ev.assemblable.mean() < 0.9  # both kinds were checked


def test_kernel_matches_reference_on_paper_designs(paper, paper_x):
    from study.inputs.designs import named_design_deg
    from study.model.units import to_core

    x = np.vstack([paper, paper_x, to_core(named_design_deg("x0"))])
    _agree(x, 360)


def test_kernel_matches_reference_across_the_wrap():
    x = random_designs(6000, seed=21)
    ev = evaluate(x, stages=None)
    lo = np.degrees(ev.metrics["theta3_lowest"])
    th_hi = np.degrees(ev.metrics["theta10_max"])
    wrap = ((lo < 10) | (lo > 350)) | ((th_hi > 360) & (np.degrees(ev.metrics["theta10_min"]) < 360))
    assert wrap.sum() > 50
    _agree(x[wrap], 360)


def test_kernel_transmission_constraint():
    _agree(random_designs(500, seed=4), 360, Goals(min_transmission=40 * DEG))


def test_kernel_computes_the_continuous_definition_only(paper_x):
    with pytest.raises(ValueError, match="'sampled'"):
        evaluate_fg(paper_x, goals=Goals(bands="sampled"))
    with pytest.raises(ValueError, match="'nearest'"):
        evaluate_fg(paper_x, goals=Goals(bands="nearest"))


@pytest.mark.parametrize("stages", [Stages(), Stages.paper_fixed()], ids=["anchored", "fixed"])
def test_kernel_acceptance_constraints_match_reference(stages, paper_x):
    """With acceptance limits the kernel's G holds the same seven graded columns as the reference,
    for assemblable and unassemblable designs alike (and with g5), the drive's against a limit
    with the default mass model."""
    x = np.vstack([paper_x, random_designs(800, seed=11)])
    goals = Goals(min_transmission=30 * DEG)
    acceptance = Acceptance(drive_torque_peak_max=16.0)
    ev = evaluate(x, goals=goals, stages=stages, acceptance=acceptance, mass=MassModel())
    F, G = evaluate_fg(x, goals=goals, stages=stages, acceptance=acceptance, mass=MassModel())
    assert G.shape == (len(x), 12) and np.all(np.isfinite(G))
    assert (G[:, -1] > 0).any() and (G[:, -1] < 0).any()  # the drive's limit binds some
    np.testing.assert_allclose(F, ev.f, rtol=RTOL, atol=RTOL)
    np.testing.assert_allclose(G, ev.g, rtol=RTOL, atol=RTOL)
    assert 0.1 < ev.assemblable.mean() < 0.9
    assert np.all(G[0, 5:] < 0)  # paper-x passes


def test_kernel_compiles_one_signature_for_every_use(paper_x):
    """With or without acceptance limits, g5, integer goal values, a strided design array or a
    strided ``metrics_out``, the compiled body gets the same argument types: one compilation
    (each further signature costs about 15 s on a fresh cache). The strided ``metrics_out`` is
    filled as a contiguous one is."""
    from study.model.kernel import KERNEL_METRICS, _evaluate

    x = np.vstack([paper_x, random_designs(40, seed=3)])
    evaluate_fg(x[::2])
    evaluate_fg(x, goals=Goals(height=300, min_transmission=30 * DEG))
    A = np.empty((len(x), len(KERNEL_METRICS)))
    evaluate_fg(x, acceptance=Acceptance(), metrics_out=A)
    wide = np.full((len(x), 2 * len(KERNEL_METRICS)), -1.0)
    strided = wide[:, ::2]
    assert not strided.flags.c_contiguous
    evaluate_fg(x, acceptance=Acceptance(), metrics_out=strided)
    np.testing.assert_array_equal(strided, A)
    assert np.all(wide[:, 1::2] == -1.0)  # only its own columns written
    assert len(_evaluate.signatures) == 1, _evaluate.signatures
