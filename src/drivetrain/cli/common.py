"""Options shared by the commands: model, vehicle set, gear, parameter overrides, and
the checks and writing of output files."""

from __future__ import annotations

import argparse
import contextlib
import io
import os
from collections.abc import Iterator, Mapping
from pathlib import Path

from drivetrain.errors import DrivetrainError, ParameterError
from drivetrain.io import check_writable_folder

__all__ = [
    "add_model_option",
    "add_model_options",
    "model_from_args",
    "numeric_model_from_args",
    "parse_sets",
    "number",
    "check_output",
    "figure_formats",
    "FIGURE",
    "CSV",
    "output_error",
]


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


def add_model_option(p: argparse.ArgumentParser, default_model: str = "clutch-driveshaft"):
    """--model, its help listing the model names."""
    p.add_argument("--model", action=_ModelOption, default=default_model, metavar="MODEL")


def add_model_options(p: argparse.ArgumentParser, *, default_model: str = "clutch-driveshaft"):
    """--model, --vehicle, --gear, --set."""
    add_model_option(p, default_model)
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


def numeric_model_from_args(args):
    """The numeric system of the model the options describe (no sympy when it is cached).

    A named model's system comes from the plan an earlier command stored
    (:func:`drivetrain.models.system.numeric_model`); a ``--model`` TOML file is
    built every time.
    """
    if str(args.model).endswith(".toml"):
        return model_from_args(args).numeric
    from drivetrain.models.system import numeric_model

    return numeric_model(args.model, args.vehicle, args.gear, parse_sets(args.set) or None)


def figure_formats() -> dict[str, str]:
    """``{extension: description}`` of the figure formats matplotlib can write.

    Imports matplotlib's base classes only, not pyplot: a figure will be drawn
    anyway when a command is asked for one.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    return {f".{ext}": name for ext, name in FigureCanvasBase.get_supported_filetypes().items()}


#: ``formats`` of :func:`check_output` for a matplotlib figure.
FIGURE = "figure"
#: ``formats`` of :func:`check_output` for a CSV table.
CSV = {".csv": "comma-separated values"}


def check_output(path: str | os.PathLike[str] | None, option: str,
                 formats: Mapping[str, str] | str) -> str | None:
    """Check an output file before any computing; return its format.

    Parameters
    ----------
    path : path-like or None
        The file the option names; None (option not given) passes.
    option : str
        The option, for the message, e.g. ``"--out"``.
    formats : mapping or ``FIGURE``
        ``{extension: description}`` of the formats this output may have (the
        extension with its dot, lower case), or :data:`FIGURE` for every figure
        format matplotlib can write here.

    Returns
    -------
    str or None
        The format: the extension in lower case, without the dot.

    Raises
    ------
    ParameterError
        If the extension is not one of ``formats``, the path is a folder or some
        other thing than a file, its folder is missing or takes no new file, or (for
        a figure) matplotlib cannot write that format on this machine.
    """
    if path is None:
        return None
    what = f"{option} {str(path)!r}"
    target = Path(path)
    ext = target.suffix.lower()
    if formats != FIGURE:
        allowed = dict(formats)
    elif ext[1:] in _OWN_FORMATS:
        # matplotlib's own backends write these: no need to import it to know
        allowed = {ext: ext[1:]}
    else:
        allowed = figure_formats()
    if target.is_dir():
        raise ParameterError(f"{what} is a folder; give a file name")
    if target.exists() and not target.is_file():
        raise ParameterError(f"{what} exists and is not a regular file")
    if not ext or ext not in allowed:
        expected = ", ".join(sorted(figure_formats() if formats == FIGURE else allowed))
        if not ext:
            raise ParameterError(f"{what} has no extension; expected one of {expected}")
        raise ParameterError(f"{what}: unknown extension {ext!r}; expected one of {expected}")
    check_writable_folder(target.parent if str(target.parent) else ".", what)
    if formats == FIGURE and ext[1:] not in _OWN_FORMATS:
        _check_figure_format(ext[1:], what)
    return ext[1:]


#: Formats matplotlib writes by itself (Agg, its PDF, SVG and PostScript backends):
#: known without importing matplotlib, and no trial drawing needed, which would cost a
#: command a third of a second.  (A matplotlibrc that asks for TeX text without TeX
#: installed fails when the figure is drawn, after the computing.)
_OWN_FORMATS = frozenset({"png", "raw", "rgba", "pdf", "svg", "svgz", "ps", "eps"})


def _check_figure_format(fmt: str, what: str) -> None:
    """Draw a small figure with text in ``fmt``, in memory: some formats need more
    than matplotlib (pgf a TeX installation, avif and webp Pillow's codecs)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(1.0, 1.0))
    fig.add_subplot().set_title("x")
    try:
        fig.savefig(io.BytesIO(), format=fmt)
    except Exception as exc:  # noqa: BLE001 - any failure means this format will not be written
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ParameterError(f"{what}: cannot write {fmt} figures here ({reason})") from None


@contextlib.contextmanager
def output_error(option: str, path: str | os.PathLike[str]) -> Iterator[None]:
    """Report an OSError while writing an output as one line that names it.

    The file is written atomically, so the message can say that nothing changed at
    that path; files written before it are kept.
    """
    try:
        yield
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise DrivetrainError(
            f"{option} {str(path)!r}: cannot write the file ({reason}); nothing at that "
            "path was changed"
        ) from exc
