"""The workshop sheet (issue 21): the drawing read back, the design as made re-evaluated, the
tolerances at their edges, the nearest accepted rounding, bad input."""

import dataclasses
import json
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import numpy as np
import pandas as pd
import pytest

from study.app.cli import main
from study.errors import InputError
from study.experiments.manufacture import find_tolerances, round_design, share_one
from study.inputs.designs import named_design_deg
from study.inputs.sheet_settings import SheetSettings
from study.model.kinematics import crank_grid, solve
from study.model.metrics import evaluate
from study.model.records import columns
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.store import write_parquet

#: the tiny configuration with the drive's limit out of the way: paper-x sits exactly on its own
#: peak torque (the default limit), which would make every tolerance of paper-x zero and its
#: rounding a question of the drive alone; the drive's verdict is tested on its own below
TINY = Path(tempfile.mkdtemp(prefix="sheet-config-")) / "tiny_sheet.toml"
TINY.write_text(
    Path(__file__).with_name("tiny_study.toml").read_text()
    + "\n[acceptance]\ndrive_torque_peak_max_N_m = 1000.0\n"
)

#: paper-x rounded to its nearest 0.5 mm / 0.5 deg: the paper's printed design but alpha 3.5 (not 3),
#: beta 8.5 (not 8); the made design is a floor/ceiling choice around it with at least its margin
PAPER_X_NEAREST = [198.0, 50.5, 29.5, 196.0, 106.5, 52.0, 391.0, 410.0, 97.0, 45.0, 241.0, 3.5, 8.5, 172.5]
COPIES = "200"  # Monte Carlo copies of the CLI runs: cheap


@pytest.fixture(scope="module")
def cfg():
    """The sheet tests' configuration (``TINY`` above, not the conftest's)."""
    from study.inputs.config import load_config

    return load_config(TINY)


@pytest.fixture(scope="module")
def sheet(tmp_path_factory):
    """paper-x's sheet, written once through the command line (tiny configuration: 90 samples)."""
    out = tmp_path_factory.mktemp("sheet") / "paper-x"
    assert main(["sheet", "--design", "paper-x", "--config", str(TINY), "--out", str(out),
                 "--tolerance-samples", COPIES]) == 0  # fmt: skip
    return out, json.loads((out / "sheet.json").read_text())


def _made(data) -> np.ndarray:
    return np.array([data["design"][c]["made"] for c in DESIGN_COLUMNS])


def test_sheet_writes_every_file(sheet):
    out, data = sheet
    for name in (
        "mechanism.dxf",
        "mechanism.svg",
        "sheet.md",
        "sheet.html",
        "sheet.json",
        "path.png",
        "swing.png",
    ):
        assert (out / name).stat().st_size > 0, name
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no temporary folder left
    nearest = np.array([data["design"][c]["nearest"] for c in DESIGN_COLUMNS])
    np.testing.assert_array_equal(nearest, PAPER_X_NEAREST)
    assert np.all(np.abs(_made(data) - np.array(PAPER_X_NEAREST)) <= 0.5)
    assert data["made_margin"] >= data["nearest_margin"]
    md = (out / "sheet.md").read_text()
    alpha = data["design"]["alpha_deg"]["made"]
    assert f"| α | deg | 3.3805 | {alpha:g} | **{alpha:g}** |" in md
    html = (out / "sheet.html").read_text()
    assert html.count('src="data:image/') == 3 and 'src="mechanism.svg"' not in html  # self-contained
    # strict JSON: a value the design does not have is null, never NaN (json.loads would take NaN)
    json.loads(
        (out / "sheet.json").read_text(), parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}")
    )


