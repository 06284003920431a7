"""The design explorer: a local web application over the model (``python -m study explore``).

A shell like the command line: every number it shows comes from :func:`study.model.metrics.evaluate`
and :func:`study.model.records.records` (what ``python -m study evaluate --json`` prints), every figure
from :mod:`study.figures.web`; the callbacks hold no model code of their own.

Framework: Dash (Plotly). Its callbacks are plain Python functions of the page's values, so they
stay one call into the package each; the figures are interactive Plotly charts (zoom, hover, a
crank-angle slider and animation that run in the browser without a round trip); the parallel
coordinates brush natively; the server is a Flask application that binds to 127.0.0.1 and starts
in a thread, so a browser test can drive it.

Views
-----
Design view: the 14 parameters as sliders with number fields within the paper's bounds, starting
at a named design (or a front row); each change is evaluated at once. Front view: the global
Pareto front of each study as parallel coordinates with brushing, a sortable table of the brushed
designs and "open in design view". Export: a ``--x`` string, a TOML entry for
``data/designs.toml`` and the path of P as CSV.
"""

from __future__ import annotations

import json
import math
import threading
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from study.errors import InputError
from study.inputs.designs import bounds_deg, design_names, design_source, named_design_deg
from study.model.metrics import OBJECTIVES, Evaluation, Goals, Stages, evaluate
from study.model.records import records
from study.model.units import DESIGN_COLUMNS, to_core
from study.results.store import read_table

#: Largest number of front designs drawn in the front view (see :func:`front_subset`).
FRONT_LIMIT = 2000

#: Acceptance verdicts of a record (issue "Designs an engineer would build") and their metrics.
ACCEPTANCE = (
    ("accept_swing", "swing while planting", ("swing_planting_range_deg", "swing_planting_abs_max_deg")),
    ("accept_hole", "hole width at 60..100 mm depth", ("hole_width_max_mm",)),
    ("accept_vx", "horizontal velocity at the lowest point", ("vx_at_lowest_m_s",)),
    ("accept_transmission", "transmission angles", ("min_transmission_DEF_deg", "min_transmission_GHC_deg")),
    ("accept_height", "path height", ("height_mm",)),
)  # fmt: skip

#: Metrics shown in the design view: (record key, label).
SHOWN = (
    ("height_mm", "path height H"),
    ("lower_width_mm", "d1, width of the lower band"),
    ("top_width_mm", "d2, width of the top band"),
    ("theta10_min_deg", "smallest θ10"),
    ("theta10_max_deg", "largest θ10"),
    ("crank_at_lowest_deg", "crank angle at the lowest point a"),
    ("crank_at_highest_deg", "crank angle at the highest point b"),
    ("swing_planting_min_deg", "smallest swing ψ while planting"),
    ("swing_planting_max_deg", "largest swing ψ while planting"),
    ("swing_receiving_min_deg", "smallest swing ψ while receiving"),
    ("swing_receiving_max_deg", "largest swing ψ while receiving"),
    ("vx_at_lowest_m_s", "horizontal velocity at a"),
    ("vy_at_lowest_m_s", "vertical velocity at a"),
    ("min_transmission_DEF_deg", "smallest transmission angle at E"),
    ("min_transmission_GHC_deg", "smallest transmission angle at H"),
    ("swing_planting_range_deg", "swing range while planting"),
    ("swing_planting_abs_max_deg", "largest |ψ| while planting"),
    ("hole_width_max_mm", "largest hole width (60..100 mm)"),
)


@dataclass(frozen=True)
class Settings:
    """What the explorer evaluates with and where it reads results.

    Parameters
    ----------
    model : dict
        The model objects of the configuration as keyword arguments of
        :func:`study.model.metrics.evaluate` (``Config.model``: mechanism, goals and, where the
        configuration has them, stages); empty for the paper's defaults.
    samples : int
        Crank samples per revolution. [-]
    data : Path
        Root folder of the study's results (``front/`` or ``pareto/`` inside). [-]
    config : str or None
        The configuration file given, for the page's header. [-]
    """

    model: dict = field(default_factory=dict)
    samples: int = 360
    data: Path = field(default_factory=lambda: Path("data"))
    config: str | None = None

    @property
    def goals(self) -> Goals:
        """The goals f1..f5 are measured against. [mm, rad]"""
        return self.model.get("goals", Goals())

    @property
    def stages(self) -> Stages:
        """The stage windows of the swing-angle figures. [rad]"""
        return self.model.get("stages") or Stages()


