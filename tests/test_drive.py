"""What it takes to drive a design (issue 19): the mass model in the configuration, the drive's
acceptance limit, the dynamics in `study evaluate --json` and the planting rate."""

import json

import numpy as np
import pytest
from conftest import random_designs
from dynamics_reference import reference

from study.app.cli import main
from study.inputs.config import DRIVE_TIE, load_config
from study.model.dynamics import MassModel
from study.model.kernel_dynamics import DYNAMICS_METRICS
from study.model.kinematics import crank_grid
from study.model.units import from_core


def evaluate_json(capsys, *args) -> dict:
    assert main(["evaluate", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_evaluate_json_carries_the_dynamics_and_the_drive_verdict(capsys):
    rec = evaluate_json(capsys, "--design", "paper-x")
    for name in DYNAMICS_METRICS:
        assert np.isfinite(rec[name]), name
    assert rec["drive_torque_peak_N_m"] == pytest.approx(13.35, abs=0.01)  # issue 19: 13.3 N m
    # the default limit is paper-x's own peak at the configured operating point: it passes
    assert rec["accept_drive"] is True and rec["accepted"] is True and rec["a_drive"] <= 0


def _clear_of_dead_points(n: int, seed: int) -> np.ndarray:
    from study.model.metrics import evaluate, min_transmission

    x = random_designs(4000, seed)
    ev = evaluate(x, stages=None)
    return x[ev.assemblable & (min_transmission(ev.kinematics) > np.radians(10))][:n]


def test_evaluate_json_agrees_with_an_independent_computation(capsys):
    """For random assemblable designs: peak and rms drive torque and peak shaking force from
    `study evaluate --json` against the independent 18 x 18 Newton-Euler reference
    (tests/dynamics_reference.py: positions solved and differenced afresh), to 1 %."""
    x = _clear_of_dead_points(3, seed=21)
    assert len(x) == 3
    th = crank_grid(360)
    for design in x:
        text = ",".join(f"{v:.12g}" for v in from_core(design))
        rec = evaluate_json(capsys, "--x", text)
        ref = reference(design, th, 2 * np.pi, MassModel())
        T = ref["T_AD"] + ref["T_BF"]
        frame = ref["F_A"] + ref["F_B"] + ref["F_C"]  # the bearing loads on the frame [N]
        lengths_m = (design[[2, 5, 3, 4, 6, 7, 8]].sum() + 300.0) / 1000.0  # the eight moving bars
        weight = 9.81 * (1.18 * lengths_m + 1.5)  # [N], the default mass model
        assert rec["drive_torque_peak_N_m"] == pytest.approx(np.max(np.abs(T)), rel=0.01)
        assert rec["drive_torque_rms_N_m"] == pytest.approx(np.sqrt(np.mean(T**2)), rel=0.01)
        # beyond its weight (which pulls down, -y): what the mechanism shakes the frame with
        assert rec["shaking_force_peak_N"] == pytest.approx(np.max(np.abs(frame + 1j * weight)), rel=0.01)


def test_the_rate_keeps_the_spacing_and_scales_the_inertia(capsys):
    base = evaluate_json(capsys, "--design", "paper-x")
    fast = evaluate_json(capsys, "--design", "paper-x", "--rate", "120")
    # one plant per turn: the spacing is kept, so the path and f1..f5 stay; vx scales with the rate
    assert fast["f"] == pytest.approx(base["f"], abs=1e-9)
    assert fast["vx_at_lowest_m_s"] == pytest.approx(2 * base["vx_at_lowest_m_s"], rel=1e-9)
    assert fast["drive_torque_peak_N_m"] > 2 * base["drive_torque_peak_N_m"]
    assert fast["accept_drive"] is True  # the limit follows paper-x to the rate


@pytest.mark.parametrize("rate", ["0", "-60", "inf", "nan", "fast"])
def test_a_bad_rate_is_refused(rate, capsys):
    assert main(["evaluate", "--design", "paper-x", "--rate", rate]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--rate" in err


BAD = [
    ("dynamics", "link_mass_kg_per_m", "0.0"),
    ("dynamics", "link_mass_kg_per_m", "nan"),
    ("dynamics", "planting_unit_mass_kg", "-1.5"),
    ("dynamics", "planting_unit_inertia_kg_m2", "-0.01"),
    ("dynamics", "planting_unit_offset_mm", "301.0"),
    ("dynamics", "planting_unit_offset_mm", "-1.0"),
    ("dynamics", "gravity_m_s2", "inf"),
    ("dynamics", "soil_force_N", "nan"),
    ("acceptance", "drive_torque_peak_max_N_m", "0.0"),
    ("acceptance", "drive_torque_peak_max_N_m", '"paper"'),
]


@pytest.mark.parametrize("section, key, value", BAD)
def test_a_bad_mass_model_or_drive_limit_is_refused(section, key, value, tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text(f"[{section}]\n{key} = {value}\n")
    assert main(["evaluate", "--config", str(path), "--design", "paper-x"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"[{section}] {key}" in err and "Traceback" not in err


def test_a_number_as_drive_limit_and_the_mass_model_take_effect(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text(
        "[acceptance]\ndrive_torque_peak_max_N_m = 10.0\n[dynamics]\nplanting_unit_mass_kg = 3.0\n"
    )
    cfg = load_config(path)
    assert cfg.acceptance.drive_torque_peak_max == 10.0 and cfg.mass.planting_unit_mass_kg == 3.0
    rec = evaluate_json(capsys, "--config", str(path), "--design", "paper-x")
    assert rec["drive_torque_peak_N_m"] > 13.35 and rec["accept_drive"] is False and not rec["accepted"]


def test_the_default_limit_is_paper_x_at_the_configured_operating_point(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text("[mechanism]\ncrank_speed_r_min = 90.0\nforward_speed_m_s = 0.45\n")
    slow, fast = load_config(), load_config(path)
    assert fast.acceptance.drive_torque_peak_max > slow.acceptance.drive_torque_peak_max
    # paper-x's own peak and the 1 % tie of "beats paper-x everywhere"
    assert slow.acceptance.drive_torque_peak_max == pytest.approx(13.35 * (1 + DRIVE_TIE), abs=0.01)
