"""The study configuration (issue 14 item 1): one schema, the paper's defaults, one message per
bad value, and a hash that covers what changes a run's result and not the list of seeds."""

import dataclasses
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from study.errors import InputError
from study.inputs.config import (
    DRIVE_TIE,
    MODEL_DEFAULTS,
    ROBUSTNESS_DEFAULTS,
    build_config,
    check_seeds,
    load_config,
    packaged_path,
)
from study.inputs.designs import data_dir
from study.model.dynamics import MassModel
from study.model.kinematics import Mechanism
from study.model.metrics import DEG, Acceptance, Goals, Stages
from study.results.identity import run_hash

TINY = Path(__file__).with_name("tiny_study.toml")
OTHER_MACHINE = """
[mechanism]
forward_speed_m_s = 0.4
crank_speed_r_min = 80.0
[goals]
height_mm = 250.0
"""


def tiny_with(text: str, tmp_path: Path) -> Path:
    path = tmp_path / "study.toml"
    path.write_text(TINY.read_text() + text)
    return path


def test_defaults_are_the_papers():
    """Sections 3.1 and 3.2: v = 0.3 m/s, 60 r/min, l10 = 300 mm, the paper's assembly mode, and the
    goals 300 mm, 200/20 mm, 25/200 mm, 285..315 deg; the shipped study.toml says the same."""
    for cfg in (load_config(TINY), load_config(data_dir() / "study.toml")):
        assert cfg.mechanism == Mechanism()
        assert cfg.goals == Goals()
    m = load_config(TINY).mechanism
    assert m.v == 300.0 and math.isclose(m.omega, 2 * math.pi) and m.l10 == 300.0


def test_another_operating_point_and_goals(tmp_path):
    cfg = load_config(tiny_with(OTHER_MACHINE, tmp_path))
    assert cfg.mechanism.v == pytest.approx(400.0)
    assert cfg.mechanism.omega == pytest.approx(80 * 2 * math.pi / 60)
    assert cfg.goals.height == 250.0
    assert cfg.goals.lower_band == Goals().lower_band  # what the file does not say stays the paper's


def test_evaluate_follows_the_configuration(tmp_path):
    """0.4 m/s at 80 r/min travels 300 mm per revolution, as 0.3 m/s at 60 r/min: the same absolute
    path, so the same height, but every speed 80/60 times larger, and f1 measured from 250 mm."""
    path = tiny_with(OTHER_MACHINE, tmp_path)

    def evaluate(*extra):
        p = subprocess.run(
            [sys.executable, "-m", "study", "evaluate", "--design", "paper-x", "--json",
             "--samples", "360", *extra],
            capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout)

    paper, other = evaluate(), evaluate("--config", str(path))
    assert other["height_mm"] == pytest.approx(paper["height_mm"], abs=1e-9)
    assert other["f"][0] == pytest.approx(250.0 - other["height_mm"], abs=1e-9)
    assert other["vy_at_lowest_m_s"] == pytest.approx(paper["vy_at_lowest_m_s"] * 80 / 60, rel=1e-9)


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[mechanism]\nforward_speed_m_s = -0.3\n", "[mechanism] forward_speed_m_s = -0.3"),
        ("[mechanism]\ncrank_speed_r_min = 'fast'\n", "crank_speed_r_min = 'fast'"),
        ("[mechanism]\nsigma_E = 0\n", "[mechanism] sigma_E = 0 must be -1 or +1"),
        ("[mechanism]\nspeed = 1.0\n", "unknown key [mechanism] speed"),
        ("[goal]\nheight_mm = 250.0\n", "unknown section [goal]"),
        ("[goals]\nheight_mm = 0\n", "[goals] height_mm = 0"),
        ("[goals]\ntheta10_max_deg = 280.0\n", "[goals] theta10_max_deg = 280.0"),
        ("[goals]\nlower_band_mm = 400.0\n", "[goals] lower_band_mm = 400.0"),
        ("[goals]\nmin_transmission_deg = 95.0\n", "min_transmission_deg = 95.0"),
        ("[stages]\nanchor = 'highest'\n", "[stages] anchor = 'highest'"),
        ("[stages]\nplanting_deg = [6.0, -12.0]\n", "[stages] planting_deg = [6.0, -12.0]"),
        ("[robustness]\nlength_tolerance_mm = -0.1\n", "[robustness] length_tolerance_mm = -0.1"),
        ("[robustness]\nsamples = 0\n", "[robustness] samples = 0"),
        ("[robustness]\nmin_share = 1.5\n", "[robustness] min_share = 1.5"),
        ("[robustness]\ntolerance = 0.1\n", "unknown key [robustness] tolerance"),
    ],
)
def test_one_message_per_bad_value(tmp_path, text, needle):
    path = tiny_with(text, tmp_path)
    with pytest.raises(InputError) as err:
        load_config(path)
    assert needle in str(err.value)
    assert str(path) in str(err.value)  # the message names the file too