def load_settings(config: str | None = None, data: str | Path = "data") -> Settings:
    """The explorer's settings from the study configuration (:func:`study.inputs.config.load_config`:
    ``config``, or study.toml in the data folder); it validates the file and names a bad value."""
    from study.inputs.config import load_config

    cfg = load_config(config)
    return Settings(model=dict(cfg.model), samples=int(cfg.samples), data=Path(data), config=config)


def evaluate_design(x_deg: np.ndarray, settings: Settings) -> tuple[Evaluation, dict]:
    """Evaluate one design (angles in degrees): the evaluation and its record, the numbers that
    ``python -m study evaluate --json`` prints for it with the same configuration. [mm, deg, m/s]"""
    ev = evaluate(to_core(np.asarray(x_deg, dtype=float)), **settings.model, samples=settings.samples)
    return ev, records(ev)[0]


def parse_value(column: str, text, lb: float, ub: float) -> float:
    """One typed design value: a finite number within the paper's bounds ``lb..ub``.

    Raises InputError naming the field and the bad value. [mm or deg]
    """
    unit = "mm" if column.endswith("_mm") else "deg"
    if text is None or str(text).strip() == "":
        raise InputError(f"{column}: enter a number ({lb:g}..{ub:g} {unit})")
    try:
        v = float(str(text).strip())
    except ValueError:
        raise InputError(f"{column} = {str(text)!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{column} = {text!r} is not finite")
    if not lb <= v <= ub:
        raise InputError(f"{column} = {v:g} is outside the paper's bounds {lb:g}..{ub:g} {unit}")
    return v


def failure_text(record: dict) -> str | None:
    """The dead-point message of an unassemblable design, in words; None if it assembles."""
    f = record.get("failure")
    if f is None:
        return None
    links = {"DEF": "DE = l4 and EF = l5", "GHC": "GH = l9 and CH = l8"}[f["dyad"]]
    if f.get("crank_deg") is None:
        where = "reaches a dead point between two crank samples"
    else:
        where = (
            f"cannot close from crank angle θ3 = {f['crank_deg']:.0f}° on"
            f" ({100 * f['share_of_cycle']:.0f}% of the cycle)"
        )
    return (
        f"This design cannot be assembled: the triangle {f['dyad']} (links {links}) {where}."
        " The curves show the links continued collinear at the dead point."
    )


def x_option(x_deg: np.ndarray) -> str:
    """The design as the command line's ``--x`` value (l1..l9 [mm], angles [deg])."""
    return ",".join(f"{float(v):.10g}" for v in x_deg)


def toml_entry(name: str, x_deg: np.ndarray, source: str = "saved from the design explorer") -> str:
    """The design as an entry of ``data/designs.toml``. [mm, deg]"""
    key = name if name.replace("-", "").replace("_", "").isalnum() else json.dumps(name)
    lines = [f"[{key}]", f"source = {json.dumps(source)}"]
    lines += [f"{col} = {float(v):.10g}" for col, v in zip(DESIGN_COLUMNS, x_deg)]
    return "\n".join(lines) + "\n"


def path_table(ev: Evaluation, n: int = 0) -> pd.DataFrame:
    """The path of P over one revolution: crank angle, absolute X, Y, theta10, velocities and
    accelerations on the absolute path. [deg, mm, m/s, m/s^2]"""
    k = ev.kinematics
    return pd.DataFrame(
        {
            "crank_deg": np.degrees(k.theta3[n]),
            "X_P_mm": k.X_P[n],
            "Y_P_mm": k.Y_P[n],
            "theta10_deg": np.degrees(k.theta10[n]) % 360.0,
            "vx_m_s": k.VX_P[n] * 1e-3,
            "vy_m_s": k.VY_P[n] * 1e-3,
            "ax_m_s2": k.aP.real[n] * 1e-3,
            "ay_m_s2": k.aP.imag[n] * 1e-3,
        }
    )