def test_dxf_holds_the_model_coordinates(sheet, cfg):
    """Pivots on FRAME and joints on JOINTS_POSE_A / _C at the model's coordinates (1e-6 mm), the
    path on PATH, the link lengths as DIMENSIONs; units mm; ezdxf's audit finds no error."""
    out, data = sheet
    doc = ezdxf.readfile(out / "mechanism.dxf")
    assert doc.header["$INSUNITS"] == 4
    auditor = doc.audit()
    assert not auditor.has_errors, [str(e) for e in auditor.errors]
    msp = doc.modelspace()
    x = to_core(_made(data))
    ev = evaluate(x, **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance)
    th = np.array([[ev.metrics["theta3_lowest"][0], ev.metrics["theta3_c"][0]]])
    k = solve(x, th, cfg.mechanism)

    def points(layer):
        return np.array(
            [complex(e.dxf.location.x, e.dxf.location.y) for e in msp.query(f'POINT[layer=="{layer}"]')]
        )

    def near(layer, z):
        return np.min(np.abs(points(layer) - z)) < 1e-6

    for name, z in (("A", 0j), ("B", k.B[0, 0]), ("C", k.C[0, 0])):
        assert near("FRAME", z), name
    for n, pose in enumerate(("POSE_A", "POSE_C")):
        for j in "DEFGHP":
            assert near(f"JOINTS_{pose}", getattr(k, j)[0, n]), (pose, j)
        circles = [
            complex(c.dxf.center.x, c.dxf.center.y) for c in msp.query(f'CIRCLE[layer=="JOINTS_{pose}"]')
        ]
        assert len(circles) == 5 and all(
            np.min(np.abs(np.array(circles) - getattr(k, j)[0, n])) < 1e-6 for j in "DEFGH"
        )
        assert len(msp.query(f'LINE[layer=="LINKS_{pose}"]')) == 8
    # the path of P relative to the frame
    (path,) = msp.query('LWPOLYLINE[layer=="PATH"]')
    P = solve(x, crank_grid(720), cfg.mechanism).P[0]
    xy = np.array([complex(px, py) for px, py, *_ in path.get_points()])
    np.testing.assert_allclose(xy, P, atol=1e-6)
    # every link length l1..l10 and the angles theta1, theta2, alpha, beta measured by a dimension
    dims = msp.query('DIMENSION[layer=="DIMENSIONS"]')
    lengths = sorted(d.get_measurement() for d in dims if d.dimtype in (0, 1))
    np.testing.assert_allclose(lengths, sorted([*_made(data)[:9], cfg.mechanism.l10]), atol=1e-6)
    angles = sorted(d.get_measurement() for d in dims if d.dimtype == 5)
    np.testing.assert_allclose(angles, sorted(_made(data)[9:13]), atol=1e-9)


def test_svg_parses(sheet):
    out, _ = sheet
    root = ET.parse(out / "mechanism.svg").getroot()
    assert root.tag.endswith("svg") and root.attrib["width"].endswith("mm")
    assert len(root.findall(".//{http://www.w3.org/2000/svg}path")) > 50


def test_made_design_is_re_evaluated(sheet, cfg):
    """The sheet's metrics of the design as made are the model's for the rounded numbers."""
    _, data = sheet
    ev = evaluate(to_core(_made(data)), **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance)
    cols = columns(ev, cfg.acceptance)
    shown = data["evaluations"]["made"]
    for key in ("f1", "f2", "f3", "f4", "f5", "height_mm", "hole_width_max_mm", "min_transmission_DEF_deg",
                "swing_planting_range_deg", "vx_at_lowest_m_s"):  # fmt: skip
        assert shown[key] == pytest.approx(float(cols[key][0]), rel=1e-12, abs=1e-12), key
    assert shown["accepted"] == bool(cols["accepted"][0]) is True
    # and not the exact design's: rounding moves the path
    assert abs(shown["height_mm"] - data["evaluations"]["exact"]["height_mm"]) > 0.1


def test_height_of_A_above_the_soil(sheet):
    """paper-x: about 225..265 mm for planting depths 100..60 mm (issue 21)."""
    _, data = sheet
    h = data["height_of_A_above_soil_mm"]
    assert 222 < h["100"] < 229 and 262 < h["60"] < 269
    assert h["60"] - h["100"] == pytest.approx(40.0)


def test_tolerances_are_the_edges_they_claim(cfg):
    """For paper-x: the share at the stated tolerance is >= 95 %, at 1.5 x it is lower."""
    s = SheetSettings(tolerance_samples=300)
    x = named_design_deg("paper-x")
    t = find_tolerances(x, cfg, s)
    assert not t.capped.any() and np.all(t.one_at_a_time > 0)
    for j in (DESIGN_COLUMNS.index("l1_mm"), DESIGN_COLUMNS.index("l8_mm")):
        tol = t.one_at_a_time[j]
        assert share_one(x, j, tol, cfg, s) == t.share[j] >= 0.95
        assert share_one(x, j, tol + t.resolution[j], cfg, s) < 0.95
        assert share_one(x, j, 1.5 * tol, cfg, s) < 0.95
    assert 0 < t.factor < 1 and t.share_together >= 0.95 > t.share_together_above
    assert round(t.one_at_a_time[0] / t.resolution[0], 9) % 1 == 0  # on the stated grid