@pytest.mark.parametrize(
    "text, needle, model",
    [
        ("[stages]\nplanting_deg = [0.0, 360.0]\n", "[stages] planting_deg = [0.0, 360.0] needs two offsets",
         lambda: Stages(planting=(0.0, 2 * np.pi)).validate()),
        ("[stages]\nreceiving_deg = [1.0, 2.0, 3.0]\n", "[stages] receiving_deg = [1.0, 2.0, 3.0]", None),
        ("[acceptance]\nhole_depths_mm = [0.0, 100.0]\n", "[acceptance] hole_depths_mm = [0.0, 100.0]",
         lambda: Acceptance(hole_depths=(0.0, 100.0)).validate()),
        ("[dynamics]\nplanting_unit_offset_mm = 300.5\n", "planting_unit_offset_mm = 300.5 must lie within",
         lambda: MassModel(planting_unit_offset_mm=300.5).validate(300.0)),
    ],
)  # fmt: skip
def test_a_rule_between_fields_is_the_model_objects(tmp_path, text, needle, model):
    """A rule that joins fields (a window less than a turn wide, the hole's depths, the planting
    unit within GP) is the model object's ``validate`` (issue 29 item 1): the file refuses what
    the model refuses, with the file's message (a window of a whole turn passed the file's own
    check before and then failed inside the model)."""
    with pytest.raises(InputError) as err:
        load_config(tiny_with(text, tmp_path))
    assert needle in str(err.value)
    if model is not None:
        with pytest.raises(ValueError):
            model()


