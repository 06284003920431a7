"""Shared fixtures: the paper's designs and random designs within the paper's bounds."""

from pathlib import Path

import numpy as np
import pytest

import study.search.problem
from study.inputs.designs import named_design_deg
from study.model.units import to_core


@pytest.fixture(scope="session")
def paper_x():
    """The optimiser's vector X of section 3.4, core units (1, 14)."""
    return to_core(named_design_deg("paper-x"))[None, :]


@pytest.fixture(scope="session")
def paper():
    """The rounded design of sections 4 and 6, core units (1, 14)."""
    return to_core(named_design_deg("paper"))[None, :]


def random_designs(n: int, seed: int) -> np.ndarray:
    """n designs uniform within the paper's bounds lb, ub, core units (n, 14), from ``seed``."""
    return study.search.problem.random_designs(n, np.random.default_rng(seed))


TINY = Path(__file__).with_name("tiny_study.toml")


@pytest.fixture(scope="session")
def cfg():
    """The tiny study configuration of the tests."""
    from study.inputs.config import load_config

    return load_config(TINY)


@pytest.fixture(scope="session")
def tiny_results(tmp_path_factory, cfg):
    """A tiny campaign and a small sensitivity study, shared read-only by the report tests."""
    from study.experiments.campaign import run_campaign
    from study.experiments.sensitivity import SensitivitySettings, run_sensitivity

    root = tmp_path_factory.mktemp("tiny")
    run_campaign(cfg, root, workers=1, progress=False)
    s = SensitivitySettings(points=5, mc_samples=20, sobol_n=8, samples=90)
    run_sensitivity(named_design_deg("paper"), "paper", s, root, progress=False)
    return root


@pytest.fixture(params=[0o022, 0o077], ids=["umask022", "umask077"])
def umask(request):
    """The process's umask set to 022 (files 0644: others may read) or 077 (0600) for one test,
    restored after it; the value is that umask."""
    import os

    old = os.umask(request.param)
    try:
        yield request.param
    finally:
        os.umask(old)


# --- the explorer's browser tests (tests/test_explore.py) ---------------------------------------


def under_ci() -> bool:
    """CI set and not "", "0" or "false" (as tools/chromium.sh reads it)."""
    import os

    return os.environ.get("CI", "") not in ("", "0", "false")


def browser_missing() -> str | None:
    """Why the browser tests cannot run here (Chromium or its driver not found), with how to
    enable them; None where both are there."""
    from study.app.explorer.screenshot import missing_browser

    missing = missing_browser()
    if not missing:
        return None
    return (
        f"the explorer's browser tests need {' and '.join(map(str, missing))}: install chromium and"
        " chromedriver there (Debian: apt-get install chromium chromium-driver), or run `make test`"
        " as root with apt-get"
    )


def pytest_collection_modifyitems(config, items):
    """Without Chromium the browser tests (those that use the ``browser`` fixture) are skipped as
    collected, so pytest -ra reports them in one line with the reason; under CI they are not, and
    the fixture fails them."""
    tests = [item for item in items if "browser" in getattr(item, "fixturenames", ())]
    reason = browser_missing() if tests and not under_ci() else None
    if reason:
        for item in tests:
            item.add_marker(pytest.mark.skip(reason=reason))


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """A headless Chromium driven by Selenium (window 1500x1200), its downloads folder as
    ``driver.downloads``; one per test module. Chromium missing: a failure under CI (a skip
    otherwise, made at collection above)."""
    import os

    reason = browser_missing()
    if reason:
        if under_ci():
            pytest.fail(f"CI={os.environ['CI']}: {reason}")
        pytest.skip(reason)
    from study.app.explorer.screenshot import chromium_driver

    downloads = tmp_path_factory.mktemp("downloads")
    driver = chromium_driver(tmp_path_factory.mktemp("chromium-profile"), (1500, 1200), downloads)
    driver.set_script_timeout(30)
    driver.downloads = downloads  # where the page's downloads land
    yield driver
    driver.quit()
