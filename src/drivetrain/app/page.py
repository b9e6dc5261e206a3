"""The study page (Dash) and its JSON API, served from the installed packages only.

:func:`create_app` builds the Dash application of a :class:`~drivetrain.app.study.Study`.
Every script and style sheet comes from the dash package itself (``serve_locally``),
so the page works without a network. The page keeps its design in the browser: each
control change sends the whole design, and the server answers from it alone, so two
sessions never see each other's changes.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache

from drivetrain.app import figures
from drivetrain.app.study import Request, Study, result_metrics
from drivetrain.errors import DrivetrainError

__all__ = ["create_app", "page_update", "query_from_controls"]

MANEUVERS = ("tip-in", "tip-out", "pulse", "ramp", "launch")

_CSS = """
body{font-family:system-ui,sans-serif;margin:0;color:#222}
header{background:#1f3b5a;color:#fff;padding:8px 16px}
header h1{font-size:18px;margin:0}
.main{display:flex;gap:12px;padding:8px}
.controls{width:360px;flex:none;font-size:13px;overflow-y:auto;max-height:calc(100vh - 60px)}
.results{flex:1;min-width:0}
details{border:1px solid #ddd;border-radius:4px;margin-bottom:6px;padding:4px 8px}
summary{font-weight:600;cursor:pointer}
.row{display:grid;grid-template-columns:150px 100px 1fr;gap:4px;align-items:center;margin:3px 0}
.row input,.row select{width:95px}
.meaning{grid-column:1/4;color:#666;font-size:11px;margin-top:-2px}
table{border-collapse:collapse;font-size:12px;margin:4px 0}
td,th{border:1px solid #ddd;padding:2px 6px;text-align:right}
th{background:#f3f3f3}
.error{color:#a00;font-weight:600;min-height:1em}
.bond{display:flex;flex-wrap:wrap;align-items:center;gap:4px;font-size:13px}
.bond span.box{border:1px solid #555;padding:3px 6px;border-radius:3px;background:#f7f7f7}
pre{font-size:11px;white-space:pre-wrap;background:#f7f7f7;padding:6px}
button{margin:4px 4px 4px 0}
"""


def query_from_controls(names, values, maneuver, throttle, t_step, t_end, v0, gear, lash_on,
                        lash_location, lash_size) -> list[tuple[str, object]]:
    """The API query of the page's controls (only the parameters that are filled in)."""
    query: list[tuple[str, object]] = [
        ("maneuver", maneuver), ("throttle", throttle), ("t_step", t_step), ("t_end", t_end),
        ("v0", v0), ("gear", gear),
    ]
    query = [(k, v) for k, v in query if v not in (None, "")]
    if lash_on:
        query.append(("lash", f"{lash_location}={'' if lash_size is None else lash_size}"))
    query += [(n, v) for n, v in zip(names, values, strict=True) if v not in (None, "")]
    return query


def page_update(study: Study, query, baseline_of, part: str = "response") -> dict:
    """What the page shows for a query: the response part or the analysis part.

    Parameters
    ----------
    study : Study
    query : sequence of (str, object)
        The API query of the controls (:func:`query_from_controls`).
    baseline_of : callable
        ``baseline_of(request, part)``: the baseline design's TimeResult (``part``
        ``"response"``) or analysis (``"analysis"``) under the request's manoeuvre.
    part : {"response", "analysis"}
        ``"response"``: the time plots, the metrics table and a summary line;
        ``"analysis"``: the modes table, the shuffle mode's shape and the Bode plot.
        The page asks for both at once, and the server answers them in parallel.

    Returns
    -------
    dict
        The figures and table rows, and ``"error"``: the message of a query the command
        line would refuse (then nothing else), or ``""``.
    """
    try:
        req = study.request(query)
        if part == "response":
            model, result = study.simulate(req)
        else:
            analysis = study.analysis(req)
    except DrivetrainError as exc:
        return {"error": str(exc)}
    base = baseline_of(req, part)
    if part != "response":
        base_modes = base and base["modes"]
        return {
            "error": "",
            "bode": figures.bode_figure(analysis["bode"], base and base["bode"]),
            "shape": figures.shape_rows(analysis["modes"], base_modes),
            "modes": figures.mode_rows(analysis["modes"], base_modes),
        }
    units = type(result.metrics).units() if req.maneuver != "launch" else {}
    metrics = result_metrics(result, req.maneuver)
    base_metrics = None if base is None else result_metrics(base, req.maneuver)
    return {
        "error": "",
        "time": figures.time_figure(result, base),
        "metrics": figures.metric_rows(metrics, base_metrics, units),
        "summary": _summary(model, req, result),
    }


def _summary(model, req: Request, result) -> str:
    events = getattr(result, "events", None)
    extra = f", {len(events)} regime changes" if events else ""
    if req.maneuver == "launch":
        t = result.lock_up_time
        extra += ", clutch still slipping" if t != t else f", clutch lock-up at {t:.3f} s"
    return (f"{model.name}, gear {req.gear}, {req.maneuver} at {req.throttle:g} %, "
            f"{len(result.time)} samples to {req.t_end:g} s{extra}")


def _table(header: list[str], rows: list[list[str]], table_id: str):
    from dash import html

    return html.Table(id=table_id, children=[
        html.Thead(html.Tr([html.Th(h) for h in header])),
        html.Tbody([html.Tr([html.Td(c) for c in row]) for row in rows]),
    ])


def _shape_table(rows):
    """The shuffle mode's energy shares as a table with a bar per state (HTML: drawn in
    no time, unlike one more plot)."""
    from dash import html

    if not rows:
        return html.P("This design has no shuffle mode.")

    def bar(share, color):
        if share is None:
            return html.Td("-")
        return html.Td(html.Div(style={"width": f"{120 * share:.0f}px", "height": "10px",
                                       "background": color}), style={"textAlign": "left"})

    return html.Table(id="shape", children=[
        html.Thead(html.Tr([html.Th(h) for h in ("state", "share", "", "baseline", "")])),
        html.Tbody([html.Tr([html.Td(state), html.Td(f"{share:.3f}"), bar(share, "#1f5fa8"),
                             html.Td("-" if base is None else f"{base:.3f}"),
                             bar(base, "#9a9a9a")])
                    for state, share, base in rows]),
    ])


MODE_HEADER = ["#", "mode", "eigenvalue [1/s]", "f [Hz]", "damping [-]", "baseline f [Hz]",
               "baseline damping [-]"]
METRIC_HEADER = ["metric", "unit", "current", "baseline", "change"]


def _number_row(label: str, control_id, value, *, unit: str = "", title: str = "",
                minimum=None, step="any"):
    from dash import dcc, html

    return html.Div(className="row", title=title, children=[
        html.Label(label, htmlFor=control_id if isinstance(control_id, str) else None),
        dcc.Input(id=control_id, type="number", value=value, min=minimum, step=step,
                  debounce=True),
        html.Span(unit),
    ])


def _parameter_groups(study: Study):
    from dash import dcc, html

    groups: dict[str, list] = {}
    for c in study.controls:
        label = c.name.split(".", 1)[1].replace("_", " ")
        if c.symbol:
            label += f" ({c.symbol})"
        groups.setdefault(c.component, []).append(html.Div(children=[
            html.Div(className="row", title=f"{c.name}: {c.meaning}; {c.allowed}", children=[
                html.Label(label),
                dcc.Input(id={"type": "param", "name": c.name}, type="number", value=c.value,
                          min=c.minimum, step="any", debounce=True),
                html.Span(c.unit),
            ]),
            html.Div(f"{c.meaning} ({c.allowed})", className="meaning"),
        ]))
    return [html.Details(open=True, children=[html.Summary(comp.replace("_", " "))] + rows)
            for comp, rows in groups.items()]


def _bond_graph(study: Study):
    from dash import html

    links = study.word_bond_graph()
    chain = [links[0][0]] if links else []
    for a, b in links:
        if a != chain[-1]:
            chain = []  # not one chain: list the bonds instead
            break
        chain.append(b)
    if not chain:
        return html.Ul([html.Li(f"{a} ⇀ {b}") for a, b in links])
    parts = []
    for i, comp in enumerate(chain):
        if i:
            parts.append(html.Span("⇀"))
        parts.append(html.Span(comp.replace("_", " "), className="box"))
    return html.Div(parts, className="bond", id="bond-graph")


def _layout(study: Study, default: Request):
    from dash import dcc, html

    ratios = study.baseline_model.vehicle.gearbox.ratios
    maneuver = html.Details(open=True, children=[
        html.Summary("manoeuvre"),
        html.Div(className="row", children=[
            html.Label("manoeuvre"),
            dcc.Dropdown(id="maneuver", options=list(MANEUVERS), value=default.maneuver,
                         clearable=False, style={"width": "120px"}),
            html.Span(""),
        ]),
        _number_row("throttle", "throttle", default.throttle, unit="%", minimum=0),
        _number_row("event time t-step", "t_step", default.t_step, unit="s", minimum=0),
        _number_row("end time t-end", "t_end", default.t_end, unit="s", minimum=0),
        _number_row("initial speed v0", "v0", default.v0, unit="m/s", minimum=0),
        html.Div(className="row", children=[
            html.Label("gear"),
            dcc.Dropdown(id="gear", options=[{"label": f"{g} (n_g {r:g})", "value": g}
                                             for g, r in enumerate(ratios, start=1)],
                         value=default.gear, clearable=False, style={"width": "120px"}),
            html.Span(""),
        ]),
        html.Div(className="row", children=[
            dcc.Checklist(id="lash_on", options=[{"label": " lash", "value": "on"}], value=[]),
            dcc.Dropdown(id="lash_location", options=["gearbox", "final_drive", "driveshaft"],
                         value="driveshaft", clearable=False, style={"width": "120px"}),
            html.Span(""),
        ]),
        _number_row("lash size", "lash_size", 0.05, unit="rad", minimum=0),
    ])
    buttons = html.Div([
        html.Button("Reset to baseline", id="reset"),
        html.Button("Download CSV", id="download-csv-button"),
        html.Button("Download vehicle TOML", id="download-toml-button"),
        dcc.Download(id="download-csv"), dcc.Download(id="download-toml"),
    ])
    m = study.baseline_model
    return html.Div([
        html.Header(html.H1(f"drivetrain study: {m.name} ({m.spec.description}), "
                            f"{m.vehicle.name}")),
        html.Div(className="main", children=[
            html.Div(className="controls", children=[buttons, maneuver,
                                                     *_parameter_groups(study)]),
            html.Div(className="results", children=[
                html.Div(id="error", className="error"),
                html.Div(id="summary"),
                dcc.Graph(id="time-plots", config={"displaylogo": False}),
                html.H3("Driveability metrics (current against baseline)"),
                html.Div(id="metrics-table"),
                html.H3("Modes"),
                html.Div(id="modes-table"),
                html.H4("Shuffle mode: share of its energy in each state"),
                html.Div(id="shape-table"),
                html.H3("Bode: vehicle acceleration per engine torque"),
                dcc.Graph(id="bode-plot", config={"displaylogo": False}),
                html.H3("Word bond graph"),
                _bond_graph(study),
                html.H3("State equations"),
                html.Pre(study.equations_text(), id="equations"),
            ]),
        ]),
    ])


def create_app(study: Study):
    """The Dash application of a study, its API routes included.

    Parameters
    ----------
    study : Study

    Returns
    -------
    dash.Dash
        ``app.server`` is the Flask application (WSGI) to serve.

    Notes
    -----
    The starting design's tip-in is computed here, which compiles the model
    structure's kernel (once per cache directory) before the first page asks.
    """
    import dash
    from dash import ALL, Input, Output, State, dcc, no_update
    from flask import Response, request

    app = dash.Dash(__name__, serve_locally=True, title="drivetrain study",
                    update_title=None, include_assets_files=False)
    app.index_string = app.index_string.replace("{%css%}", "{%css%}<style>" + _CSS + "</style>")
    default = study.default_request()
    app.layout = _layout(study, default)
    names = [c.name for c in study.controls]

    @lru_cache(maxsize=32)
    def baseline_for(maneuver_key, part):
        req = study.request(maneuver_key)
        try:
            return study.simulate(req)[1] if part == "response" else study.analysis(req)
        except DrivetrainError:
            return None

    def baseline_of(req: Request, part: str):
        """The starting design under the request's manoeuvre (its gear and lash too)."""
        key = (("model", req.model), ("vehicle", req.vehicle), ("gear", req.gear),
               ("v0", req.v0), ("maneuver", req.maneuver), ("throttle", req.throttle),
               ("t_step", req.t_step), ("t_end", req.t_end))
        key += tuple(("lash", f"{k}={v!r}") for k, v in req.lash.items())
        return baseline_for(key, part)

    # compiles the structure's kernels before the first page asks
    result = baseline_of(default, "response")
    if result is not None:
        result_metrics(result, default.maneuver)  # the rigid-body trend's kernel too
    baseline_of(default, "analysis")

    controls = [Input({"type": "param", "name": ALL}, "value"), Input("maneuver", "value"),
                Input("throttle", "value"), Input("t_step", "value"), Input("t_end", "value"),
                Input("v0", "value"), Input("gear", "value"), Input("lash_on", "value"),
                Input("lash_location", "value"), Input("lash_size", "value")]

    def query(values, *rest):
        maneuver, throttle, t_step, t_end, v0, gear, lash_on, location, size = rest
        return query_from_controls(names, values, maneuver, throttle, t_step, t_end, v0, gear,
                                   bool(lash_on), location, size)

    @app.callback(
        Output("time-plots", "figure"), Output("metrics-table", "children"),
        Output("error", "children"), Output("summary", "children"), *controls,
    )
    def update_response(values, *rest):
        out = page_update(study, query(values, *rest), baseline_of, "response")
        if out["error"]:
            return no_update, no_update, out["error"], no_update
        return (out["time"], _table(METRIC_HEADER, out["metrics"], "metrics"), "",
                out["summary"])

    @app.callback(
        Output("bode-plot", "figure"), Output("shape-table", "children"),
        Output("modes-table", "children"), *controls,
    )
    def update_analysis(values, *rest):
        out = page_update(study, query(values, *rest), baseline_of, "analysis")
        if out["error"]:  # the response callback shows the message
            return no_update, no_update, no_update
        return out["bode"], _shape_table(out["shape"]), _table(MODE_HEADER, out["modes"], "modes")

    @app.callback(
        Output({"type": "param", "name": ALL}, "value"), Output("maneuver", "value"),
        Output("throttle", "value"), Output("t_step", "value"), Output("t_end", "value"),
        Output("v0", "value"), Output("gear", "value"), Output("lash_on", "value"),
        Input("reset", "n_clicks"), prevent_initial_call=True,
    )
    def reset(_):
        return ([c.value for c in study.controls], default.maneuver, default.throttle,
                default.t_step, default.t_end, default.v0, default.gear, [])

    states = [State(c.component_id, c.component_property) for c in controls]

    def download(values, rest, text_of, name_of):
        """The file of the current design, or the CLI's message in the error line."""
        try:
            req = study.request(query(values, *rest))
            text = text_of(req)
        except DrivetrainError as exc:
            return no_update, str(exc)
        return dcc.send_string(text, name_of(req)), ""

    @app.callback(Output("download-csv", "data"), Output("error", "children",
                                                         allow_duplicate=True),
                  Input("download-csv-button", "n_clicks"), *states,
                  prevent_initial_call=True)
    def download_csv(_, values, *rest):
        return download(values, rest, study.csv_text, lambda r: f"{r.model}_{r.maneuver}.csv")

    @app.callback(Output("download-toml", "data"), Output("error", "children",
                                                          allow_duplicate=True),
                  Input("download-toml-button", "n_clicks"), *states,
                  prevent_initial_call=True)
    def download_toml(_, values, *rest):
        return download(values, rest, study.vehicle_toml, lambda r: "design.toml")

    def api(compute):
        try:
            doc = compute(study.request(request.args.items(multi=True)))
            status = 200
        except DrivetrainError as exc:
            doc, status = {"error": str(exc)}, 400
        return Response(json.dumps(_json_safe(doc)), status=status, mimetype="application/json")

    app.server.add_url_rule("/api/simulate", "api_simulate",
                            lambda: api(study.simulation_document))
    app.server.add_url_rule("/api/modes", "api_modes", lambda: api(study.modes_document))
    return app


def _json_safe(doc):
    """The document with NaN and infinities as null (JSON has neither); lists of numbers
    come finite already (:func:`~drivetrain.app.study.finite_list`)."""
    if isinstance(doc, dict):
        return {k: _json_safe(v) for k, v in doc.items()}
    if isinstance(doc, float) and not math.isfinite(doc):
        return None
    if isinstance(doc, list) and doc and not isinstance(doc[0], float | None):
        return [_json_safe(v) for v in doc]
    return doc
