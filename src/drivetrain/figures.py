"""Matplotlib figures: made without pyplot where none is in use, saved atomically,
and drawn in a second process while a command computes.

Importing pyplot costs a command a few tenths of a second and picks an
interactive backend; a figure that is only saved needs neither.  Where the
caller has imported pyplot (a script that shows figures, a notebook) a figure is
made through it, so that ``plt.show()`` and inline display work as usual.

Importing matplotlib and drawing a figure take a command about 0.8 s, as long as
its computing.  :class:`FigureProcess` starts a second Python process that
imports matplotlib while the command computes; the command then sends it the
data (plain numbers: a JSON header and the arrays' bytes, nothing executable)
and the process draws and writes the file (:func:`save_figure`), on the other
core.  What it draws is a function of this module (:data:`DRAWINGS`), the same
one the result's ``plot()`` calls in-process.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

__all__ = [
    "DRAWINGS",
    "FigureProcess",
    "close_figure",
    "new_figure",
    "save_figure",
    "time_panels",
]

#: Resolution of saved raster figures [dots per inch].
DPI = 110


def new_figure(**kwargs):
    """A matplotlib Figure (``figsize`` etc. as for ``matplotlib.figure.Figure``)."""
    if "matplotlib.pyplot" in sys.modules:
        return sys.modules["matplotlib.pyplot"].figure(**kwargs)
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def close_figure(fig) -> None:
    """Release a figure: pyplot forgets it if it manages it."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)


def save_figure(fig, path: str | os.PathLike[str]) -> None:
    """Save a matplotlib figure atomically, in the format of the file extension, and
    release it.

    Raises
    ------
    ParameterError
        If the path has no extension.
    OSError
        If the file cannot be written (nothing at the path is changed then).
    """
    from drivetrain.errors import ParameterError
    from drivetrain.io.atomic import atomic_output

    fmt = Path(path).suffix.lower()[1:]
    if not fmt:
        raise ParameterError(f"figure file {str(path)!r} has no extension, e.g. .png")
    try:
        with atomic_output(path) as fh:
            fig.savefig(fh, format=fmt, dpi=DPI)
    finally:
        close_figure(fig)


def time_panels(time, panels: Sequence[tuple[str, Sequence[float]]], *, title: str,
                xlabel: str = "Time [s]", fig=None):
    """Stacked panels of signals over one time axis; returns the Figure.

    Parameters
    ----------
    time : array of float
        Sample times [s].
    panels : sequence of (label, values)
        Each panel's y-axis label (with its unit) and its values at `time`.
    title : str
        The figure's title.
    xlabel : str
        Label of the shared time axis.
    fig : Figure, optional
        Draw into this figure instead of a new one.
    """
    if fig is None:
        fig = new_figure(figsize=(7, 2.1 * len(panels)))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (label, values) in zip(axes, panels, strict=True):
        ax.plot(time, values, lw=1.2)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.4)
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(title, fontsize=10)
    # fixed margins in inches: tight_layout measures every text first, most of the
    # time of drawing this figure
    h = fig.get_figheight()
    fig.subplots_adjust(left=0.12, right=0.97, top=1.0 - 0.4 / h, bottom=0.5 / h, hspace=0.25)
    return fig


#: The drawings a :class:`FigureProcess` makes, by name.
DRAWINGS = {"time_panels": time_panels}