@pytest.mark.parametrize(
    "command", ["evaluate --design paper-x", "pareto", "report", "sensitivity --design paper"]
)
def test_every_command_takes_config_and_refuses_a_bad_one(tmp_path, command):
    path = tiny_with("[mechanism]\nduckbill_length_mm = -300\n", tmp_path)
    p = subprocess.run(
        [sys.executable, "-m", "study", *command.split(), "--config", str(path)],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )  # fmt: skip
    assert p.returncode == 2, p.stderr
    assert "duckbill_length_mm = -300" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert sorted(x.name for x in tmp_path.iterdir()) == ["study.toml"]  # nothing written


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        load_config(tmp_path / "nope.toml")
    (tmp_path / "bad.toml").write_text("[mechanism\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_config(tmp_path / "bad.toml")


def test_run_hash_covers_the_run_not_the_seed_list():
    cfg = load_config(TINY)
    raw = cfg.as_dict()
    more_seeds = build_config({**raw, "campaign": {**raw["campaign"], "seeds": [1, 2, 3]}})
    one_algorithm = build_config({**raw, "campaign": {**raw["campaign"], "algorithms": ["nsga2"]}})
    longer_nsga2 = build_config({**raw, "nsga2": {**raw["nsga2"], "n_gen": raw["nsga2"]["n_gen"] + 1}})
    faster = build_config({**raw, "mechanism": {"forward_speed_m_s": 0.31},
                           "spacing": {**raw["spacing"], "range_mm": [300.0, 310.0]}})  # fmt: skip
    for a in ("nsga2", "nsga3"):
        assert run_hash(more_seeds, a) == run_hash(cfg, a)
    assert run_hash(one_algorithm, "nsga2") == run_hash(cfg, "nsga2")
    assert run_hash(longer_nsga2, "nsga2") != run_hash(cfg, "nsga2")
    assert run_hash(longer_nsga2, "nsga3") == run_hash(cfg, "nsga3")  # another algorithm's settings
    assert run_hash(faster, "nsga3") != run_hash(cfg, "nsga3")  # the operating point changes results


def test_config_is_recorded_whole():
    cfg = load_config(TINY)
    raw = cfg.as_dict()
    assert raw["mechanism"]["forward_speed_m_s"] == 0.3 and raw["goals"]["height_mm"] == 300.0
    assert build_config(raw).as_dict() == raw  # what a result file records rebuilds the same config
    assert np.isclose(build_config(raw).goals.theta10_max, 315 * DEG)


def test_band_definition(tmp_path):
    assert load_config(TINY).goals.bands == "continuous"  # the study's default (issue 9)
    assert load_config(tiny_with('[goals]\nbands = "sampled"\n', tmp_path)).goals.bands == "sampled"
    with pytest.raises(InputError, match="bands = 'exact'"):
        load_config(tiny_with('[goals]\nbands = "exact"\n', tmp_path))


def test_stages_from_the_configuration(tmp_path):
    """Section 4's windows as offsets from the lowest point a; anchor = 111 (paper-x's a) gives
    the paper's fixed windows for every design."""
    from study.model.metrics import Stages

    assert load_config(TINY).stages == Stages()  # anchored to each design's own lowest point
    fixed = load_config(tiny_with("[stages]\nanchor = 111.0\n", tmp_path)).stages
    assert fixed.anchor == pytest.approx(Stages.paper_fixed().anchor)
    assert fixed.planting == pytest.approx(Stages().planting)


# ---------------------------------------------------------------- a file needs only what differs (issue 18)


def run_study(*args, cwd=None):
    p = subprocess.run([sys.executable, "-m", "study", *args], capture_output=True, text=True, timeout=600,
                       cwd=cwd)  # fmt: skip
    return p.returncode, p.stdout, p.stderr


def test_a_file_for_another_machine_needs_only_what_differs(tmp_path):
    """The README's three-key file: every other key takes the packaged study.toml's value, and the
    three take effect (80/60 times the speeds, f1 measured from 250 mm)."""
    path = tmp_path / "machine.toml"
    path.write_text(OTHER_MACHINE)
    cfg, packaged = load_config(path), load_config(packaged_path())
    assert cfg.mechanism.v == pytest.approx(400.0) and cfg.goals.height == 250.0
    for section in ("problem", "campaign", "hybrid", "nsga2", "nsga3", "history", "baseline", "compare"):
        assert cfg[section] == packaged[section], section
    assert cfg["mechanism"]["duckbill_length_mm"] == packaged["mechanism"]["duckbill_length_mm"]
    code, out, err = run_study("evaluate", "--config", str(path), "--design", "paper-x", "--json")
    assert code == 0, err
    _, base, _ = run_study("evaluate", "--design", "paper-x", "--json", cwd=tmp_path)
    other, paper = json.loads(out), json.loads(base)
    assert other["vx_at_lowest_m_s"] == pytest.approx(paper["vx_at_lowest_m_s"] * 80 / 60, rel=1e-9)
    assert other["f"][0] == pytest.approx(250.0 - other["height_mm"], abs=1e-9)
    assert other["f"][0] != pytest.approx(paper["f"][0])


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[hybrid]\npop_sise = 20\n", "unknown key [hybrid] pop_sise"),
        ("[nsga2]\nngen = 20\n", "unknown key [nsga2] ngen"),
        ("[compare.engineering]\nbudgets = 20\n", "unknown key [compare.engineering] budgets"),
        ("[machine]\nforward_speed_m_s = 0.4\n", "unknown section [machine]"),
    ],
)
def test_a_typo_is_refused_not_a_default(tmp_path, text, needle):
    path = tmp_path / "machine.toml"
    path.write_text(OTHER_MACHINE + text)
    code, out, err = run_study("evaluate", "--config", str(path), "--design", "paper-x")
    assert code == 2 and out == ""
    assert needle in err and str(path) in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_the_packaged_file_gives_the_same_config():
    """Merged over itself, the packaged study.toml gives exactly the configuration it gave read on
    its own (as before the merge); it states every key, and its model sections say what the
    default model objects say."""
    path = packaged_path()
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
    assert load_config(path) == build_config(raw, str(path))
    assert load_config(path).as_dict() == raw
    for section, defaults in MODEL_DEFAULTS.items():
        assert raw[section] == defaults, section


