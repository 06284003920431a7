"""Results you can extend and trust (issue 14 item 2): adding seeds re-uses finished runs, a
damaged result file is named (and its run re-run), a second campaign on the same folder is
refused."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from study.errors import InputError
from study.experiments.campaign import run_campaign
from study.inputs.config import build_config
from study.results.layout import Layout
from study.results.store import read_meta, read_table, results_lock

TINY = Path(__file__).with_name("tiny_study.toml")


def one_algorithm(cfg, seeds):
    raw = cfg.as_dict()
    campaign = {**raw["campaign"], "studies": ["paper"], "algorithms": ["nsga2"], "seeds": seeds}
    return build_config({**raw, "campaign": campaign})


@pytest.fixture(scope="module")
def small(tmp_path_factory, cfg):
    root = tmp_path_factory.mktemp("results")
    run_campaign(one_algorithm(cfg, [1]), root, workers=1, progress=False)
    return root


@pytest.mark.slow
def test_adding_a_seed_runs_only_the_new_one(small, cfg):
    kept = Layout(small).study("paper").run_file("pareto", "nsga2", 1)
    before = kept.stat().st_mtime_ns
    metas = run_campaign(one_algorithm(cfg, [1, 2]), small, workers=1, progress=False)
    assert [(m["algorithm"], m["seed"]) for m in metas] == [("nsga2", 2)]
    assert kept.stat().st_mtime_ns == before
    assert (
        read_meta(kept)["config_hash"]
        == read_meta(Layout(small).study("paper").run_file("pareto", "nsga2", 2))["config_hash"]
    )


@pytest.mark.slow
def test_a_truncated_front_is_named_and_run_again(small, cfg, capsys):
    run_campaign(one_algorithm(cfg, [1, 2]), small, workers=1, progress=False)  # both runs there
    path = Layout(small).study("paper").run_file("pareto", "nsga2", 1)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])  # as a full disk or a killed copy would leave it
    with pytest.raises(InputError, match="front.parquet"):
        read_table(small / "pareto")  # every reader names the file
    metas = run_campaign(one_algorithm(cfg, [1, 2]), small, workers=1, progress=False)
    assert [(m["algorithm"], m["seed"]) for m in metas] == [("nsga2", 1)]
    assert "seed=1/front.parquet" in capsys.readouterr().err
    assert read_meta(path)["seed"] == 1


@pytest.mark.slow
def test_report_names_a_damaged_file_and_exits_2(small, tmp_path):
    path = Layout(small).study("paper").run_file("pareto", "nsga2", 2)
    saved = path.read_bytes()
    path.write_bytes(b"not parquet at all")
    try:
        p = subprocess.run(
            [sys.executable, "-m", "study", "report", "--data", str(small), "--out", str(tmp_path / "r"),
             "--config", str(TINY)],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
    finally:
        path.write_bytes(saved)
    assert p.returncode == 2
    assert "seed=2/front.parquet" in p.stderr and "Traceback" not in p.stderr


def test_a_second_campaign_on_the_same_folder_is_refused(tmp_path, cfg):
    with results_lock(tmp_path):
        with pytest.raises(InputError, match=r"in use by pid \d+"):
            run_campaign(one_algorithm(cfg, [1]), tmp_path, workers=1, progress=False)
    assert not (tmp_path / "pareto").exists()


def test_the_lock_goes_with_its_holder(tmp_path):
    """A holder that dies (here: a process that exits) leaves no stale lock."""
    code = (
        "import sys; from pathlib import Path; from study.results.store import results_lock\n"
        f"with results_lock(Path({str(tmp_path)!r})): sys.exit(0)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    with results_lock(tmp_path):
        pass


@pytest.mark.slow
def test_nothing_to_do_touches_nothing_and_a_deleted_run_is_rebuilt(small, cfg):
    """What `make pareto` relies on: with every run stored, the campaign writes no file; with a run
    deleted it runs that run and renews the derived products."""
    cfg2 = one_algorithm(cfg, [1, 2])
    run_campaign(cfg2, small, workers=1, progress=False)
    rec = small / "recommended.parquet"
    before = rec.stat().st_mtime_ns
    assert run_campaign(cfg2, small, workers=1, progress=False) == []
    assert rec.stat().st_mtime_ns == before
    import shutil

    shutil.rmtree(Layout(small).study("paper").run_file("pareto", "nsga2", 2).parent)
    metas = run_campaign(cfg2, small, workers=1, progress=False)
    assert [(m["algorithm"], m["seed"]) for m in metas] == [("nsga2", 2)]
    assert rec.stat().st_mtime_ns > before


@pytest.mark.slow
def test_another_machine_end_to_end(tmp_path, cfg):
    """Issue 14's example: 0.4 m/s, 80 r/min, a 250 mm path, from a configuration file through
    evaluate, pareto (tiny budget) and report; every result records that configuration."""
    from study.documents.report import build_report

    text = TINY.read_text().replace('studies = ["paper", "engineering"]', 'studies = ["paper"]')
    text = text.replace('algorithms = ["nsga2", "nsga3"]', 'algorithms = ["nsga2"]').replace(
        "seeds = [1, 2]", "seeds = [1]"
    )
    path = tmp_path / "mine.toml"
    path.write_text(
        text + "[mechanism]\nforward_speed_m_s = 0.4\ncrank_speed_r_min = 80.0\n[goals]\nheight_mm = 250.0\n"
    )
    root = tmp_path / "results"
    for args in (
        ["evaluate", "--design", "paper-x", "--json"],
        ["pareto", "--no-progress", "--workers", "1"],
    ):
        p = subprocess.run(
            [sys.executable, "-m", "study", *args, "--config", str(path),
             *(["--data", str(root)] if args[0] == "pareto" else [])],
            capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert p.returncode == 0, p.stderr
    meta = read_meta(Layout(root).study("paper").run_file("pareto", "nsga2", 1))
    assert (
        meta["config"]["mechanism"]["crank_speed_r_min"] == 80.0
        and meta["config"]["goals"]["height_mm"] == 250.0
    )
    front = read_table(root / "front")
    assert len(front) > 0
    np.testing.assert_allclose(front["f1"], 250.0 - front["height_mm"], atol=1e-9)
    from study.inputs.config import load_config

    report = build_report(root, tmp_path / "report", load_config(path))
    assert "study in numbers" in report.read_text()


@pytest.mark.slow
def test_a_campaign_listing_the_spacing_study_runs_it_when_missing_or_stale(small, cfg, monkeypatch):
    """[campaign] studies = ["paper", "spacing"] (issue 20 item 4): the campaign runs the
    multi-spacing study into DATA/spacing (here on a tiny budget), leaves it while it is up to
    date, and runs it again when [spacing] changes."""
    import study.experiments.campaign as campaign
    from study.experiments.spacing import SpacingSettings, ensure_spacing_study

    tiny, calls = SpacingSettings(seeds=(1,), pop_size=6, n_gen=3), []
    monkeypatch.setattr(
        campaign, "ensure_spacing_study", lambda c, root: calls.append(ensure_spacing_study(c, root, tiny))
    )
    raw = one_algorithm(cfg, [1]).as_dict()
    listed = build_config({**raw, "campaign": {**raw["campaign"], "studies": ["paper", "spacing"]}})
    assert listed.campaign_studies == ["paper"] and listed.runs_spacing_study
    run_campaign(listed, small, workers=1, progress=False)
    front = Layout(small).study("spacing").front
    assert calls[0]["runs"] == 1 and read_meta(front)["counts"] == calls[0]
    before = front.stat().st_mtime_ns
    run_campaign(listed, small, workers=1, progress=False)
    assert calls[1] is None and front.stat().st_mtime_ns == before
    other = {**listed.as_dict(), "spacing": {**raw["spacing"], "spacings_mm": [250.0, 300.0]}}
    run_campaign(build_config(other), small, workers=1, progress=False)
    assert calls[2]["runs"] == 1 and front.stat().st_mtime_ns > before
