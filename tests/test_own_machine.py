"""Your own machine (issue 28 item 6): the search bounds in the configuration (``[bounds]``), a
height limit that follows the height goal, and both in the run hash."""

from pathlib import Path

import numpy as np
import pytest

from study.errors import InputError
from study.inputs.config import build_config, load_config, packaged_path
from study.inputs.designs import bounds_deg
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.identity import model_identity, run_hash
from study.search.problem import make_problem

TINY = Path(__file__).with_name("tiny_study.toml")
#: a machine of its own: a shorter crank and a narrower phase than the paper's bounds
NARROW = "[bounds]\nl1_mm = [200.0, 210.0]\ngamma_deg = [100.0, 120.0]\n"


def _config(tmp_path: Path, text: str, base: Path | None = TINY):
    """``text`` after the tiny configuration (``base``; None: alone, over the packaged file)."""
    path = tmp_path / "mine.toml"
    path.write_text(("" if base is None else base.read_text() + "\n") + text)
    return load_config(path)


# ---------------------------------------------------------------- [bounds]


def test_default_bounds_are_the_papers():
    """No [bounds] (the packaged study.toml states none): designs.toml's lb, ub, section 3.4; the
    packaged file's commented lines say the same values."""
    cfg = load_config(packaged_path())
    lb, ub = bounds_deg()
    assert cfg.bounds == (tuple(lb), tuple(ub))
    for got, want in zip(cfg.bounds_core(), (to_core(lb), to_core(ub))):
        np.testing.assert_array_equal(got, want)
    stated = {}
    for line in packaged_path().read_text().split("[bounds]", 1)[1].split("[campaign]")[0].splitlines():
        if line.startswith("# ") and " = [" in line:
            key, value = line[2:].split(" = ")
            stated[key] = [float(v) for v in value.strip("[]").split(",")]
    assert stated == {c: [lb[k], ub[k]] for k, c in enumerate(DESIGN_COLUMNS)}


def test_configured_bounds_replace_the_papers_variable_by_variable(tmp_path):
    cfg = _config(tmp_path, NARROW)
    lb, ub = bounds_deg()
    lb[0], ub[0], lb[13], ub[13] = 200.0, 210.0, 100.0, 120.0
    assert cfg.bounds == (tuple(lb), tuple(ub))