def test_a_spacing_is_served_only_where_the_made_copies_are_kept(tmp_path):
    """Issue 27 done-when: the sheet calls a spacing served only where >= 95 % of the design's
    copies stay accepted there and at every spacing served before it. paper-x, its setting
    re-tuned every 1.5 mm, copies within +-0.02 mm / +-0.02 deg (200, seed 0): served 294..304.5
    mm; at 292.5 and 306 mm its setting is accepted but keeps about 69 % of the copies, so the
    walk stops there (accepted alone, they would count as served). The copies kept at the last
    spacing are those accepted at every spacing served at once, counted anew by
    ``spacing.accepted_where_served``."""
    from study.documents.sheet import served_settings, spacing_settings
    from study.experiments.sensitivity import tolerance_errors
    from study.experiments.spacing import accepted_where_served
    from study.inputs.config import load_config

    f = tmp_path / "tight.toml"
    f.write_text(TINY.read_text() + "\n[spacing]\ncheck_step_mm = 1.5\n[robustness]\n"
                 "length_tolerance_mm = 0.02\nangle_tolerance_deg = 0.02\n")  # fmt: skip
    x, cfg = named_design_deg("paper-x"), load_config(f)
    table = spacing_settings(to_core(x), cfg, SheetSettings(tolerance_samples=200))
    rows = {r["spacing_mm"]: r for r in table}
    served = sorted(k for k, r in rows.items() if r["served"])
    assert served == [294.0 + 1.5 * k for k in range(8)]
    for end in (292.5, 306.0):
        assert rows[end]["accepted"] and not rows[end]["served"] and rows[end]["copies_share"] < 0.95
    for k in served:
        assert rows[k]["accepted"] and rows[k]["copies_share"] >= 0.95
    joint = accepted_where_served(cfg, x, tolerance_errors(cfg, 200, 0), served_settings(x, table)).mean()
    assert joint == rows[served[-1]]["copies_share"] >= 0.95


def test_tolerances_hold_at_every_spacing_the_design_serves(cfg):
    """Issue 27 done-when: the sheet's tolerances keep the share at every spacing it lists as
    served, each with its setting. paper-x with its own setting at 298.5 and 301.5 mm: each
    tolerance at most the configured spacing's alone and the edge it claims on copies judged at
    all three, and another spacing limits some of them; a setting that moves c 6.5 mm
    (pivot B 1 deg further, limit 5) leaves no tolerance, and says so."""
    s = SheetSettings(tolerance_samples=200)
    x = named_design_deg("paper-x")
    at = [{"spacing_mm": v, "x_deg": x} for v in (298.5, 301.5)]
    alone, t = find_tolerances(x, cfg, s), find_tolerances(x, cfg, s, at)
    assert t.served_mm == (298.5, 300.0, 301.5) and alone.served_mm == (300.0,)
    assert np.all(t.one_at_a_time <= alone.one_at_a_time) and np.any(t.one_at_a_time < alone.one_at_a_time)
    for j in range(14):
        if not t.capped[j]:
            assert share_one(x, j, t.one_at_a_time[j], cfg, s, at) == t.share[j] >= 0.95
            assert share_one(x, j, t.one_at_a_time[j] + t.resolution[j], cfg, s, at) < 0.95
            assert t.limited_at_mm[j] in t.served_mm
    assert {t.limited_at_mm[j] for j in range(14)} - {300.0}  # another spacing limits some tolerance
    turned = x.copy()
    turned[DESIGN_COLUMNS.index("theta1_deg")] += 1.0
    with pytest.raises(InputError, match="not accepted at every spacing of its settings"):
        find_tolerances(x, cfg, s, [*at, {"spacing_mm": 304.5, "x_deg": turned}])


