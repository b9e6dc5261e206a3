"""Entry point of the ``drivetrain`` command.

Each sub-command lives in its own module with ``add_parser(subparsers)`` and
``run(args) -> int``. User errors (any :class:`DrivetrainError`) print one line to
stderr and exit with status 2, without a traceback. SIGINT (Ctrl-C) and SIGTERM
remove the temporary file of any output being written, print one line and exit
with 128 plus the signal's number: 130 and 143.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import threading

from drivetrain.errors import DrivetrainError
from drivetrain.io import exit_at_once, remove_temporaries

__all__ = ["main", "build_parser", "COMMANDS"]

# command name -> module under drivetrain.cli
COMMANDS = {
    "simulate": "simulate_cmd",
    "steady": "steady_cmd",
    "modes": "modes_cmd",
    "bode": "bode_cmd",
    "equations": "equations_cmd",
    "params": "params_cmd",
    "bondgraph": "bondgraph_cmd",
    "report": "report_cmd",
    "sweep": "sweep_cmd",
    "metrics": "metrics_cmd",
    "campbell": "campbell_cmd",
    "app": "app_cmd",
    "cache": "cache_cmd",
    "export": "export_cmd",
}


# one-line help of each command, shown without importing it
HELP = {
    "simulate": "simulate a throttle manoeuvre",
    "steady": "steady state at a vehicle speed",
    "modes": "natural frequencies and damping ratios",
    "bode": "frequency response engine torque -> vehicle speed, acceleration",
    "equations": "state equations of a model",
    "params": "list the parameters of a vehicle set",
    "bondgraph": "derive the state equations of a bond graph TOML file",
    "report": "HTML report that reproduces the chapter's examples",
    "sweep": "parameter sweep (in-process or on a Dask cluster)",
    "metrics": "driveability metrics of a manoeuvre",
    "campbell": "Campbell diagram of the modes against engine orders",
    "app": "study app in the browser: every parameter, live response and modes",
    "cache": "show or clear the cache of compiled kernels and derived equations",
    "export": "export a model for other tools (an FMU)",
}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other user error."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser; with ``only``, just that command is imported and complete.

    Importing a command pulls in sympy, scipy and the models, so the other
    commands stay stubs that only carry their help line: ``drivetrain --help``
    and every command start without loading what they do not use.
    """
    parser = _Parser(
        prog="drivetrain",
        description="Vehicle driveline dynamics on a bond-graph core.",
    )
    from drivetrain import __version__

    parser.add_argument(
        "--version", action="version", version=f"drivetrain {__version__}",
        help="print the version and exit",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, module in COMMANDS.items():
        if only is not None and name != only:
            sub.add_parser(name, help=HELP.get(name, ""), add_help=False)
            continue
        mod = importlib.import_module(f"drivetrain.cli.{module}")
        p = mod.add_parser(sub)
        p.set_defaults(_run=mod.run)
    return parser


class _Interrupted(KeyboardInterrupt):
    """Raised by the CLI's handler of SIGINT and SIGTERM; ``signum`` is the signal."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


_STOPPED = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated"}


def _on_signal(signum: int, frame) -> None:
    """Remove the temporary outputs, then unwind (a second signal ends the process at once)."""
    remove_temporaries()
    signal.signal(signum, exit_at_once)
    raise _Interrupted(signum)



@contextlib.contextmanager
def _signals_handled():
    """Install the handlers of SIGINT and SIGTERM for the duration of a command.

    Only the main thread may set handlers; called from another thread (an
    application that runs commands in a worker), the host's handling stays.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _on_signal) for s in _STOPPED}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


#: Commands whose ``--plot`` figure is drawn by a second process
#: (:class:`drivetrain.figures.FigureProcess`), started before the options are parsed.
DRAWN_APART = ("simulate",)


@contextlib.contextmanager
def _figure_process(command: str | None, argv: list[str]):
    """The figure process of a command that will draw one, started first: it imports
    matplotlib while this process imports and computes what the command needs."""
    if command not in DRAWN_APART or not any(a == "--plot" or a.startswith("--plot=")
                                             for a in argv):
        yield None
        return
    from drivetrain.figures import FigureProcess

    with FigureProcess() as painter:
        yield painter


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    prog = f"drivetrain {command}" if command in COMMANDS else "drivetrain"
    try:
        with _signals_handled(), _figure_process(command, argv) as painter:
            parser = build_parser(command if command in COMMANDS else "")
            args = parser.parse_args(argv)
            args._painter = painter
            try:
                return int(args._run(args) or 0)
            except DrivetrainError as exc:
                print(f"drivetrain {args.command}: error: {exc}", file=sys.stderr)
                return 2
            except BrokenPipeError:  # pragma: no cover - e.g. piped into head
                return 0
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"{prog}: {_STOPPED.get(signum, 'interrupted')}", file=sys.stderr)
        return 128 + signum


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
