"""Options shared by the commands: model, vehicle set, gear, parameter overrides."""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from drivetrain.errors import ParameterError
from drivetrain.simulation.result import finish_atomic

__all__ = ["add_model_options", "model_from_args", "parse_sets", "save_figure", "number"]


def number(text: str) -> float:
    """argparse type: a finite float, with a message naming the bad value."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


class _ModelOption(argparse.Action):
    """``--model``, whose help lists the model names only when it is shown.

    The names come from :mod:`drivetrain.models`, which imports sympy and the bond
    graph; a sweep started from its stored plan never needs them.
    """

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)

    @property
    def help(self) -> str:
        from drivetrain.models import MODEL_NAMES

        return (
            f"one of {', '.join(MODEL_NAMES)} (default {self.default}), or a TOML file "
            "with an ordered list of components"
        )

    @help.setter
    def help(self, value) -> None:
        # argparse assigns the help text on construction; the property computes it
        pass


def add_model_options(p: argparse.ArgumentParser, *, default_model: str = "clutch-driveshaft"):
    """--model, --vehicle, --gear, --set."""
    p.add_argument("--model", action=_ModelOption, default=default_model, metavar="MODEL")
    p.add_argument(
        "--vehicle",
        default="textbook",
        metavar="SET_OR_TOML",
        help="shipped parameter set name or a TOML file (default textbook)",
    )
    p.add_argument("--gear", type=int, default=1, metavar="N", help="selected gear (default 1)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter, e.g. --set clutch.stiffness=800 (repeatable)",
    )


def parse_sets(items: list[str]) -> dict[str, str]:
    """``["a.b=1", ...]`` -> ``{"a.b": "1"}``; ParameterError for a malformed item."""
    out: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise ParameterError(f"--set {item!r}: expected NAME=VALUE, e.g. clutch.stiffness=800")
        out[name.strip()] = value.strip()
    return out


def model_from_args(args, name: str | None = None):
    """Build the model the options describe.

    ``--model`` may also name a TOML file with an ordered list of components
    (see :mod:`drivetrain.models.custom`); its gear is the file's.
    """
    from drivetrain.models import build_model

    name = name or args.model
    if str(name).endswith(".toml"):
        from drivetrain.models import load_custom_model

        if args.set:
            raise ParameterError("--set does not apply to a --model TOML file; edit the file")
        vehicle = None if args.vehicle == "textbook" else args.vehicle
        return load_custom_model(name, vehicle)
    return build_model(name, args.vehicle, args.gear, parse_sets(args.set) or None)


def save_figure(fig, path: str | Path) -> None:
    """Save a matplotlib figure atomically (format from the file extension)."""
    path = Path(path)
    suffix = path.suffix or ".png"
    fd, tmp = tempfile.mkstemp(
        dir=str(path.parent) if str(path.parent) else ".", prefix=f".{path.stem}.", suffix=suffix
    )
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        finish_atomic(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def check_writable(path: str | None, what: str) -> None:
    """Fail early, before any computing, if an output file cannot be written."""
    if path is None:
        return
    parent = Path(path).resolve().parent
    if not parent.is_dir():
        raise ParameterError(f"{what} {path!r}: folder {str(parent)!r} does not exist")
    if Path(path).is_dir():
        raise ParameterError(f"{what} {path!r} is a folder; give a file name")
