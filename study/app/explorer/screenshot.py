"""Pictures of the explorer made by a command (``python -m study explore --screenshot FILE``).

The page is served on a free loopback port and opened in headless Chromium from Debian's packages
(``chromium``, ``chromium-driver``) through Selenium, with the driver given explicitly: Selenium
Manager never downloads anything. The browser tests open their browser with
:func:`chromium_driver` too, so the pictures and the tests see the same page.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from study.app.explorer.design import ExplorerSettings, start_name, starting_designs
from study.app.explorer.fronts import front_paths
from study.errors import InputError

#: Debian's Chromium and its driver (``apt-get install chromium chromium-driver``).
CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")

#: Flags of a headless Chromium that asks the network for nothing of its own.
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage", "--hide-scrollbars",
)  # fmt: skip

#: The views a picture can show, as the tab that shows them.
VIEWS = {"design": "Design", "front": "Front"}

#: The size of the pictures of the manual (``make screenshots``): the design view's controls,
#: tables and first row of figures (the path of P, the mechanism with its crank slider). [px]
WINDOW = (1400, 1140)


class ScreenshotError(RuntimeError):
    """The browser started but the page did not render in time, or the browser failed."""


def missing_browser() -> list[Path]:
    """Which of :data:`CHROMIUM` and :data:`CHROMEDRIVER` are missing."""
    return [p for p in (CHROMIUM, CHROMEDRIVER) if not p.exists()]


def chromium_driver(profile: Path, size: tuple[int, int] = WINDOW, downloads: Path | None = None):
    """A headless Chromium driven by Selenium, with a fresh profile folder ``profile``, a window
    and page of ``size`` (width, height) [px] at one device pixel per CSS pixel, and downloads
    saved to ``downloads`` without asking."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    opts = Options()
    opts.binary_location = str(CHROMIUM)
    for flag in (*CHROMIUM_FLAGS, f"--window-size={size[0]},{size[1]}", f"--user-data-dir={profile}"):
        opts.add_argument(flag)
    if downloads is not None:
        opts.add_experimental_option(
            "prefs", {"download.default_directory": str(downloads), "download.prompt_for_download": False}
        )
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)
    # the page exactly ``size``, whatever the window's frame takes: the picture's size
    metrics = {"width": size[0], "height": size[1], "deviceScaleFactor": 1, "mobile": False}
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", metrics)
    driver.set_script_timeout(30)
    return driver


#: True when the design view shows a design: its metrics, its six figures drawn, the path's
#: notes (H, d1, d2) written and no component waiting for a callback.
_DESIGN_READY = """
const figs = ['fig-path', 'fig-mechanism', 'fig-swing', 'fig-velocity', 'fig-torque', 'fig-shaking'];
const drawn = figs.every(id => {
  const gd = document.querySelector('#' + id + ' .js-plotly-plot');
  return gd && gd._fullLayout && gd.data && gd.data.length > 0;
});
const h = document.getElementById('m-height_mm');
return drawn && h !== null && h.textContent !== ''
  && document.querySelectorAll('#fig-path .annotation-text').length > 0
  && document.querySelector('[data-dash-is-loading="true"]') === null;
"""

#: True when the front view shows the parallel coordinates at the view's width and the table's rows.
_FRONT_READY = """
const v = document.getElementById('front-view');
const gd = document.querySelector('#front-parcoords .js-plotly-plot');
return v !== null && v.offsetParent !== null && gd && gd._fullLayout
  && Math.abs(gd._fullLayout.width - gd.parentElement.clientWidth) < 2
  && document.querySelectorAll('#front-parcoords .axis-brush').length > 0
  && document.querySelectorAll('#front-table input[type=radio]').length > 0
  && document.querySelector('[data-dash-is-loading="true"]') === null;
"""