# ---------------------------------------------------------------- results


@dataclass(frozen=True)
class Front:
    """One study's Pareto front as read from its results folder."""

    name: str  #: label of the study [-]
    path: Path  #: the dataset read [-]
    frame: pd.DataFrame  #: every design of the front, f1..f5 and the design columns [mm, deg]


def load_fronts(root: Path) -> list[Front]:
    """The global Pareto front of each study under ``root``: ``front/`` (else the per-run fronts
    ``pareto/``) for the paper's problem and ``engineering/front/`` (else ``engineering/pareto/``)
    for the constrained study. Missing ones are left out; an unreadable one raises InputError."""
    out = []
    for name, base in (("paper's problem", root), ("engineering study", root / "engineering")):
        for sub in ("front", "pareto"):
            path = base / sub
            if path.is_dir() and any(path.rglob("*.parquet")):
                df = read_table(path)  # names an unreadable file (InputError), no traceback
                missing = [c for c in (*DESIGN_COLUMNS, *OBJECTIVES) if c not in df.columns]
                if missing:
                    raise InputError(f"the front {path} lacks the columns {', '.join(missing)}")
                out.append(Front(name, path, df.reset_index(drop=True)))
                break
    return out


def front_subset(df: pd.DataFrame, limit: int = FRONT_LIMIT) -> pd.DataFrame:
    """The designs of a front that the front view draws, at most ``limit`` of them.

    Rule: where the front has the ``accepted`` column, accepted designs come first; then the
    designs in the order of their worst goal value max(f1..f5) (mm or deg, the goals are 0), the
    smallest first; the first ``limit`` rows are drawn. The index keeps each row's position in
    the whole front.
    """
    key = df[list(OBJECTIVES)].max(axis=1)
    order = pd.DataFrame({"key": key})
    if "accepted" in df.columns:
        order["rejected"] = ~df["accepted"].astype(bool)
        order = order.sort_values(["rejected", "key"], kind="stable")
    else:
        order = order.sort_values("key", kind="stable")
    return df.loc[order.index[:limit]]


def _front_dims(df: pd.DataFrame) -> list[tuple[str, str]]:
    dims = [(f, f) for f in OBJECTIVES]
    for col, label in (
        ("height_mm", "H [mm]"),
        ("swing_planting_range_deg", "swing range [deg]"),
        ("hole_width_max_mm", "hole width [mm]"),
        ("vx_at_lowest_m_s", "vx at a [m/s]"),
        ("min_transmission_DEF_deg", "μ min at E [deg]"),
        ("min_transmission_GHC_deg", "μ min at H [deg]"),
    ):
        if col in df.columns:
            dims.append((col, label))
    return dims


def _table_columns(df: pd.DataFrame) -> list[str]:
    cols = ["row", *OBJECTIVES]
    extra = ("height_mm", "lower_width_mm", "top_width_mm", "accepted", "beats_paper_everywhere",
             "dominates_paper", "meets_all_goals", "algorithm", "seed", "found_by")  # fmt: skip
    return cols + [c for c in extra if c in df.columns]


def _table_rows(df: pd.DataFrame) -> list[dict]:
    """Rows of the front table: numbers to 3 decimals, flags as yes/no, gaps as None."""
    cols = _table_columns(df)[1:]
    out = pd.DataFrame({"id": df.index.astype(int), "row": df.index.astype(int)}, index=df.index)
    for c in cols:
        v = df[c]
        if pd.api.types.is_bool_dtype(v):
            out[c] = np.where(v, "yes", "no")
        elif pd.api.types.is_float_dtype(v):
            out[c] = v.round(3)
        elif pd.api.types.is_integer_dtype(v):
            out[c] = v
        else:
            out[c] = v.astype(str)
    return out.astype(object).where(out.notna(), None).to_dict("records")


