"""The explorer assembled (:func:`build_app`) and served on 127.0.0.1 (:class:`Server`, :func:`serve`)."""

from __future__ import annotations

import logging
import socket
import threading
from pathlib import Path

from study.app.explorer.callbacks import ExplorerCallbacks, register
from study.app.explorer.design import ExplorerSettings, start_name, starting_designs
from study.app.explorer.fronts import explorer_fronts
from study.app.explorer.layout import page
from study.errors import InputError

#: The folder Dash serves at ``/assets/`` (the style sheet), shipped as package data.
ASSETS = Path(__file__).parent / "assets"


def build_app(settings: ExplorerSettings = ExplorerSettings()):
    """The Dash application of the explorer (not started): the page of
    :mod:`~study.app.explorer.layout` with the callbacks of :mod:`~study.app.explorer.callbacks`.

    Reads the starting designs and the stored fronts once; an unreadable front raises InputError.
    """
    import dash

    starts = starting_designs(settings.data)
    fronts = explorer_fronts(settings.data)
    app = dash.Dash(__name__, title="study explorer", update_title=None, assets_folder=str(ASSETS))
    app.layout = page(settings, starts, start_name(starts), fronts)
    register(app, ExplorerCallbacks(settings, starts, fronts))
    return app


class Server:
    """The explorer served on 127.0.0.1 in a background thread (``url``, ``start()``, ``stop()``).

    Parameters
    ----------
    app : dash.Dash
        The application (:func:`build_app`).
    port : int
        Port on 127.0.0.1; 0 takes any free one. [-]
    """

    def __init__(self, app, port: int = 0):
        from werkzeug.serving import make_server

        logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request
        try:  # werkzeug prints and exits on a busy port: ask first, in one message
            with socket.socket() as probe:
                probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                probe.bind(("127.0.0.1", int(port)))
            self._server = make_server("127.0.0.1", int(port), app.server, threaded=True)
        except (OSError, SystemExit) as exc:
            why = getattr(exc, "strerror", None) or "address in use"
            raise InputError(f"--port {port}: cannot listen on 127.0.0.1:{port} ({why})") from None
        self.port = self._server.server_port
        self.url = f"http://127.0.0.1:{self.port}/"
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)

    def start(self) -> Server:
        """Serve in the background thread."""
        self._thread.start()
        return self

    def serve_forever(self) -> None:
        """Serve in this thread until interrupted."""
        self._server.serve_forever()

    def stop(self) -> None:
        """Stop serving and wait for the thread."""
        self._server.shutdown()
        self._thread.join(timeout=10)

    def __enter__(self) -> Server:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def serve(settings: ExplorerSettings, port: int = 8050) -> None:
    """Start the explorer on 127.0.0.1:``port``, print its address, serve until Ctrl+C."""
    server = Server(build_app(settings), port)
    print(f"design explorer at {server.url} (Ctrl+C stops it)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