def test_defaults_are_defined_once():
    """The file-unit defaults are the default model objects' fields: built back, the same objects."""
    cfg = build_config({s: load_config(TINY).as_dict()[s] for s in ("problem", "campaign", "hybrid",
                        "nsga2", "nsga3", "history")})  # fmt: skip
    assert cfg.mechanism == Mechanism() and cfg.goals == Goals()
    assert cfg.stages == Stages() and cfg.mass == MassModel()
    # the drive's limit is paper-x's own peak (the model object's default is no limit)
    limit = cfg.acceptance.drive_torque_peak_max
    assert cfg.acceptance == dataclasses.replace(Acceptance(), drive_torque_peak_max=limit)
    assert limit == pytest.approx(13.3484 * (1 + DRIVE_TIE), abs=1e-4)  # paper-x's peak and the 1 % tie
    assert cfg["robustness"] == ROBUSTNESS_DEFAULTS
    from study.results.decide import MIN_TOLERANCE_SHARE

    assert MIN_TOLERANCE_SHARE == ROBUSTNESS_DEFAULTS["min_share"]
    from study.model.hole import HOLE_DEPTHS
    from study.model.records import depths_label

    assert Acceptance().hole_depths is HOLE_DEPTHS  # the 60..100 mm planting depths, typed once
    assert MODEL_DEFAULTS["acceptance"]["hole_depths_mm"] == list(HOLE_DEPTHS)
    assert depths_label() == "60..100 mm" and depths_label((40.0, 120.5)) == "40..120.5 mm"


@pytest.mark.parametrize("seeds", [[], [1, 1], [-1], [1.0], [True], "1", None])
def test_one_seeds_rule(seeds):
    with pytest.raises(InputError, match="--seeds .* must be distinct non-negative integers"):
        check_seeds(seeds, "--seeds")
    assert check_seeds([3, 1, 2], "--seeds") == (3, 1, 2)


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[campaign]\nseeds = [1, 1]\n", "[campaign] seeds = [1, 1] must be distinct non-negative integers"),
        ("[compare]\nseeds = [-2]\n", "[compare] seeds = [-2] must be distinct non-negative integers"),
        ("[hybrid]\neverywhere_n_gen = 1.5\n", "[hybrid] everywhere_n_gen = 1.5 must be an integer >= 0"),
        ("[hybrid]\nstart_from_archive = 1\n", "[hybrid] start_from_archive = 1 must be true or false"),
        ("[baseline]\nmaxiter = 0\n", "[baseline] maxiter = 0 must be an integer >= 1"),
        ("[compare.budgets]\nlib-nsga2 = 0\n", "[compare.budgets] lib-nsga2 = 0 must be an integer >= 1"),
        ("[compare]\nde_share = 1.0\n", "[compare] de_share = 1.0 must lie between 0 and 1"),
        ("[acceptance]\nhole_depths_mm = [0.0, 100.0]\n", "[acceptance] hole_depths_mm = [0.0, 100.0]"),
        ("[problem]\nsamples = 4\n", "[problem] samples = 4 must be an integer >= 8"),
        (
            '[campaign]\nstudies = ["spacing"]\n',
            "[campaign] studies = ['spacing'] must name paper or engineering",
        ),
        (
            '[campaign]\nstudies = ["paper", "paper"]\n',
            "studies out of paper, engineering, spacing, each once",
        ),
        ('[campaign]\nstudies = ["other"]\n', "studies out of paper, engineering, spacing, each once"),
    ],
)
def test_one_message_per_bad_value_of_the_search(tmp_path, text, needle):
    path = tmp_path / "machine.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_config(path)
    assert needle in str(err.value) and str(path) in str(err.value)


def test_the_growers_range_follows_a_files_spacing(tmp_path):
    """A file that states the plant spacing but not ``range_mm`` asks for its own spacing alone;
    stated, the range must hold it (one message)."""
    cfg = load_config(tiny_with("[mechanism]\nplant_spacing_mm = 250.0\n", tmp_path))
    assert cfg["spacing"]["range_mm"] == [250.0, 250.0]
    with pytest.raises(InputError, match="must hold the configured spacing 250"):
        load_config(tiny_with("[mechanism]\nplant_spacing_mm = 250.0\n[spacing]\nrange_mm = [280.0, 320.0]\n",
                              tmp_path))  # fmt: skip


def test_the_run_hash_of_the_shipped_file_does_not_move(monkeypatch):
    """The configuration's part of the run hash for data/study.toml, pinned (issue 29: the schema's
    refactoring must not invalidate stored results); the code's digest is held fixed so that a
    change of the model's code, which must change the hash, does not fail this test."""
    import study.results.identity as identity

    monkeypatch.setattr(identity, "_code_digest", lambda parts=identity.RUN_CODE: "code")
    cfg = load_config(Path(__file__).parents[1] / "data" / "study.toml")
    studies = ("paper", "engineering")
    got = {s: {a: run_hash(cfg.for_study(s), a) for a in ("nsga2", "nsga3")} for s in studies}
    assert got == {
        "paper": {"nsga2": "5be4f4fb1bab2737", "nsga3": "3f4b6999be8fce36"},
        "engineering": {"nsga2": "670c6699136d255f", "nsga3": "83c73881f261723b"},
    }
