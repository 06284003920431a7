"""The benchmark runs in quick mode and writes its files (issue 3); no time is asserted."""

import json
import subprocess
import sys

import pandas as pd
import pytest


@pytest.mark.slow
def test_bench_quick_json(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "study", "bench", "--quick", "--json", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    for key in (
        "kernel_designs_per_s",
        "kernel_acceptance_designs_per_s",
        "kernel_spacing_designs_per_s",
        "kernel_dynamics_designs_per_s",
        "rows_designs_per_s",
        "reference_designs_per_s",
        "loop_designs_per_s",
        "generation_eval_s",
        "generation_other_s",
        "run_evals_per_s",
        "run_model_share",
        "run_model_s",
        "run_pymoo_s",
        "cpu_count",
        "versions",
    ):
        assert key in summary
    assert summary["kernel_designs_per_s"] > 0 and summary["reference_designs_per_s"] > 0
    table = pd.read_parquet(tmp_path / "bench.parquet")
    assert set(table["method"]) == {"kernel", "reference", "loop"}
    assert 0 < summary["run_model_share"] < 1 and summary["run_evals_per_s"] > 0
    from study.inputs.config import load_config
    from study.search.phases import hybrid_directions

    c = load_config()  # the quick run is the default configuration with fewer generations
    hybrid = len(hybrid_directions(c)) * c["hybrid"]["pop_size"] * summary["run_hybrid_generations"]
    nsga3 = c["nsga3"]["pop_size"] * summary["run_nsga3_generations"]
    assert summary["run_evaluations"] == hybrid + nsga3
    text = (tmp_path / "bench.md").read_text()
    assert "Designs per second" in text and "where a run's time goes" in text


def test_rows_rate_times_the_stored_rows(monkeypatch):
    """``rows_designs_per_s``: the stored rows' rate, design_frame of n designs timed (no time
    asserted, only that it is the rows that are timed)."""
    import study.results.rows
    from study.experiments import bench

    sizes = []
    frame = study.results.rows.design_frame

    def counted(x, *args, **kwargs):
        sizes.append(len(x))
        return frame(x, *args, **kwargs)

    monkeypatch.setattr(study.results.rows, "design_frame", counted)
    rate = bench.rows_rate(n=20)
    assert set(rate) == {"rows_designs_per_s"} and rate["rows_designs_per_s"] > 0
    assert sizes == [8, 20, 20, 20]  # compiled first, then best of three
