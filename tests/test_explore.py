"""The design explorer (issue 13): its functions, and the page in a real headless Chromium.

The browser tests start one server per module on a free loopback port and drive Chromium from
Debian's packages through Selenium, with /usr/bin/chromedriver given explicitly (Selenium
Manager never downloads anything). Without Chromium they skip, all with one reason line, on a
developer's machine and fail in CI (CI=true): `make test` installs it where it can (as root, with
apt-get; tools/chromium.sh), and says so where it cannot. The ``browser`` fixture and that skip
are in tests/conftest.py.
"""

from __future__ import annotations

import json
import operator
import statistics
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from study.app.cli import main
from study.app.explorer.design import (
    ExplorerSettings,
    drive_curves,
    evaluate_design,
    failure_text,
    load_settings,
    parse_value,
    path_table,
    toml_entry,
    x_option,
)
from study.app.explorer.fronts import brushed, explorer_fronts, front_subset, update_brush
from study.errors import InputError
from study.figures import web as wf
from study.inputs.designs import bounds_deg, named_design_deg, parse_design_deg
from study.model.metrics import OBJECTIVES, evaluate
from study.model.units import DESIGN_COLUMNS, from_core
from study.results.store import write_parquet
from study.search.problem import random_designs

LB, UB = bounds_deg()
DEFAULT = ExplorerSettings()


# ---------------------------------------------------------------- functions


@pytest.mark.parametrize(
    "text, words",
    [
        ("abc", ["l4_mm", "'abc'", "not a number"]),
        ("", ["l4_mm", "enter a number", "150..250"]),
        ("nan", ["l4_mm", "not finite"]),
        ("300", ["l4_mm = 300", "outside", "150..250 mm"]),
        ("149.9", ["l4_mm = 149.9", "outside"]),
    ],
)
def test_bad_typed_value_names_field_and_value(text, words):
    with pytest.raises(InputError) as exc:
        parse_value("l4_mm", text, LB[3], UB[3])
    for w in words:
        assert w in str(exc.value)


def test_typed_value_within_bounds_is_taken():
    assert parse_value("gamma_deg", " 172.5 ", LB[13], UB[13]) == 172.5
    assert parse_value("l4_mm", "150", LB[3], UB[3]) == 150.0  # the bound itself


designs = st.integers(0, 2**32 - 1).map(lambda s: from_core(random_designs(1, np.random.default_rng(s)))[0])


@given(designs)
@settings(max_examples=30, deadline=None)
def test_exported_x_option_parses_back_to_the_design(x):
    assert np.allclose(parse_design_deg(x_option(x)), x, rtol=1e-9, atol=0)


@given(designs)
@settings(max_examples=20, deadline=None)
def test_exported_toml_entry_reads_back_as_a_named_design(x):
    table = tomllib.loads(toml_entry("my-design", x, 'from "somewhere"'))
    entry = table["my-design"]
    assert entry["source"] == 'from "somewhere"'
    assert np.allclose([entry[c] for c in DESIGN_COLUMNS], x, rtol=1e-9, atol=0)


def test_path_csv_is_the_models_path():
    ev, rec = evaluate_design(named_design_deg("paper-x"), DEFAULT)
    df = path_table(ev)
    assert list(df.columns) == [
        "crank_deg", "X_P_mm", "Y_P_mm", "theta10_deg", "vx_m_s", "vy_m_s", "ax_m_s2", "ay_m_s2",
    ]  # fmt: skip
    assert len(df) == DEFAULT.samples
    # the samples' span is the continuous height H, up to what lies between samples (issue 9)
    sampled_height = df.Y_P_mm.max() - df.Y_P_mm.min()
    assert sampled_height <= rec["height_mm"] + 1e-9
    assert sampled_height == pytest.approx(rec["height_mm"], abs=0.05)
    assert df.theta10_deg.min() >= rec["theta10_min_deg"] % 360 - 1e-9
    assert df.theta10_deg.min() == pytest.approx(rec["theta10_min_deg"] % 360, abs=0.01)
    i = int(np.argmin(df.Y_P_mm))  # the sample nearest the lowest point a, located between samples
    assert df.crank_deg[i] == pytest.approx(rec["crank_at_lowest_deg"], abs=360 / DEFAULT.samples)
    assert df.vx_m_s[i] == pytest.approx(rec["vx_at_lowest_m_s"], abs=0.01)


def test_failure_message_in_words():
    _, rec = evaluate_design(named_design_deg("x0"), DEFAULT)  # x0 cannot be assembled (GHC)
    text = failure_text(rec)
    f = rec["failure"]
    assert "cannot be assembled" in text and "GHC" in text and "l9" in text and "l8" in text
    assert f"θ3 = {f['crank_deg']:.0f}°" in text
    _, ok = evaluate_design(named_design_deg("paper-x"), DEFAULT)
    assert failure_text(ok) is None


def _same_numbers(fig) -> None:
    """A figure travels as strict JSON: no NaN or infinity (gaps are None)."""
    json.dumps(fig, allow_nan=False)


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_figures_of_any_design_are_strict_json(seed):
    """Random designs within bounds (most cannot be assembled): every figure is drawn."""
    x = random_designs(1, np.random.default_rng(seed))
    ev = evaluate(x, samples=90)
    for fig in (wf.path_figure(ev), wf.mechanism_figure(ev), wf.swing_figure(ev), wf.velocity_figure(ev)):
        _same_numbers(fig)
    if not ev.assemblable[0]:
        assert "dead point" in json.dumps(wf.path_figure(ev)["layout"]["annotations"])


def test_mechanism_frames_follow_the_crank():
    ev = evaluate(_core("paper-x"), samples=360)
    fig = wf.mechanism_figure(ev, step_deg=10)
    assert len(fig["frames"]) == 36
    # frame "90": the joint trace holds D, E, F, G, H, P at crank 90 deg, sample 90
    frame = next(f for f in fig["frames"] if f["name"] == "90")
    jx, jy = frame["data"][1]["x"], frame["data"][1]["y"]
    P = ev.kinematics.P[0, 90]
    assert (jx[5], jy[5]) == pytest.approx((P.real, P.imag), abs=0.01)


def _core(name):
    from study.model.units import to_core

    return to_core(named_design_deg(name))