def test_the_made_rounding_keeps_the_largest_margin(cfg):
    """paper-x to 1 mm / 1 deg (issue 27 item 4): the nearest rounding is not accepted; the made
    one is (by the reference model too), and no floor/ceiling choice, of 400 drawn at random and
    of the 14 one change away from it, keeps a larger margin to the limits."""
    from study.experiments.sensitivity import margin
    from study.model.kernel import evaluate_fg

    s = SheetSettings(step_mm=1.0, step_deg=1.0)
    x = named_design_deg("paper-x")
    r = round_design(x, cfg, s)
    assert not r.nearest_accepted and r.made_accepted and r.margin > 0 > r.nearest_margin

    def accepted(X):
        ev = evaluate(to_core(np.atleast_2d(X)), **cfg.model, samples=cfg.samples, acceptance=cfg.acceptance)
        return columns(ev, cfg.acceptance)["accepted"]

    assert not accepted(r.nearest)[0] and accepted(r.made)[0]
    lo, hi = np.floor(x), np.ceil(x)
    assert np.all((r.made == lo) | (r.made == hi))
    rng = np.random.default_rng(0)
    others = np.where(rng.random((400, 14)) < 0.5, lo, hi)
    for j in range(14):
        y = r.made.copy()
        y[j] = hi[j] if y[j] == lo[j] else lo[j]
        others = np.vstack([others, y])
    _, G = evaluate_fg(to_core(others), cfg.mechanism, cfg.goals, cfg.samples, cfg.stages, cfg.acceptance,
                       mass=cfg.mass)  # fmt: skip
    ok = np.all(G <= 0, axis=1) & np.all(G[:, :4] < 0, axis=1)
    assert ok.any() and margin(G)[ok].max() <= r.margin


def test_an_accepted_nearest_rounding_close_to_a_limit_is_made_otherwise(cfg):
    """Where the nearest rounding is accepted, the made one keeps at least its margin."""
    r = round_design(named_design_deg("paper-x"), cfg, SheetSettings())
    assert r.made_accepted and r.margin >= r.nearest_margin


def test_on_grid_design_is_made_as_given(cfg):
    """paper (section 6, printed to 0.5 mm / 0.5 deg): made as printed."""
    r = round_design(named_design_deg("paper"), cfg, SheetSettings())
    assert r.candidates == 1 and r.nearest_accepted
    np.testing.assert_array_equal(r.made, named_design_deg("paper"))


def test_settings_validation(cfg):
    def with_sheet(**values):
        return dataclasses.replace(cfg, settings={**cfg.settings, "sheet": values})

    assert SheetSettings.from_config(cfg) == SheetSettings()
    assert SheetSettings.from_config(with_sheet(step_mm=0.1)).step_mm == 0.1
    for values, words in (
        ({"step_mm": -1.0}, "[sheet] step_mm = -1.0"),
        ({"step_deg": float("nan")}, "[sheet] step_deg = nan"),
        ({"step_mm": "0.5"}, "[sheet] step_mm = '0.5'"),
        ({"tolerance_samples": 10.5}, "[sheet] tolerance_samples = 10.5"),
        ({"min_share": 1.0}, "[sheet] min_share = 1.0"),
        ({"steps": 1}, "unknown key [sheet] steps"),
    ):
        with pytest.raises(InputError, match=words.replace("[", r"\[").replace("]", r"\]")):
            SheetSettings.from_config(with_sheet(**values))
    with pytest.raises(InputError, match="--step-mm = inf"):
        SheetSettings.from_config(cfg, step_mm=float("inf"))


PAPER_X = "198.2,50.7,29.5,196.2,106.5,52,391.1,410,97,45.206,241.1,3.38,8.308,172.575"


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["--design", "paper", "--x", PAPER_X],
        ["--design", "paper", "--design", "paper-x"],
        ["--design", "paper", "--step-mm", "-0.5"],
        ["--design", "paper", "--step-mm", "nan"],
        ["--design", "paper", "--step-deg", "inf"],
        ["--design", "paper", "--step-deg", "0"],
        ["--design", "paper", "--step-mm", "half"],
        ["--design", "x0"],  # cannot be assembled: exit 2 here, deliberately
        ["--x", "198,50.5,29.5,196,106.5,52,391,410,97,45,241,3,8"],
        ["--row", "missing.parquet:0"],
        ["--design", "recommended"],  # no study results in --data
    ],
)
def test_bad_input_one_message_exit_2_nothing_written(args, tmp_path, capsys):
    out = tmp_path / "sheet"
    code = main(["sheet", *args, "--config", str(TINY), "--data", str(tmp_path / "data"), "--out", str(out),
                 "--tolerance-samples", COPIES])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert list(tmp_path.iterdir()) == []  # nothing written, not even a temporary folder


def test_bad_output_folder(tmp_path, capsys):
    base = ["sheet", "--design", "paper", "--config", str(TINY), "--tolerance-samples", COPIES]
    (tmp_path / "file").write_text("x")
    full = tmp_path / "full"
    full.mkdir()
    (full / "notes.txt").write_text("mine")
    for out, extra, words in (
        (tmp_path / "file", [], "is not a folder"),
        (full, [], "is not empty"),
        (full, ["--overwrite"], "holds files the sheet did not write"),
    ):
        assert main([*base, "--out", str(out), *extra]) == 2
        err = capsys.readouterr().err
        assert words in err and err.count("\n") == 1
    assert (tmp_path / "file").read_text() == "x" and [p.name for p in full.iterdir()] == ["notes.txt"]


