"""Figures: the stacked time panels and the second process that draws and saves them."""

import io
import os

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from drivetrain.figures import FigureProcess, save_figure, time_panels

T = np.linspace(0.0, 2.0, 201)
PANELS = [("a [m]", np.sin(T)), ("b [s]", np.cos(3 * T)), ("c [N m]", T**2)]


def test_time_panels_draws_one_axis_per_panel_with_its_data_and_label():
    fig = time_panels(T, PANELS, title="study")
    assert len(fig.axes) == 3
    for ax, (label, values) in zip(fig.axes, PANELS, strict=True):
        (line,) = ax.get_lines()
        assert_array_equal(line.get_xdata(), T)
        assert_array_equal(line.get_ydata(), values)
        assert ax.get_ylabel() == label
    assert fig.axes[-1].get_xlabel() == "Time [s]"
    assert fig.get_suptitle() == "study"


def _pixels(data: bytes) -> np.ndarray:
    from matplotlib.image import imread

    return imread(io.BytesIO(data), format="png")


def test_figure_process_writes_the_figure_plot_would(tmp_path):
    """The figure drawn by the second process is the one drawn in-process, pixel for pixel."""
    here, there = tmp_path / "here.png", tmp_path / "there.png"
    save_figure(time_panels(T, PANELS, title="study"), here)
    with FigureProcess() as painter:
        painter.send(there, "time_panels", T, PANELS, title="study")
        painter.wait()
    assert there.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert_array_equal(_pixels(there.read_bytes()), _pixels(here.read_bytes()))
    assert sorted(os.listdir(tmp_path)) == ["here.png", "there.png"]


def test_leaving_without_data_writes_nothing_and_stops_the_process(tmp_path):
    with FigureProcess() as painter:
        proc = painter._proc
    assert proc.poll() is not None
    assert os.listdir(tmp_path) == []


def test_a_write_that_fails_there_raises_oserror_here(tmp_path):
    """Guards against a lost reason: the second process's OSError (here a missing
    folder) comes back as an OSError with its errno and text."""
    target = tmp_path / "gone" / "f.png"
    with FigureProcess() as painter:
        painter.send(target, "time_panels", T, PANELS, title="x")
        with pytest.raises(OSError) as info:
            painter.wait()
    assert info.value.errno is not None and info.value.strerror
    assert not target.parent.exists()


def test_only_the_module_drawings_are_sent(tmp_path):
    with FigureProcess() as painter:
        with pytest.raises(ValueError, match="unknown drawing 'os.system'; known: time_panels"):
            painter.send(tmp_path / "f.png", "os.system", T, PANELS)
        with pytest.raises(RuntimeError, match="nothing was sent"):
            painter.wait()
    assert os.listdir(tmp_path) == []
