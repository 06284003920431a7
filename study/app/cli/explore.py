"""``python -m study explore``: the interactive design explorer in the browser, or a screenshot of it."""

from __future__ import annotations

import argparse
import sys

from study.app.cli.options import (
    add_config,
)
from study.errors import InputError


def add_arguments(sub) -> None:
    """The ``explore`` command's parser, its options and the folders it writes."""
    ex = sub.add_parser("explore", help="the interactive design explorer in the browser (127.0.0.1)")
    add_config(ex)
    ex.add_argument("--data", default="data", help="root folder of the stored results (fronts)")
    ex.add_argument("--port", type=int, default=8050, help="port on 127.0.0.1 (0: any free port)")
    ex.add_argument(
        "--screenshot", default=None, metavar="FILE",
        help="save a PNG of the page to FILE (headless Chromium on a free port) instead of serving",
    )  # fmt: skip
    ex.add_argument("--view", default=None, choices=("design", "front"), help="the view of --screenshot")
    ex.add_argument(
        "--size",
        type=window_size,
        default=None,
        metavar="WxH",
        help="picture WIDTHxHEIGHT [px], default 1400x1140",
    )
    ex.set_defaults(func=run)


def run(args) -> int:
    try:
        import dash  # noqa: F401
    except ImportError:
        raise InputError(
            "the explorer needs its optional dependencies: pip install -e '.[explore]'"
        ) from None
    from study.app.explorer.design import load_settings

    if args.screenshot is None:
        if args.view is not None or args.size is not None:
            raise InputError("--view and --size describe a picture: give --screenshot FILE too")
        if not 0 <= args.port <= 65535:
            raise InputError(f"--port {args.port} must be within 0..65535 (0: any free port)")
        from study.app.explorer.server import serve

        serve(load_settings(args.config, args.data), args.port)
        return 0
    from study.app.explorer.screenshot import WINDOW, ScreenshotError, save_screenshot

    try:
        path = save_screenshot(
            load_settings(args.config, args.data), args.screenshot, args.view or "design", args.size or WINDOW
        )
    except ScreenshotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0


def window_size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT in pixels, e.g. 1400x1000."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give WIDTHxHEIGHT in px, e.g. 1400x1000") from None
    return w, h
