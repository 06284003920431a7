"""The explorer's page: the header, the tabs, the design view and the front view.

Components only, with the ids the callbacks (:mod:`study.app.explorer.callbacks`) and the browser
tests address; the style is ``assets/style.css``.
"""

from __future__ import annotations

import json

import numpy as np

from study.app.explorer.design import RATE_BOUNDS, SPACING_BOUNDS, ExplorerSettings
from study.app.explorer.fronts import Front
from study.inputs.designs import design_source
from study.model.units import DESIGN_COLUMNS

#: Options of every interactive figure.
GRAPH = {"responsive": True, "config": {"displaylogo": False}}

#: The figures of the design view: (id, height [px]): the path, the mechanism, the swing, the
#: velocities, the drive torque and the shaking force.
DESIGN_FIGURES = (
    ("fig-path", 420), ("fig-mechanism", 470), ("fig-swing", 340), ("fig-velocity", 400), ("fig-torque", 360),
    ("fig-shaking", 400),
)  # fmt: skip


def dom_id(kind: str, k: int) -> str:
    """The DOM id Dash gives the pattern-matching id {"type": kind, "index": k}."""
    return json.dumps({"index": k, "type": kind}, separators=(",", ":"))


def page(settings: ExplorerSettings, starts: dict[str, np.ndarray], start: str, fronts: list[Front]):
    """The whole page: header, tabs, both views and the stores the callbacks share (``design``:
    the design shown, ``rate``: the planting rate shown [plants/min], ``spacing``: the plant
    spacing shown [mm], ``open-request``: a front row to open, ``front-brush``: the brushed
    ranges)."""
    from dash import dcc, html

    lb, ub = settings.bounds
    tabs = dcc.Tabs(
        id="tabs",
        value="design",
        children=[dcc.Tab(label="Design", value="design"), dcc.Tab(label="Front", value="front")],
    )
    design = {"x_deg": [float(v) for v in starts[start]], "label": start}
    return html.Div(
        [
            header(settings),
            tabs,
            design_view(starts, start, lb, ub, settings.rate, settings.spacing),
            front_view(fronts, settings),
            dcc.Store(id="design", data=design),
            dcc.Store(id="rate", data=settings.rate),
            dcc.Store(id="spacing", data=settings.spacing),
            dcc.Store(id="open-request"),
            dcc.Store(id="front-brush", data={}),
            dcc.Store(id="design-view-shown"),  # written by assets/explorer.js
            dcc.Store(id="front-view-shown"),
        ],
        className="page",
    )


def header(settings: ExplorerSettings):
    """The title and what the page evaluates with."""
    from dash import html

    return html.Div(
        className="header",
        children=[
            html.H2("Double five-bar planting mechanism: design explorer"),
            html.Div(
                f"configuration: {settings.config or settings.configuration.source or 'packaged'};"
                f" results: {settings.data}/;"
                f" {settings.samples} crank samples per revolution; lengths mm, angles deg",
                className="label",
            ),
        ],
    )


def design_view(
    starts: dict[str, np.ndarray],
    start: str,
    lb: np.ndarray,
    ub: np.ndarray,
    rate: float,
    spacing: float,
):
    """The controls (start design, planting rate [plants/min], plant spacing [mm], 14
    parameters, export) beside the results (the dead-point message, the metrics panel and the
    figures)."""
    from dash import dcc, html

    x = starts[start]
    options = [
        {
            "label": n,
            "value": n,
            "title": design_source(n) if n != "recommended" else "data/recommended.parquet",
        }
        for n in starts
    ]
    controls = html.Div(
        className="controls",
        children=[
            html.Label("start from", htmlFor="start-design"),
            dcc.Dropdown(id="start-design", options=options, value=start, clearable=False),
            html.Div(id="design-label", className="label"),
            rate_row(rate),
            spacing_row(spacing),
            *(parameter_row(k, lb[k], ub[k], x[k]) for k in range(len(DESIGN_COLUMNS))),
            html.H3("Export"),
            html.Div("--x for the command line:"),
            html.Pre(id="export-x", className="export"),
            html.Div("entry for data/designs.toml:"),
            html.Pre(id="export-toml", className="export"),
            html.Button("path of P as CSV", id="export-csv-button"),
            dcc.Download(id="export-csv"),
            html.Button("workshop sheet (zip)", id="export-sheet-button", title=SHEET_HINT),
            dcc.Download(id="export-sheet"),
            dcc.Loading(html.Div(id="sheet-msg", className="label"), type="dot"),
        ],
    )
    figures = [dcc.Graph(id=i, style={"height": f"{h}px"}, **GRAPH) for i, h in DESIGN_FIGURES]
    results = html.Div(
        className="results",
        children=[
            html.Div(id="failure", className="failure"),
            html.Div(id="metrics", className="metrics"),
            html.Div(className="figures", children=figures),
        ],
    )
    return html.Div(id="design-view", className="design-view", children=[controls, results])


