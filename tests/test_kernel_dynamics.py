"""The compiled kinetostatics (study.model.kernel_dynamics) against the reference
(study.model.dynamics), as the kernel of f and g is tested against its reference."""

import numpy as np
import pytest
from conftest import random_designs

from study.model.dynamics import MassModel, evaluate_dynamics
from study.model.kernel_dynamics import DYNAMICS_METRICS, dynamics_metrics
from study.model.kinematics import Mechanism

MASSES = {
    "default": MassModel(),
    "soil": MassModel(soil_force_N=80.0, soil_depth_mm=60.0),
    "no gravity": MassModel(gravity_m_s2=0.0),
    "heavy unit": MassModel(planting_unit_mass_kg=3.0, planting_unit_offset_mm=100.0),
}


@pytest.mark.parametrize("name", sorted(MASSES))
@pytest.mark.parametrize("omega", [2 * np.pi, 4 * np.pi])
def test_kernel_agrees_with_the_reference(name, omega, paper_x):
    x = np.vstack([paper_x, random_designs(400, 7)])
    mechanism = Mechanism(omega=omega)
    k = dynamics_metrics(x, mechanism, MASSES[name], 180)
    r = evaluate_dynamics(x, mechanism, MASSES[name], 180)
    assert list(r) == list(DYNAMICS_METRICS)
    for j, key in enumerate(r):
        np.testing.assert_array_equal(np.isnan(k[:, j]), np.isnan(r[key]), err_msg=key)
        np.testing.assert_allclose(k[:, j], r[key], rtol=1e-9, atol=1e-9, err_msg=key)
    assert np.isfinite(k[0]).all() and np.isfinite(k[:, 0]).sum() > 50


def test_the_soil_force_changes_the_torque(paper_x):
    """The control of the soil case above: a soil force is not silently ignored."""
    free = dynamics_metrics(paper_x, Mechanism(), MassModel(), 360)
    soil = dynamics_metrics(paper_x, Mechanism(), MASSES["soil"], 360)
    rms, shaking = (
        DYNAMICS_METRICS.index("drive_torque_rms_N_m"),
        DYNAMICS_METRICS.index("shaking_force_peak_N"),
    )
    assert abs(soil[0, rms] - free[0, rms]) > 0.1 and soil[0, shaking] > free[0, shaking] + 10


def test_paper_x_drive_torque_and_shaking_force(paper_x):
    """Issue 19's figures for paper-x with the default mass model: 13.3 N m, 42.5 N."""
    k = dict(zip(DYNAMICS_METRICS, dynamics_metrics(paper_x, Mechanism(), MassModel(), 360)[0]))
    assert k["drive_torque_peak_N_m"] == pytest.approx(13.3, abs=0.05)
    assert k["shaking_force_peak_N"] == pytest.approx(42.5, abs=0.05)
