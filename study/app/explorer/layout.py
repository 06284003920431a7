"""The explorer's page: the header, the tabs, the design view and the front view.

Components only, with the ids the callbacks (:mod:`study.app.explorer.callbacks`) and the browser
tests address; the style is ``assets/style.css``.
"""

from __future__ import annotations

import json

import numpy as np

from study.app.explorer.design import ExplorerSettings
from study.app.explorer.fronts import Front
from study.inputs.designs import bounds_deg, design_source
from study.model.units import DESIGN_COLUMNS

#: Options of every interactive figure.
GRAPH = {"responsive": True, "config": {"displaylogo": False}}

#: The four figures of the design view: (id, height [px]).
DESIGN_FIGURES = (("fig-path", 420), ("fig-mechanism", 470), ("fig-swing", 340), ("fig-velocity", 400))


def dom_id(kind: str, k: int) -> str:
    """The DOM id Dash gives the pattern-matching id {"type": kind, "index": k}."""
    return json.dumps({"index": k, "type": kind}, separators=(",", ":"))


def page(settings: ExplorerSettings, starts: dict[str, np.ndarray], start: str, fronts: list[Front]):
    """The whole page: header, tabs, both views and the stores the callbacks share (``design``:
    the design shown, ``open-request``: a front row to open, ``front-brush``: the brushed ranges)."""
    from dash import dcc, html

    lb, ub = bounds_deg()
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
            design_view(starts, start, lb, ub),
            front_view(fronts, settings),
            dcc.Store(id="design", data=design),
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
                f"configuration: {settings.config or 'paper defaults'}; results: {settings.data}/;"
                f" {settings.samples} crank samples per revolution; lengths mm, angles deg",
                className="label",
            ),
        ],
    )


def design_view(starts: dict[str, np.ndarray], start: str, lb: np.ndarray, ub: np.ndarray):
    """The controls (start design, 14 parameters, export) beside the results (the dead-point
    message, the metrics panel and the four figures)."""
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
            *(parameter_row(k, lb[k], ub[k], x[k]) for k in range(len(DESIGN_COLUMNS))),
            html.H3("Export"),
            html.Div("--x for the command line:"),
            html.Pre(id="export-x", className="export"),
            html.Div("entry for data/designs.toml:"),
            html.Pre(id="export-toml", className="export"),
            html.Button("path of P as CSV", id="export-csv-button"),
            dcc.Download(id="export-csv"),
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


def parameter_row(k: int, lb: float, ub: float, value: float):
    """Design parameter ``k``: its name, a slider over the paper's bounds ``lb..ub``, a text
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
