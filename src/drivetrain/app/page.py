"""The study page and its JSON API (a Flask application), served from the installed
packages only.

:func:`create_app` builds the application of a :class:`~drivetrain.app.study.Study`.
The page is one template (``templates/study.html``) with its script and style sheet
(``static/``) and plotly.js from the installed plotly package, so it works without a
network. Its script keeps the design in the controls: each change asks
``/api/page/response`` and ``/api/page/analysis`` for the whole design, and the server
answers from it alone, so two pages never see each other's changes.

The page draws with plotly.js directly rather than through a component framework: on
2 cores a framework's own rendering of the controls and of each answer cost about
80 ms of a control change (``benchmarks/bench_app.py``, docs/app.md).
"""

from __future__ import annotations

import json
import math
from functools import lru_cache

from drivetrain.app import figures
from drivetrain.app.study import MANEUVERS, Request, Study, result_metrics
from drivetrain.components.backlash import LASH_LOCATIONS
from drivetrain.errors import DrivetrainError

__all__ = ["create_app", "page_update"]


def page_update(study: Study, query, baseline_of, part: str = "response") -> dict:
    """What the page shows for a query: the response part or the analysis part.

    Parameters
    ----------
    study : Study
    query : sequence of (str, object)
        The API query of the page's controls (``static/study.js`` ``designQuery``).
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
    events = getattr(result, "events", None)  # a model with regimes (lash, clutch slip)
    extra = "".join(f", lash at {where} {size:g} rad" for where, size in req.lash.items())
    extra += "" if events is None else f", {len(events)} regime changes"
    if req.maneuver == "launch":
        t = result.lock_up_time
        extra += ", clutch still slipping" if t != t else f", clutch lock-up at {t:.3f} s"
    return (f"{model.name}, gear {req.gear}, {req.maneuver} at {req.throttle:g} %, "
            f"{len(result.time)} samples to {req.t_end:g} s{extra}")


def _number(value) -> str:
    """A value as its box shows it: integers without a decimal point, others exact."""
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)


def _chain(links) -> list[str]:
    """The components of a word bond graph that is one chain, in order; [] otherwise."""
    chain = [links[0][0]] if links else []
    for a, b in links:
        if a != chain[-1]:
            return []
        chain.append(b)
    return chain


def _page_context(study: Study, default: Request) -> dict:
    groups: dict[str, list] = {}
    for c in study.controls:
        groups.setdefault(c.component, []).append(c)
    links = study.word_bond_graph()
    return {
        "model": study.baseline_model,
        "default": default,
        "maneuvers": MANEUVERS,
        "manoeuvre_numbers": [
            ("throttle", "throttle", default.throttle, "%"),
            ("t_step", "event time t-step", default.t_step, "s"),
            ("t_end", "end time t-end", default.t_end, "s"),
            ("v0", "initial speed v0", default.v0, "m/s"),
        ],
        "ratios": study.baseline_model.vehicle.gearbox.ratios,
        "lash_locations": LASH_LOCATIONS,
        "groups": list(groups.items()),
        "links": links,
        "chain": _chain(links),
        "equations": study.equations_text(),
    }


def create_app(study: Study, notify=None):
    """The Flask application of a study: the page and its JSON API.

    Parameters
    ----------
    study : Study
    notify : callable, optional
        Called with one line of text before the kernels are compiled, where they
        are (the first start in a cache directory).

    Returns
    -------
    flask.Flask
        A WSGI application (``drivetrain app`` serves it with threads).

    Notes
    -----
    The starting design's tip-in is computed here, which compiles the model
    structure's kernel (once per cache directory) before the first page asks.
    """
    from importlib.resources import files

    from flask import Flask, Response, render_template, request, send_file

    app = Flask(__name__)
    app.jinja_env.filters["number"] = _number
    default = study.default_request()
    plotly_js = files("plotly") / "package_data" / "plotly.min.js"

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
    if notify is not None:
        names = study.kernels_to_compile(default)
        if names:
            notify(f"compiling the simulation kernels of {' and '.join(names)} once for this "
                   "cache directory (15-40 s; later starts load the machine code from it)")
    result = baseline_of(default, "response")
    if result is not None:
        result_metrics(result, default.maneuver)  # the rigid-body trend's kernel too
    baseline_of(default, "analysis")
    context = _page_context(study, default)

    def reply(doc, status=200):
        return Response(json.dumps(_json_safe(doc)), status=status, mimetype="application/json")

    def api(compute):
        try:
            return reply(compute(study.request(request.args.items(multi=True))))
        except DrivetrainError as exc:
            return reply({"error": str(exc)}, 400)

    def download(text_of, name_of, mimetype):
        try:
            req = study.request(request.args.items(multi=True))
            text = text_of(req)
        except DrivetrainError as exc:
            return reply({"error": str(exc)}, 400)
        return Response(text, mimetype=mimetype, headers={
            "Content-Disposition": f'attachment; filename="{name_of(req)}"'})

    @app.get("/")
    def page():
        return render_template("study.html", **context)

    @app.get("/favicon.ico")
    def no_icon():
        return Response(status=204)  # the page has no icon; a 404 only fills the log

    @app.get("/vendor/plotly.min.js", endpoint="plotly_js")
    def plotly_js_file():
        return send_file(plotly_js, mimetype="text/javascript", max_age=3600)

    @app.get("/api/page/<part>")
    def page_part(part):
        if part not in ("response", "analysis"):
            return reply({"error": f"/api/page/{part}: expected response or analysis"}, 404)
        out = page_update(study, request.args.items(multi=True), baseline_of, part)
        return reply(out, 400 if out["error"] else 200)

    app.add_url_rule("/api/simulate", "api_simulate", lambda: api(study.simulation_document))
    app.add_url_rule("/api/modes", "api_modes", lambda: api(study.modes_document))
    app.add_url_rule("/api/csv", "api_csv", lambda: download(
        study.csv_text, lambda r: f"{r.model}_{r.maneuver}.csv", "text/csv"))
    app.add_url_rule("/api/toml", "api_toml", lambda: download(
        study.vehicle_toml, lambda r: "design.toml", "application/toml"))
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