class FigureProcess:
    """A second process that draws one figure and saves it, started before the data exists.

    Use as a context manager around the computing, :meth:`send` the data when it is
    there and :meth:`wait` for the file; leaving the context before (an error, an
    interrupt) stops the process, which then removes its temporary file, so nothing
    is written.

    The process can be started before the figure's file is known (the command line
    starts it before it parses its options, :func:`drivetrain.cli.main.main`).
    """

    def __init__(self):
        self.path: str | None = None
        # one pipe for the reply and any diagnostics, so neither can fill up unread
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "drivetrain.figures"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        )
        self._writer: threading.Thread | None = None

    def send(self, path: str | os.PathLike[str], drawing: str, time,
             panels: Sequence[tuple[str, Sequence[float]]], **options) -> None:
        """Send the data of drawing `drawing` (a name in :data:`DRAWINGS`: its time axis
        [s], its panels as (label, values) and its keyword options) for the figure
        file `path` (its extension gives the format; check it first, e.g. with
        ``drivetrain.cli.common.check_output``) without waiting: the process draws
        while this one goes on; :meth:`wait` for the file."""
        import numpy as np

        self.path = str(path)
        if drawing not in DRAWINGS:
            raise ValueError(f"unknown drawing {drawing!r}; known: {', '.join(DRAWINGS)}")
        data = np.array([np.asarray(time, float)] + [np.asarray(v, float) for _, v in panels])
        header = {"drawing": drawing, "path": self.path, "labels": [lb for lb, _ in panels],
                  "shape": list(data.shape), "options": options}
        payload = json.dumps(header).encode() + b"\n" + data.astype("<f8").tobytes()
        # the pipe holds less than the data: a thread writes while the process
        # may still be importing
        self._writer = threading.Thread(target=self._write, args=(payload,), daemon=True)
        self._writer.start()

    def _write(self, payload: bytes) -> None:
        try:
            self._proc.stdin.write(payload)
            self._proc.stdin.close()
        except (BrokenPipeError, ValueError):  # the process ended; wait() says why
            pass

    def wait(self) -> None:
        """Wait until the figure sent is written.

        Raises
        ------
        OSError
            If the file cannot be written, as :func:`save_figure` would raise it.
        DrivetrainError
            If matplotlib cannot draw it here (TeX text asked for and not installed).
        RuntimeError
            If the process failed otherwise (its last line in the message).
        """
        if self._writer is None:
            raise RuntimeError("nothing was sent to the figure process")
        self._writer.join()
        out = self._proc.stdout.read().decode(errors="replace")
        self._proc.wait()
        lines = out.strip().splitlines()
        try:
            reply = json.loads(lines[-1]) if lines else None
        except ValueError:
            reply = None
        if not isinstance(reply, dict):
            why = lines[-1] if lines else f"exit status {self._proc.returncode}"
            raise RuntimeError(f"the figure process did not write {self.path!r}: {why}")
        if reply.get("errno") is not None:
            raise OSError(reply["errno"], reply["strerror"], self.path)
        if reply.get("failed"):
            from drivetrain.errors import DrivetrainError

            raise DrivetrainError(f"figure {self.path!r} cannot be drawn here: {reply['failed']}")

    def close(self) -> None:
        """Stop the process if it still runs (it removes its temporary file)."""
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:  # pragma: no cover - a hung process
                self._proc.kill()
                self._proc.wait()
        for pipe in (self._proc.stdin, self._proc.stdout):
            with contextlib.suppress(OSError):
                pipe.close()

    def __enter__(self) -> FigureProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _serve() -> int:
    """The second process of :class:`FigureProcess`: read, draw, save, reply."""
    from drivetrain.io.atomic import exit_at_once

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, exit_at_once)
    # the imports are this process's head start on the command's computing
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401
    import numpy as np

    stream = sys.stdin.buffer
    line = stream.readline()
    if not line:  # the command needed no figure after all
        return 0
    header = json.loads(line)
    shape = tuple(header["shape"])
    data = np.frombuffer(stream.read(), dtype="<f8").reshape(shape)
    panels = list(zip(header["labels"], data[1:], strict=True))
    try:
        save_figure(DRAWINGS[header["drawing"]](data[0], panels, **header["options"]),
                    header["path"])
    except OSError as exc:
        reply = {"errno": exc.errno, "strerror": exc.strerror or str(exc)}
    except Exception as exc:  # noqa: BLE001 - e.g. TeX text asked for and not installed
        lines = str(exc).strip().splitlines()
        reply = {"failed": lines[0] if lines else type(exc).__name__}
    else:
        reply = {"written": True}
    sys.stdout.write("\n" + json.dumps(reply) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(_serve())