def _front(n: int, seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    df = pd.DataFrame(rng.normal(size=(n, 5)) * 10, columns=list(OBJECTIVES))
    return df


@given(st.integers(1, 60), st.integers(1, 80), st.integers(0, 1000), st.booleans())
@settings(max_examples=40, deadline=None)
def test_front_subset_rule(n, limit, seed, with_acceptance):
    df = _front(n, seed)
    if with_acceptance:
        df["accepted"] = np.random.default_rng(seed + 1).random(n) < 0.3
    sub = front_subset(df, limit)
    assert len(sub) == min(n, limit)
    assert set(sub.index) <= set(df.index)
    worst = sub[list(OBJECTIVES)].max(axis=1).to_numpy()
    if with_acceptance:
        acc = sub["accepted"].to_numpy()
        assert not np.any(~acc[:-1] & acc[1:])  # accepted ones first
        assert acc.sum() == min(int(df.accepted.sum()), limit)
        for group in (acc, ~acc):
            assert np.all(np.diff(worst[group]) >= 0)
    else:
        assert np.all(np.diff(worst) >= 0)
        # nothing left out is better than what is drawn
        rest = df.drop(sub.index)[list(OBJECTIVES)].max(axis=1)
        assert rest.empty or rest.min() >= worst.max()


def test_brushing_keeps_rows_inside_every_range():
    df = _front(200, 3)
    dims = [(f, f) for f in OBJECTIVES]
    brush = update_brush({}, [{"dimensions[0].constraintrange": [[-5.0, 5.0]]}, [0]])
    brush = update_brush(brush, [{"dimensions[2].constraintrange": [[[-20.0, -1.0], [2.0, 8.0]]]}, [0]])
    shown = brushed(df, dims, brush)
    assert len(shown) > 0
    assert shown.f1.between(-5, 5).all()
    assert (shown.f3.between(-20, -1) | shown.f3.between(2, 8)).all()
    outside = df.drop(shown.index)
    assert not (outside.f1.between(-5, 5) & (outside.f3.between(-20, -1) | outside.f3.between(2, 8))).any()
    cleared = update_brush(brush, [{"dimensions[0].constraintrange": None}, [0]])
    assert set(cleared) == {"2"}


def test_fronts_are_found_and_bad_ones_named(tmp_path):
    assert explorer_fronts(tmp_path) == []
    df = _tiny_front()
    write_parquet(df, tmp_path / "pareto" / "algorithm=nsga2" / "seed=1" / "front.parquet", {})
    (f,) = explorer_fronts(tmp_path)
    assert f.path == tmp_path / "pareto" and len(f.frame) == len(df)
    write_parquet(df, tmp_path / "front" / "part.parquet", {})
    (f,) = explorer_fronts(tmp_path)
    assert f.path == tmp_path / "front"  # the global front wins over the run fronts
    write_parquet(df.head(3), tmp_path / "engineering" / "front" / "part.parquet", {})
    paper, eng = explorer_fronts(tmp_path)
    assert eng.path == tmp_path / "engineering" / "front" and len(eng.frame) == 3
    (tmp_path / "front" / "part.parquet").write_bytes(b"PAR1 truncated")
    with pytest.raises(InputError, match="part.parquet"):
        explorer_fronts(tmp_path)


def test_settings_follow_the_configuration(tmp_path):
    """The page evaluates with the configuration's model: another forward speed changes vx."""
    cfg = tmp_path / "study.toml"  # a file needs only what differs from the packaged one
    cfg.write_text("[mechanism]\nforward_speed_m_s = 0.4\n")
    try:
        s = load_settings(str(cfg), tmp_path)
    except InputError as exc:  # the key's name is the configuration's; say which one it refused
        pytest.fail(f"the test's configuration is refused: {exc}")
    x = named_design_deg("paper-x")
    _, rec = evaluate_design(x, s)
    _, ref = evaluate_design(x, DEFAULT)
    assert rec["vx_at_lowest_m_s"] == pytest.approx(ref["vx_at_lowest_m_s"] - 0.1, abs=1e-9)
    assert s.data == tmp_path and s.config == str(cfg)


def test_a_configuration_with_a_wider_box_lets_its_designs_be_shown(tmp_path):
    """The fields and sliders take the configuration's ``[bounds]``: theta1 97.2 deg (a design of
    the wider box the spacing study searched, decisions) is refused with the paper's bounds
    (0..90 deg) and taken with theta1 0..135 deg; a bound not given stays the paper's."""
    from study.app.explorer.callbacks import ExplorerCallbacks

    cfg = tmp_path / "study.toml"
    cfg.write_text("[bounds]\ntheta1_deg = [0.0, 135.0]\n")
    wide = load_settings(str(cfg), tmp_path)
    k = DESIGN_COLUMNS.index("theta1_deg")
    lb, ub = wide.bounds
    assert (lb[k], ub[k]) == (0.0, 135.0) and ub[k] > UB[k]
    others = [j for j in range(len(DESIGN_COLUMNS)) if j != k]
    np.testing.assert_array_equal(lb[others], LB[others])
    np.testing.assert_array_equal(ub[others], UB[others])
    assert np.array_equal(ExplorerCallbacks(wide, {}, []).ub, ub)
    assert parse_value("theta1_deg", "97.2", lb[k], ub[k]) == 97.2
    with pytest.raises(InputError, match="outside the study's bounds 0..90 deg"):
        parse_value("theta1_deg", "97.2", *(b[k] for b in DEFAULT.bounds))


def test_settings_reject_a_missing_config(tmp_path):
    with pytest.raises(InputError, match="nope.toml"):
        load_settings(str(tmp_path / "nope.toml"))


@pytest.mark.parametrize(
    "args, words",
    [
        (["explore", "--port", "70000"], ["--port 70000"]),
        (["explore", "--port", "x"], ["--port", "'x'"]),
        (["explore", "--config", "/nonexistent/study.toml"], ["/nonexistent/study.toml"]),
    ],
)
def test_cli_bad_options_exit_2(args, words, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err
    assert "Traceback" not in err


# ---------------------------------------------------------------- the page in a browser


def _tiny_front() -> pd.DataFrame:
    """A few evaluated designs written as a front (study.model.records's columns, units in the names):
    paper-x and the assemblable ones of 200 random designs."""
    from study.model.records import columns

    x = np.vstack([random_designs(200, np.random.default_rng(7)), _core("paper-x")[None, :]])
    df = pd.DataFrame(columns(evaluate(x)))
    return df[df.assemblable].reset_index(drop=True)


@pytest.fixture(scope="module")
def front_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("explore-data")
    write_parquet(_tiny_front(), root / "front" / "part-0.parquet", {"made_by": "tests"})
    return root


@pytest.fixture(scope="module")
def server(front_root):
    from study.app.explorer.server import Server, build_app

    s = Server(build_app(ExplorerSettings(data=front_root)), port=0).start()
    yield s
    s.stop()


def _wait(driver, cond, timeout: float = 20.0, what: str = "the page"):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.02).until(
        lambda d: cond(d), message=f"timed out waiting for {what}"
    )


def _field(driver, k: int, kind: str = "x-input"):
    """The element of a pattern-matching id (Dash writes it as compact JSON, keys sorted)."""
    el = driver.execute_script("return document.getElementById(arguments[0])", _field_id(k, kind))
    assert el is not None, f"no element {_field_id(k, kind)}"
    return el


def _field_id(k: int, kind: str = "x-input") -> str:
    return json.dumps({"index": k, "type": kind}, separators=(",", ":"))


def _text(driver, element_id: str) -> str:
    from selenium.webdriver.common.by import By

    els = driver.find_elements(By.ID, element_id)
    return els[0].text if els else ""


def _number(text: str) -> float:
    return float(text.split()[0])


def _load(driver, server):
    driver.get(server.url)
    _wait(driver, lambda d: _text(d, "m-height_mm") != "", what="the first evaluation")
    _wait(driver, lambda d: len(d.find_elements("css selector", "#fig-path .annotation-text")) > 0)


def _type(driver, k: int, value: str):
    from selenium.webdriver.common.keys import Keys

    el = _field(driver, k)
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(Keys.DELETE)
    el.send_keys(value, Keys.ENTER)


_WATCH = """
const [fieldId, oldText] = arguments;
const lat = {t0: null, metrics: null, figures: {}};
window.__latency = lat;
document.getElementById(fieldId).addEventListener('keydown', e => {
  if (e.key === 'Enter' && lat.t0 === null) lat.t0 = performance.now();
}, true);
for (const id of ['fig-path', 'fig-mechanism', 'fig-swing', 'fig-velocity']) {
  const gd = document.querySelector('#' + id + ' .js-plotly-plot');
  gd.on('plotly_afterplot', () => {
    if (lat.t0 !== null && !(id in lat.figures)) lat.figures[id] = performance.now();
  });
}
new MutationObserver(() => {
  const m = document.getElementById('m-height_mm');
  if (lat.t0 !== null && lat.metrics === null && m && m.textContent !== oldText) {
    lat.metrics = performance.now();
  }
}).observe(document.getElementById('metrics'), {subtree: true, childList: true, characterData: true});
"""


def test_change_a_parameter_shows_the_models_height_and_f1(browser, server, front_root):
    """Type l3 (the crank AD) and see H and f1 become the model's values; the latency from the
    key press to the shown metrics and to the four redrawn figures is printed, not asserted."""
    _load(browser, server)
    x = named_design_deg("paper-x")
    assert _number(_text(browser, "m-height_mm")) == pytest.approx(
        evaluate_design(x, DEFAULT)[1]["height_mm"], abs=0.006
    )
    metrics_ms, figures_ms = [], []
    for value in (31.0, 33.5, 28.0, 30.25, 32.0):
        x[2] = value
        _, rec = evaluate_design(x, DEFAULT)
        old = _text(browser, "m-height_mm")
        assert abs(_number(old) - rec["height_mm"]) > 0.5  # the change must be visible
        browser.execute_script(_WATCH, _field_id(2), old)
        _type(browser, 2, f"{value}")
        want = f"{rec['height_mm']:.2f} mm"
        _wait(browser, lambda d, w=want: _text(d, "m-height_mm") == w, what=f"H = {want}")
        assert _number(_text(browser, "m-f1")) == pytest.approx(rec["f"][0], abs=0.006)
        assert _number(_text(browser, "m-lower_width_mm")) == pytest.approx(rec["lower_width_mm"], abs=0.006)
        lat = _wait(
            browser,
            lambda d: (lambda v: v if v["metrics"] and len(v["figures"]) == 4 else None)(
                d.execute_script("return window.__latency")
            ),
            what="the redrawn figures",
        )
        notes = [e.text for e in browser.find_elements("css selector", "#fig-path .annotation-text")]
        assert f"H = {rec['height_mm']:.1f} mm" in notes
        metrics_ms.append(lat["metrics"] - lat["t0"])
        figures_ms.append(max(lat["figures"].values()) - lat["t0"])
    print(
        f"\nexplorer latency over {len(metrics_ms)} changes (key press to page): metrics median"
        f" {statistics.median(metrics_ms):.0f} ms (max {max(metrics_ms):.0f}), four figures redrawn median"
        f" {statistics.median(figures_ms):.0f} ms (max {max(figures_ms):.0f})"
    )


def test_unassemblable_design_says_which_dyad_and_where(browser, server):
    _load(browser, server)
    assert not browser.find_element("id", "failure").is_displayed()
    x = named_design_deg("paper-x")
    x[0] = 150.0  # l1 at its lower bound: the triangle DEF cannot close
    _, rec = evaluate_design(x, DEFAULT)
    assert rec["failure"]["dyad"] == "DEF"
    _type(browser, 0, "150")
    _wait(browser, lambda d: d.find_element("id", "failure").is_displayed(), what="the dead-point message")
    text = _text(browser, "failure")
    assert text == failure_text(rec)
    assert f"θ3 = {rec['failure']['crank_deg']:.0f}°" in text and "DEF" in text
    notes = " ".join(e.text for e in browser.find_elements("css selector", "#fig-path .annotation-text"))
    assert "dead point" in notes
    # back to an assemblable length: the message goes
    _type(browser, 0, "198.2")
    _wait(browser, lambda d: not d.find_element("id", "failure").is_displayed(), what="the message to go")


def test_bad_value_is_reported_beside_the_field_and_the_design_stays(browser, server):
    _load(browser, server)
    before = _text(browser, "m-height_mm")
    _type(browser, 3, "abc")
    _wait(browser, lambda d: "not a number" in _field(d, 3, "x-msg").text, what="the message")
    assert "l4_mm = 'abc'" in _field(browser, 3, "x-msg").text
    _type(browser, 3, "260")
    _wait(browser, lambda d: "outside the study's bounds 150..250 mm" in _field(d, 3, "x-msg").text)
    assert _text(browser, "m-height_mm") == before  # the last valid design stays shown
    assert "(edited)" not in _text(browser, "design-label")
    _type(browser, 3, "196.2")
    _wait(browser, lambda d: _field(d, 3, "x-msg").text == "", what="the message to go")


def test_open_a_front_design_in_the_design_view(browser, server, front_root, tmp_path):
    from selenium.webdriver.common.by import By

    _load(browser, server)
    browser.find_element(By.XPATH, "//*[@id='tabs']//*[text()='Front']").click()
    _wait(browser, lambda d: d.find_element(By.ID, "front-view").is_displayed(), what="the front view")
    front = pd.read_parquet(front_root / "front")
    count = _text(browser, "front-count")
    assert f"{len(front):,} designs in the front" in count
    radios = _wait(browser, lambda d: d.find_elements(By.CSS_SELECTOR, "#front-table input[type=radio]"))
    # the table lists the drawn subset in its rule's order; pick the second row shown
    first = front_subset(front).index[1]
    radios[1].click()
    browser.find_element(By.ID, "open-design").click()
    _wait(browser, lambda d: d.find_element(By.ID, "design-view").is_displayed(), what="the design view")
    row = front.loc[first]
    _wait(browser, lambda d: f"front row {first}" in _text(d, "design-label"), what="the front row")
    for k, col in enumerate(DESIGN_COLUMNS):
        assert float(_field(browser, k).get_attribute("value")) == pytest.approx(row[col], rel=1e-5)
    want = f"{row['height_mm']:.2f} mm"
    _wait(browser, lambda d: _text(d, "m-height_mm") == want, what=f"H = {want}")
    assert _number(_text(browser, "m-f2")) == pytest.approx(row["f2"], abs=0.006)
    shot = tmp_path / "explorer.png"
    browser.save_screenshot(str(shot))
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 20_000


def test_page_without_results_says_how_to_make_them(browser, tmp_path):
    from study.app.explorer.server import Server, build_app

    s = Server(build_app(ExplorerSettings(data=tmp_path)), port=0).start()
    try:
        _load(browser, s)
        assert "make pareto" in browser.find_element("id", "no-results").get_attribute("textContent")
    finally:
        s.stop()


def test_brushing_an_axis_filters_the_table(browser, server, front_root):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    _load(browser, server)
    browser.find_element(By.XPATH, "//*[@id='tabs']//*[text()='Front']").click()
    _wait(browser, lambda d: "nothing brushed" in _text(d, "front-selected"), what="the table")
    sub = front_subset(pd.read_parquet(front_root / "front"))
    assert _text(browser, "front-selected").startswith(f"{len(sub):,} of the {len(sub):,} drawn designs")
    axis = browser.find_elements(By.CSS_SELECTOR, "#front-parcoords .axis-brush")[0]  # f1
    h = int(axis.rect["height"])
    ActionChains(browser).move_to_element_with_offset(axis, 0, -h // 4).click_and_hold().move_by_offset(
        0, h // 2
    ).release().perform()
    _wait(browser, lambda d: "brushed: f1 in" in _text(d, "front-selected"), what="the brushed table")
    lo, hi = browser.execute_script(
        "return document.querySelector('#front-parcoords .js-plotly-plot').data[0]"
        ".dimensions[0].constraintrange"
    )
    inside = sub[(sub.f1 >= lo) & (sub.f1 <= hi)]
    assert 0 < len(inside) < len(sub)
    assert _text(browser, "front-selected").startswith(f"{len(inside):,} of the {len(sub):,} drawn designs")
    shown = [
        float(c.text) for c in browser.find_elements(By.CSS_SELECTOR, "#front-table td[data-dash-column=f1]")
    ]
    assert shown and all(lo - 1e-3 <= v <= hi + 1e-3 for v in shown)


def _cells(component) -> dict[str, str]:
    """id -> text of every element with an id in a Dash component tree."""
    out = {}

    def walk(c):
        if isinstance(c, (list, tuple)):
            for x in c:
                walk(x)
            return
        if not hasattr(c, "children"):
            return
        if getattr(c, "id", None):
            out[c.id] = c.children if isinstance(c.children, str) else ""
        walk(c.children)

    walk(component)
    return out


def test_panel_shows_acceptance_as_pass_or_fail_when_the_record_has_it():
    from study.app.explorer.panel import metrics_panel

    _, rec = evaluate_design(named_design_deg("paper-x"), DEFAULT)
    # the model's record has the verdicts (issue 11): paper-x passes every limit
    shown = _cells(metrics_panel(rec))
    assert shown["m-accepted"] == "accepted" and shown["m-accept_transmission"] == "pass"
    rec = {k: v for k, v in rec.items() if not k.startswith(("accept", "a_"))}
    plain = _cells(metrics_panel(rec))
    assert plain["m-f1"] == f"{rec['f'][0]:.2f} mm" and plain["m-height_mm"] == f"{rec['height_mm']:.2f} mm"
    assert not any(k.startswith("m-accept") for k in plain)  # works without the acceptance keys
    # the keys the acceptance metrics add to the record (issue 11), one limit failed
    extra = {
        "swing_planting_range_deg": 4.7, "swing_planting_abs_max_deg": 2.4, "hole_width_max_mm": 1.12,
        "accept_swing": True, "accept_hole": True, "accept_vx": True, "accept_transmission": False,
        "accept_height": True, "accepted": False,
    }  # fmt: skip
    cells = _cells(metrics_panel({**rec, **extra}))
    assert cells["m-accept_swing"] == "pass" and cells["m-accept_transmission"] == "fail"
    assert cells["m-accepted"] == "not accepted"
    assert cells["m-hole_width_max_mm"] == "1.12 mm"


def test_slider_moves_the_design(browser, server):
    """The slider's thumb driven from the keyboard (End: the upper bound): the field follows and
    the metrics become the model's for the new design."""
    from selenium.webdriver.common.keys import Keys

    _load(browser, server)
    x = named_design_deg("paper-x")
    x[8] = UB[8]  # l9 at its upper bound, 100 mm
    _, rec = evaluate_design(x, DEFAULT)
    thumb = _field(browser, 8, "x-slider").find_element("css selector", "[role=slider]")
    thumb.send_keys(Keys.END)
    _wait(browser, lambda d: _field(d, 8).get_attribute("value") == f"{UB[8]:g}", what="the field")
    want = f"{rec['height_mm']:.2f} mm"
    _wait(browser, lambda d: _text(d, "m-height_mm") == want, what=f"H = {want}")
    assert "(edited)" in _text(browser, "design-label")


def test_export_of_the_shown_design(browser, server):
    """--x string, TOML entry and the CSV download all describe the design on the page."""
    _load(browser, server)
    _type(browser, 13, "180")  # gamma
    x = named_design_deg("paper-x")
    x[13] = 180.0
    _wait(browser, lambda d: x_option(x) in _text(d, "export-x"), what="the --x string")
    entry = tomllib.loads(_text(browser, "export-toml"))
    (name,) = entry
    assert np.allclose([entry[name][c] for c in DESIGN_COLUMNS], x, rtol=1e-9, atol=0)
    for old in browser.downloads.glob("*.csv"):
        old.unlink()
    browser.find_element("id", "export-csv-button").click()
    target = browser.downloads / "path_of_P.csv"
    _wait(browser, lambda d: target.exists() and target.stat().st_size > 0, what="the CSV download")
    ev, _ = evaluate_design(x, DEFAULT)
    got, want = pd.read_csv(target), path_table(ev)
    assert list(got.columns) == list(want.columns)
    assert np.allclose(got.to_numpy(), want.to_numpy(), rtol=1e-9, atol=1e-9)


def test_page_and_command_line_show_the_same_numbers(capsys):
    """The explorer's record is what `python -m study evaluate --json` prints (same configuration)."""
    assert main(["evaluate", "--design", "paper", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    _, rec = evaluate_design(named_design_deg("paper"), load_settings(None))
    cli.pop("name")
    assert _gaps_as_none(rec) == _gaps_as_none(cli)  # paper is not accepted: its interval is NaN


def _gaps_as_none(v):
    """A record with NaN (a gap, which never equals itself) as None, for comparing records."""
    if isinstance(v, dict):
        return {k: _gaps_as_none(w) for k, w in v.items()}
    if isinstance(v, (list, tuple)):
        return [_gaps_as_none(w) for w in v]
    return None if isinstance(v, float) and v != v else v


def test_port_in_use_is_one_message(capsys, tmp_path):
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        assert main(["explore", "--port", str(port), "--data", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"--port {port}: cannot listen on 127.0.0.1:{port}" in err and "Traceback" not in err


def test_start_from_a_named_design(browser, server):
    """Choosing x0 (fgoalattain's start, which cannot be assembled) loads its values and says why."""
    from selenium.webdriver.common.by import By

    _load(browser, server)
    x0 = named_design_deg("x0")
    _, rec = evaluate_design(x0, DEFAULT)
    browser.find_element(By.ID, "start-design").click()
    _wait(
        browser, lambda d: d.find_elements(By.XPATH, "//*[@role='option']//*[normalize-space(text())='x0']")
    )
    browser.find_element(By.XPATH, "//*[@role='option']//*[normalize-space(text())='x0']").click()
    _wait(browser, lambda d: _text(d, "failure") == failure_text(rec), what="x0's dead-point message")
    assert _text(browser, "design-label") == "design: x0"
    for k in range(len(DESIGN_COLUMNS)):
        assert float(_field(browser, k).get_attribute("value")) == pytest.approx(x0[k], rel=1e-6)


# ---------------------------------------------------------------- the acceptance verdicts


def test_panel_rows_are_the_models_verdicts():
    """One row of the panel per verdict the model's record has (study.model.records.VERDICTS)."""
    from study.app.explorer.panel import VERDICT_ROWS
    from study.model.records import VERDICTS

    assert [flag for flag, _ in VERDICT_ROWS] == list(VERDICTS)
    _, rec = evaluate_design(named_design_deg("paper-x"), DEFAULT)
    for _, keys in VERDICT_ROWS:
        assert all(k in rec for k in keys)


def test_design_view_of_paper_x_shows_the_models_verdicts(browser, server):
    """The page opens at paper-x with the acceptance table of the current model: every verdict of
    its record, the metrics behind them, and no word of verdicts not computed."""
    from study.app.explorer.panel import NO_VERDICTS, VERDICT_ROWS

    _load(browser, server)
    assert _text(browser, "design-label") == "design: paper-x"
    _, rec = evaluate_design(named_design_deg("paper-x"), DEFAULT)
    for flag, _ in VERDICT_ROWS:
        assert _text(browser, f"m-{flag}") == ("pass" if rec[flag] else "fail")
    assert _text(browser, "m-accepted") == ("accepted" if rec["accepted"] else "not accepted")
    assert _text(browser, "m-hole_width_max_mm") == f"{rec['hole_width_max_mm']:.2f} mm"
    page = browser.find_element("id", "metrics").text
    assert NO_VERDICTS not in page and "not computed" not in page
    from study.model.metrics import Acceptance  # the depths evaluate takes the hole width over

    lo, hi = Acceptance().hole_depths
    # the verdict's row and the metric's: one label of the hole width, with its depths
    assert (
        f"largest hole width ({lo:g}..{hi:g} mm)" in page
        and page.count(f"hole width ({lo:g}..{hi:g} mm)") == 2
    )
    # f3 of the continuous top band (issue 9), not the one-degree sampling's
    assert _text(browser, "m-f3") == f"{rec['f'][2]:.2f} mm"


# ---------------------------------------------------------------- the state machine of a change


def test_design_change_follows_the_trigger():
    from study.app.explorer.callbacks import design_change

    KEEP = object()
    starts = {"paper-x": named_design_deg("paper-x"), "x0": named_design_deg("x0")}
    design = {"x_deg": list(starts["paper-x"]), "label": "paper-x"}
    args = (starts, LB, UB, KEEP)
    n = len(DESIGN_COLUMNS)
    # the first call shows the stored design and changes nothing
    assert design_change(None, [0] * n, [""] * n, "paper-x", None, design, *args) == (
        [KEEP] * n, [KEEP] * n, [KEEP] * n, design,
    )  # fmt: skip
    # a named design: every slider and field, no message
    sliders, fields, msgs, new = design_change("start-design", None, None, "x0", None, design, *args)
    assert new == {"x_deg": list(starts["x0"]), "label": "x0"} and msgs == [""] * n
    assert fields == [f"{v:.6g}" for v in starts["x0"]]
    assert all(LB[k] <= v <= UB[k] for k, v in enumerate(sliders))
    # a slider: its field follows, the label says edited (once)
    moved = list(design["x_deg"])
    moved[8] = UB[8]
    sliders, fields, msgs, new = design_change(
        {"type": "x-slider", "index": 8}, moved, [""] * n, "paper-x", None, design, *args
    )
    assert new["x_deg"][8] == UB[8] and new["label"] == "paper-x (edited)"
    assert fields[8] == f"{UB[8]:g}" and fields.count(KEEP) == n - 1 and sliders == [KEEP] * n
    again = design_change({"type": "x-slider", "index": 8}, moved, [""] * n, "paper-x", None, new, *args)
    assert again[3]["label"] == "paper-x (edited)"
    # a bad typed value: refused, reported beside its field
    typed = [""] * n
    typed[3] = "abc"
    sliders, fields, msgs, new = design_change(
        {"type": "x-input", "index": 3}, moved, typed, "paper-x", None, design, *args
    )
    assert new is None and "l4_mm = 'abc'" in msgs[3] and "last valid one" in msgs[3]
    # a front row opened
    opened = {"x_deg": list(starts["x0"]), "label": "paper's problem, front row 7"}
    assert design_change("open-request", None, None, "paper-x", opened, design, *args)[3] == opened


# ---------------------------------------------------------------- the page's assets


def test_style_sheet_and_script_are_served(server):
    """Dash serves study/app/explorer/assets/ (assets_folder) and the page links both files."""
    from urllib.request import urlopen

    with urlopen(server.url, timeout=10) as r:
        html = r.read().decode()
    assert "/assets/style.css" in html and "/assets/explorer.js" in html
    with urlopen(server.url + "assets/style.css", timeout=10) as r:
        assert r.status == 200 and ".design-view" in r.read().decode()
    with urlopen(server.url + "assets/explorer.js", timeout=10) as r:
        assert r.status == 200 and "resizeShown" in r.read().decode()


@pytest.mark.slow
def test_wheel_ships_the_explorers_assets(tmp_path):
    """`pip install .` carries the explorer's package and its assets/ (package data)."""
    import subprocess
    import sys
    import zipfile

    root = Path(__file__).parents[1]
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        (src / name).write_bytes((root / name).read_bytes())
    for f in root.joinpath("study").rglob("*"):
        if f.is_file() and "__pycache__" not in f.parts:
            (src / f.relative_to(root)).parent.mkdir(parents=True, exist_ok=True)
            (src / f.relative_to(root)).write_bytes(f.read_bytes())
    (src / "data").mkdir()
    for f in root.joinpath("data").glob("*.toml"):
        (src / "data" / f.name).write_bytes(f.read_bytes())
    p = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp_path), "."],
        cwd=src, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    (wheel,) = tmp_path.glob("study-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in ("server.py", "callbacks.py", "layout.py", "assets/style.css", "assets/explorer.js"):
        assert f"study/app/explorer/{name}" in names


# ---------------------------------------------------------------- the front view's width


def test_front_figure_takes_the_views_width_once_shown(browser, server):
    """The parallel coordinates are drawn while the front view is hidden; once it shows they take
    its width, not Plotly's default 700 px (assets/explorer.js)."""
    from selenium.webdriver.common.by import By

    _load(browser, server)
    browser.find_element(By.XPATH, "//*[@id='tabs']//*[text()='Front']").click()
    width = "const gd = document.querySelector('#front-parcoords .js-plotly-plot');" \
        " return [gd._fullLayout.width, gd.parentElement.clientWidth];"  # fmt: skip
    _wait(browser, lambda d: d.find_element(By.ID, "front-view").is_displayed(), what="the front view")
    _wait(browser, lambda d: abs(operator.sub(*d.execute_script(width))) < 2, what="the full width")
    assert browser.execute_script(width)[1] > 1000


# ---------------------------------------------------------------- pictures by a command


def _png_size(path: Path) -> tuple[int, int]:
    """Width and height of a PNG from its header (the IHDR chunk). [px]"""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", f"{path} is not a PNG"
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def _not_blank(path: Path) -> None:
    """A picture of a page, not an empty one: many shades, dark text on a light page."""
    import matplotlib.image as mpimg

    img = mpimg.imread(path)[..., :3]
    grey = img.mean(axis=2)
    assert grey.std() > 0.05  # a blank page has none
    assert (grey < 0.3).mean() > 0.005 and (grey > 0.9).mean() > 0.5  # text on white
    assert len(np.unique((img * 255).astype(np.uint8).reshape(-1, 3), axis=0)) > 200


@pytest.fixture(params=["design", "front"])
def view(request):
    """The views of the picture (a fixture's params, not a parametrize mark: without Chromium the
    browser tests' skips then fold into the one line of tests/conftest.py)."""
    return request.param


def test_screenshot_command_writes_a_png_of_the_view(browser, front_root, tmp_path, capsys, view):
    """`python -m study explore --screenshot FILE`: a PNG of the requested size, of a rendered page,
    its folder created, no temporary file left; --view front shows the front view."""
    shot = tmp_path / "images" / f"{view}.png"
    args = ["explore", "--data", str(front_root), "--screenshot", str(shot), "--size", "1200x900"]
    assert main([*args, "--view", view]) == 0
    assert f"wrote {shot}" in capsys.readouterr().out
    assert _png_size(shot) == (1200, 900)
    _not_blank(shot)
    assert [p.name for p in shot.parent.iterdir()] == [shot.name]


def test_screenshot_default_size_is_the_manuals(browser, tmp_path):
    """Without --size the picture is the manual's 1400x1140 (the design view needs no results)."""
    from study.app.explorer.screenshot import WINDOW

    shot = tmp_path / "explorer.png"
    assert main(["explore", "--data", str(tmp_path), "--screenshot", str(shot)]) == 0
    assert _png_size(shot) == WINDOW == (1400, 1140)
    _not_blank(shot)


def test_screenshot_without_a_browser_is_one_message_exit_2(monkeypatch, tmp_path, capsys):
    from study.app.explorer import screenshot

    monkeypatch.setattr(screenshot, "CHROMIUM", tmp_path / "no-chromium")
    shot = tmp_path / "out" / "shot.png"
    assert main(["explore", "--data", str(tmp_path), "--screenshot", str(shot)]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "no-chromium") in err and "apt-get install chromium chromium-driver" in err
    assert "Traceback" not in err and err.count("\n") == 1
    assert not shot.parent.exists()  # nothing made


@pytest.mark.parametrize(
    "args, words",
    [
        (["--view", "front"], ["--view and --size", "--screenshot FILE"]),
        (["--size", "1400x1000"], ["--view and --size", "--screenshot FILE"]),
        (["--screenshot", "{tmp}/a.png", "--size", "big"], ["--size", "'big'", "WIDTHxHEIGHT"]),
        (["--screenshot", "{tmp}/a.png", "--size", "100x100"], ["--size 100x100", "200..8000"]),
        (["--screenshot", "{tmp}/a.png", "--view", "side"], ["--view", "'side'"]),
        (["--screenshot", "{tmp}/a.png", "--view", "front"], ["--view front", "no fronts", "make pareto"]),
        (["--screenshot", "{tmp}"], ["is a folder"]),
        (["--screenshot", "{tmp}/file.txt/a.png"], ["file.txt is a file, not a folder"]),
    ],
)
def test_screenshot_bad_options_exit_2(args, words, tmp_path, capsys):
    (tmp_path / "file.txt").write_text("not a folder")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["explore", "--data", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err
    assert "Traceback" not in err


# ---------------------------------------------------------------- the drive at a planting rate (issue 19)


def _callbacks(settings: ExplorerSettings):
    from study.app.explorer.callbacks import ExplorerCallbacks

    return ExplorerCallbacks(settings, {"paper-x": named_design_deg("paper-x")}, [])


def test_record_at_a_rate_is_the_command_lines(capsys):
    """The record the page shows at 90 plants/min is what `python -m study evaluate --rate 90
    --json` prints for paper-x (same keys, same values); the rate scales vx at a and changes the
    drive, not f1..f5; the panel shows those numbers."""
    assert main(["evaluate", "--design", "paper-x", "--rate", "90", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    cli.pop("name")
    settings = load_settings(None)
    cb = _callbacks(settings)
    x = tuple(named_design_deg("paper-x"))
    _, rec = cb.evaluated(x, 90.0)
    assert list(rec) == list(cli) and rec == cli
    _, base = cb.evaluated(x, settings.rate)
    assert settings.rate == 60.0 and rec["f"] == pytest.approx(base["f"], abs=1e-9)  # round-off only
    assert rec["vx_at_lowest_m_s"] == pytest.approx(base["vx_at_lowest_m_s"] * 90 / 60, rel=1e-9)
    assert rec["drive_torque_peak_N_m"] != pytest.approx(base["drive_torque_peak_N_m"], rel=1e-3)
    shown = _cells(cb.view({"x_deg": list(x), "label": "paper-x"}, 90.0)[0])
    assert shown["m-vx_at_lowest_m_s"] == f"{rec['vx_at_lowest_m_s']:.3f} m/s"
    assert shown["m-drive_torque_peak_N_m"] == f"{rec['drive_torque_peak_N_m']:.2f} N m"
    assert shown["m-accept_drive"] == ("pass" if rec["accept_drive"] else "fail")
    assert shown["m-f1"] == f"{base['f'][0]:.2f} mm"


def test_panel_shows_every_dynamics_metric_and_the_drive_verdict():
    """accept_drive has its row with the peak drive torque and its limit; each of the twenty
    dynamics metrics of the record has its cell (m-KEY)."""
    from study.app.explorer.panel import metrics_panel
    from study.model.kernel_dynamics import DYNAMICS_METRICS

    _, rec = evaluate_design(named_design_deg("paper-x"), DEFAULT)
    assert set(DYNAMICS_METRICS) <= set(rec)
    limit = DEFAULT.acceptance.drive_torque_peak_max
    panel = metrics_panel(rec, rate=60.0, drive_limit=limit)
    shown = _cells(panel)
    assert shown["m-accept_drive"] == "pass" and rec["accept_drive"]  # paper-x: its own limit
    for key in DYNAMICS_METRICS:
        assert f"m-{key}" in shown
    assert shown["m-shaking_force_peak_N"] == f"{rec['shaking_force_peak_N']:.2f} N"
    text = json.dumps(panel[2].to_plotly_json(), default=str)
    assert f"peak drive torque \\u2264 {limit:.2f} N m" in text
    assert f"{rec['drive_torque_peak_N_m']:.3f} N m" in text
    assert "drive at 60 plants/min" in json.dumps(panel[3].to_plotly_json(), default=str)


def test_drive_curves_are_the_records_loads():
    """The torque and shaking curves at a rate are the report's computation, their peaks the
    record's; their figures are strict JSON, for an unassemblable design too."""
    from study.documents.sections.kinetostatics import curves

    settings = load_settings(None).at_rate(90.0)
    x = named_design_deg("paper-x")
    c = _callbacks(load_settings(None)).curves(tuple(x), 90.0)
    pd.testing.assert_frame_equal(
        c, curves(x, settings.configuration, rates=(90.0,), samples=settings.samples)
    )
    _, rec = evaluate_design(x, settings)
    assert np.abs(c.drive_torque_N_m).max() == pytest.approx(rec["drive_torque_peak_N_m"], rel=1e-9)
    assert np.hypot(c.shaking_x_N, c.shaking_y_N).max() == pytest.approx(
        rec["shaking_force_peak_N"], rel=1e-9
    )
    torque, shaking = wf.drive_torque_figure(c), wf.shaking_force_figure(c)
    assert [t["name"] for t in torque["data"]] == ["90 plants/min"]
    assert f"peak |T| = {rec['drive_torque_peak_N_m']:.2f} N m" in torque["layout"]["annotations"][0]["text"]
    assert (
        shaking["data"][0]["type"] == "scatterpolar" and len(shaking["data"][0]["r"]) == settings.samples + 1
    )
    for fig in (torque, shaking):
        _same_numbers(fig)
    broken = drive_curves(named_design_deg("x0"), settings)  # cannot be assembled
    for fig in (wf.drive_torque_figure(broken), wf.shaking_force_figure(broken)):
        _same_numbers(fig)


def test_rate_field_takes_30_to_120_plants_per_minute():
    import dash

    from study.app.explorer.callbacks import ExplorerCallbacks

    assert ExplorerCallbacks.rate(" 90 ") == (90.0, "")
    for text, words in (("abc", ["planting rate = 'abc'", "not a number"]), ("200", ["30..120 plants/min"])):
        kept, msg = ExplorerCallbacks.rate(text)
        assert kept is dash.no_update and all(w in msg for w in words) and "last valid one" in msg


def test_workshop_sheet_download_of_the_design_shown(tmp_path):
    """The button's callback returns the sheet of the design shown at the rate shown as a zip
    holding the drawing and the page (a small Monte Carlo through the configuration's [sheet]);
    an unassemblable design is named instead."""
    import base64
    import io
    import zipfile

    import dash

    cfg = tmp_path / "study.toml"
    # a drive limit in N m: the rounded paper-x may exceed paper-x's own peak, and the sheet's
    # page has no words yet for a failed accept_drive (study.documents.sheet.CRITERIA)
    cfg.write_text("[sheet]\ntolerance_samples = 20\n[acceptance]\ndrive_torque_peak_max_N_m = 1000.0\n")
    cb = _callbacks(load_settings(str(cfg), tmp_path))
    x = named_design_deg("paper-x")
    sent, msg = cb.sheet(1, {"x_deg": list(x), "label": "paper-x (edited)"}, 90.0)
    assert sent["filename"] == "workshop_sheet.zip" and "paper-x (edited)" in msg
    archive = zipfile.ZipFile(io.BytesIO(base64.b64decode(sent["content"])))
    assert {"mechanism.dxf", "sheet.html"} <= set(archive.namelist())
    assert b"SECTION" in archive.read("mechanism.dxf")[:200] and b"<html" in archive.read("sheet.html")[:500]
    sheet = json.loads(archive.read("sheet.json"))
    assert (
        sheet["source"]["planting rate"] == "90 plants/min" and sheet["settings"]["tolerance_samples"] == 20
    )
    _, rec = cb.evaluated(tuple(x), 90.0)  # the sheet's exact design is the page's, at its rate
    assert sheet["evaluations"]["exact"]["vx_at_lowest_m_s"] == pytest.approx(
        rec["vx_at_lowest_m_s"], rel=1e-9
    )
    sent, msg = cb.sheet(1, {"x_deg": list(named_design_deg("x0")), "label": "x0"}, 60.0)
    assert sent is dash.no_update and "cannot be assembled" in msg


def test_change_the_rate_shows_the_models_numbers_at_it(browser, server):
    """Type 90 plants/min: vx at a and the drive become the model's at 90, f1 stays, the torque
    figure is redrawn at 90; a rate outside 30..120 is refused beside the field."""
    from selenium.webdriver.common.keys import Keys

    _load(browser, server)
    x = named_design_deg("paper-x")
    _, rec = evaluate_design(x, DEFAULT.at_rate(90.0))
    f1 = _text(browser, "m-f1")
    assert browser.find_element("id", "export-sheet-button").text == "workshop sheet (zip)"
    field = browser.find_element("id", "rate-input")
    assert field.get_attribute("value") == f"{DEFAULT.rate:g}"
    field.send_keys(Keys.CONTROL, "a", Keys.DELETE)
    field.send_keys("90", Keys.ENTER)
    want = f"{rec['vx_at_lowest_m_s']:.3f} m/s"
    _wait(browser, lambda d: _text(d, "m-vx_at_lowest_m_s") == want, what=f"vx = {want}")
    assert _text(browser, "m-drive_torque_peak_N_m") == f"{rec['drive_torque_peak_N_m']:.2f} N m"
    assert _text(browser, "m-f1") == f1
    names = "return document.querySelector('#fig-torque .js-plotly-plot').data.map(t => t.name)"
    _wait(browser, lambda d: d.execute_script(names) == ["90 plants/min"], what="the torque at 90")
    assert "--rate 90" in _text(browser, "export-x")
    field.send_keys(Keys.CONTROL, "a", Keys.DELETE)
    field.send_keys("200", Keys.ENTER)
    _wait(browser, lambda d: "30..120 plants/min" in _text(d, "rate-msg"), what="the rate's message")
    assert _text(browser, "m-vx_at_lowest_m_s") == want


# ---------------------------------------------------------------- the plant spacing (issue 20)


def test_view_at_a_spacing_is_the_command_lines(capsys):
    """At 250 mm (the rate kept) the page shows what `python -m study evaluate --spacing 250
    --json` prints for paper-x: the hole width grows to about 13.2 mm and fails, the drive does
    not change; the spacing columns have their rows; the export names the spacing."""
    from study.app.explorer.callbacks import VIEW_OUTPUTS

    assert main(["evaluate", "--design", "paper-x", "--spacing", "250", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    cli.pop("name")
    settings = load_settings(None)
    cb = _callbacks(settings)
    x = named_design_deg("paper-x")
    design = {"x_deg": list(x), "label": "paper-x"}
    _, base = cb.evaluated(tuple(x), None, None)
    _, rec = cb.evaluated(tuple(x), settings.rate, 250.0)
    assert _gaps_as_none(rec) == _gaps_as_none(cli)
    assert settings.spacing == 300.0 and settings.at(None, 250.0).spacing == pytest.approx(250.0)
    assert rec["hole_width_max_mm"] == pytest.approx(13.2, abs=0.05) and base["hole_width_max_mm"] < 2.0
    assert rec["drive_torque_peak_N_m"] == pytest.approx(base["drive_torque_peak_N_m"], rel=1e-9)
    view = cb.view(design, None, 250.0)
    shown = _cells(view[0])
    assert shown["m-hole_width_max_mm"] == f"{rec['hole_width_max_mm']:.2f} mm" == "13.24 mm"
    assert shown["m-accept_hole"] == "fail" and shown["m-accepted"] == "not accepted"
    assert shown["m-drive_torque_peak_N_m"] == f"{base['drive_torque_peak_N_m']:.2f} N m"
    assert shown["m-spacing_accepted_min_mm"] == "- mm"  # not accepted at 250 mm: no interval
    assert shown["m-spacing_zero_speed_mm"] == f"{base['spacing_zero_speed_mm']:.2f} mm"
    assert "acceptance at 250 mm spacing" in json.dumps(view[0][2].to_plotly_json(), default=str)
    assert view[[i for i, _ in VIEW_OUTPUTS].index("export-x")].endswith("--rate 60 --spacing 250")
    at_base = _cells(cb.view(design)[0])  # the configured spacing: paper-x accepted, its interval
    assert at_base["m-accepted"] == "accepted"
    lo, hi = base["spacing_accepted_min_mm"], base["spacing_accepted_max_mm"]
    assert lo <= 300.0 <= hi and at_base["m-spacing_accepted_max_mm"] == f"{hi:.2f} mm"
    # the rate first, then the spacing: 90 plants/min at 250 mm
    both = cb.rated(90.0, 250.0)
    assert both.rate == 90.0 and both.spacing == pytest.approx(250.0)


def test_spacing_field_takes_150_to_400_mm():
    """A typed spacing within 150..400 mm is kept; a bad one is a message beside the field (no
    traceback), the spacing shown stays."""
    import dash

    from study.app.explorer.callbacks import ExplorerCallbacks

    assert ExplorerCallbacks.spacing(" 250 ") == (250.0, "")
    bad = (
        ("abc", ["plant spacing = 'abc'", "not a number"]),
        ("-1", ["plant spacing = -1", "150..400 mm"]),
        ("", ["plant spacing: enter a number"]),
        ("nan", ["not finite"]),
    )
    for text, words in bad:
        kept, msg = ExplorerCallbacks.spacing(text)
        assert kept is dash.no_update and all(w in msg for w in words) and "last valid one" in msg, msg