#: What the sheet's button says on hover.
SHEET_HINT = (
    "the workshop sheet of the design shown at the rate and spacing shown: drawing (DXF, SVG),"
    " dimensions as made, tolerances (study sheet); takes some seconds"
)


def _operating_row(name: str, value: float, unit: str, title: str, words: str):
    """A field of the operating point: its unit, the words under it, the text field
    ``{name}-input`` and the message line ``{name}-msg``."""
    from dash import dcc, html

    field = dcc.Input(
        id=f"{name}-input", type="text", debounce=True, size="8", value=f"{value:g}", className="pinput"
    )
    return html.Div(
        className="param",
        children=[
            html.Label(unit, htmlFor=f"{name}-input", className="plabel", title=title),
            html.Div(words, className="label"),
            field,
            html.Div(id=f"{name}-msg", className="pmsg"),
        ],
    )


def rate_row(rate: float):
    """The planting rate [plants/min] (the crank speed, one plant per turn; the spacing kept):
    a text field within :data:`~study.app.explorer.design.RATE_BOUNDS` and its message line."""
    lo, hi = RATE_BOUNDS
    words = f"planting rate {lo:g}..{hi:g} (the crank speed [r/min])"
    return _operating_row("rate", rate, "plants/min", "planting rate", words)


def spacing_row(spacing: float):
    """The plant spacing [mm] (the distance travelled per crank turn, 2 pi v / omega; the rate
    kept, the forward speed follows): a text field within
    :data:`~study.app.explorer.design.SPACING_BOUNDS` and its message line."""
    lo, hi = SPACING_BOUNDS
    words = f"plant spacing {lo:g}..{hi:g} (the forward speed follows)"
    return _operating_row("spacing", spacing, "mm", "plant spacing", words)


def parameter_row(k: int, lb: float, ub: float, value: float):
    """Design parameter ``k``: its name, a slider over the study's bounds ``lb..ub``, a text
    field and the message line under them. [mm or deg]"""
    from dash import dcc, html

    slider = dcc.Slider(
        id={"type": "x-slider", "index": k},
        min=float(lb),
        max=float(ub),
        step=(ub - lb) / 10000,
        value=float(value),
        marks={float(lb): f"{lb:g}", float(ub): f"{ub:g}"},
        updatemode="mouseup",
        allow_direct_input=False,
    )
    # a text field, not type="number": the browser would blank "abc" before the explorer could
    # say what is wrong with it
    field = dcc.Input(
        id={"type": "x-input", "index": k},
        type="text",
        debounce=True,
        size="8",
        value=f"{value:.6g}",
        className="pinput",
    )
    return html.Div(
        className="param",
        children=[
            html.Label(DESIGN_COLUMNS[k], htmlFor=dom_id("x-input", k), className="plabel"),
            html.Div(slider, className="pslider"),
            field,
            html.Div(id={"type": "x-msg", "index": k}, className="pmsg"),
        ],
    )


def front_view(fronts: list[Front], settings: ExplorerSettings):
    """The study chooser, the parallel coordinates, the table of brushed designs and "open in
    design view"; without fronts, how to make them."""
    from dash import dash_table, dcc, html

    if not fronts:
        return html.Div(
            id="front-view",
            className="front-view",
            children=[
                html.P(
                    f"No study results under {settings.data}/ (looked for front/ and pareto/). Make"
                    f" them with `make pareto` (or `python -m study pareto --out {settings.data}`), then"
                    " start the explorer again. The design view works with the named designs meanwhile.",
                    id="no-results",
                )
            ],
        )
    studies = [{"label": f.name, "value": i} for i, f in enumerate(fronts)]
    table = dash_table.DataTable(
        id="front-table",
        row_selectable="single",
        sort_action="native",
        page_size=12,
        style_table={"overflowX": "auto"},
        style_cell={"fontFamily": "inherit", "fontSize": 13},
    )
    return html.Div(
        id="front-view",
        className="front-view",
        children=[
            html.Label("study", htmlFor="front-study"),
            dcc.Dropdown(id="front-study", options=studies, value=0, clearable=False),
            html.Div(id="front-count", className="label"),
            dcc.Graph(id="front-parcoords", style={"height": "380px"}, **GRAPH),
            html.Div(
                "Drag along an axis to brush; the table lists the brushed designs. Select one and"
                " open it in the design view.",
                className="hint",
            ),
            html.Div(id="front-selected", className="label"),
            html.Button("open in design view", id="open-design"),
            html.Span(id="open-msg", className="pmsg"),
            table,
        ],
    )
