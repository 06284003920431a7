"""What each change of the explorer's page calls: thin callbacks over the model and the figures.

:class:`ExplorerCallbacks` holds what the page was built from (settings, starting designs,
fronts, bounds) and has one method per callback; :func:`register` wires them to the page's ids
(:mod:`study.app.explorer.layout`). Each method is one call into the model
(:func:`~study.app.explorer.design.evaluate_design`) or the stored fronts, then the plotting
functions of :mod:`study.figures.web`; the one decision of its own, which design a change leads
to, is the pure function :func:`design_change`.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from study.app.explorer.design import (
    ExplorerSettings,
    drive_curves,
    evaluate_design,
    failure_text,
    parse_rate,
    parse_spacing,
    parse_value,
    path_table,
    sheet_zip,
    toml_entry,
    x_option,
)
from study.app.explorer.fronts import (
    Front,
    brush_summary,
    brushed,
    front_axes,
    front_subset,
    front_summary,
    table_columns,
    table_rows,
    update_brush,
)
from study.app.explorer.panel import metrics_panel
from study.errors import InputError
from study.figures import web as wf
from study.model.metrics import Evaluation
from study.model.units import DESIGN_COLUMNS

#: Evaluations kept for the CSV export and repeated designs (one per slider position revisited).
CACHE_SIZE = 64
#: Planting rates and plant spacings whose configuration is kept (each pair's is built once).
RATES_KEPT = 16

#: What :meth:`ExplorerCallbacks.view` draws, in the order it returns them.
VIEW_OUTPUTS = (
    ("metrics", "children"), ("failure", "children"), ("failure", "style"), ("fig-path", "figure"),
    ("fig-mechanism", "figure"), ("fig-swing", "figure"), ("fig-velocity", "figure"),
    ("fig-torque", "figure"), ("fig-shaking", "figure"), ("export-x", "children"),
    ("export-toml", "children"), ("design-label", "children"),
)  # fmt: skip


def edited_label(label: str) -> str:
    """The label of a design changed by hand: ``LABEL (edited)``, once."""
    return label if label.endswith("(edited)") else f"{label} (edited)"


def design_change(trigger, sliders, inputs, start, opened, design, starts, lb, ub, keep):
    """The new (sliders, fields, messages, design) after one change of the design view.

    Parameters
    ----------
    trigger : str, dict or None
        What changed: ``"start-design"`` (a named design chosen), ``"open-request"`` (a front
        row opened), a pattern-matching id ``{"type": "x-slider" | "x-input", "index": k}``, or
        None (the page's first call).
    sliders, inputs : list
        The 14 slider values [mm, deg] and the 14 typed texts.
    start : str
        The chosen named design.
    opened : dict or None
        The front row to open: ``{"x_deg": [...], "label": ...}``.
    design : dict
        The design shown: ``{"x_deg": [...], "label": ...}``. [mm, deg]
    starts : dict
        The named designs. [mm, deg]
    lb, ub : array (14,)
        The study's bounds (``ExplorerSettings.bounds``). [mm, deg]
    keep : object
        What leaves a component as it is (``dash.no_update``).

    Returns
    -------
    tuple
        New slider values, field texts and messages (lists of 14, ``keep`` where unchanged) and
        the new design; the design is None when the change is refused (a bad typed value,
        reported beside its field: the last valid design stays shown).
    """
    n = len(DESIGN_COLUMNS)
    if trigger == "start-design":
        return _whole_design(starts[start], start, lb, ub)
    if trigger == "open-request":
        return _whole_design(np.asarray(opened["x_deg"], dtype=float), opened["label"], lb, ub)
    if not isinstance(trigger, dict):  # the first call: show the stored design
        return [keep] * n, [keep] * n, [keep] * n, design
    k = int(trigger["index"])
    x = list(design["x_deg"])
    label = edited_label(design["label"])
    msgs = [keep] * n
    msgs[k] = ""
    if trigger["type"] == "x-slider":
        x[k] = float(sliders[k])
        fields = [keep] * n
        fields[k] = f"{x[k]:.6g}"
        return [keep] * n, fields, msgs, {"x_deg": x, "label": label}
    try:
        x[k] = parse_value(DESIGN_COLUMNS[k], inputs[k], lb[k], ub[k])
    except InputError as exc:
        msgs[k] = f"{exc}; the design shown is the last valid one"
        return [keep] * n, [keep] * n, msgs, None
    new_sliders = [keep] * n
    new_sliders[k] = x[k]
    return new_sliders, [keep] * n, msgs, {"x_deg": x, "label": label}


def _whole_design(x: np.ndarray, label: str, lb: np.ndarray, ub: np.ndarray) -> tuple:
    """Every slider (within the bounds ``lb..ub``) and field set to the design ``x``, no message.
    [mm, deg]"""
    sliders = [float(np.clip(v, lb[k], ub[k])) for k, v in enumerate(x)]
    return sliders, [f"{v:.6g}" for v in x], [""] * len(x), {"x_deg": [float(v) for v in x], "label": label}


class ExplorerCallbacks:
    """The callbacks of one page, over what it was built from. The fields and sliders take
    values within the study's bounds (``settings.bounds``).

    Parameters
    ----------
    settings : ExplorerSettings
        What designs are evaluated with.
    starts : dict
        The named designs of the "start from" list. [mm, deg]
    fronts : list of Front
        The stored fronts of the front view (may be empty).
    """

    def __init__(self, settings: ExplorerSettings, starts: dict, fronts: list[Front]):
        self.settings = settings
        self.starts = starts
        self.fronts = fronts
        self.lb, self.ub = settings.bounds
        #: the settings at a planting rate [plants/min], then at a plant spacing [mm]
        #: (``ExplorerSettings.at``: ``at_rate``, then ``at_spacing``)
        self.rated = lru_cache(maxsize=RATES_KEPT)(settings.at)
        #: one design [mm, deg] at a rate [plants/min] and a spacing [mm]: its evaluation and record
        self.evaluated = lru_cache(maxsize=CACHE_SIZE)(self._evaluate)
        #: one design at a rate and a spacing: its drive torque and shaking force over the cycle
        self.curves = lru_cache(maxsize=CACHE_SIZE)(self._curves)

    def _evaluate(
        self, x: tuple[float, ...], rate: float | None = None, spacing: float | None = None
    ) -> tuple[Evaluation, dict]:
        return evaluate_design(np.array(x), self.rated(rate, spacing))

    def _curves(self, x: tuple[float, ...], rate: float | None = None, spacing: float | None = None):
        return drive_curves(np.array(x), self.rated(rate, spacing))

    @staticmethod
    def tab(tab: str) -> tuple[dict, dict]:
        """Show the chosen view, hide the other."""
        show, hide = {"display": "flex"}, {"display": "none"}
        return (show, hide) if tab == "design" else (hide, {"display": "block"})

    def update(self, sliders, inputs, start, opened, rate, spacing, design):
        """One change of the design (slider, field, named design, front row), of the planting
        rate [plants/min] or of the plant spacing [mm]: keep sliders and fields in step,
        evaluate, redraw; all in one round trip."""
        import dash
        from dash import ctx

        sliders, fields, msgs, new = design_change(
            ctx.triggered_id, sliders, inputs, start, opened, design, self.starts, self.lb, self.ub,
            dash.no_update,
        )  # fmt: skip
        if new is None:
            return (sliders, fields, msgs, dash.no_update) + (dash.no_update,) * len(VIEW_OUTPUTS)
        return (sliders, fields, msgs, new) + self.view(new, rate, spacing)

    def view(self, design: dict, rate: float | None = None, spacing: float | None = None) -> tuple:
        """Evaluate the design at the planting rate [plants/min], then at the plant spacing [mm]
        (None: the configured ones), and draw it (:data:`VIEW_OUTPUTS`): one call into the model
        and one into the drive's curves, then the figures and the exports."""
        x = tuple(float(v) for v in design["x_deg"])
        settings = self.rated(rate, spacing)
        ev, rec = self.evaluated(x, rate, spacing)
        goals = settings.goals
        msg = failure_text(rec)
        panel = metrics_panel(
            rec, goals, settings.acceptance.hole_depths, rate=settings.rate,
            drive_limit=settings.acceptance.drive_torque_peak_max, spacing=settings.spacing,
        )  # fmt: skip
        return (
            panel,
            msg or "",
            {"display": "block"} if msg else {"display": "none"},
            wf.path_figure(ev, goals),
            wf.mechanism_figure(ev),
            wf.swing_figure(ev),
            wf.velocity_figure(ev),
            wf.drive_torque_figure(self.curves(x, rate, spacing), wf.stage_windows(ev)),
            wf.shaking_force_figure(self.curves(x, rate, spacing)),
            f'--x "{x_option(np.array(x))}" --rate {settings.rate:g} --spacing {settings.spacing:g}',
            toml_entry("my-design", np.array(x), f"design explorer, from {design['label']}"),
            f"design: {design['label']}",
        )

    @staticmethod
    def rate(text):
        """A typed planting rate [plants/min]: kept (the view redraws at it), or refused with a
        message beside the field (the rate shown stays)."""
        import dash

        try:
            return parse_rate(text), ""
        except InputError as exc:
            return dash.no_update, f"{exc}; the rate shown is the last valid one"

    @staticmethod
    def spacing(text):
        """A typed plant spacing [mm]: kept (the view redraws at it, the rate shown kept), or
        refused with a message beside the field (the spacing shown stays)."""
        import dash

        try:
            return parse_spacing(text), ""
        except InputError as exc:
            return dash.no_update, f"{exc}; the spacing shown is the last valid one"

    def csv(self, _clicks, design, rate=None, spacing=None):
        """The path of P of the design shown at the rate and spacing shown (its velocities follow
        them), as a download."""
        from dash import dcc

        ev, _rec = self.evaluated(tuple(float(v) for v in design["x_deg"]), rate, spacing)
        return dcc.send_data_frame(path_table(ev).to_csv, "path_of_P.csv", index=False)

    def sheet(self, _clicks, design, rate, spacing=None):
        """The workshop sheet of the design shown at the rate and spacing shown, as a zip
        download (``study.documents.sheet.sheet_archive``); a design that cannot be made is
        named beside the button instead."""
        import dash
        from dash import dcc

        try:
            data = sheet_zip(design["x_deg"], design["label"], self.rated(rate, spacing))
        except InputError as exc:
            return dash.no_update, str(exc)
        return dcc.send_bytes(data, "workshop_sheet.zip"), f"workshop sheet of {design['label']} written"

    def front(self, i):
        """The parallel coordinates of the chosen study's front and the line above them."""
        f = self.fronts[int(i)]
        sub = front_subset(f.frame)
        return wf.front_parcoords(sub, front_axes(sub)), front_summary(f, sub)

    def table(self, restyle, i, brush):
        """The table of the brushed designs (a new study clears the brush)."""
        from dash import ctx

        sub = front_subset(self.fronts[int(i)].frame)
        axes = front_axes(sub)
        brush = {} if ctx.triggered_id == "front-study" else update_brush(brush, restyle)
        shown = brushed(sub, axes, brush)
        cols = [{"name": c, "id": c} for c in table_columns(sub)]
        return table_rows(shown), cols, [], brush, brush_summary(axes, brush, len(shown), len(sub))

    def open(self, _clicks, ids, i):
        """Open the selected front row in the design view."""
        import dash

        if not ids:
            return dash.no_update, dash.no_update, "select a design in the table first"
        f = self.fronts[int(i)]
        row = int(ids[0])
        x = f.frame.loc[row, list(DESIGN_COLUMNS)].to_numpy(dtype=float)
        return {"x_deg": [float(v) for v in x], "label": f"{f.name}, front row {row}"}, "design", ""


def register(app, cb: ExplorerCallbacks) -> None:
    """Wire the callbacks to the page's ids: the tabs, the design view and, with fronts, the
    front view."""
    from dash import ClientsideFunction, Input, Output

    views = (Output("design-view", "style"), Output("front-view", "style"))
    app.callback(*views, Input("tabs", "value"))(cb.tab)
    # in the browser (assets/explorer.js): a view's figures take its width once it shows
    for view in ("design-view", "front-view"):
        resize = ClientsideFunction("explorer", "resizeShown")
        app.clientside_callback(resize, Output(f"{view}-shown", "data"), Input(view, "style"))
    _register_design_view(app, cb)
    if cb.fronts:
        _register_front_view(app, cb)


def _register_design_view(app, cb: ExplorerCallbacks) -> None:
    """A change of the design, of the planting rate or of the plant spacing redraws the whole
    view in one round trip; the CSV and the workshop sheet on a click."""
    from dash import ALL, Input, Output, State

    app.callback(
        Output({"type": "x-slider", "index": ALL}, "value"),
        Output({"type": "x-input", "index": ALL}, "value"),
        Output({"type": "x-msg", "index": ALL}, "children"),
        Output("design", "data"),
        *(Output(i, p) for i, p in VIEW_OUTPUTS),
        Input({"type": "x-slider", "index": ALL}, "value"),
        Input({"type": "x-input", "index": ALL}, "value"),
        Input("start-design", "value"),
        Input("open-request", "data"),
        Input("rate", "data"),
        Input("spacing", "data"),
        State("design", "data"),
    )(cb.update)
    app.callback(
        Output("rate", "data"),
        Output("rate-msg", "children"),
        Input("rate-input", "value"),
        prevent_initial_call=True,
    )(cb.rate)
    app.callback(
        Output("spacing", "data"),
        Output("spacing-msg", "children"),
        Input("spacing-input", "value"),
        prevent_initial_call=True,
    )(cb.spacing)
    app.callback(
        Output("export-csv", "data"),
        Input("export-csv-button", "n_clicks"),
        State("design", "data"),
        State("rate", "data"),
        State("spacing", "data"),
        prevent_initial_call=True,
    )(cb.csv)
    app.callback(
        Output("export-sheet", "data"),
        Output("sheet-msg", "children"),
        Input("export-sheet-button", "n_clicks"),
        State("design", "data"),
        State("rate", "data"),
        State("spacing", "data"),
        prevent_initial_call=True,
    )(cb.sheet)


def _register_front_view(app, cb: ExplorerCallbacks) -> None:
    """The chosen study's figure, the brushed table, and "open in design view"."""
    from dash import Input, Output, State

    app.callback(
        Output("front-parcoords", "figure"), Output("front-count", "children"), Input("front-study", "value")
    )(cb.front)
    app.callback(
        Output("front-table", "data"),
        Output("front-table", "columns"),
        Output("front-table", "selected_rows"),
        Output("front-brush", "data"),
        Output("front-selected", "children"),
        Input("front-parcoords", "restyleData"),
        Input("front-study", "value"),
        State("front-brush", "data"),
    )(cb.table)
    app.callback(
        Output("open-request", "data"),
        Output("tabs", "value"),
        Output("open-msg", "children"),
        Input("open-design", "n_clicks"),
        State("front-table", "selected_row_ids"),
        State("front-study", "value"),
        prevent_initial_call=True,
    )(cb.open)
