"""Running the command line in the test's own process."""

from __future__ import annotations

from drivetrain.cli.main import main

__all__ = ["run_command"]


def run_command(capsys, *args) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``drivetrain ARGS``; argparse's exits count too."""
    try:
        rc = main([str(a) for a in args])
    except SystemExit as exc:
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err