def test_recommended_overwrites_a_previous_sheet(sheet, tmp_path):
    """--design recommended reads data/recommended.parquet (provenance on the sheet); --overwrite
    replaces a previous sheet whole."""
    out, _ = sheet
    target = tmp_path / "again"
    target.mkdir()
    for f in out.iterdir():
        (target / f.name).write_bytes(f.read_bytes())
    row = pd.DataFrame([dict(zip(DESIGN_COLUMNS, named_design_deg("paper")))]).assign(
        study="engineering", found_by="nsga3/2", reason="the test's choice"
    )
    write_parquet(row, tmp_path / "data" / "recommended.parquet", {"recommended": "the test's choice"})
    assert main(["sheet", "--design", "recommended", "--data", str(tmp_path / "data"), "--config", str(TINY),
                 "--out", str(target), "--overwrite", "--tolerance-samples", COPIES]) == 0  # fmt: skip
    data = json.loads((target / "sheet.json").read_text())
    assert data["source"]["label"] == "recommended" and data["source"]["study"] == "engineering"
    assert data["source"]["why"] == "the test's choice"
    np.testing.assert_array_equal(_made(data), named_design_deg("paper"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again", "data"]


def test_the_sheet_has_the_mode_of_the_umask(umask, cfg, tmp_path):
    """The sheet's folder and every file in it as the umask says: readable by others under 022
    (0755, 0644), private under 077 (0700, 0600); mkdtemp's private folder is not kept."""
    from study.documents.sheet import SHEET_FILES, Source, write_sheet

    out = tmp_path / "sheet"
    write_sheet(named_design_deg("paper"), Source("paper"), cfg, SheetSettings(tolerance_samples=50), out)
    folder, file = {0o022: (0o755, 0o644), 0o077: (0o700, 0o600)}[umask]
    assert oct(out.stat().st_mode & 0o777) == oct(folder)
    modes = {n: oct((out / n).stat().st_mode & 0o777) for n in SHEET_FILES}
    assert modes == {n: oct(file) for n in SHEET_FILES}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sheet"]


def test_masses_and_loads_where_the_model_has_them(sheet, cfg):
    """Without a mass model the sheet says so; with one (study.model.dynamics) it shows the
    model's masses and peak loads of the design as made."""
    import importlib.util

    out, data = sheet
    md = (out / "sheet.md").read_text()
    if importlib.util.find_spec("study.model.dynamics") is None:
        assert data["dynamics"] is None and "not in this model version (no mass model)" in md
        return
    from study.documents.sheet import made_dynamics
    from study.model import dynamics

    x = to_core(_made(data))
    shown = made_dynamics(x, cfg)
    assert data["dynamics"]["masses_kg"] == pytest.approx(shown["masses_kg"])
    peak = dynamics.evaluate_dynamics(x, cfg.mechanism, dynamics.MassModel(), cfg.samples)
    assert data["dynamics"]["loads"]["drive_torque_peak_N_m"] == pytest.approx(
        peak["drive_torque_peak_N_m"][0]
    )


def test_sheet_table_as_the_configuration_validates_it():
    """``SheetSettings.from_table`` is what study.inputs.config calls for a file's [sheet] table."""
    s = SheetSettings.from_table({"step_mm": 0.25, "tolerance_samples": 500}, "configuration my.toml")
    assert (s.step_mm, s.step_deg, s.tolerance_samples) == (0.25, 0.5, 500)
    np.testing.assert_array_equal(s.steps, [0.25] * 9 + [0.5] * 5)
    with pytest.raises(InputError, match=r"^configuration my.toml: \[sheet\] seed = -1 "):
        SheetSettings.from_table({"seed": -1}, "configuration my.toml")


def test_sheet_archive_for_a_download(cfg):
    import io
    import zipfile

    from study.documents.sheet import SHEET_FILES, Source, sheet_archive

    data = sheet_archive(named_design_deg("paper"), Source("paper"), cfg, SheetSettings(tolerance_samples=50))
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        assert sorted(z.namelist()) == sorted(SHEET_FILES)
        assert json.loads(z.read("sheet.json"))["made_accepted"] is True


def test_the_packaged_sheet_section_states_the_settings_defaults():
    """data/study.toml's [sheet] says what SheetSettings' defaults say (one set of values)."""
    import dataclasses

    from study.inputs.config import load_config
    from study.inputs.sheet_settings import SheetSettings

    assert load_config()["sheet"] == dataclasses.asdict(SheetSettings())


def test_the_drive_limit_ties_paper_x_as_printed_and_can_break_a_rounding(tmp_path):
    """The default limit is paper-x's own peak torque with the 1 % tie (issue 27 item 4): paper-x
    rounded to its nearest 0.5 (13.37 N m against 13.35) is accepted. With a limit between the
    two the nearest rounding breaks the drive's verdict, and the sheet names it."""
    import json

    out = tmp_path / "px"
    assert main(["sheet", "--design", "paper-x", "--out", str(out), "--tolerance-samples", "50"]) == 0
    assert json.loads((out / "sheet.json").read_text())["nearest_accepted"]
    cfg = tmp_path / "tight.toml"
    cfg.write_text("[acceptance]\ndrive_torque_peak_max_N_m = 13.36\n")
    out = tmp_path / "tight"
    assert main(["sheet", "--design", "paper-x", "--config", str(cfg), "--out", str(out),
                 "--tolerance-samples", "50"]) == 0  # fmt: skip
    text = (out / "sheet.md").read_text()
    assert "not accepted, criteria broken: peak drive torque" in text
    assert "| peak drive torque [N m] |" in text


def test_iso2768_general_tolerances_of_paper_x():
    """ISO 2768-1 (lengths by nominal size, angles by the shorter leg): paper-x's l1 = 198 mm is in
    120..400 (f 0.2, m 0.5), l3 = 29.5 in 6..30 (f 0.1, m 0.2); alpha's shorter leg is l4 = 196 in
    120..400 (10'), beta's l9 = 97 in 50..120 (20')."""
    from study.experiments.manufacture import iso2768_class, iso2768_tolerances

    x = named_design_deg("paper-x")
    f, m = iso2768_tolerances(x, "f"), iso2768_tolerances(x, "m")
    assert (f[0], m[0], f[2], m[2]) == (0.2, 0.5, 0.1, 0.2)
    assert f[11] == m[11] == pytest.approx(1 / 6)
    assert f[12] == pytest.approx(1 / 3)
    assert (
        iso2768_class({"f": 0.97, "m": 0.5}, 0.95) == "f"
        and iso2768_class({"f": 0.9, "m": 0.2}, 0.95) is None
    )
    assert iso2768_class({"f": 1.0, "m": 0.96}, 0.95) == "m"
    with pytest.raises(KeyError):
        iso2768_tolerances(x, "c")


def test_the_sheet_states_the_iso2768_class(sheet):
    out, data = sheet
    assert set(data["iso2768_share"]) == {"f", "m"} and data["iso2768_class"] in ("f", "m", None)
    assert "ISO 2768-1" in (out / "sheet.md").read_text()


def test_the_sheet_is_an_adjustment_table(sheet):
    """Issue 27 item 5: sheet.json's spacings walk every check_step_mm out from the configured
    spacing through the interval served (one connected run of spacings accepted with at least
    95 % of the made design's copies kept there and at every served spacing before it, the first
    spacing not served beyond it on each side listed too), each with its setting, verdict, copies
    kept and shifts; the DXF carries each served setting's pivots B and C on the layer
    ADJUSTMENT."""
    import ezdxf

    out, data = sheet
    rows = data["spacings"]
    for r in rows:
        assert {"spacing_mm", "setting", "accepted", "served", "receiving_shift_mm", "receiving_turn_deg",
                "lowest_shift_mm", "pivots_mm"} <= set(r)  # fmt: skip
        if r["served"]:
            assert r["accepted"] and r["receiving_shift_mm"] <= 5.0 and r["lowest_shift_mm"] <= 20.0
            assert r["spacing_mm"] == 300.0 or r["copies_share"] >= 0.95
    served = sorted(r["spacing_mm"] for r in rows if r["served"])
    assert 300.0 in served and np.allclose(np.diff(served), 10.0)
    by = {r["spacing_mm"]: r for r in rows}
    for end in (served[0] - 10.0, served[-1] + 10.0):  # the walk stops at a spacing not served
        assert end in by and not by[end]["served"]
        assert not by[end]["accepted"] or by[end]["copies_share"] < 0.95
    adjustment = [
        e for e in ezdxf.readfile(out / "mechanism.dxf").modelspace() if e.dxf.layer == "ADJUSTMENT"
    ]
    assert sum(e.dxftype() == "CIRCLE" for e in adjustment) == 2 * len(served)
