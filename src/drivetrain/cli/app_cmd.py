"""``drivetrain app``: the study app, a local web page (docs/app.md)."""

from __future__ import annotations

__all__ = ["add_parser", "run", "serve"]


def add_parser(sub):
    p = sub.add_parser(
        "app",
        help="study app in the browser: every parameter, live response, modes, Bode",
        description="Serve the study app on this machine and open it in the browser: "
        "move any parameter of the model and see the time response, the modes, the Bode "
        "plot and the driveability metrics change against the starting design. The page "
        "and its JSON API (/api/simulate, /api/modes) work offline.",
    )
    from drivetrain.cli.common import add_model_options

    add_model_options(p)
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on, and only there (default 127.0.0.1: this machine only)",
    )
    p.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    p.add_argument("--no-open", action="store_true", help="do not open the browser")
    return p


def run(args) -> int:
    import sys

    from drivetrain.errors import ParameterError

    if not 0 <= args.port <= 65535:
        raise ParameterError(f"--port {args.port}: expected a port number from 0 to 65535")
    from importlib.util import find_spec

    if find_spec("flask") is None or find_spec("plotly") is None:  # pragma: no cover
        raise ParameterError(
            "drivetrain app needs flask and plotly: pip install 'drivetrain[app]'"
        )
    from drivetrain.app import Study, create_app
    from drivetrain.cli.common import parse_sets

    study = Study(args.model, args.vehicle, args.gear, parse_sets(args.set))
    app = create_app(study, notify=lambda line: print(f"drivetrain app: {line}",
                                                      file=sys.stderr, flush=True))
    serve(app, args.host, args.port, open_browser=not args.no_open)
    return 0


def serve(app, host: str, port: int, *, open_browser: bool = False, ready=None) -> None:
    """Serve the app on ``host:port`` until interrupted (threads: one per request).

    Parameters
    ----------
    app : flask.Flask
        A WSGI application (:func:`drivetrain.app.create_app`).
    host : str
        The one address listened on.
    port : int
        0 picks a free port.
    open_browser : bool
        Open the page in the default browser once the server listens.
    ready : callable, optional
        Called with the URL once the server listens.
    """
    import sys

    from werkzeug.serving import make_server

    from drivetrain.errors import DrivetrainError

    try:
        server = make_server(host, port, app, threaded=True)
    except (OSError, SystemExit) as exc:
        reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        raise DrivetrainError(f"--host {host} --port {port}: cannot listen there ({reason})") \
            from None
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{server.server_port}/"
    print(f"drivetrain app: serving {url} (Ctrl+C stops)", file=sys.stderr, flush=True)
    if ready is not None:
        ready(url)
    if open_browser:
        import webbrowser

        webbrowser.open(url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