def save_screenshot(
    settings: ExplorerSettings,
    path: str | Path,
    view: str = "design",
    size: tuple[int, int] = WINDOW,
    timeout: float = 60.0,
) -> Path:
    """Serve the explorer, open it in headless Chromium, save a PNG of ``view`` to ``path``.

    The design view shows the starting design (:data:`~study.app.explorer.design.START_DESIGN`,
    paper-x) with its metrics, verdicts and four figures; the front view shows the first study's
    front. The file is written under a temporary name and then renamed, its folder created.

    Parameters
    ----------
    settings : ExplorerSettings
        What the page evaluates with and where it reads the fronts.
    path : str or Path
        The PNG to write. [-]
    view : {"design", "front"}
        Which view the picture shows.
    size : (int, int)
        Width and height of the picture. [px]
    timeout : float
        Longest wait for the page to render. [s]

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InputError
        A missing browser or Selenium, an unknown view, a size out of 200..8000 px, the front
        view without fronts, a folder or a file in the way of ``path``.
    ScreenshotError
        The page did not render within ``timeout``, or the browser failed.
    """
    path = _check_request(settings, Path(path), view, size)
    _check_browser()
    _make_folder(path)
    from selenium.common.exceptions import TimeoutException, WebDriverException

    from study.app.explorer.server import Server, build_app

    first = start_name(starting_designs(settings.data))
    with (
        tempfile.TemporaryDirectory(prefix="study-chromium-") as profile,
        Server(build_app(settings)) as server,
    ):
        try:
            driver = chromium_driver(Path(profile), size)
        except WebDriverException as exc:
            raise ScreenshotError(f"{CHROMEDRIVER} could not start {CHROMIUM}: {exc.msg}") from None
        try:
            png = _render(driver, server.url, view, first, timeout)
        except TimeoutException:
            raise ScreenshotError(f"the explorer's {view} view did not render within {timeout:g} s") from None
        finally:
            driver.quit()
    return _write_atomically(path, png)


def _check_browser() -> None:
    missing = missing_browser()
    if missing:
        raise InputError(
            f"--screenshot needs Chromium and its driver: {' and '.join(map(str, missing))} not found"
            " (apt-get install chromium chromium-driver, or `make screenshots`, which installs them)"
        )
    try:
        import selenium  # noqa: F401
    except ImportError:
        raise InputError("--screenshot needs selenium: make dev (or pip install -e '.[dev]')") from None


def _check_request(settings: ExplorerSettings, path: Path, view: str, size: tuple[int, int]) -> Path:
    """``path`` if the picture asked for can be made; else InputError naming the bad value: an
    unknown view, a size out of 200..8000 px, the front view without fronts, a folder or a file
    in the way of ``path``."""
    if view not in VIEWS:
        raise InputError(f"--view {view!r}: choose one of {', '.join(VIEWS)}")
    if min(size) < 200 or max(size) > 8000:
        raise InputError(f"--size {size[0]}x{size[1]}: each side must lie within 200..8000 px")
    if view == "front" and not front_paths(settings.data):
        raise InputError(
            f"--view front: no fronts under {settings.data}/ (looked for front/ and pareto/); make them"
            " with `make pareto` first"
        )
    if path.is_dir():
        raise InputError(f"--screenshot {path}: is a folder; give the PNG file to write")
    blocking = next((p for p in path.parents if p.exists() and not p.is_dir()), None)
    if blocking is not None:
        raise InputError(f"--screenshot {path}: {blocking} is a file, not a folder")
    return path


def _make_folder(path: Path) -> None:
    """Create the folder of ``path`` and check that it is writable; else InputError naming it."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        why = exc.strerror or exc
        raise InputError(f"--screenshot {path}: cannot create the folder {path.parent} ({why})") from None
    if not os.access(path.parent, os.W_OK):
        raise InputError(f"--screenshot {path}: the folder {path.parent} is not writable")


def _render(driver, url: str, view: str, first: str, timeout: float) -> bytes:
    """Open the page, wait until the design view shows the design ``first`` (its label), show
    ``view`` and wait until it has rendered; the picture as PNG bytes."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    wait = WebDriverWait(driver, timeout, poll_frequency=0.1)
    driver.get(url)
    wait.until(lambda d: d.execute_script(_DESIGN_READY))
    wait.until(lambda d: d.find_element(By.ID, "design-label").text == f"design: {first}")
    if view == "front":
        driver.find_element(By.XPATH, f"//*[@id='tabs']//*[text()='{VIEWS[view]}']").click()
        wait.until(lambda d: d.execute_script(_FRONT_READY))
    driver.execute_async_script("document.fonts.ready.then(() => arguments[arguments.length - 1]())")
    return driver.get_screenshot_as_png()


def _write_atomically(path: Path, data: bytes) -> Path:
    """Write ``data`` to a unique temporary file beside ``path``, then rename it to ``path``
    (:func:`study.results.store.atomic_path`: the umask's mode, nothing half-written)."""
    from study.results.store import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return path