def _brushed(df: pd.DataFrame, dims: list[tuple[str, str]], brush: dict) -> pd.DataFrame:
    """Rows of ``df`` inside every brushed range (``brush``: axis index -> list of [lo, hi])."""
    keep = np.ones(len(df), dtype=bool)
    for k, ranges in brush.items():
        col = dims[int(k)][0]
        v = df[col].to_numpy(dtype=float)
        inside = np.zeros(len(df), dtype=bool)
        for lo, hi in ranges:
            inside |= (v >= lo) & (v <= hi)
        keep &= inside
    return df[keep]


def _update_brush(brush: dict, restyle) -> dict:
    """Fold one parcoords ``restyleData`` event into ``brush`` (axis index -> ranges)."""
    brush = dict(brush or {})
    if not restyle or not isinstance(restyle[0], dict):
        return brush
    for key, value in restyle[0].items():
        if not key.startswith("dimensions[") or not key.endswith("].constraintrange"):
            continue
        k = key[len("dimensions[") : -len("].constraintrange")]
        rng = (
            value[0]
            if isinstance(value, list) and value and (value[0] is None or isinstance(value[0], list))
            else value
        )
        if rng and isinstance(rng[0], (int, float)):
            rng = [rng]
        if not rng:
            brush.pop(k, None)
        else:
            brush[k] = [[float(a), float(b)] for a, b in rng]
    return brush


def starting_designs(root: Path) -> dict[str, np.ndarray]:
    """The named designs of ``data/designs.toml`` and, when results exist, the recommended one.
    [mm, deg]"""
    out = {name: named_design_deg(name) for name in design_names()}
    rec = root / "recommended.parquet"
    if rec.is_file():
        try:
            df = pd.read_parquet(rec)
            out["recommended"] = df[list(DESIGN_COLUMNS)].to_numpy(dtype=float)[0]
        except Exception:
            pass  # an unreadable file is reported by the report and pareto commands
    return out


# ---------------------------------------------------------------- the application


def _fmt(v, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}f}"


def _unit(key: str) -> str:
    for suffix, unit in (("_mm", "mm"), ("_deg", "°"), ("_m_s2", "m/s²"), ("_m_s", "m/s")):
        if key.endswith(suffix):
            return unit
    return ""


def _dom_id(kind: str, k: int) -> str:
    """The DOM id Dash gives the pattern-matching id {"type": kind, "index": k}."""
    return json.dumps({"index": k, "type": kind}, separators=(",", ":"))