@pytest.mark.parametrize(
    "text, needle",
    [
        ("l1_mm = [250.0, 150.0]", r"\[bounds\] l1_mm = \[250.0, 150.0\] must be \[lower, upper\] in mm"),
        ("l2_mm = [0.0, 150.0]", r"\[bounds\] l2_mm = \[0.0, 150.0\] must be .* 0 < lower < upper"),
        ("l3_mm = [20.0]", r"\[bounds\] l3_mm = \[20.0\] must be \[lower, upper\]"),
        ("l3_mm = [20.0, 30.0, 40.0]", r"\[bounds\] l3_mm = \[20.0, 30.0, 40.0\] must be"),
        ("l4_mm = 200.0", r"\[bounds\] l4_mm = 200.0 must be \[lower, upper\]"),
        ('l5_mm = [100.0, "x"]', r"\[bounds\] l5_mm = \[100.0, 'x'\] must be"),
        ("theta2_deg = [300.0, 240.0]", r"\[bounds\] theta2_deg = \[300.0, 240.0\] must be .* in deg"),
        ("gamma_deg = [0.0, 0.0]", r"\[bounds\] gamma_deg = \[0.0, 0.0\] must be .* lower < upper"),
        ("gamma_deg = [-10.0, 360.0]", r"\[bounds\] gamma_deg = \[-10.0, 360.0\] must be .* within one turn"),
        ("l10_mm = [1.0, 2.0]", r"unknown key \[bounds\] l10_mm; known: alpha_deg"),
    ],
)
def test_a_bad_bound_is_refused_with_one_message(tmp_path, text, needle):
    path = tmp_path / "mine.toml"
    path.write_text(f"[bounds]\n{text}\n")
    with pytest.raises(InputError, match=needle) as err:
        load_config(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_the_problem_searches_within_the_configured_bounds(tmp_path):
    """make_problem (every study's problem) has the configuration's bounds, in core units."""
    cfg = _config(tmp_path, NARROW)
    lb, ub = cfg.bounds_core()
    for study in ("paper", "engineering"):
        p = make_problem(cfg.for_study(study))
        np.testing.assert_array_equal(p.xl, lb)
        np.testing.assert_array_equal(p.xu, ub)
    assert lb[0] == 200.0 and ub[13] == pytest.approx(np.radians(120.0), abs=1e-15)
    paper = make_problem(load_config(TINY))
    np.testing.assert_array_equal(paper.xl, to_core(bounds_deg()[0]))


def test_a_run_stays_within_the_configured_bounds(tmp_path):
    """A whole run of the tiny campaign (random starts, DE, NSGA-II): every design it archives lies
    within the configured bounds, none in the rest of the paper's."""
    from study.search.hybrid import run

    cfg = _config(tmp_path, NARROW)
    result = run(cfg, "nsga2", 1)
    lb, ub = cfg.bounds_core()
    X = np.vstack([result.X, result.archive_X])
    assert len(X) > 0
    assert np.all(X >= lb) and np.all(X <= ub)


def test_bounds_enter_the_run_hash(tmp_path):
    """A stored run of other bounds is stale; the paper's bounds stated are the default."""
    base = load_config(TINY)
    narrow = _config(tmp_path, NARROW)
    assert run_hash(narrow, "nsga2") != run_hash(base, "nsga2")
    lb, ub = bounds_deg()
    same = _config(tmp_path, f"[bounds]\nl1_mm = [{lb[0]}, {ub[0]}]\n")
    assert run_hash(same, "nsga2") == run_hash(base, "nsga2")
    assert model_identity(base)["lb"] == lb.tolist() and model_identity(base)["ub"] == ub.tolist()


# ---------------------------------------------------------------- the height limit follows the goal


def test_the_height_limit_follows_the_goal(tmp_path):
    """1.5 x the height goal: 450 mm at the paper's 300 (exactly, as before), 375 mm at 250."""
    assert load_config(packaged_path()).acceptance.height_max == 450.0
    cfg = _config(tmp_path, "[goals]\nheight_mm = 250.0\n", base=None)
    assert cfg.acceptance.height_max == 375.0
    assert cfg.replace(goals={**cfg["goals"], "height_mm": 220.0}).acceptance.height_max == pytest.approx(
        330.0
    )
    factor = _config(tmp_path, "[goals]\nheight_mm = 250.0\n[acceptance]\nheight_max_factor = 2.0\n")
    assert factor.acceptance.height_max == 500.0


def test_an_absolute_height_limit_stays(tmp_path):
    """``height_max_mm`` stated: the limit in mm, whatever the goal (it wins over the factor)."""
    cfg = _config(tmp_path, "[goals]\nheight_mm = 250.0\n[acceptance]\nheight_max_mm = 450.0\n")
    assert cfg.acceptance.height_max == 450.0 and "height_max_factor" not in cfg["acceptance"]
    assert cfg.replace(goals={**cfg["goals"], "height_mm": 220.0}).acceptance.height_max == 450.0
    raw = {**load_config(TINY).as_dict()}
    raw["acceptance"] = {**raw["acceptance"], "height_max_mm": 400.0}  # both in a table: mm wins
    assert build_config(raw).acceptance.height_max == 400.0


@pytest.mark.parametrize(
    "text, needle",
    [
        ("height_max_mm = 450.0\nheight_max_factor = 1.5", "states both height_max_mm = 450.0 and"),
        ("height_max_factor = 0.9", r"\[acceptance\] height_max_factor = 0.9 must be a number >= 1"),
        ("height_max_mm = -1.0", r"\[acceptance\] height_max_mm = -1.0 must be a positive number"),
    ],
)
def test_a_bad_height_limit_is_refused(tmp_path, text, needle):
    path = tmp_path / "mine.toml"
    path.write_text(f"[acceptance]\n{text}\n")
    with pytest.raises(InputError, match=needle):
        load_config(path)


def test_a_factor_and_the_limit_it_gives_hash_alike(tmp_path):
    """Stored runs stay valid: the default factor hashes as the 450 mm it gives (the hash sees the
    limit in mm), and a limit that moved makes them stale."""
    base = load_config(TINY)
    stated = _config(tmp_path, "[acceptance]\nheight_max_mm = 450.0\n")
    assert run_hash(stated, "nsga3") == run_hash(base, "nsga3")
    assert model_identity(base)["model"]["acceptance"]["height_max_mm"] == 450.0
    lower = _config(tmp_path, "[goals]\nheight_mm = 250.0\n")
    kept = _config(tmp_path, "[goals]\nheight_mm = 250.0\n[acceptance]\nheight_max_mm = 450.0\n")
    assert run_hash(lower, "nsga3") != run_hash(kept, "nsga3")


# ---------------------------------------------------------------- `make all` without warnings


def _rate_rows():
    import pandas as pd

    rates = [30.0, 60.0, 90.0]
    return pd.concat(
        pd.DataFrame(
            {
                "rate_per_min": rates,
                "drive_torque_peak_N_m": np.array(rates) / k,
                "drive_power_peak_W": np.array(rates) * k,
                "pin_force_peak_N": np.array(rates) + k,
                "design": name,
            }
        )  # fmt: skip
        for k, name in ((2.0, "paper-x"), (3.0, "recommended"))
    )


def _spacing_rows():
    import pandas as pd

    s = [200.0, 250.0, 300.0]
    return pd.DataFrame(
        [{"design": d, "setting": st, "spacing_mm": x, "hole_width_max_mm": 1.0 + x / 300.0,
          "abs_vx_at_lowest_m_s": x / 6000.0, "vx_limit_m_s": x / 6000.0 * 1.1, "hole_limit_mm": 1.5}
         for d in ("paper-x", "recommended") for st in ("fixed", "re-tuned") for x in s]
    )  # fmt: skip


@pytest.mark.filterwarnings("error")
def test_the_reports_figures_draw_without_warnings(tmp_path):
    """The figures of the report's sections laid out twice (tight_layout on a constrained-layout
    figure): matplotlib warned "The figure layout has changed to tight" in `make all`'s output.
    Drawn and saved in the project's style, any warning an error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from study.figures import plots
    from study.figures.compare_plots import plot_convergence, plot_hv_boxes

    plots.use_style()
    hv = [0.3, 0.4, 0.5, 0.1, 0.2, 0.25]
    runs = pd.DataFrame({"study": "paper", "algorithm": ["default-nsga2"] * 3 + ["lib-nsga2"] * 3,
                         "seed": [1, 2, 3] * 2, "hv_beyond_paper": hv})  # fmt: skip
    history = pd.concat(runs.assign(evaluations=e, hv_beyond_paper=runs["hv_beyond_paper"] * e / 100.0)
                        for e in (10, 50, 100))  # fmt: skip
    algorithms = ["default-nsga2", "lib-nsga2"]
    for name, fig in (
        ("boxes", plot_hv_boxes(runs, "paper", algorithms)),
        ("convergence", plot_convergence(history, "paper", algorithms, algorithms[:1])),
    ):
        fig.savefig(tmp_path / f"{name}.png")
        plt.close(fig)
    for name, fig in (
        ("rates", plots.rate_peaks(_rate_rows())),
        ("spacing", plots.spacing_curves(_spacing_rows())),
    ):
        fig.savefig(tmp_path / f"{name}.png")
        assert fig.get_layout_engine() is not None
        plt.close(fig)
    # the fronts' pair plot: seaborn lays its grid out with tight_layout, twice
    rng = np.random.default_rng(0)
    front = pd.DataFrame(rng.normal(size=(40, 5)), columns=["f1", "f2", "f3", "f4", "f5"])
    front["algorithm"] = ["nsga2", "nsga3"] * 20
    marks = front.iloc[:1].assign(label="paper-x")
    fig = plots.pair_plot(front, marks)
    fig.savefig(tmp_path / "pairs.png")
    plt.close(fig)


def test_no_figure_is_laid_out_twice():
    """No plotting code calls tight_layout: the style lays every figure out (constrained), but
    seaborn's pair plot, made without it (seaborn calls tight_layout itself)."""
    folder = Path(__file__).resolve().parents[1] / "study"
    calls = [p for p in folder.rglob("*.py") if "tight_layout(" in p.read_text()]
    assert calls == []
