"""``build_report``: compute everything, draw everything, then write the folder."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from drivetrain.errors import DrivetrainError
from drivetrain.io import write_bytes
from drivetrain.parameters import VehicleParameters
from drivetrain.report.content import compute_report
from drivetrain.report.figures import figure_specs, render_figures
from drivetrain.report.files import check_output_folder, make_output_folder
from drivetrain.report.html import render_html

__all__ = ["build_report", "INDEX"]

INDEX = "index.html"


def build_report(
    out_dir: str | os.PathLike[str],
    vehicle: str | VehicleParameters = "textbook",
    overrides: Mapping[str, Any] | None = None,
    *,
    t_end: float = 5.0,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Write the section 6.5 report (``index.html`` and its PNG figures) to ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Report folder; created if missing, but its parent must exist.
    vehicle : str or VehicleParameters
        Shipped set name, TOML path or parameter object (default ``"textbook"``).
    overrides : mapping, optional
        Dotted parameter name -> value, as ``--set``.
    t_end : float
        End time of the simulations [s].
    progress : callable, optional
        Called with a short description before each stage (the command line prints
        them on stderr).

    Returns
    -------
    pathlib.Path
        The ``index.html`` written.

    Raises
    ------
    ParameterError
        If the folder cannot be used or a parameter is invalid.
    DrivetrainError
        If a computation fails (nothing is written then), or a file cannot be written.

    Notes
    -----
    Every result and every figure is made in memory first; files are written only
    afterwards, each through a temporary file and a rename, figures before the page,
    so a page on disk never points at a figure that is not there.
    """
    path = check_output_folder(out_dir)
    start = time.perf_counter()
    say = progress or (lambda stage: None)
    content = compute_report(vehicle, overrides, t_end=t_end, progress=say)
    specs = figure_specs(content)
    say(f"{len(specs)} figures")
    images = render_figures(specs)
    say("writing the page")
    page = render_html(content, specs, images, elapsed=time.perf_counter() - start)
    make_output_folder(path)
    index = path / INDEX
    try:
        for name, data in images.items():
            write_bytes(path / name, data)
        write_bytes(index, page.encode("utf-8"))
    except OSError as exc:
        raise DrivetrainError(f"cannot write the report into {str(path)!r}: {exc}") from exc
    return index