def build_app(settings: Settings = Settings()):
    """The Dash application of the explorer (not started). See the module's docstring."""
    import dash
    from dash import ALL, Input, Output, State, ctx, dash_table, dcc, html

    from study.figures import web as wf

    lb, ub = bounds_deg()
    starts = starting_designs(settings.data)
    start_name = "paper-x" if "paper-x" in starts else next(iter(starts))
    fronts = load_fronts(settings.data)
    goals = settings.goals

    @lru_cache(maxsize=64)
    def _evaluated(x: tuple[float, ...]) -> tuple[Evaluation, dict]:
        return evaluate_design(np.array(x), settings)

    app = dash.Dash(__name__, title="study explorer", update_title=None)

    # ----- design view
    rows = []
    for k, col in enumerate(DESIGN_COLUMNS):
        span = ub[k] - lb[k]
        rows.append(
            html.Div(
                className="param",
                children=[
                    html.Label(col, htmlFor=_dom_id("x-input", k), className="plabel"),
                    html.Div(
                        dcc.Slider(
                            id={"type": "x-slider", "index": k},
                            min=float(lb[k]),
                            max=float(ub[k]),
                            step=span / 10000,
                            value=float(starts[start_name][k]),
                            marks={float(lb[k]): f"{lb[k]:g}", float(ub[k]): f"{ub[k]:g}"},
                            updatemode="mouseup",
                            allow_direct_input=False,
                        ),  # fmt: skip
                        className="pslider",
                    ),
                    # a text field, not type="number": the browser would blank "abc" before the
                    # explorer could say what is wrong with it
                    dcc.Input(
                        id={"type": "x-input", "index": k},
                        type="text",
                        debounce=True,
                        size="8",
                        value=f"{starts[start_name][k]:.6g}",
                        className="pinput",
                    ),  # fmt: skip
                    html.Div(id={"type": "x-msg", "index": k}, className="pmsg"),
                ],
            )
        )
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
            dcc.Dropdown(id="start-design", options=options, value=start_name, clearable=False),
            html.Div(id="design-label", className="label"),
            *rows,
            html.H3("Export"),
            html.Div("--x for the command line:"),
            html.Pre(id="export-x", className="export"),
            html.Div("entry for data/designs.toml:"),
            html.Pre(id="export-toml", className="export"),
            html.Button("path of P as CSV", id="export-csv-button"),
            dcc.Download(id="export-csv"),
        ],
    )
    graph = {"responsive": True, "config": {"displaylogo": False}}
    results = html.Div(
        className="results",
        children=[
            html.Div(id="failure", className="failure"),
            html.Div(id="metrics", className="metrics"),
            html.Div(
                className="figures",
                children=[
                    dcc.Graph(id="fig-path", style={"height": "420px"}, **graph),
                    dcc.Graph(id="fig-mechanism", style={"height": "470px"}, **graph),
                    dcc.Graph(id="fig-swing", style={"height": "340px"}, **graph),
                    dcc.Graph(id="fig-velocity", style={"height": "400px"}, **graph),
                ],
            ),
        ],
    )
    design_view = html.Div(id="design-view", className="design-view", children=[controls, results])

    # ----- front view
    if fronts:
        front_children = [
            html.Label("study", htmlFor="front-study"),
            dcc.Dropdown(
                id="front-study",
                options=[{"label": f.name, "value": i} for i, f in enumerate(fronts)],
                value=0,
                clearable=False,
            ),  # fmt: skip
            html.Div(id="front-count", className="label"),
            dcc.Graph(id="front-parcoords", style={"height": "380px"}, **graph),
            html.Div(
                "Drag along an axis to brush; the table lists the brushed designs. Select one and"
                " open it in the design view.",
                className="hint",
            ),
            html.Div(id="front-selected", className="label"),
            html.Button("open in design view", id="open-design"),
            html.Span(id="open-msg", className="pmsg"),
            dash_table.DataTable(
                id="front-table",
                row_selectable="single",
                sort_action="native",
                page_size=12,
                style_table={"overflowX": "auto"},
                style_cell={"fontFamily": "inherit", "fontSize": 13},
            ),  # fmt: skip
        ]
    else:
        front_children = [
            html.P(
                f"No study results under {settings.data}/ (looked for front/ and pareto/). Make them"
                f" with `make pareto` (or `python -m study pareto --out {settings.data}`), then start"
                " the explorer again. The design view works with the named designs meanwhile.",
                id="no-results",
            )
        ]
    front_view = html.Div(id="front-view", className="front-view", children=front_children)

    header = html.Div(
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
    app.layout = html.Div(
        [
            header,
            dcc.Tabs(
                id="tabs",
                value="design",
                children=[dcc.Tab(label="Design", value="design"), dcc.Tab(label="Front", value="front")],
            ),  # fmt: skip
            design_view,
            front_view,
            dcc.Store(
                id="design", data={"x_deg": [float(v) for v in starts[start_name]], "label": start_name}
            ),
            dcc.Store(id="open-request"),
            dcc.Store(id="front-brush", data={}),
        ],
        className="page",
    )
    app.index_string = app.index_string.replace("</head>", f"<style>{_CSS}</style></head>")

    @app.callback(Output("design-view", "style"), Output("front-view", "style"), Input("tabs", "value"))
    def _tab(tab):
        show, hide = {"display": "flex"}, {"display": "none"}
        return (show, hide) if tab == "design" else (hide, {"display": "block"})

    n_vars = len(DESIGN_COLUMNS)
    keep = [dash.no_update] * n_vars

    def _change(trig, sliders, inputs, start, opened, design):
        """The new (sliders, fields, messages, design) after one change; design None when the
        change is refused (a bad typed value: reported beside its field, the last valid design
        stays) or there is nothing new."""
        if trig in ("start-design", "open-request"):
            if trig == "start-design":
                x, label = starts[start], start
            else:
                x, label = np.asarray(opened["x_deg"], dtype=float), opened["label"]
            sliders = [float(np.clip(v, lb[k], ub[k])) for k, v in enumerate(x)]
            return (
                sliders,
                [f"{v:.6g}" for v in x],
                [""] * n_vars,
                {"x_deg": [float(v) for v in x], "label": label},
            )
        if not isinstance(trig, dict):  # the first call: show the stored design
            return keep, keep, keep, design
        k = int(trig["index"])
        x = list(design["x_deg"])
        label = design["label"] if design["label"].endswith("(edited)") else f"{design['label']} (edited)"
        msgs = list(keep)
        msgs[k] = ""
        if trig["type"] == "x-slider":
            x[k] = float(sliders[k])
            fields = list(keep)
            fields[k] = f"{x[k]:.6g}"
            return keep, fields, msgs, {"x_deg": x, "label": label}
        try:
            x[k] = parse_value(DESIGN_COLUMNS[k], inputs[k], lb[k], ub[k])
        except InputError as exc:
            msgs[k] = f"{exc}; the design shown is the last valid one"
            return keep, keep, msgs, None
        new_sliders = list(keep)
        new_sliders[k] = x[k]
        return new_sliders, keep, msgs, {"x_deg": x, "label": label}

    def _view(design: dict) -> tuple:
        """Evaluate the design and draw it: one call into the model, then the figures."""
        x = tuple(float(v) for v in design["x_deg"])
        ev, rec = _evaluated(x)
        msg = failure_text(rec)
        return (
            metrics_panel(rec, goals),
            msg or "",
            {"display": "block"} if msg else {"display": "none"},
            wf.path_figure(ev, goals),
            wf.mechanism_figure(ev),
            wf.swing_figure(ev),
            wf.velocity_figure(ev),
            f'--x "{x_option(np.array(x))}"',
            toml_entry("my-design", np.array(x), f"design explorer, from {design['label']}"),
            f"design: {design['label']}",
        )

    @app.callback(
        Output({"type": "x-slider", "index": ALL}, "value"),
        Output({"type": "x-input", "index": ALL}, "value"),
        Output({"type": "x-msg", "index": ALL}, "children"),
        Output("design", "data"),
        Output("metrics", "children"),
        Output("failure", "children"),
        Output("failure", "style"),
        Output("fig-path", "figure"),
        Output("fig-mechanism", "figure"),
        Output("fig-swing", "figure"),
        Output("fig-velocity", "figure"),
        Output("export-x", "children"),
        Output("export-toml", "children"),
        Output("design-label", "children"),
        Input({"type": "x-slider", "index": ALL}, "value"),
        Input({"type": "x-input", "index": ALL}, "value"),
        Input("start-design", "value"),
        Input("open-request", "data"),
        State("design", "data"),
    )
    def _update(sliders, inputs, start, opened, design):
        """One change of the design (slider, field, named design, front row): keep sliders and
        fields in step, evaluate, redraw; all in one round trip."""
        sliders, fields, msgs, new = _change(ctx.triggered_id, sliders, inputs, start, opened, design)
        if new is None:
            return (sliders, fields, msgs, dash.no_update) + (dash.no_update,) * 10
        return (sliders, fields, msgs, new) + _view(new)

    @app.callback(
        Output("export-csv", "data"),
        Input("export-csv-button", "n_clicks"),
        State("design", "data"),
        prevent_initial_call=True,
    )
    def _csv(_, design):
        ev, _rec = _evaluated(tuple(float(v) for v in design["x_deg"]))
        return dcc.send_data_frame(path_table(ev).to_csv, "path_of_P.csv", index=False)

    if fronts:

        @app.callback(
            Output("front-parcoords", "figure"),
            Output("front-count", "children"),
            Input("front-study", "value"),
        )
        def _front(i):
            f = fronts[int(i)]
            sub = front_subset(f.frame)
            rule = "accepted first, then by the worst goal value max(f1..f5)" if "accepted" in sub else (
                "by the worst goal value max(f1..f5), smallest first")  # fmt: skip
            text = f"{f.name} ({f.path}): {len(f.frame):,} designs in the front; drawn: {len(sub):,}" + (
                f" ({rule})" if len(sub) < len(f.frame) else ""
            )
            return wf.front_parcoords(sub, _front_dims(sub)), text

        @app.callback(
            Output("front-table", "data"),
            Output("front-table", "columns"),
            Output("front-table", "selected_rows"),
            Output("front-brush", "data"),
            Output("front-selected", "children"),
            Input("front-parcoords", "restyleData"),
            Input("front-study", "value"),
            State("front-brush", "data"),
        )
        def _table(restyle, i, brush):
            f = fronts[int(i)]
            sub = front_subset(f.frame)
            brush = {} if ctx.triggered_id == "front-study" else _update_brush(brush, restyle)
            shown = _brushed(sub, _front_dims(sub), brush)
            cols = [{"name": c, "id": c} for c in _table_columns(sub)]
            dims = _front_dims(sub)
            ranges = "; ".join(
                f"{dims[int(k)][1]} in " + " or ".join(f"{lo:.4g}..{hi:.4g}" for lo, hi in r)
                for k, r in sorted(brush.items())
            )
            text = f"{len(shown):,} of the {len(sub):,} drawn designs in the table" + (
                f" (brushed: {ranges})" if brush else " (nothing brushed)"
            )
            return _table_rows(shown), cols, [], brush, text

        @app.callback(
            Output("open-request", "data"),
            Output("tabs", "value"),
            Output("open-msg", "children"),
            Input("open-design", "n_clicks"),
            State("front-table", "selected_row_ids"),
            State("front-study", "value"),
            prevent_initial_call=True,
        )
        def _open(_, ids, i):
            if not ids:
                return dash.no_update, dash.no_update, "select a design in the table first"
            f = fronts[int(i)]
            row = int(ids[0])
            x = f.frame.loc[row, list(DESIGN_COLUMNS)].to_numpy(dtype=float)
            return {"x_deg": [float(v) for v in x], "label": f"{f.name}, front row {row}"}, "design", ""

    return app


def metrics_panel(rec: dict, goals: Goals = Goals()) -> list:
    """The design view's tables of one record: f1..f5 against their goals, the path and stage
    metrics, the acceptance criteria as pass/fail where the record has them, and g1..g4.
    Each value cell has the id ``m-KEY`` (``m-f1``, ``m-height_mm``, ``m-accept_swing``). [units
    in the cells]"""
    from dash import html

    defs = (
        f"{goals.height:g} - H", f"d1 - {goals.lower_width:g}", f"{goals.upper_width:g} - d2",
        f"max θ10 - {math.degrees(goals.theta10_max):g}",
        f"{math.degrees(goals.theta10_min):g} - min θ10",
    )  # fmt: skip
    units = ("mm", "mm", "mm", "°", "°")
    obj_rows = [html.Tr([html.Th("objective"), html.Th("value"), html.Th("goal"), html.Th("")])]
    for k, name in enumerate(OBJECTIVES):
        v = rec["f"][k]
        ok = v <= 0
        obj_rows.append(
            html.Tr(
                [
                    html.Td(f"{name} = {defs[k]}"),
                    html.Td(f"{_fmt(v)} {units[k]}", id=f"m-{name}", className="num"),
                    html.Td("≤ 0"),
                    html.Td("meets" if ok else "misses", className="pass" if ok else "fail"),
                ]
            )
        )
    met_rows = [html.Tr([html.Th("quantity"), html.Th("value")])]
    for key, label in SHOWN:
        if key in rec:
            digits = 3 if key.endswith("_m_s") else 2
            met_rows.append(
                html.Tr(
                    [html.Td(label), html.Td(f"{_fmt(rec[key], digits)} {_unit(key)}", id=f"m-{key}",
                                             className="num")]
                )
            )  # fmt: skip
    g_text = ", ".join(f"g{k + 1} = {v:.3f}" for k, v in enumerate(rec["g"]))
    parts = [
        html.Table(obj_rows, className="tbl"),
        html.Table(met_rows, className="tbl"),
    ]
    acc_rows = []
    for flag, label, keys in ACCEPTANCE:
        if flag in rec:
            vals = ", ".join(f"{_fmt(rec[k], 3)} {_unit(k)}" for k in keys if k in rec)
            ok = bool(rec[flag])
            acc_rows.append(
                html.Tr([html.Td(label), html.Td(vals, className="num"),
                         html.Td("pass" if ok else "fail", id=f"m-{flag}",
                                 className="pass" if ok else "fail")])
            )  # fmt: skip
    side = [html.Div(f"dead-point constraints (≤ 0 assembles): {g_text}", className="label")]
    if acc_rows:
        ok = bool(rec.get("accepted", all(rec[f] for f, _, _ in ACCEPTANCE if f in rec)))
        head = html.Tr([html.Th("acceptance"), html.Th("value"),
                        html.Th("accepted" if ok else "not accepted", id="m-accepted",
                                className="pass" if ok else "fail")])  # fmt: skip
        side.insert(0, html.Table([head, *acc_rows], className="tbl"))
    else:
        side.insert(0, html.Div("acceptance criteria: not computed by this version of the model",
                                className="label"))  # fmt: skip
    parts.append(html.Div(side))
    return parts


_CSS = """
body { font-family: 'DejaVu Sans', Arial, sans-serif; margin: 0; color: #222; }
.page { padding: 8px 16px; }
.header h2 { margin: 4px 0; font-size: 20px; }
.label { color: #555; font-size: 13px; margin: 4px 0; }
.design-view { display: flex; gap: 16px; align-items: flex-start; }
.controls { flex: 0 0 380px; }
.results { flex: 1 1 auto; min-width: 0; }
.param { display: grid; grid-template-columns: 110px 1fr 80px; align-items: center; gap: 4px;
         margin: 2px 0; }
.plabel { font-size: 13px; font-family: monospace; }
.pinput { width: 74px; }
.pmsg { grid-column: 1 / 4; color: firebrick; font-size: 12px; }
.pmsg:empty { display: none; }
.failure { background: #fde8e8; color: firebrick; border: 1px solid firebrick; padding: 8px;
           margin: 6px 0; font-weight: bold; }
.metrics { display: flex; gap: 16px; flex-wrap: wrap; align-items: flex-start; }
.tbl { border-collapse: collapse; font-size: 13px; }
.tbl td, .tbl th { padding: 2px 8px; border-bottom: 1px solid #eee; text-align: left; }
.num { text-align: right !important; font-variant-numeric: tabular-nums; }
.pass { color: #1a7f37; font-weight: bold; }
.fail { color: firebrick; font-weight: bold; }
.figures { display: grid; grid-template-columns: 1fr 1fr; gap: 8px; }
.export { background: #f6f6f6; padding: 4px; font-size: 11px; white-space: pre-wrap;
          word-break: break-all; }
.hint { color: #555; font-size: 13px; margin: 6px 0; }
"""


# ---------------------------------------------------------------- serving


class Server:
    """The explorer served on 127.0.0.1 in a background thread (``url``, ``stop()``)."""

    def __init__(self, app, port: int = 0):
        import logging

        from werkzeug.serving import make_server

        logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request
        import socket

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
        self._thread.start()
        return self

    def stop(self) -> None:
        self._server.shutdown()
        self._thread.join(timeout=10)


def serve(settings: Settings, port: int = 8050) -> None:
    """Start the explorer on 127.0.0.1:``port``, print its address, serve until Ctrl+C."""
    server = Server(build_app(settings), port)
    print(f"design explorer at {server.url} (Ctrl+C stops it)", flush=True)
    try:
        server._server.serve_forever()
    except KeyboardInterrupt:
        pass
