"""Entry point of the ``drivetrain`` command.

Each sub-command lives in its own module with ``add_parser(subparsers)`` and
``run(args) -> int``. User errors (any :class:`DrivetrainError`) print one line to
stderr and exit with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from drivetrain.errors import DrivetrainError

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
    "app": "interactive study window with sliders",
    "cache": "show or clear the cache of compiled kernels and derived equations",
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


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(command if command in COMMANDS else "")
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except DrivetrainError as exc:
        print(f"drivetrain {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover - e.g. piped into head
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
